"""Small, pure helpers the manoeuvres' metrics share: extrema, values at an instant, fits.

Every function takes sampled time histories (numpy arrays, SI) and returns plain floats;
NaN where the quantity does not exist in the window (the CSV writes it empty).
"""
from __future__ import annotations

import math

import numpy as np


def refine_extremum(time: np.ndarray, values: np.ndarray, best: int, lo: int, hi: int) -> tuple[float, float]:
    """Parabolic refinement of a sampled extremum at index ``best`` (neighbours inside
    [lo, hi]); exact for a locally quadratic peak, O(Δt³) in time otherwise."""
    if lo < best < hi:
        y0, y1, y2 = values[best - 1:best + 2]
        curvature = y0 - 2.0 * y1 + y2
        if curvature != 0.0:
            shift = 0.5 * (y0 - y2) / curvature
            if abs(shift) < 1.0:
                step = 0.5 * (time[best + 1] - time[best - 1])
                return float(time[best] + shift * step), float(y1 - 0.25 * (y0 - y2) * shift)
    return float(time[best]), float(values[best])


def extremum(time, values, start: float = -math.inf, stop: float = math.inf,
             sign: float | None = None) -> tuple[float, float]:
    """(time [s], value) of the largest |value| (or, with ``sign`` = ±1, the largest
    sign·value) in [start, stop]; (NaN, NaN) if the window holds no sample."""
    time, values = np.asarray(time, dtype=float), np.asarray(values, dtype=float)
    index = np.flatnonzero((time >= start) & (time <= stop) & np.isfinite(values))
    if index.size == 0:
        return math.nan, math.nan
    score = np.abs(values[index]) if sign is None else sign * values[index]
    best = int(index[np.argmax(score)])
    return refine_extremum(time, values, best, int(index[0]), int(index[-1]))


def first_peak(time, values, after: float, sign: float, stop: float = math.inf) -> tuple[float, float]:
    """(time [s], value) of the first local maximum of sign·value after ``after`` at which
    sign·value > 0 (a peak of that sign); (NaN, NaN) if there is none before ``stop``."""
    time, values = np.asarray(time, dtype=float), np.asarray(values, dtype=float)
    signed = sign * values
    index = np.flatnonzero((time > after) & (time <= stop))
    for i in index:
        if 0 < i < len(values) - 1 and signed[i] > 0.0 and signed[i - 1] <= signed[i] > signed[i + 1]:
            return refine_extremum(time, values, int(i), int(index[0]), int(index[-1]))
    return math.nan, math.nan


def value_at(time, values, instant: float) -> float:
    """The history at ``instant`` [s] (linear interpolation); NaN outside the run."""
    time, values = np.asarray(time, dtype=float), np.asarray(values, dtype=float)
    if not time[0] <= instant <= time[-1] + 1e-12:
        return math.nan
    return float(np.interp(instant, time, values))


def slope(x, y) -> tuple[float, float]:
    """Least-squares line y = slope·x + intercept (``numpy.polynomial``); NaN for fewer than
    two distinct x."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.size < 2 or np.ptp(x) == 0.0:
        return math.nan, math.nan
    intercept, gradient = np.polynomial.polynomial.polyfit(x, y, 1)
    return float(gradient), float(intercept)


def before_spin(result) -> float:
    """The last instant a Result's metrics may use [s]: its spin time, or its end."""
    spin = result.info.get("spin_time_s")
    return float(result.time[-1]) if spin is None else float(spin)
