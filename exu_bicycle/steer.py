"""Steer inputs (pure functions of time)."""
from __future__ import annotations

import numpy as np

from .mathops import NUMPY
from .parameters import Steer


def adams_step(t, t0: float, h0: float, t1: float, h1: float, ops=NUMPY):
    """The ADAMS ``STEP(t, t0, h0, t1, h1)`` function: a cubic blend from h0 to h1.

    .. math:: h(t) = h_0 + (h_1 - h_0)\\,\\Lambda^2 (3 - 2\\Lambda),
              \\quad \\Lambda = \\min\\left(\\max\\left(\\frac{t - t_0}{t_1 - t_0}, 0\\right), 1\\right)

    Its first derivative is continuous (zero at both ends), which the index-3 solver needs
    for a prescribed joint offset. Source: MSC Adams/Solver function reference, STEP.

    Parameters
    ----------
    t : float or numpy.ndarray
        Time [s].
    t0, t1 : float
        Start and end of the blend [s], t1 > t0.
    h0, h1 : float
        Values before t0 and after t1.
    ops : namespace, optional
        Math functions (:mod:`exu_bicycle.mathops`).
    """
    lam = ops.minimum(ops.maximum((t - t0) * (1.0 / (t1 - t0)), 0.0), 1.0)
    return h0 + (h1 - h0) * lam * lam * (3.0 - 2.0 * lam)


def adams_step_rate(t, t0: float, h0: float, t1: float, h1: float):
    """Time derivative of :func:`adams_step`, 6 (h1 - h0) Λ (1 - Λ) / (t1 - t0) [1/s]."""
    lam = np.clip((np.asarray(t, dtype=float) - t0) / (t1 - t0), 0.0, 1.0)
    return 6.0 * (h1 - h0) * lam * (1.0 - lam) / (t1 - t0)


def steer_angle(steer: Steer, t, ops=NUMPY):
    """Road-wheel steer angle δ(t) [rad] of a steer input (positive turns left)."""
    return adams_step(t, steer.start, 0.0, steer.start + steer.duration, steer.angle, ops)


def steer_rate(steer: Steer, t):
    """Steer rate dδ/dt [rad/s]."""
    return adams_step_rate(t, steer.start, 0.0, steer.start + steer.duration, steer.angle)
