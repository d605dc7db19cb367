"""The manoeuvres' own figures: what a handling engineer reads off each test.

- the ramp (slowly increasing steer): the understeer δ − l/R against a_y with the fitted
  understeer gradient and the theory's K, and δ against a_y with the regression that gives
  the angle at 0.3 g;
- the sine with dwell: steer and yaw rate against time with the standard's instants (BOS,
  COS, COS + 1.00 s, COS + 1.75 s) and ψ̇_peak, and the lateral displacement with its 1.07 s
  instant;
- the fishhook: steer and yaw rate with the reversal, and the sideslip with the spin threshold;
- braking and power-off in a turn: the yaw rate against that of a car that stays on the
  initial circle, with t0, t0 + 0.5 s and t0 + 1 s, and the path against the initial circle;
- the straight-line stop: the speed against the brake's target u_0(t) and the distance.

Each function takes the multibody and theory Results of one scenario and returns a Figure;
the numbers are the manoeuvre's own metrics (no physics here). :data:`FIGURES` registers them by
manoeuvre class; ``compare`` and ``report`` write ``<scenario>_<name>.png`` of each.
"""
from __future__ import annotations

import math

import numpy as np

from ..analysis.braking_metrics import INSTANTS_S
from ..analysis.dwell_metrics import DISPLACEMENT_LIMIT_M, DISPLACEMENT_TIME_S, lateral_offset
from ..analysis.input_metrics import GRADIENT_FIT_M_S2, REFERENCE_FIT_G, understeer_curve
from ..analysis.manoeuvre_metrics import measure
from ..manoeuvres import BrakingInTurn, Fishhook, LiftOffInTurn, Ramp, SineWithDwell, StraightStop
from ..manoeuvres.registry import ByManoeuvre
from ..physics.speed_control import reference_speed
from ..schema import GRAVITY
from ..theory.bicycle import understeer_gradient
from . import new_figure


def _understeer(result):
    """The ramp's handling-diagram data of a Result in degrees: (a_y [m/s^2], δ [deg],
    δ − l/R [deg]) (:func:`exu_bicycle.analysis.input_metrics.understeer_curve` from the
    ramp's start)."""
    ay, delta, understeer = understeer_curve(result, result.scenario.steer.start)
    return ay, np.degrees(delta), np.degrees(understeer)


def ramp_figure(multibody, theory):
    """Handling diagram of a slowly increasing steer: understeer and steer against a_y."""
    steer = multibody.scenario.steer
    sign = 1.0 if steer.angle >= 0 else -1.0
    figure, (left, right) = new_figure(3.4, ncols=2)
    metrics = {"multibody": measure(steer, multibody), "theory": measure(steer, theory)}
    curves = {"multibody": _understeer(multibody), "theory": _understeer(theory)}
    for kind, style in (("multibody", "-"), ("theory", "--")):
        ay, delta, understeer = curves[kind]
        left.plot(sign * ay, sign * understeer, style, label=f"{kind}: "
                  f"{metrics[kind]['understeer_gradient_deg_g']:.3g} °/g fitted"
                  if math.isfinite(metrics[kind]["understeer_gradient_deg_g"]) else kind)
        right.plot(sign * ay / GRAVITY, sign * delta, style, label=kind)
    k = math.degrees(understeer_gradient(multibody.scenario))
    span = np.array(GRADIENT_FIT_M_S2)
    left.axvspan(*span, color="0.92", zorder=0, label="fit range")
    left.plot(span, k * span / GRAVITY + _intercept(curves["multibody"], sign, k), ":", color="k",
              label=f"linear theory K = {k:.3g} °/g (slope)")
    left.set_xlabel("lateral acceleration |a_y| [m/s²]")
    left.set_ylabel("understeer δ − l/R [deg]")
    left.set_title("understeer gradient (ISO 4138)")
    left.legend(loc="best", fontsize=7)
    right.axvspan(*REFERENCE_FIT_G, color="0.92", zorder=0, label="regression range")
    at = metrics["multibody"]["steer_at_0_3g_deg"]
    if math.isfinite(at):
        right.plot([0.3], [abs(at)], "o", color="k", label=f"{abs(at):.3g}° at 0.3 g")
    right.set_xlabel("lateral acceleration |a_y| [g]")
    right.set_ylabel("road-wheel steer |δ| [deg]")
    right.set_title("steer at 0.3 g (FMVSS 126 A)")
    right.legend(loc="best", fontsize=7)
    figure.suptitle(f"{multibody.scenario.name}: {steer.describe()}")
    return figure


