"""The metrics of the sine with dwell (FMVSS 126, 49 CFR 571.126 S5.2.1-S5.2.3; UN R140),
registered for :class:`exu_bicycle.manoeuvres.SineWithDwell`.

- ``peak_yaw_rate_after_reversal_deg_s`` — ψ̇_peak, the first peak of the yaw rate after
  the steer changes sign (at t_s + 1/(2f)), i.e. between the input's first and second peaks;
- ``yaw_rate_ratio_1_00_s``, ``yaw_rate_ratio_1_75_s`` — the yaw rate 1.00 s and 1.75 s after
  COS over ψ̇_peak (limits: at most 0.35 and 0.20, S5.2.1 and S5.2.2);
- ``lateral_displacement_1_07_s_m`` — the CoG's displacement from its initial straight path
  (the line through its position at BOS along its heading there) 1.07 s after BOS, from the
  path itself, positive towards the first steer; ``lateral_displacement_1_07_s_integrated_m``
  — the standard's way (S7.11.6 of the 2007 rule): a_y integrated twice from BOS. The limit is
  at least 1.83 m for vehicles up to 3500 kg GVWR (S5.2.3; the standard applies it to runs at
  amplitudes of 5A and more, which the ``sine-with-dwell`` procedure knows and a single run
  does not);
- ``passes_yaw_rate_ratio_1_00_s``, ``passes_yaw_rate_ratio_1_75_s``,
  ``passes_lateral_displacement`` — the three limits.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..manoeuvres import SineWithDwell
from .manoeuvre_metrics import register
from .signals import first_peak, value_at

RATIO_LIMITS = {"yaw_rate_ratio_1_00_s": (1.00, 0.35), "yaw_rate_ratio_1_75_s": (1.75, 0.20)}
"""ratio -> (seconds after COS, largest allowed ratio) (S5.2.1, S5.2.2)."""
DISPLACEMENT_TIME_S = 1.07
DISPLACEMENT_LIMIT_M = 1.83
"""Lateral displacement 1.07 s after BOS must reach 1.83 m (S5.2.3, GVWR <= 3500 kg)."""

UNITS = {"peak_yaw_rate_after_reversal_deg_s": "deg/s", "yaw_rate_ratio_1_00_s": "-",
         "yaw_rate_ratio_1_75_s": "-", "lateral_displacement_1_07_s_m": "m",
         "lateral_displacement_1_07_s_integrated_m": "m", "passes_yaw_rate_ratio_1_00_s": "-",
         "passes_yaw_rate_ratio_1_75_s": "-", "passes_lateral_displacement": "-"}
"""The metrics and their units, in the order of the metrics CSV."""


@register(SineWithDwell, UNITS)
def sine_with_dwell_metrics(steer: SineWithDwell, result) -> dict[str, Any]:
    """The :data:`UNITS` metrics of a Result (module docstring)."""
    time, yaw = result.time, result["yaw_rate_deg_s"]
    sign = 1.0 if steer.angle >= 0.0 else -1.0
    reversal = steer.start + 0.5 / steer.frequency
    _, peak = first_peak(time, yaw, reversal, -sign, stop=steer.completion_time + 1.75)
    out: dict[str, Any] = {"peak_yaw_rate_after_reversal_deg_s": peak}
    for name, (after, limit) in RATIO_LIMITS.items():
        ratio = value_at(time, yaw, steer.completion_time + after) / peak if peak else math.nan
        out[name] = ratio
        out[f"passes_{name}"] = bool(ratio <= limit) if math.isfinite(ratio) else None
    out["lateral_displacement_1_07_s_m"] = value_at(
        result.time, lateral_offset(steer, result), steer.start + DISPLACEMENT_TIME_S)
    out["lateral_displacement_1_07_s_integrated_m"] = sign * integrated_displacement(steer, result)
    displacement = out["lateral_displacement_1_07_s_m"]
    out["passes_lateral_displacement"] = (bool(displacement >= DISPLACEMENT_LIMIT_M)
                                          if math.isfinite(displacement) else None)
    return out


def lateral_offset(steer: SineWithDwell, result):
    """The CoG's distance from the straight line it was on at BOS [m] over the whole run,
    positive towards the first steer: the line through its position at BOS along its
    heading there."""
    time = result.time
    x0, y0 = value_at(time, result["x_m"], steer.start), value_at(time, result["y_m"], steer.start)
    heading = math.radians(value_at(time, result["heading_deg"], steer.start))
    sign = 1.0 if steer.angle >= 0.0 else -1.0
    return sign * (-(result["x_m"] - x0) * math.sin(heading)
                   + (result["y_m"] - y0) * math.cos(heading))


def integrated_displacement(steer: SineWithDwell, result) -> float:
    """∫∫ a_y dt dt from BOS with zero initial values [m] (the standard's estimate)."""
    time = result.time
    keep = time >= steer.start
    if not keep.any():
        return math.nan
    from scipy.integrate import cumulative_trapezoid  # here: scipy.integrate costs 0.5 s to import
    t = time[keep]
    t = np.concatenate([[steer.start], t]) if t[0] > steer.start else t
    ay = np.interp(t, time, result["lateral_acceleration_m_s2"])
    velocity = cumulative_trapezoid(ay, t, initial=0.0)
    displacement = cumulative_trapezoid(velocity, t, initial=0.0)
    return value_at(t, displacement, steer.start + DISPLACEMENT_TIME_S)
