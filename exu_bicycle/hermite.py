"""Piecewise cubic Hermite interpolation in numpy: values and first derivatives.

The output grid of a scheduled solve (:func:`exu_bicycle.simulate.kinematics_on_grid`) needs
one cubic Hermite interpolant through the solver's steps. ``scipy.interpolate`` does the same
(``CubicHermiteSpline``) but its import costs about a second, three times the whole of a run;
these few lines of numpy give the same numbers to the last bit (the same coefficients and the
same order of operations; tests/test_hermite.py checks it against scipy).
"""
from __future__ import annotations

import numpy as np


def cubic_hermite(knots, values, slopes, points) -> tuple[np.ndarray, np.ndarray]:
    """The cubic Hermite interpolant and its derivative at ``points``.

    On each interval [t_i, t_i+1] of length h_i, with s = t - t_i, the cubic through the values
    y_i, y_i+1 with the slopes m_i, m_i+1 is

        p(s) = y_i + m_i s + c_1 s^2 + c_0 s^3,
        k = (y_i+1 - y_i) / h_i,   d = (m_i + m_i+1 - 2 k) / h_i,
        c_0 = d / h_i,             c_1 = (k - m_i) / h_i - d

    (Burden & Faires, *Numerical Analysis*, 9th ed., sec. 3.4); p'(s) = m_i + 2 c_1 s + 3 c_0 s^2.
    The error is at most h^4/384 max|f''''| over a step h.

    Parameters
    ----------
    knots : array_like, shape (n,)
        Strictly increasing abscissae t_i, n >= 2.
    values, slopes : array_like, shape (n, k)
        f(t_i) and f'(t_i), one column per interpolated quantity.
    points : array_like, shape (m,)
        Where to evaluate, within [t_0, t_n-1] (a point outside takes the end interval's cubic).

    Returns
    -------
    value, derivative : numpy.ndarray, shape (m, k)
    """
    t = np.asarray(knots, dtype=float)
    y = np.asarray(values, dtype=float)
    m = np.asarray(slopes, dtype=float)
    x = np.asarray(points, dtype=float)
    h = np.diff(t)[:, None]
    slope = np.diff(y, axis=0) / h
    d = (m[:-1] + m[1:] - 2 * slope) / h
    cubic, square = d / h, (slope - m[:-1]) / h - d
    # the interval of each point: t_i <= x < t_i+1, the last one closed
    i = np.clip(np.searchsorted(t, x, side="right") - 1, 0, t.size - 2)
    s = (x - t[i])[:, None]
    s2 = s * s
    value = y[:-1][i] + m[:-1][i] * s + square[i] * s2 + cubic[i] * (s2 * s)
    derivative = m[:-1][i] + square[i] * s * 2 + cubic[i] * s2 * 3
    return value, derivative