def _intercept(curve, sign: float, k_deg_g: float) -> float:
    """Offset [deg] of the line of slope K through the multibody data at the fit range's middle
    (``curve``: :func:`_understeer`'s)."""
    ay, _, understeer = curve
    middle = 0.5 * sum(GRADIENT_FIT_M_S2)
    order = np.argsort(sign * ay)
    value = np.interp(middle, (sign * ay)[order], (sign * understeer)[order])
    return float(value - k_deg_g * middle / GRAVITY)


def sine_with_dwell_run_figure(multibody, theory):
    """One sine-with-dwell run: steer and yaw rate with the standard's instants, and the
    lateral displacement from the initial path with the 1.07 s instant."""
    steer = multibody.scenario.steer
    metrics = measure(steer, multibody)
    figure, (top, bottom) = new_figure(4.6, nrows=2, sharex=True)
    top.plot(multibody.time, multibody["yaw_rate_deg_s"], label="yaw rate, multibody")
    top.plot(theory.time, theory["yaw_rate_deg_s"], "--", label="yaw rate, linear theory")
    twin = top.twinx()
    twin.plot(multibody.time, multibody["steer_deg"], color="0.5", linewidth=0.9, label="steer")
    twin.set_ylabel("road-wheel steer δ [deg]")
    instants = {"BOS": steer.start, "COS": steer.completion_time,
                "COS + 1.00 s": steer.completion_time + 1.00, "COS + 1.75 s": steer.completion_time + 1.75}
    for label, instant in instants.items():
        for ax in (top, bottom):
            ax.axvline(instant, color="0.6", linestyle=":", linewidth=0.8)
        top.annotate(label, (instant, 1.0), xycoords=("data", "axes fraction"), xytext=(-1, -3),
                     textcoords="offset points", fontsize=6, rotation=90, ha="right", va="top")
        # along the line, left of it: inside the panel, clear of the next label and the ticks
    peak = metrics["peak_yaw_rate_after_reversal_deg_s"]
    if math.isfinite(peak):
        top.axhline(peak, color="C3", linewidth=0.8, linestyle="--",
                    label=f"ψ̇_peak {peak:.2f} °/s; ratios {metrics['yaw_rate_ratio_1_00_s']:.3f}, "
                          f"{metrics['yaw_rate_ratio_1_75_s']:.3f}")
    top.set_ylabel("yaw rate r [°/s]")
    handles, labels = top.get_legend_handles_labels()
    steer_handles, steer_labels = twin.get_legend_handles_labels()
    figure.legend(handles + steer_handles, labels + steer_labels, loc="outside lower center",
                  fontsize=7, ncols=2)  # below the panels: the curves fill the yaw-rate panel
    lateral = lateral_offset(steer, multibody)
    bottom.plot(multibody.time, lateral, color="C2", label="from the path")
    bottom.axvline(steer.start + DISPLACEMENT_TIME_S, color="C2", linestyle="--", linewidth=0.8)
    bottom.axhline(DISPLACEMENT_LIMIT_M, color="C2", linestyle=":", linewidth=0.8,
                   label=f"{DISPLACEMENT_LIMIT_M:g} m (from 5A)")
    bottom.plot([steer.start + DISPLACEMENT_TIME_S], [metrics["lateral_displacement_1_07_s_m"]],
                "o", color="C2",
                label=f"{metrics['lateral_displacement_1_07_s_m']:.2f} m at BOS + 1.07 s")
    bottom.set_ylabel("lateral displacement [m]")
    bottom.set_xlabel("time [s]")
    bottom.legend(loc="best", fontsize=7)
    top.set_title(f"{multibody.scenario.name}: {steer.describe()}")
    return figure


