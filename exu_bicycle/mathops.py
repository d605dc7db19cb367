"""Math namespaces, so each physics formula is written once and evaluated three ways.

The tyre, steer and speed-control formulas take an ``ops`` argument with the functions
they need (``sin, cos, atan, atan2, abs, exp, minimum, maximum, where, interp``):

- :data:`NUMPY` - vectorised, for post-processing, plots and theory (the default);
- :data:`MATH` - scalar ``math`` functions, for plain-Python Exudyn user functions, where
  a numpy call on a scalar costs ~20x more;
- ``exu_bicycle.model`` adds Exudyn's symbolic functions, recorded once and run in C++.

``where(condition, a, b)`` is a branch that also works on a symbolic condition (a Python
``if`` on a symbolic time would be decided once, when the function is recorded);
``interp(x, xs, ys)`` is linear interpolation clamped at both ends (``numpy.interp``).
"""
from __future__ import annotations

import bisect
import math
from types import SimpleNamespace

import numpy as np


def interp_scalar(x: float, xs, ys) -> float:
    """``numpy.interp`` for one float (bisection; clamped at both ends)."""
    if x <= xs[0]:
        return ys[0]
    if x >= xs[-1]:
        return ys[-1]
    i = bisect.bisect_right(xs, x) - 1
    return ys[i] + (ys[i + 1] - ys[i]) * (x - xs[i]) / (xs[i + 1] - xs[i])


def interp_clamped_sum(ops):
    """Linear interpolation written with ``minimum``/``maximum`` only, for namespaces without
    a table lookup (Exudyn symbolic):

    .. math:: y(x) = y_0 + \\sum_i s_i\\,(\\min(\\max(x, x_i), x_{i+1}) - x_i),
              \\quad s_i = \\frac{y_{i+1} - y_i}{x_{i+1} - x_i}

    (each term is the segment's rise up to x; the cost grows with the number of rows)."""
    def interp(x, xs, ys):
        out = 0.0 * x + ys[0]
        for i in range(len(xs) - 1):
            rise = (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i])
            if rise != 0.0:
                out = out + rise * (ops.minimum(ops.maximum(x, xs[i]), xs[i + 1]) - xs[i])
        return out
    return interp


NUMPY = SimpleNamespace(sin=np.sin, cos=np.cos, atan=np.arctan, atan2=np.arctan2, abs=np.abs,
                        exp=np.exp, minimum=np.minimum, maximum=np.maximum, where=np.where,
                        interp=np.interp)
MATH = SimpleNamespace(sin=math.sin, cos=math.cos, atan=math.atan, atan2=math.atan2, abs=abs,
                       exp=math.exp, minimum=min, maximum=max,
                       where=lambda condition, a, b: a if condition else b, interp=interp_scalar)
