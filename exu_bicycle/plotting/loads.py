"""The wheel loads and the axles' longitudinal forces of a run of the loaded model (load
transfer or a driven axle: the columns of :data:`exu_bicycle.result.LOADED_COLUMNS`).

How to read it: in a left turn (a_y > 0) the right wheels carry more; the axle with the larger
share of the roll stiffness moves more load from its inner to its outer wheel. Braking
(F_x < 0) loads the front axle, driving (F_x > 0) the rear. A wheel at 0 has lifted off.
"""
from __future__ import annotations

from matplotlib import rc_context

from ..result import LOADED_COLUMNS
from . import STYLE, new_figure

WHEELS = {"wheel_load_front_left_N": ("front left", "C0", "-"),
          "wheel_load_front_right_N": ("front right", "C0", "--"),
          "wheel_load_rear_left_N": ("rear left", "C3", "-"),
          "wheel_load_rear_right_N": ("rear right", "C3", "--")}
"""Line of each wheel: label, colour (one per axle), style (solid left, dashed right)."""


def has_loads(result) -> bool:
    """Whether ``result`` holds the loaded model's columns."""
    return all(name in result.columns for name in LOADED_COLUMNS)


def wheel_load_figure(result):
    """The four wheel loads [kN] (top) and each axle's longitudinal force [kN] (bottom)
    against time, the static loads dotted (module docstring)."""
    figure, (top, bottom) = new_figure(4.6, nrows=2, sharex=True,
                                       gridspec_kw={"height_ratios": [1.6, 1]})
    with rc_context(STYLE):  # the labels and lines in the project's sizes
        time = result.time
        for name, (label, colour, style) in WHEELS.items():
            top.plot(time, result[name] / 1e3, color=colour, linestyle=style, label=label)
            top.axhline(result[name][0] / 1e3, color=colour, linestyle=":", linewidth=0.8)
        top.plot([], [], color="0.4", linestyle=":", linewidth=0.8, label="at the start")
        top.set_ylabel("wheel load F_z [kN]")
        top.set_ylim(bottom=min(0.0, top.get_ylim()[0]))
        top.legend(loc="best", ncol=3)
        vehicle = result.scenario.vehicle
        top.set_title(f"{result.scenario.name}: wheel loads (h = {vehicle.cog_height:g} m, "
                      f"front roll-stiffness share {vehicle.roll_stiffness_front_share:g})")
        for name, label, colour in (("longitudinal_force_front_N", "front axle", "C0"),
                                    ("longitudinal_force_rear_N", "rear axle", "C3")):
            bottom.plot(time, result[name] / 1e3, color=colour, label=label)
        bottom.axhline(0.0, color="0.5", linewidth=0.8)
        bottom.set_ylabel("F_x [kN]\n(+ drive, − brake)")
        bottom.set_xlabel("time [s]")
        bottom.legend(loc="best")
        bottom.set_title(f"longitudinal force of the axles (driven axle: {vehicle.driven_axle})",
                         fontsize=9)
    return figure


__all__ = ["WHEELS", "has_loads", "wheel_load_figure"]
