"""Pulse steer (ISO 7401, pulse input): a triangle of base ``duration`` and peak ``angle``.

.. math:: δ(t) = A \\max\\left(0,\\ 1 - \\left|\\frac{2 (t - t_s)}{T} - 1\\right|\\right)

δ rises linearly from ``start`` to A at t_s + T/2 and falls back to 0 at t_s + T. Its metrics
(ISO 7401's peak response from the steer peak at t_s + T/2) are registered in
:mod:`exu_bicycle.analysis.input_metrics`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from ..mathops import NUMPY
from ..schema import key_field, keys_from_fields
from .base import OpenLoop, angle_field, degrees


@keys_from_fields
@dataclass(frozen=True)
class Pulse(OpenLoop):
    """Triangular steer pulse.

    Attributes
    ----------
    duration : float
        Base T of the triangle [s].
    angle : float
        Peak A [rad].
    """

    duration: float = key_field(0.5, "s", "base of the triangular pulse", minimum=0.0,
                                open_minimum=True)
    angle: float = angle_field("peak road-wheel angle, + turns left", default=1.0)

    SHAPE: ClassVar[str] = "pulse"
    def steer_angle(self, t, ops=NUMPY):
        phase = (t - self.start) * (2.0 / self.duration) - 1.0
        return self.angle * ops.maximum(1.0 - ops.abs(phase), 0.0)

    def breakpoints(self) -> tuple[float, ...]:
        return (self.start, self.start + 0.5 * self.duration, self.start + self.duration)

    @property
    def reference_time(self) -> float:
        """The steer peak, t_s + T/2 [s]: the lags are measured from it."""
        return self.start + 0.5 * self.duration

    def describe(self) -> str:
        return f"{degrees(self.angle)} pulse of {self.duration:g} s from {self.start:g} s"
