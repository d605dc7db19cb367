"""Math namespaces, so each physics formula is written once and evaluated three ways.

The tyre, steer and speed-control formulas take an ``ops`` argument with the functions
they need (``sin, cos, atan, atan2, abs, exp, sqrt, minimum, maximum, where, interp``):

- :data:`NUMPY` - vectorised, for post-processing, plots and theory (the default);
- :data:`MATH` - scalar ``math`` functions, for plain-Python Exudyn user functions, where
  a numpy call on a scalar costs ~20x more;
- ``exu_bicycle.model.forces`` adds Exudyn's symbolic functions, recorded once and run in C++.

``where(condition, a, b)`` is a branch that also works on a symbolic condition (a Python
``if`` on a symbolic time would be decided once, when the function is recorded);
``interp(x, xs, ys)`` is linear interpolation clamped at both ends (``numpy.interp``).
``sqrt`` is used by the friction ellipse of :mod:`exu_bicycle.physics.combined_slip`
(wired in :mod:`exu_bicycle.model.loaded`); the symbolic namespace has Exudyn's
``symbolic.sqrt``.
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


def interp_bisection(ops):
    """Linear interpolation clamped at both ends (``numpy.interp``), written with ``where``,
    ``minimum`` and ``maximum`` only, for namespaces without a table lookup (Exudyn symbolic).

    The rows are split in halves, ``where(x < x_m, <left half>, <right half>)``, down to one
    segment i, where :math:`y = y_i + s_i (x_c - x_i)`, :math:`s_i = (y_{i+1} - y_i) / (x_{i+1}
    - x_i)`, :math:`x_c` = x clamped to :math:`[x_0, x_{n-1}]`. Exudyn's ``IfThenElse``
    evaluates only the branch it takes, so an evaluation costs ~log2(n) comparisons and one
    segment (an expression of n segments is recorded once); a sum of one clamped term per
    segment cost n terms per evaluation (a 4000-row steer table: 2e-4 s against 2e-6 s,
    measured)."""
    def interp(x, xs, ys):
        xs, ys = [float(v) for v in xs], [float(v) for v in ys]
        if len(xs) == 1:
            return 0.0 * x + ys[0]
        clamped = ops.minimum(ops.maximum(x, xs[0]), xs[-1])

        def half(lo: int, hi: int):  # segments lo .. hi - 1
            if hi - lo == 1:
                rise = (ys[lo + 1] - ys[lo]) / (xs[lo + 1] - xs[lo])
                return ys[lo] + rise * (clamped - xs[lo])
            mid = (lo + hi) // 2
            return ops.where(clamped < xs[mid], half(lo, mid), half(mid, hi))
        return half(0, len(xs) - 1)
    return interp


NUMPY = SimpleNamespace(sin=np.sin, cos=np.cos, atan=np.arctan, atan2=np.arctan2, abs=np.abs,
                        exp=np.exp, sqrt=np.sqrt, minimum=np.minimum, maximum=np.maximum,
                        where=np.where, interp=np.interp)
MATH = SimpleNamespace(sin=math.sin, cos=math.cos, atan=math.atan, atan2=math.atan2, abs=abs,
                       exp=math.exp, sqrt=math.sqrt, minimum=min, maximum=max,
                       where=lambda condition, a, b: a if condition else b, interp=interp_scalar)
