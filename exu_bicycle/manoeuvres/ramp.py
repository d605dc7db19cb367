"""Ramp steer: the slowly increasing steer of ISO 4138 (constant-speed method) and FMVSS 126.

.. math:: δ(t) = \\operatorname{sign}(δ_1)\\,\\min(\\dot δ\\,\\max(t - t_s, 0), |δ_1|)

δ rises at ``rate_deg_s`` from ``start`` until it reaches ``angle_deg``, then is held.

Its metrics (ISO 4138's understeer gradient, the FMVSS 126 steer at 0.3 g) are registered in
:mod:`exu_bicycle.analysis.input_metrics`; its handling figure in
:mod:`exu_bicycle.plotting.manoeuvres`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import ClassVar

from ..mathops import NUMPY
from ..schema import DEG, key_field, keys_from_fields
from .base import OpenLoop, angle_field, degrees


@keys_from_fields
@dataclass(frozen=True)
class Ramp(OpenLoop):
    """Slowly increasing steer.

    Attributes
    ----------
    start : float
        Time the ramp begins [s].
    rate : float
        Steer rate [rad/s], > 0.
    angle : float
        Angle at which the ramp stops and is held [rad]; its sign is the steer direction.
    """

    rate: float = key_field(1.0, "deg/s", "road-wheel steer rate", name="rate_deg_s", scale=DEG,
                            minimum=0.0, open_minimum=True, maximum=1000.0)
    angle: float = angle_field("angle at which the ramp stops (then held), + turns left")

    SHAPE: ClassVar[str] = "ramp"

    @property
    def ramp_end(self) -> float:
        """Time the held angle is reached [s]."""
        return self.start + abs(self.angle) / self.rate

    def steer_angle(self, t, ops=NUMPY):
        direction = 1.0 if self.angle >= 0.0 else -1.0
        return direction * ops.minimum(self.rate * ops.maximum(t - self.start, 0.0), abs(self.angle))

    def breakpoints(self) -> tuple[float, ...]:
        return (self.start, self.ramp_end)

    def scaled(self, factor: float):
        return replace(self, angle=self.angle * factor, rate=self.rate * abs(factor))

    def describe(self) -> str:
        return (f"ramp at {math.degrees(self.rate):.3g}°/s from {self.start:g} s "
                f"to {degrees(self.angle)}")

