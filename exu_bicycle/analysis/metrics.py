"""Step-steer metrics in the usage of ISO 7401 (pure functions of time histories).

Time reference: t0 is the instant the steer reaches 50 % of its final value. For the
study's ADAMS STEP ramp this is exactly ``steer.start + steer.duration / 2`` (the cubic is
symmetric about its midpoint), which is also where the linear theory applies its ideal
step; :func:`step_metrics` takes it from the scenario, not from the sampled steer, so it
does not depend on the output grid.

All times in the returned metrics are measured from t0.

A metric that does not exist is NaN (empty in the CSV files, "—" in the report): the peak of
a response that never comes back down from its largest value, and every steady-state metric
of a run that spun out (:mod:`exu_bicycle.physics.spin`) or of a theory past its critical speed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .signals import refine_extremum

STEADY_WINDOW_S = 0.5
"""Length of the end-of-run window that defines a steady value [s]."""

SETTLED_TOLERANCE = 0.01
"""A run has settled if its value moves by less than this fraction of the steady value
across the steady window (1 %)."""

PEAK_FALLBACK_TOLERANCE = 1e-4
"""A sampled (solved) response has a peak only if it falls back from its largest value by
more than this fraction of it: 10 x the solver's Newton relative tolerance (1e-5,
``exu_bicycle.model.settings.NEWTON_RELATIVE_TOLERANCE``). Measured: overdamped cars at constant
speed, whose exact response has no maximum, "fall back" by up to 1.0e-5 of their largest
value from the solver's jitter alone (15 runs, ζ 1.03-2.34, tests/test_metrics.py). So a real
overshoot below 0.01 % reads as no peak: for the study's car at 0.05 deg that is ζ above
0.974 (at 22 and 33.3 m/s); the study's "critical" car, ζ = 0.988, overshoots its r_inf by
1.3e-6 in the theory."""

EXACT_PEAK_TOLERANCE = 1e-13
"""The same for exact data (the closed-form theory, which carries its exact r_inf): its
rounding, measured up to 4e-16 of r_inf on long overdamped runs, x 250."""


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
    return refine_extremum(time, values, best, int(index[0]), len(values) - 1)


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
        (response time, overshoot, gain) are then provisional. False after a spin.
    peak_yaw_rate_deg_s : float
        The peak yaw rate [deg/s]: the largest-magnitude yaw rate after t0 if the response
        comes back down from it (by more than :data:`PEAK_FALLBACK_TOLERANCE` of it, or
        :data:`EXACT_PEAK_TOLERANCE` for exact data) and it exceeds r_ss; else NaN (no peak).
    overshoot_percent : float
        (r_peak - r_ss) / r_ss x 100 for a response that peaks; 0 for one that does not.
    response_time_s : float
        t0 -> first time the yaw rate reaches 90 % of r_ss [s].
    peak_response_time_s : float
        t0 -> time of the peak [s]; NaN when there is no peak. The peak's three metrics go
        together: a peak time and value exactly when the overshoot is above 0.
    yaw_gain_1_s : float
        Steady yaw gain r_ss / δ [1/s] (both in rad).
    lateral_acceleration_response_time_s : float
        t0 -> first time a_y reaches 90 % of its steady value [s].
    spun_out : bool
        The run spun out (``Result.info``): it has no steady state, and every metric above
        (steady yaw rate, gain, response times, overshoot, peak) is NaN.
    spin_time_s : float
        Time of the spin [s] (absolute, like the run's time axis); NaN if none.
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
    spun_out: bool = False
    spin_time_s: float = math.nan

    UNITS = {"steady_yaw_rate_deg_s": "deg/s", "peak_yaw_rate_deg_s": "deg/s",
             "overshoot_percent": "%", "response_time_s": "s", "peak_response_time_s": "s",
             "yaw_gain_1_s": "1/s", "lateral_acceleration_response_time_s": "s"}
    """The reported metrics and their units, in the order of the metrics CSV."""

    def table(self) -> dict[str, float]:
        """The reported metrics by name (see :attr:`UNITS`)."""
        return {name: getattr(self, name) for name in self.UNITS}

    @classmethod
    def without_steady_state(cls, reference_time: float, spun_out: bool = False,
                             spin_time: float | None = None) -> StepMetrics:
        """The metrics of a run with no steady state: all NaN, not settled; ``spun_out`` at
        ``spin_time`` [s] (or a theory past its critical speed: not spun)."""
        nan = math.nan
        return cls(reference_time_s=reference_time, steady_yaw_rate_deg_s=nan, settled=False,
                   peak_yaw_rate_deg_s=nan, overshoot_percent=nan, response_time_s=nan,
                   peak_response_time_s=nan, yaw_gain_1_s=nan,
                   lateral_acceleration_response_time_s=nan, spun_out=spun_out,
                   spin_time_s=nan if spin_time is None else float(spin_time))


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
        theory); default: the end-of-run mean (:func:`steady_value`). Exact values also mark
        the histories as exact data, for which a peak is told from rounding rather than from
        the solver's noise.

    Notes
    -----
    A peak is the largest-magnitude sample r_peak after t0 (refined by :func:`peak_value`)
    if the response falls back from it, |r_peak| - |r_end| > ε |r_peak|, and it exceeds the
    steady value, (r_peak - r_ss)/r_ss > ε' (0 for sampled data, ε for exact data); ε is
    :data:`PEAK_FALLBACK_TOLERANCE` for sampled data (the solver's noise) and
    :data:`EXACT_PEAK_TOLERANCE` for exact data (rounding). Otherwise the largest value is
    the still-rising end, or noise, and there is no peak.
    """
    exact = steady_yaw_rate is not None
    steady = steady_yaw_rate if exact else steady_value(time, yaw_rate_deg_s)
    peak_time, peak = peak_value(time, yaw_rate_deg_s, after=reference_time)
    # a peak is a maximum the response comes back down from, not a still-rising end or noise
    final = float(np.asarray(yaw_rate_deg_s)[-1])
    noise = EXACT_PEAK_TOLERANCE if exact else PEAK_FALLBACK_TOLERANCE
    overshoots = (steady != 0.0 and abs(peak) - abs(final) > noise * abs(peak)
                  and (peak - steady) / steady > (noise if exact else 0.0))
    steady_ay = (steady_lateral_acceleration if steady_lateral_acceleration is not None
                 else steady_value(time, lateral_acceleration))
    return StepMetrics(
        reference_time_s=reference_time,
        steady_yaw_rate_deg_s=steady,
        settled=exact or has_settled(time, yaw_rate_deg_s),
        peak_yaw_rate_deg_s=peak if overshoots else math.nan,
        overshoot_percent=100.0 * (peak - steady) / steady if overshoots else 0.0,
        response_time_s=crossing_time(time, yaw_rate_deg_s, 0.9 * steady, reference_time) - reference_time,
        peak_response_time_s=peak_time - reference_time if overshoots else math.nan,
        yaw_gain_1_s=math.radians(steady) / steer_rad if steer_rad else math.nan,
        lateral_acceleration_response_time_s=crossing_time(
            time, lateral_acceleration, 0.9 * steady_ay, reference_time) - reference_time,
    )


def step_metrics(result) -> StepMetrics:
    """Step-steer metrics of a Result (multibody or theory), t0 from its scenario; the exact
    steady state where the Result carries one (the theory's ``info``).

    A run that spun out (``info["spun_out"]``) has no steady state: its steady yaw rate,
    gain, response times, overshoot and peak are NaN, ``settled`` is False, and the metrics
    carry the spin time. A peak before the spin is not reported either: its overshoot has no
    steady value to be measured against, and the largest yaw rate of a spun run is usually
    the spin's own. The same NaN metrics (without a spin) for a theory past its critical
    speed (``info["stable"]`` False), whose response grows without bound.
    """
    steer = result.scenario.steer
    if result.info.get("spun_out"):
        return StepMetrics.without_steady_state(steer.reference_time, True, result.info.get("spin_time_s"))
    if result.info.get("stable") is False:
        return StepMetrics.without_steady_state(steer.reference_time)
    return response_metrics(result.time, result["yaw_rate_deg_s"],
                            result["lateral_acceleration_m_s2"], steer.reference_time, steer.angle,
                            result.info.get("steady_yaw_rate_deg_s"),
                            result.info.get("steady_lateral_acceleration_m_s2"))
