"""The metrics of the closed-loop inputs: path following and the ISO 3888-1 double lane change
(registered with :func:`exu_bicycle.analysis.manoeuvre_metrics.register`).

Path (:class:`exu_bicycle.manoeuvres.Path`): the lateral error e of the CoG from the reference
path (+ left) over the run and over the last :data:`SETTLED_WINDOW_S`, the steer held there,
peak steer and lateral acceleration. On a circle the settled steer of the linear theory is its
steady-state steer, δ = l/R + K·a_y (Milliken & Milliken 1995, ch. 5), which is what a
comparison on a circle checks.

Lane change (:class:`exu_bicycle.manoeuvres.LaneChange`). Pass: the course completed (the rear
of the body past the last cones) with no cone touched by the body's rectangle
(``vehicle.width`` × front_overhang + wheelbase + rear_overhang, at the CoG's position and yaw
of each output sample; :func:`cones_touched`); the peaks are taken up to the instant the
course is completed.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..manoeuvres import LaneChange, Path
from ..manoeuvres.lane_change import CONE_RADIUS_M, cones
from .manoeuvre_metrics import register
from .signals import before_spin, extremum

SETTLED_WINDOW_S = 2.0
"""[s] the settled metrics are taken over the last 2 s of the run (the driver's slowest mode,
its integral action, decays with a time constant of about 2 preview times: 2 s at the default
1 s; a run on a circle should be long enough for that, e.g. 20 s)."""


def lateral_error(steer: Path, result) -> np.ndarray:
    """e [m] of a Result's CoG track from the reference path, + left."""
    return steer.reference_path(result.scenario).lateral_error(result["x_m"], result["y_m"])


def _path_reference(steer: Path) -> str:
    return (f"settled values over the last {SETTLED_WINDOW_S:g} s of the run; lateral error "
            "of the CoG from the path, + left")


@register(Path, {"settled_lateral_error_m": "m", "settled_steer_deg": "deg",
                 "max_lateral_error_m": "m", "peak_steer_deg": "deg",
                 "peak_lateral_acceleration_m_s2": "m/s^2",
                 "settled_lateral_acceleration_m_s2": "m/s^2"}, reference=_path_reference)
def path_metrics(steer: Path, result) -> dict[str, Any]:
    """The path-following metrics of a Result (module docstring)."""
    end = before_spin(result)
    time = result.time
    error = lateral_error(steer, result)
    window = (time >= time[-1] - SETTLED_WINDOW_S) & (time <= end)
    settled = window.any() and end >= time[-1]
    return {
        "settled_lateral_error_m": float(np.max(np.abs(error[window]))) if settled else math.nan,
        "settled_steer_deg": float(np.mean(result["steer_deg"][window])) if settled else math.nan,
        "max_lateral_error_m": extremum(time, error, 0.0, end)[1],
        "peak_steer_deg": extremum(time, result["steer_deg"], 0.0, end)[1],
        "peak_lateral_acceleration_m_s2": extremum(time, result["lateral_acceleration_m_s2"],
                                                   0.0, end)[1],
        "settled_lateral_acceleration_m_s2": float(np.mean(
            result["lateral_acceleration_m_s2"][window])) if settled else math.nan,
    }


def cones_touched(vehicle, x, y, heading, cone_xy, radius: float = CONE_RADIUS_M) -> np.ndarray:
    """Which cones the body's rectangle touches at any of the samples: a cone is touched when
    the distance from its centre to the rectangle is below its base radius.

    Returns a boolean array, one per cone."""
    x, y, heading = (np.asarray(v, dtype=float) for v in (x, y, heading))
    front = vehicle.cog_to_front_axle + vehicle.front_overhang
    rear = vehicle.cog_to_rear_axle + vehicle.rear_overhang
    centre, half_length, half_width = 0.5 * (front - rear), 0.5 * (front + rear), 0.5 * vehicle.width
    dx = cone_xy[None, :, 0] - x[:, None]
    dy = cone_xy[None, :, 1] - y[:, None]
    c, s = np.cos(heading)[:, None], np.sin(heading)[:, None]
    along, across = c * dx + s * dy - centre, -s * dx + c * dy
    gap = np.hypot(np.maximum(np.abs(along) - half_length, 0.0),
                   np.maximum(np.abs(across) - half_width, 0.0))
    return (gap < radius).any(axis=0)


def _lane_change_reference(steer: LaneChange) -> str:
    return ("ISO 3888-1 double lane change: pass = course completed with no cone touched by "
            "the body's rectangle; lateral error of the CoG from the centre line, + left")


def _lane_change_summary(steer: LaneChange, metrics: dict[str, Any]) -> str:
    verdict = "PASSED" if metrics.get("passed") else "FAILED"
    why = "" if metrics.get("completed") else " (course not completed)"
    hit = metrics.get('cones_hit', 0)
    return (f"{verdict}{why}: {hit:g} cone{'' if hit == 1 else 's'} hit, peak lateral "
            f"acceleration {metrics.get('peak_lateral_acceleration_m_s2', math.nan):.3g} m/s^2")


@register(LaneChange, {"cones_hit": "-", "max_lateral_error_m": "m", "peak_steer_deg": "deg",
                       "peak_lateral_acceleration_m_s2": "m/s^2", "peak_yaw_rate_deg_s": "deg/s",
                       "course_end_time_s": "s"},
          reference=_lane_change_reference, summary=_lane_change_summary)
def lane_change_metrics(steer: LaneChange, result) -> dict[str, Any]:
    """The lane change's metrics and its ``passed`` and ``completed`` flags (module docstring)."""
    scenario = result.scenario
    vehicle = scenario.vehicle
    end = before_spin(result)
    time = result.time
    keep = time <= end
    gates = steer.gates(vehicle)
    x, y = result["x_m"], result["y_m"]
    heading = np.radians(result["heading_deg"])
    finite = keep & np.isfinite(x) & np.isfinite(y) & np.isfinite(heading)
    touched = cones_touched(vehicle, x[finite], y[finite], heading[finite], cones(gates))
    rear = x - (vehicle.cog_to_rear_axle + vehicle.rear_overhang) * np.cos(heading)
    past = np.flatnonzero(finite & (rear > gates[-1].x_end))
    completed = past.size > 0
    hits = int(touched.sum())
    error = steer.reference_path(scenario).lateral_error(x[finite], y[finite])
    stop = float(time[past[0]]) if completed else end
    return {
        "cones_hit": hits,
        "max_lateral_error_m": extremum(time[finite], error, 0.0, stop)[1],
        "peak_steer_deg": extremum(time, result["steer_deg"], 0.0, stop)[1],
        "peak_lateral_acceleration_m_s2": extremum(time, result["lateral_acceleration_m_s2"],
                                                   0.0, stop)[1],
        "peak_yaw_rate_deg_s": extremum(time, result["yaw_rate_deg_s"], 0.0, stop)[1],
        "course_end_time_s": stop if completed else math.nan,
        "passed": bool(completed and hits == 0),
        "completed": bool(completed),
    }
