"""The metrics of braking in a turn (ISO 7975), power-off in a turn (ISO 9816) and the
straight-line stop, registered for :class:`exu_bicycle.manoeuvres.BrakingInTurn`,
:class:`~exu_bicycle.manoeuvres.LiftOffInTurn` and :class:`~exu_bicycle.manoeuvres.StraightStop`.

In a turn (t0 = ``speed.brake_start`` or ``speed.lift_off_time``, the instant of the
longitudinal step; the values at t0 are those of the steady circle), at t_n = t0 + 0.5 s
and t0 + 1.0 s (the suffix ``_0_5_s``, ``_1_0_s``):

- ``yaw_rate_ratio`` — ψ̇(t_n)/ψ̇(t0);
- ``yaw_rate_deviation`` [°/s] — ψ̇(t_n) - ψ̇_ref(t_n), ψ̇_ref = ψ̇(t0) V(t_n)/V(t0): the yaw
  rate of a car that stays on the initial circle at its actual, falling speed (+: the car
  turns in more than the circle, towards the inside, for either turn direction: the
  deviation is multiplied by the sign of ψ̇(t0));
- ``path_deviation`` [m] — R0 - |p(t_n) - c0|: how far inside the initial circle the CoG is,
  c0 = the circle's centre at t0 (R0 = V(t0)/ψ̇(t0) from the CoG at t0 along the normal to its
  velocity), + inside (the car tightens its line), - outside (it runs wide);
- ``sideslip_change_1_0_s_deg`` — (β(t_n) - β(t0)) times the sign of ψ̇(t0);
- ``initial_lateral_acceleration_m_s2``, ``initial_radius_m``, ``initial_speed_m_s`` — the
  circle at t0; ``mean_deceleration_1_0_s_m_s2`` — (u(t0) - u(t0 + 1 s))/1 s.

Straight-line stop (t_b = ``speed.brake_start``): ECE R13's mean fully developed deceleration
d_m = (v_b² - v_e²)/(2 (s_e - s_b)) between v_b = 0.8 v0 and v_e = 0.1 v0 (v0 the speed at t_b,
s the distance travelled), ``stopping_distance_m`` = s(v_e) - s(t_b) + v_e²/(2 d_m) (the last
10 % extrapolated at d_m: the model's brake step ends at ``speed.brake_end_speed``, not at
rest), ``stopping_time_s`` likewise, ``lateral_deviation_m`` (the largest distance from the
line the CoG was on at t_b) and ``peak_yaw_rate_deg_s`` (both 0 for the planar symmetric car).
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..manoeuvres import BrakingInTurn, LiftOffInTurn, StraightStop
from .manoeuvre_metrics import register
from .signals import before_spin, extremum, value_at

INSTANTS_S = (0.5, 1.0)
"""The seconds after t0 at which the turn's characteristic values are taken."""


def _suffix(after: float) -> str:
    return f"{after:.1f}".replace(".", "_") + "_s"


TURN_UNITS = {**{f"yaw_rate_ratio_{_suffix(t)}": "-" for t in INSTANTS_S[::-1]},
              **{f"yaw_rate_deviation_{_suffix(t)}_deg_s": "deg/s" for t in INSTANTS_S[::-1]},
              **{f"path_deviation_{_suffix(t)}_m": "m" for t in INSTANTS_S[::-1]},
              "sideslip_change_1_0_s_deg": "deg", "mean_deceleration_1_0_s_m_s2": "m/s^2",
              "initial_lateral_acceleration_m_s2": "m/s^2", "initial_radius_m": "m",
              "initial_speed_m_s": "m/s"}
"""The metrics of both turns, in the order of the metrics CSV (1.0 s first: the headline)."""

STOP_UNITS = {"stopping_distance_m": "m", "mean_fully_developed_deceleration_m_s2": "m/s^2",
              "stopping_time_s": "s", "lateral_deviation_m": "m", "peak_yaw_rate_deg_s": "deg/s"}
"""The straight-line stop's metrics."""