def fishhook_figure(multibody, theory):
    """A fishhook run: steering-wheel angle and yaw rate with the reversal; sideslip with the
    spin threshold."""
    scenario, steer = multibody.scenario, multibody.scenario.steer
    metrics = measure(steer, multibody)
    figure, (top, bottom) = new_figure(4.6, nrows=2, sharex=True)
    top.plot(multibody.time, multibody["yaw_rate_deg_s"], label="yaw rate, multibody")
    top.plot(theory.time, theory["yaw_rate_deg_s"], "--", label="yaw rate, linear theory")
    twin = top.twinx()
    twin.plot(multibody.time, multibody["steering_wheel_deg"], color="0.5", linewidth=0.9,
              label="steering wheel")
    twin.set_ylabel("steering-wheel angle [deg]")
    for ax in (top, bottom):
        ax.axvline(steer.reversal_time, color="0.6", linestyle=":", linewidth=0.8)
    top.set_ylabel("yaw rate r [°/s]")
    handles, labels = top.get_legend_handles_labels()
    more, more_labels = twin.get_legend_handles_labels()
    top.legend(handles + more, labels + more_labels, loc="best", fontsize=7)
    bottom.plot(multibody.time, multibody["sideslip_deg"], color="C2", label="multibody")
    bottom.plot(theory.time, theory["sideslip_deg"], "--", color="C1", label="linear theory")
    limit = math.degrees(scenario.simulation.spin_sideslip)
    for sign in (1.0, -1.0):
        bottom.axhline(sign * limit, color="C3", linestyle=":", linewidth=0.8,
                       label=f"spin threshold ±{limit:g}°" if sign > 0 else None)
    spun = (f"spun out at {metrics['spin_time_s']:.2f} s" if metrics["spun_out"] else "no spin")
    bottom.set_title(spun, fontsize=8)
    bottom.set_ylabel("sideslip β [deg]")
    bottom.set_xlabel("time [s]")
    bottom.legend(loc="best", fontsize=7)
    top.set_title(f"{scenario.name}: {steer.describe()}")
    return figure


