"""Peak-response metrics of a transient input (sine, pulse): ISO 7401's time-domain values.

For an input whose first steer peak δ_p is at t_p:

- ``peak_yaw_rate_deg_s``, ``peak_lateral_acceleration_m_s2`` — the largest-magnitude yaw
  rate and lateral acceleration of the run (signed, before any spin);
- ``yaw_rate_gain_deg_s_per_deg``, ``lateral_acceleration_gain_m_s2_per_deg`` — those peaks
  per degree of the input's amplitude (magnitudes);
- ``yaw_rate_lag_s``, ``lateral_acceleration_lag_s`` — ISO 7401's response times of a
  transient input: the time from t_p to the peak of the response lobe that answers it (the
  largest value of the same sign as δ_p before the input's first lobe is over, plus the
  car's own settling: the window ends one input period after t_p).
"""
from __future__ import annotations

import math

from .signals import before_spin, extremum

PEAK_METRICS = {"peak_yaw_rate_deg_s": "deg/s", "peak_lateral_acceleration_m_s2": "m/s^2",
                "yaw_rate_gain_deg_s_per_deg": "deg/s/deg",
                "lateral_acceleration_gain_m_s2_per_deg": "m/s^2/deg",
                "yaw_rate_lag_s": "s", "lateral_acceleration_lag_s": "s"}
"""The metrics of :func:`peak_response` and their units."""


def peak_response(result, steer_peak_time: float, steer_peak: float, lobe_end: float) -> dict:
    """The :data:`PEAK_METRICS` of a Result.

    Parameters
    ----------
    result : Result
    steer_peak_time : float
        t_p, the input's first peak [s].
    steer_peak : float
        δ at t_p [rad] (its sign picks the response lobe).
    lobe_end : float
        End of the window for the answering lobe [s].
    """
    end = before_spin(result)
    amplitude_deg = abs(math.degrees(steer_peak))
    sign = 1.0 if steer_peak >= 0.0 else -1.0
    time = result.time
    out = {}
    for name, column, unit in (("yaw_rate", "yaw_rate_deg_s", "deg_s"),
                               ("lateral_acceleration", "lateral_acceleration_m_s2", "m_s2")):
        _, peak = extremum(time, result[column], result.scenario.steer.start, end)
        lobe_time, _ = extremum(time, result[column], result.scenario.steer.start,
                                min(lobe_end, end), sign=sign)
        out[f"peak_{column}"] = peak
        out[f"{name}_gain_{unit}_per_deg"] = abs(peak) / amplitude_deg if amplitude_deg else math.nan
        out[f"{name}_lag_s"] = lobe_time - steer_peak_time if lobe_end <= end else math.nan
    return out
