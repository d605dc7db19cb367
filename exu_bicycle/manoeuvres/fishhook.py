"""NHTSA fishhook (the road-edge recovery manoeuvre of NHTSA's rollover resistance rating,
49 CFR 575.106 background; the "fishhook 1a" of the 2002-2003 NHTSA research reports).

The steering robot turns the steering wheel at 720 °/s to the amplitude A, holds it for the
dwell, turns it at the same rate through zero to -A, holds that for 3 s and returns to
straight ahead. Written in road-wheel terms (the keys), with the rate ρ = ``rate_deg_s``
(720 °/s divided by ``vehicle.steering_ratio``: 45 °/s at the default 16) and T = A/ρ:

.. math:: δ(t) = s\\,ρ\\,\\left[\\min(τ, T) - \\min(\\max(τ - T - t_d, 0), 2T)
          + \\min(\\max(τ - 3T - t_d - t_h, 0), T)\\right], \\quad τ = \\max(t - t_s, 0)

(s the sign of A: + turns left first, t_d = ``dwell``, t_h = ``hold``). The standard's A
is 6.5 times the steering-wheel angle that gives 0.3 g in a slowly increasing steer (the
FMVSS 126 procedure's reference angle, :mod:`exu_bicycle.study.fmvss126`); its dwell is 250
ms or, at the roll-rate peak, shorter: a planar model has no roll, so the dwell here is the
fixed ``dwell`` (250 ms). Its metrics are registered in
:mod:`exu_bicycle.analysis.limit_metrics`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import ClassVar

from ..mathops import NUMPY
from ..schema import DEG, key_field, keys_from_fields
from .base import OpenLoop, angle_field, degrees

STEERING_WHEEL_RATE_DEG_S = 720.0
"""The fishhook's steering-wheel rate [°/s] (NHTSA)."""


@keys_from_fields
@dataclass(frozen=True)
class Fishhook(OpenLoop):
    """NHTSA fishhook: ramp to A, dwell, ramp to -A, hold, return.

    Attributes
    ----------
    angle : float
        Road-wheel amplitude A [rad] (+: left first).
    rate : float
        Road-wheel steer rate ρ [rad/s] of every ramp, > 0.
    dwell : float
        Hold at +A [s] (NHTSA: 0.25).
    hold : float
        Hold at -A [s] (NHTSA: 3).
    """

    angle: float = angle_field("road-wheel amplitude A, + turns left first", default=6.0)
    rate: float = key_field(STEERING_WHEEL_RATE_DEG_S / 16.0, "deg/s",
                            "road-wheel steer rate of the ramps (720 deg/s at the steering "
                            "wheel / vehicle.steering_ratio)", name="rate_deg_s", scale=DEG,
                            minimum=0.0, open_minimum=True, maximum=2000.0)
    dwell: float = key_field(0.25, "s", "hold at +A", minimum=0.0)
    hold: float = key_field(3.0, "s", "hold at -A", minimum=0.0)

    SHAPE: ClassVar[str] = "fishhook"

    @property
    def ramp_time(self) -> float:
        """T = |A| / ρ [s]: the time of a ramp from 0 to ±A."""
        return abs(self.angle) / self.rate

    @property
    def reversal_time(self) -> float:
        """When the steer starts to reverse, t_s + T + t_d [s]."""
        return self.start + self.ramp_time + self.dwell

    def steer_angle(self, t, ops=NUMPY):
        ramp, sign = self.ramp_time, math.copysign(1.0, self.angle)
        tau = ops.maximum(t - self.start, 0.0)
        up = ops.minimum(tau, ramp)
        down = ops.minimum(ops.maximum(tau - (ramp + self.dwell), 0.0), 2.0 * ramp)
        back = ops.minimum(ops.maximum(tau - (3.0 * ramp + self.dwell + self.hold), 0.0), ramp)
        return (sign * self.rate) * (up - down + back)

    def breakpoints(self) -> tuple[float, ...]:
        t, ramp = self.start, self.ramp_time
        return (t, t + ramp, t + ramp + self.dwell, t + 3 * ramp + self.dwell,
                t + 3 * ramp + self.dwell + self.hold, t + 4 * ramp + self.dwell + self.hold)

    def scaled(self, factor: float) -> Fishhook:
        """The same rate at a scaled amplitude (the standard's robot turns at 720 °/s always)."""
        return replace(self, angle=self.angle * factor)

    def describe(self) -> str:
        return (f"{degrees(self.angle)} fishhook at {math.degrees(self.rate):.3g}°/s, "
                f"{self.dwell:g} s dwell, from {self.start:g} s")