def turn_figure(multibody, theory):
    """Braking or power-off in a turn: the yaw rate against the circle's ψ̇(t0) V(t)/V(t0)
    with the instants, and the path against the initial circle."""
    scenario, steer = multibody.scenario, multibody.scenario.steer
    t0 = steer.change_time(scenario.speed)
    metrics = measure(steer, multibody)
    figure, (left, right) = new_figure(3.6, ncols=2)
    for kind, result, style in (("multibody", multibody, "-"), ("theory", theory, "--")):
        left.plot(result.time, result["yaw_rate_deg_s"], style, label=f"yaw rate, {kind}")
    yaw0 = float(np.interp(t0, multibody.time, multibody["yaw_rate_deg_s"]))
    speed0 = float(np.interp(t0, multibody.time, multibody["speed_m_s"]))
    after = multibody.time >= t0
    left.plot(multibody.time[after], yaw0 * multibody["speed_m_s"][after] / speed0, ":", color="k",
              label="on the initial circle, ψ̇(t0)·V/V(t0)")
    for instant in (t0, *(t0 + t for t in INSTANTS_S)):
        left.axvline(instant, color="0.6", linestyle=":", linewidth=0.8)
    left.set_xlim(max(0.0, t0 - 1.0), min(multibody.time[-1], t0 + 2.0))
    left.set_xlabel("time [s]")
    left.set_ylabel("yaw rate r [°/s]")
    ratio = metrics["yaw_rate_ratio_1_0_s"]
    left.set_title(f"t0 = {t0:g} s; ψ̇(t0 + 1 s)/ψ̇(t0) = {ratio:.3f}" if math.isfinite(ratio)
                   else f"t0 = {t0:g} s", fontsize=8)
    left.legend(loc="best", fontsize=7)
    radius = metrics["initial_radius_m"]
    window = (multibody.time >= t0 - 1.0) & (multibody.time <= t0 + 2.0)
    right.plot(multibody["x_m"][window], multibody["y_m"][window], label="CoG, multibody")
    if math.isfinite(radius):
        course = math.radians(float(np.interp(t0, multibody.time, multibody["heading_deg"]
                                              + multibody["sideslip_deg"])))
        signed = math.copysign(radius, yaw0)
        x0, y0 = (float(np.interp(t0, multibody.time, multibody[c])) for c in ("x_m", "y_m"))
        centre = (x0 - signed * math.sin(course), y0 + signed * math.cos(course))
        angle = np.linspace(0.0, 2.0 * math.pi, 721)
        right.plot(centre[0] + radius * np.cos(angle), centre[1] + radius * np.sin(angle), ":",
                   color="k", label=f"initial circle, R0 = {radius:.1f} m")
        right.plot([x0], [y0], "o", color="0.4", label="t0")
        deviation = metrics["path_deviation_1_0_s_m"]
        right.set_title(f"path deviation at t0 + 1 s: {deviation:.3f} m (+ inside)", fontsize=8)
    xs, ys = multibody["x_m"][window], multibody["y_m"][window]
    half = 0.6 * max(np.ptp(xs), np.ptp(ys), 1.0)  # a square around the window's path
    middle = (0.5 * (xs.min() + xs.max()), 0.5 * (ys.min() + ys.max()))
    right.set_xlim(middle[0] - half, middle[0] + half)
    right.set_ylim(middle[1] - half, middle[1] + half)
    right.set_aspect("equal", adjustable="box")
    right.set_xlabel("x [m]")
    right.set_ylabel("y [m]")
    right.legend(loc="best", fontsize=7)
    figure.suptitle(f"{scenario.name}: {steer.describe()}", fontsize=9)
    return figure


def stop_figure(multibody, theory):
    """A straight-line stop: the speed against the brake's target u_0(t), and the distance."""
    scenario = multibody.scenario
    metrics = measure(scenario.steer, multibody)
    figure, (left, right) = new_figure(3.4, ncols=2)
    left.plot(multibody.time, multibody["speed_m_s"], label="multibody")
    left.plot(multibody.time, reference_speed(scenario.speed, multibody.time), ":", color="k",
              label="target u0 − d·(t − t_b)")
    left.set_xlabel("time [s]")
    left.set_ylabel("speed [m/s]")
    left.legend(loc="best", fontsize=7)
    right.plot(multibody.time, multibody["x_m"], label="multibody")
    right.set_xlabel("time [s]")
    right.set_ylabel("distance x [m]")
    right.set_title(f"stopping distance {metrics['stopping_distance_m']:.2f} m, MFDD "
                    f"{metrics['mean_fully_developed_deceleration_m_s2']:.2f} m/s²", fontsize=8)
    right.legend(loc="best", fontsize=7)
    figure.suptitle(f"{scenario.name}: {scenario.steer.describe()}", fontsize=9)
    return figure


FIGURES: ByManoeuvre[dict] = ByManoeuvre("figures", default={})
"""Manoeuvre class -> its own figures, name -> function(multibody, theory) -> Figure (none by
default)."""
FIGURES.register(Ramp, {"handling": ramp_figure})
FIGURES.register(SineWithDwell, {"instants": sine_with_dwell_run_figure})
FIGURES.register(Fishhook, {"instants": fishhook_figure})
FIGURES.register(BrakingInTurn, {"instants": turn_figure})
FIGURES.register(LiftOffInTurn, {"instants": turn_figure})
FIGURES.register(StraightStop, {"stop": stop_figure})


def figure_names(steer) -> list[str]:
    """The names of a manoeuvre's own figures (:data:`FIGURES`)."""
    return list(FIGURES[steer])


def manoeuvre_figure(name: str, multibody, theory):
    """The figure ``name`` of the manoeuvre of ``multibody``'s scenario, of a comparison."""
    return FIGURES[multibody.scenario.steer][name](multibody, theory)