def turn_metrics(result, t0: float) -> dict[str, Any]:
    """The :data:`TURN_UNITS` values of a Result whose longitudinal step is at ``t0`` [s]
    (module docstring); NaN for an instant past the end of the run or a spin."""
    time, end = result.time, before_spin(result)

    def at(column, instant):
        return value_at(time, result[column], instant) if instant <= end + 1e-12 else math.nan

    yaw0, speed0 = at("yaw_rate_deg_s", t0), at("speed_m_s", t0)
    out: dict[str, Any] = {name: math.nan for name in TURN_UNITS}
    if not (math.isfinite(yaw0) and yaw0 != 0.0):
        return out
    sign = math.copysign(1.0, yaw0)
    radius = speed0 / math.radians(yaw0)  # signed: + left
    course = math.radians(at("heading_deg", t0) + at("sideslip_deg", t0))
    centre = (at("x_m", t0) - radius * math.sin(course), at("y_m", t0) + radius * math.cos(course))
    for after in INSTANTS_S:
        tn, tag = t0 + after, _suffix(after)
        yaw = at("yaw_rate_deg_s", tn)
        out[f"yaw_rate_ratio_{tag}"] = yaw / yaw0
        out[f"yaw_rate_deviation_{tag}_deg_s"] = sign * (yaw - yaw0 * at("speed_m_s", tn) / speed0)
        distance = math.hypot(at("x_m", tn) - centre[0], at("y_m", tn) - centre[1])
        out[f"path_deviation_{tag}_m"] = abs(radius) - distance
    out["sideslip_change_1_0_s_deg"] = sign * (at("sideslip_deg", t0 + 1.0) - at("sideslip_deg", t0))
    out["mean_deceleration_1_0_s_m_s2"] = (at("forward_speed_m_s", t0)
                                           - at("forward_speed_m_s", t0 + 1.0))
    out["initial_lateral_acceleration_m_s2"] = at("lateral_acceleration_m_s2", t0)
    out["initial_radius_m"] = abs(radius)
    out["initial_speed_m_s"] = speed0
    return out


@register(BrakingInTurn, TURN_UNITS, reference=lambda steer: "times from the brake step "
          "t0 = speed.brake_start (ISO 7975)")
def braking_in_turn_metrics(steer: BrakingInTurn, result) -> dict[str, Any]:
    """ISO 7975 characteristic values at t0 + 0.5 s and + 1 s (module docstring)."""
    return turn_metrics(result, steer.change_time(result.scenario.speed))


@register(LiftOffInTurn, TURN_UNITS, reference=lambda steer: "times from the lift-off "
          "t0 = speed.lift_off_time (ISO 9816)")
def lift_off_in_turn_metrics(steer: LiftOffInTurn, result) -> dict[str, Any]:
    """ISO 9816 characteristic values at t0 + 0.5 s and + 1 s (module docstring)."""
    return turn_metrics(result, steer.change_time(result.scenario.speed))


def _crossing(time, values, level: float, after: float) -> float:
    """The first instant [s] after ``after`` at which a falling history reaches ``level``
    (linear interpolation); NaN if it does not."""
    index = np.flatnonzero((time >= after) & (values <= level))
    if index.size == 0:
        return math.nan
    i = int(index[0])
    if i == 0 or time[i - 1] < after:
        return float(time[i])
    return float(np.interp(level, [values[i], values[i - 1]], [time[i], time[i - 1]]))


@register(StraightStop, STOP_UNITS, reference=lambda steer: "times from the brake step "
          "t_b = speed.brake_start")
def straight_stop_metrics(steer: StraightStop, result) -> dict[str, Any]:
    """Stopping distance and time, mean fully developed deceleration (module docstring)."""
    time, speed = result.time, result["speed_m_s"]
    tb = result.scenario.speed.brake_start
    v0 = value_at(time, speed, tb)
    step = np.hypot(np.diff(result["x_m"]), np.diff(result["y_m"]))
    travelled = np.concatenate([[0.0], np.cumsum(step)])
    out: dict[str, Any] = {name: math.nan for name in STOP_UNITS}
    t_high, t_low = (_crossing(time, speed, share * v0, tb) for share in (0.8, 0.1))
    if math.isfinite(v0) and math.isfinite(t_low):
        s_b, s_high, s_low = (value_at(time, travelled, t) for t in (tb, t_high, t_low))
        v_high, v_low = 0.8 * v0, 0.1 * v0
        mean = (v_high ** 2 - v_low ** 2) / (2.0 * (s_low - s_high))
        out["mean_fully_developed_deceleration_m_s2"] = mean
        out["stopping_distance_m"] = s_low - s_b + v_low ** 2 / (2.0 * mean)
        out["stopping_time_s"] = t_low - tb + v_low / mean
    keep = time >= tb
    if keep.any():
        x0, y0 = value_at(time, result["x_m"], tb), value_at(time, result["y_m"], tb)
        heading = math.radians(value_at(time, result["heading_deg"], tb))
        offset = (-(result["x_m"] - x0) * math.sin(heading) + (result["y_m"] - y0) * math.cos(heading))
        out["lateral_deviation_m"] = float(np.max(np.abs(offset[keep])))
    out["peak_yaw_rate_deg_s"] = extremum(time, result["yaw_rate_deg_s"], tb)[1]
    return out
