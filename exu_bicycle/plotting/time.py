"""Time histories: speed and yaw rate of several runs, and one car's multibody and theory
yaw rates with their difference."""
from __future__ import annotations

import math
import textwrap

from . import new_figure

TITLE_CHARS = 72
"""The overlay's title lines are wrapped at this many characters: a longer line (a lane
change's description) runs past the edges of a report-width figure at the title's 10 pt."""

def _label(result, zeta: float | None = None) -> str:
    a = result.scenario.vehicle.cog_to_front_axle
    text = f"{result.scenario.name} (a = {a:.2f} m"
    return text + (f", ζ = {zeta:.2f})" if zeta is not None else ")")


def speed_figure(results, zetas=None):
    """Speed vs time of multibody runs (the study's Fig. 2)."""
    figure, axes = new_figure()
    for result in results:
        zeta = (zetas or {}).get(result.scenario.name)
        axes.plot(result.time, result["speed_m_s"],
                  label=f"{_label(result, zeta)}, {result.scenario.speed.mode}")
    steer = results[0].scenario.steer
    axes.axvline(steer.reference_time, color="0.5", linestyle=":", linewidth=1.0)
    axes.set_xlabel("time [s]")
    axes.set_ylabel("speed |V| [m/s]")
    axes.set_title(f"Speed of the CoG, multibody model (reference instant {steer.reference_time:g} s, "
                   "dotted)")
    axes.legend(loc="best")
    return figure


def yaw_rate_figure(results, title: str, zetas=None):
    """Yaw rate vs time of several runs of one kind (the study's Figs. 3 and 4)."""
    figure, axes = new_figure()
    for result in results:
        axes.plot(result.time, result["yaw_rate_deg_s"],
                  label=_label(result, (zetas or {}).get(result.scenario.name)))
    axes.set_xlabel("time [s]")
    axes.set_ylabel("yaw rate r [°/s]")
    axes.set_title(title)
    axes.legend(loc="best")
    return figure


def damping_text(zeta: float | None, damping: str) -> str:
    """"ζ = 0.649 (underdamped)", or "unstable (past the critical speed)" when the linear car
    has no ζ (None or NaN: k <= 0)."""
    if zeta is None or not math.isfinite(zeta):
        return "unstable (past the critical speed)"
    return f"ζ = {zeta:.3f} ({damping})"


def overlay_figure(multibody, theory, zeta: float | None, damping: str):
    """Multibody and theory yaw rate of one car, and their difference (Figs. 5-7).

    ``zeta`` is the theory's damping ratio (None past the critical speed) and ``damping`` its
    class. A multibody run that spun out has its spin time marked by a vertical line (in the
    legend and the title): its yaw rate after it is that of a car sliding sideways.
    """
    figure, (top, bottom) = new_figure(4.6, nrows=2, sharex=True,
                                       gridspec_kw={"height_ratios": [2.4, 1]})
    top.plot(multibody.time, multibody["yaw_rate_deg_s"],
             label=f"multibody (Exudyn), {multibody.scenario.speed.mode} speed")
    stable = theory.info.get("stable", True)
    top.plot(theory.time, theory["yaw_rate_deg_s"], linestyle="--",
             label=f"linear theory, V = {theory.info.get('speed_m_s', 0.0):.4g} m/s"
                   + ("" if stable else ", unstable: grows without bound"))
    top.set_ylabel("yaw rate r [°/s]")
    name = multibody.scenario.name
    title = (f"{name}: a = {multibody.scenario.vehicle.cog_to_front_axle:.2f} m, "
             f"{damping_text(zeta, damping)},\n{multibody.scenario.steer.describe()}")
    spin_time = multibody.info.get("spin_time_s") if multibody.info.get("spun_out") else None
    if spin_time is not None:
        spin = f"multibody spun out at {spin_time:g} s"
        for ax in (top, bottom):
            ax.axvline(spin_time, color="C3", linestyle=":", linewidth=1.2,
                       label=spin if ax is top else None)
        title += f"\n{spin} (|sideslip| > {multibody.info.get('spin_sideslip_deg', 30):g}°)"
    top.set_title("\n".join(textwrap.fill(line, TITLE_CHARS) for line in title.split("\n")),
                  fontsize=10)
    top.legend(loc="best")
    bottom.plot(multibody.time, multibody["yaw_rate_deg_s"] - theory["yaw_rate_deg_s"], color="0.3")
    bottom.set_xlabel("time [s]")
    bottom.set_ylabel("multibody −\ntheory [°/s]")  # two lines: within the lower panel
    return figure
