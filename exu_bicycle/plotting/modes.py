"""The modes of the linearised car: the root locus against speed, and the steady-turn modes
against lateral acceleration."""
from __future__ import annotations

import numpy as np
from matplotlib import rc_context

from . import STYLE, new_figure


def root_locus_figure(rows, name: str, critical_speed: float | None = None, theory=None):
    """The lateral poles of the linearised multibody car against speed, with the theory's.

    Parameters
    ----------
    rows : list of dict
        One per pole and speed: ``speed_m_s``, ``real_1_s``, ``imag_rad_s``,
        ``theory_real_1_s``, ``theory_imag_rad_s`` (the ``modes`` CSV rows).
    name : str
        Scenario name (title).
    critical_speed : float, optional
        The theory's critical speed [m/s], marked where it falls in the speed range.
    theory : dict, optional
        The theory's poles sampled finely over the speed range, ``speed_m_s`` and per mode
        (``lateral_1``, ``lateral_2``) an array of complex eigenvalues, drawn as its lines (a
        line through the rows' few speeds would cut straight across the breakaway, where the
        complex pair becomes two real roots); default the rows' own theory columns.

    Returns
    -------
    matplotlib.figure.Figure
        Left: the poles in the complex plane (multibody markers coloured by speed, theory as
        a line); right: the real parts against speed, with the critical speed marked.
    """
    with rc_context(STYLE):
        return _draw_root_locus(rows, name, critical_speed, theory)


def _draw_root_locus(rows, name, critical_speed, theory):
    figure, (plane, real) = new_figure(3.6, ncols=2)
    speeds = np.array([row["speed_m_s"] for row in rows], dtype=float)
    for mode, marker in (("lateral_1", "o"), ("lateral_2", "s")):
        mine = [row for row in rows if row["mode"] == mode]
        v = np.array([row["speed_m_s"] for row in mine], dtype=float)
        re = np.array([row["real_1_s"] for row in mine], dtype=float)
        im = np.array([row["imag_rad_s"] for row in mine], dtype=float)
        if theory is None:
            th_v = v
            th_re = np.array([row["theory_real_1_s"] for row in mine], dtype=float)
            th_im = np.array([row["theory_imag_rad_s"] for row in mine], dtype=float)
        else:
            th_v = np.asarray(theory["speed_m_s"], dtype=float)
            th_re, th_im = np.real(theory[mode]), np.imag(theory[mode])
        points = plane.scatter(re, im, c=v, cmap="viridis", marker=marker, s=14, zorder=3,
                               vmin=speeds.min(), vmax=speeds.max())
        plane.plot(th_re, th_im, color="0.2", linewidth=0.9, zorder=4)
        real.plot(v, re, marker=marker, linestyle="none", markersize=3.5, color="C0",
                  label=f"multibody {mode} (Exudyn linearisation)")
        real.plot(th_v, th_re, color="0.2", linewidth=0.9,
                  label="linear theory" if mode == "lateral_1" else None)
    plane.axvline(0.0, color="0.5", linewidth=0.6)
    plane.axhline(0.0, color="0.5", linewidth=0.6)
    plane.set_xlabel("real part [1/s]")
    plane.set_ylabel("imaginary part [rad/s]")
    plane.set_title("lateral poles (colour: speed)")
    figure.colorbar(points, ax=plane, label="speed [m/s]")
    real.axhline(0.0, color="0.5", linewidth=0.6)
    if critical_speed is not None and speeds.min() <= critical_speed <= speeds.max():
        real.axvline(critical_speed, color="C3", linestyle="--", linewidth=1.0,
                     label=f"theory critical speed {critical_speed:.1f} m/s")
    real.set_xlabel("speed [m/s]")
    real.set_ylabel("real part [1/s]")
    real.set_title("real parts against speed")
    figure.legend(*real.get_legend_handles_labels(), loc="outside lower center", ncols=2)
    figure.suptitle(f"{name}: root locus of the linearised car against speed")
    return figure


def steady_turn_figure(rows, name: str):
    """ω_n and ζ of the lateral pair about steady turns against lateral acceleration.

    Parameters
    ----------
    rows : list of dict
        One per steer angle: ``lateral_acceleration_m_s2``, ``natural_frequency_rad_s``,
        ``damping_ratio``, ``stable``, ``settled`` (the steady-turn CSV rows).
    name : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    with rc_context(STYLE):
        return _draw_steady_turn(rows, name)


def _draw_steady_turn(rows, name):
    figure, (omega, zeta) = new_figure(3.3, ncols=2, sharex=True)
    kept = [row for row in rows if row["settled"] and row["natural_frequency_rad_s"] is not None]
    ay = [row["lateral_acceleration_m_s2"] for row in kept]
    omega.plot(ay, [row["natural_frequency_rad_s"] for row in kept], marker="o", markersize=3,
               label="multibody, body-frame linearisation")
    zeta.plot(ay, [row["damping_ratio"] for row in kept], marker="o", markersize=3,
              label="multibody, body-frame linearisation")
    zeta.axhline(1.0, color="0.5", linewidth=0.6, linestyle=":")
    omega.set_xlabel("lateral acceleration a_y [m/s²]")
    zeta.set_xlabel("lateral acceleration a_y [m/s²]")
    omega.set_ylabel("natural frequency ω_n [rad/s]")
    zeta.set_ylabel("damping ratio ζ [-]")
    omega.set_title("natural frequency")
    zeta.set_title("damping ratio")
    figure.legend(*omega.get_legend_handles_labels(), loc="outside lower center")  # off the points
    unsteady = [row for row in rows if not row["settled"]]
    note = (f" (not steady from {min(row['steer_deg'] for row in unsteady):g}° steer)"
            if unsteady else "")
    figure.suptitle(f"{name}: modes about steady turns{note}")
    return figure


__all__ = ["root_locus_figure", "steady_turn_figure"]
