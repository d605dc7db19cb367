"""The noise level of a sampled channel, from its samples alone.

Each interior sample is compared with the straight line through its two neighbours; for a
signal that is smooth over three samples the difference is the noise alone,

.. math:: e_i = x_i - (w_i x_{i-1} + (1 - w_i) x_{i+1}), \\quad
          w_i = \\frac{t_{i+1} - t_i}{t_{i+1} - t_{i-1}}, \\quad
          \\operatorname{var} e_i = σ^2 (1 + w_i^2 + (1 - w_i)^2)

for white noise of standard deviation σ (the variance-of-differences estimator of
von Neumann et al., Ann. Math. Statist. 12, 1941, written for uneven sampling). σ is taken
robustly, 1.4826 times the median absolute value of e_i / sqrt(1 + w_i^2 + (1 - w_i)^2), so
that the few samples where the signal itself bends sharply (a steer step) do not count.
"""
from __future__ import annotations

import numpy as np

MAD_TO_SIGMA = 1.4826
"""σ / median|x| of a normal distribution."""


def noise_level(time, values) -> float:
    """σ of the white noise on ``values`` sampled at ``time`` (module docstring); NaN samples
    are left out. Same unit as ``values``.

    >>> rng = np.random.default_rng(1)
    >>> t = np.sort(rng.uniform(0.0, 10.0, 4000))
    >>> round(noise_level(t, np.sin(t) + rng.normal(0.0, 0.1, t.size)), 2)
    0.1
    """
    t, x = np.asarray(time, dtype=float), np.asarray(values, dtype=float)
    keep = np.isfinite(x)
    t, x = t[keep], x[keep]
    w = (t[2:] - t[1:-1]) / (t[2:] - t[:-2])
    e = (x[1:-1] - (w * x[:-2] + (1.0 - w) * x[2:])) / np.sqrt(1.0 + w * w + (1.0 - w) ** 2)
    return float(MAD_TO_SIGMA * np.median(np.abs(e)))
