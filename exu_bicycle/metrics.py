"""Step-steer metrics in the usage of ISO 7401 (pure functions of time histories).

Time reference: t0 is the instant the steer reaches 50 % of its final value. For the
study's ADAMS STEP ramp this is exactly ``steer.start + steer.duration / 2`` (the cubic is
symmetric about its midpoint), which is also where the linear theory applies its ideal
step; :func:`step_metrics` takes it from the scenario, not from the sampled steer, so it
does not depend on the output grid.

All times in the returned metrics are measured from t0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

STEADY_WINDOW_S = 0.5
"""Length of the end-of-run window that defines a steady value [s]."""

SETTLED_TOLERANCE = 0.01
"""A run has settled if its value moves by less than this fraction of the steady value
across the steady window (1 %)."""


def steady_value(time, values, window: float = STEADY_WINDOW_S) -> float:
    """Steady value: the mean of ``values`` over the last ``window`` seconds of the run.

    Parameters
    ----------
    time, values : numpy.ndarray
        Sample times [s] and values.
    window : float
        Averaging window at the end of the run [s].
    """
    time, values = np.asarray(time), np.asarray(values)
    return float(np.mean(values[time >= time[-1] - window]))


def has_settled(time, values, window: float = STEADY_WINDOW_S,
                tolerance: float = SETTLED_TOLERANCE) -> bool:
    """True if max - min over the last ``window`` s is below ``tolerance`` x |steady value|."""
    time, values = np.asarray(time), np.asarray(values)
    tail = values[time >= time[-1] - window]
    return bool(np.ptp(tail) <= tolerance * abs(float(np.mean(tail))))


def peak_value(time, values, after: float = 0.0) -> tuple[float, float]:
    """Largest-magnitude sample at or after ``after`` [s]: (time [s], signed value).

    Between samples the peak is refined by the parabola through the largest sample and
    its neighbours (exact for a locally quadratic peak; error O(Δt³) in time otherwise).
    """
    time, values = np.asarray(time, dtype=float), np.asarray(values, dtype=float)
    index = np.flatnonzero(time >= after)
    best = int(index[np.argmax(np.abs(values[index]))])
    if index[0] < best < len(values) - 1:
        y0, y1, y2 = values[best - 1:best + 2]
        curvature = y0 - 2.0 * y1 + y2
        if curvature != 0.0:
            shift = 0.5 * (y0 - y2) / curvature  # in samples, within (-1, 1) at a true peak
            if abs(shift) < 1.0:
                step = 0.5 * (time[best + 1] - time[best - 1])
                return (float(time[best] + shift * step),
                        float(y1 - 0.25 * (y0 - y2) * shift))
    return float(time[best]), float(values[best])


def crossing_time(time, values, level: float, after: float = 0.0) -> float:
    """First time at or after ``after`` that ``values`` reaches ``level`` (linear
    interpolation between samples) [s]; NaN if it never does."""
    time, values = np.asarray(time, dtype=float), np.asarray(values, dtype=float)
    index = np.flatnonzero(time >= after)
    sign = 1.0 if level >= 0.0 else -1.0
    reached = np.flatnonzero(sign * values[index] >= sign * level)
    if reached.size == 0:
        return math.nan
    i = int(index[reached[0]])
    if i == 0 or i == index[0]:
        return float(time[i])
    t0, t1, y0, y1 = time[i - 1], time[i], values[i - 1], values[i]
    return float(t0 + (level - y0) / (y1 - y0) * (t1 - t0))


@dataclass(frozen=True)
class StepMetrics:
    """ISO 7401 step-steer metrics of one run.

    Attributes
    ----------
    reference_time_s : float
        t0, the steer at 50 % [s] (absolute time).
    steady_yaw_rate_deg_s : float
        Mean yaw rate over the last :data:`STEADY_WINDOW_S` of the run [deg/s].
    settled : bool
        False if the yaw rate still moves by more than :data:`SETTLED_TOLERANCE` of its
        steady value in that window: the steady values and everything scaled by them
        (response time, overshoot, gain) are then provisional.
    peak_yaw_rate_deg_s : float
        Largest-magnitude yaw rate after t0 [deg/s] (the final value if it never peaks).
    overshoot_percent : float
        (r_peak - r_ss) / r_ss x 100 for a response that peaks (comes back down from its
        largest value); 0 for one that does not.
    response_time_s : float
        t0 -> first time the yaw rate reaches 90 % of r_ss [s].
    peak_response_time_s : float
        t0 -> time of the peak [s]; NaN if the response does not overshoot (its largest
        value is then its final one, not a peak).
    yaw_gain_1_s : float
        Steady yaw gain r_ss / δ [1/s] (both in rad).
    lateral_acceleration_response_time_s : float
        t0 -> first time a_y reaches 90 % of its steady value [s].
    """

    reference_time_s: float
    steady_yaw_rate_deg_s: float
    settled: bool
    peak_yaw_rate_deg_s: float
    overshoot_percent: float
    response_time_s: float
    peak_response_time_s: float
    yaw_gain_1_s: float
    lateral_acceleration_response_time_s: float

    UNITS = {"steady_yaw_rate_deg_s": "deg/s", "peak_yaw_rate_deg_s": "deg/s",
             "overshoot_percent": "%", "response_time_s": "s", "peak_response_time_s": "s",
             "yaw_gain_1_s": "1/s", "lateral_acceleration_response_time_s": "s"}
    """The reported metrics and their units, in the order of the metrics CSV."""

    def table(self) -> dict[str, float]:
        """The reported metrics by name (see :attr:`UNITS`)."""
        return {name: getattr(self, name) for name in self.UNITS}


def response_metrics(time, yaw_rate_deg_s, lateral_acceleration, reference_time: float,
                     steer_rad: float, steady_yaw_rate: float | None = None,
                     steady_lateral_acceleration: float | None = None) -> StepMetrics:
    """Step-steer metrics from time histories (definitions: :class:`StepMetrics`).

    Parameters
    ----------
    time : numpy.ndarray
        [s].
    yaw_rate_deg_s : numpy.ndarray
        Yaw rate [deg/s].
    lateral_acceleration : numpy.ndarray
        [m/s^2].
    reference_time : float
        t0 [s].
    steer_rad : float
        Final steer angle δ [rad].
    steady_yaw_rate, steady_lateral_acceleration : float, optional
        The exact steady values [deg/s, m/s^2] where they are known (the closed-form
        theory); default: the end-of-run mean (:func:`steady_value`).
    """
    exact = steady_yaw_rate is not None
    steady = steady_yaw_rate if exact else steady_value(time, yaw_rate_deg_s)
    peak_time, peak = peak_value(time, yaw_rate_deg_s, after=reference_time)
    # a peak is a maximum the response comes back down from, not a still-rising end
    final = float(np.asarray(yaw_rate_deg_s)[-1])
    overshoots = (steady != 0.0 and abs(peak) - abs(final) > 1e-9 * abs(peak)
                  and (peak - steady) / steady > 0.0)
    steady_ay = (steady_lateral_acceleration if steady_lateral_acceleration is not None
                 else steady_value(time, lateral_acceleration))
    return StepMetrics(
        reference_time_s=reference_time,
        steady_yaw_rate_deg_s=steady,
        settled=exact or has_settled(time, yaw_rate_deg_s),
        peak_yaw_rate_deg_s=peak,
        overshoot_percent=100.0 * (peak - steady) / steady if overshoots else 0.0,
        response_time_s=crossing_time(time, yaw_rate_deg_s, 0.9 * steady, reference_time) - reference_time,
        peak_response_time_s=peak_time - reference_time if overshoots else math.nan,
        yaw_gain_1_s=math.radians(steady) / steer_rad if steer_rad else math.nan,
        lateral_acceleration_response_time_s=crossing_time(
            time, lateral_acceleration, 0.9 * steady_ay, reference_time) - reference_time,
    )


def step_metrics(result) -> StepMetrics:
    """Step-steer metrics of a Result (multibody or theory), t0 from its scenario; the exact
    steady state where the Result carries one (the theory's ``info``)."""
    steer = result.scenario.steer
    return response_metrics(result.time, result["yaw_rate_deg_s"],
                            result["lateral_acceleration_m_s2"], steer.reference_time, steer.angle,
                            result.info.get("steady_yaw_rate_deg_s"),
                            result.info.get("steady_lateral_acceleration_m_s2"))
