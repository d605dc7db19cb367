"""Spin-out detection: when the car stops following its steer (pure functions).

Criterion: the run has **spun out** at the first output sample where the body sideslip
angle |β| = |atan2(v, u)| exceeds ``simulation.spin_sideslip_deg`` (default 30°).
A diverging yaw rate (the linear oversteering car above its critical speed) drives β to
±90° and so crosses the same threshold; one criterion covers both ways of losing the car.

Why 30° (measured with ``benchmarks/tyre_measurements.py``; asserted in
``tests/test_nonlinear_tyres.py``):

- the study's cars with linear tyres at its 5° step are stable (the linear theory gives
  ζ = 0.65-1.69) yet reach up to |β| = 24.2° (over.toml, a = 1.27 m, at an unphysical
  3.7 g); they must not be flagged, so the threshold sits above that;
- the runs seen to lose the car pass 30° on their way to 50° and more (Magic Formula,
  a = 0.89 m, 5° and 10° of steer) or to 90° (the linear car at constant speed beyond its
  critical speed);
- at 30° the car slides sideways at tan 30° = 58 % of its forward speed: whatever the
  tyres, it is no longer steering along its heading.

The spin time depends on the threshold: a lower one reports the same spin earlier (on
``tyre_mf.toml``, 4.13 s at 20° against 5.02 s at 30°). The run itself continues to the end
time; the whole history is kept.
"""
from __future__ import annotations

import numpy as np

from ..schema import DEG, tidy


def spin_index(sideslip, threshold: float) -> int | None:
    """Index of the first sample with |β| > ``threshold``, or None.

    Parameters
    ----------
    sideslip : numpy.ndarray
        Body sideslip angle β [rad].
    threshold : float
        Spin-out threshold on |β| [rad], > 0.
    """
    beyond = np.flatnonzero(np.abs(np.asarray(sideslip, dtype=float)) > threshold)
    return int(beyond[0]) if beyond.size else None


def spin_record(time, sideslip, threshold: float) -> dict:
    """The spin-out fields of a Result's ``info``.

    Returns
    -------
    dict
        ``spun_out`` (bool), ``spin_time_s`` (time of the first sample beyond the threshold
        [s], to 12 digits; None if none) and ``spin_sideslip_deg`` (the threshold [deg]).
    """
    index = spin_index(sideslip, threshold)
    return {"spun_out": index is not None,
            "spin_time_s": None if index is None else tidy(float(np.asarray(time)[index])),
            "spin_sideslip_deg": tidy(threshold / DEG)}

