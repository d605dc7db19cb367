"""Scalar measures of a time history (pure functions)."""
from __future__ import annotations

import numpy as np

STEADY_WINDOW_S = 0.5
"""Length of the end-of-run window that defines a steady value [s]."""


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


def peak_value(time, values, after: float = 0.0) -> tuple[float, float]:
    """Largest-magnitude sample at or after ``after`` [s]: (time [s], signed value)."""
    time, values = np.asarray(time), np.asarray(values)
    index = np.flatnonzero(time >= after)
    best = index[np.argmax(np.abs(values[index]))]
    return float(time[best]), float(values[best])
