"""The metrics of the NHTSA fishhook, registered for :class:`exu_bicycle.manoeuvres.Fishhook`.

- ``peak_yaw_rate_deg_s``, ``peak_lateral_acceleration_m_s2``, ``peak_sideslip_deg`` — the
  largest-magnitude values (signed) from the start of the input to the end of the run or the
  last sample before the spin;
- ``peak_yaw_rate_after_reversal_deg_s`` — the largest yaw rate of the reversed sign after
  the steer starts to reverse (t_s + T + t_d);
- ``spun_out``, ``spin_time_s`` — the spin detector of :mod:`exu_bicycle.physics.spin` on the
  run's sideslip (|β| beyond ``simulation.spin_sideslip_deg``);
- ``minimum_wheel_load_N``, ``inner_wheels_lift`` — NHTSA's criterion is two-wheel lift (both
  inner wheels at least 2 in off the ground at once). A planar model has no roll and no
  wheels to lift; what it can say is the quasi-static wheel loads of
  :func:`exu_bicycle.physics.load_transfer.wheel_loads` at the run's accelerations
  a_x = du/dt - r v, a_y (a post-processing of the history, not a model state: the model's
  own loads do not move): the smallest wheel load before any spin, and whether both wheels of
  one side reach zero load at the same sample. Only when ``vehicle.cog_height`` is given
  (> 0); empty otherwise, since without a CoG height there is no load transfer to judge.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..manoeuvres import Fishhook
from ..physics.load_transfer import transfer_on, wheel_loads
from ..physics.spin import spin_index
from .manoeuvre_metrics import register
from .signals import extremum

UNITS = {"peak_yaw_rate_deg_s": "deg/s", "peak_lateral_acceleration_m_s2": "m/s^2",
         "peak_sideslip_deg": "deg", "peak_yaw_rate_after_reversal_deg_s": "deg/s",
         "spun_out": "-", "spin_time_s": "s", "minimum_wheel_load_N": "N",
         "inner_wheels_lift": "-"}
"""The fishhook's metrics and units, in the order of the metrics CSV."""


def body_accelerations(result) -> tuple[np.ndarray, np.ndarray]:
    """(a_x, a_y) [m/s^2] of the CoG in the body frame from a Result: a_x = du/dt - r v
    (du/dt by :func:`numpy.gradient`, second order inside), a_y the column."""
    u, v = result["forward_speed_m_s"], result["lateral_speed_m_s"]
    r = np.radians(result["yaw_rate_deg_s"])
    ax = np.gradient(u, result.time) - r * v if len(u) > 1 else np.zeros_like(u)
    return ax, result["lateral_acceleration_m_s2"]


def wheel_lift(result, stop: float) -> tuple[float, bool | None]:
    """(smallest wheel load [N], both wheels of one side unloaded at once) up to ``stop``
    [s]; (NaN, None) without a CoG height (module docstring)."""
    vehicle = result.scenario.vehicle
    if not transfer_on(vehicle):
        return math.nan, None
    keep = result.time <= stop
    ax, ay = body_accelerations(result)
    fl, fr, rl, rr = (np.asarray(w)[keep] for w in wheel_loads(vehicle, ax, ay))
    lift = bool(np.any(((fl <= 0.0) & (rl <= 0.0)) | ((fr <= 0.0) & (rr <= 0.0))))
    return float(np.min([fl, fr, rl, rr])), lift


def _notes(steer, metrics, kind: str) -> list[str]:
    lines = []
    if metrics.get("inner_wheels_lift") is None:
        lines.append(f"{kind}: minimum_wheel_load_N, inner_wheels_lift empty: no "
                     "vehicle.cog_height, so no load transfer to judge wheel lift by (a planar "
                     "model cannot judge NHTSA's two-wheel lift)")
    if not metrics.get("spun_out"):
        lines.append(f"{kind}: spin_time_s empty: no spin")
    return lines


@register(Fishhook, UNITS, reference=lambda steer: f"times from the start of the input "
          f"({steer.start:g} s); the steer reverses at {steer.reversal_time:g} s", notes=_notes)
def fishhook_metrics(steer: Fishhook, result) -> dict[str, Any]:
    """The :data:`UNITS` metrics of a Result (module docstring)."""
    time = result.time
    threshold = result.scenario.simulation.spin_sideslip
    spin = spin_index(np.radians(result["sideslip_deg"]), threshold)
    end = float(time[-1]) if spin is None else float(time[max(spin - 1, 0)])  # before the spin
    out: dict[str, Any] = {
        name: extremum(time, result[column], steer.start, end)[1]
        for name, column in (("peak_yaw_rate_deg_s", "yaw_rate_deg_s"),
                             ("peak_lateral_acceleration_m_s2", "lateral_acceleration_m_s2"),
                             ("peak_sideslip_deg", "sideslip_deg"))}
    reverse = -math.copysign(1.0, steer.angle)
    out["peak_yaw_rate_after_reversal_deg_s"] = extremum(time, result["yaw_rate_deg_s"],
                                                         steer.reversal_time, end, reverse)[1]
    out["spun_out"] = spin is not None
    out["spin_time_s"] = math.nan if spin is None else float(time[spin])
    out["minimum_wheel_load_N"], out["inner_wheels_lift"] = wheel_lift(result, end)
    return out
