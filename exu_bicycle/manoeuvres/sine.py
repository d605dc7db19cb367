"""Sinusoidal steer (ISO 7401, sinusoidal input; one period or several).

.. math:: δ(t) = A \\sin(2π f\\,τ), \\quad τ = \\min(\\max(t - t_s, 0), N/f)

for ``cycles`` = N periods from ``start``, then 0 (the clamp ends the input at a zero of the
sine, so δ is continuous; its slope jumps at both ends). Its metrics (ISO 7401's peak
response) are registered in :mod:`exu_bicycle.analysis.input_metrics`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from ..errors import ScenarioError
from ..mathops import NUMPY
from ..schema import key_field, keys_from_fields, tidy
from .base import OpenLoop, angle_field, degrees


@keys_from_fields
@dataclass(frozen=True)
class Sine(OpenLoop):
    """Sine steer of ``cycles`` periods.

    Attributes
    ----------
    frequency : float
        f [Hz].
    angle : float
        Amplitude A [rad] (its sign: the first half-wave's direction).
    cycles : float
        Number of periods N (whole or half periods end at a zero of the sine).
    """

    frequency: float = key_field(0.5, "Hz", "frequency of the sine", name="frequency_hz",
                                 minimum=0.0, open_minimum=True, maximum=50.0)
    angle: float = angle_field("amplitude, + turns left first", default=1.0)
    cycles: float = key_field(1.0, "-", "number of periods (a multiple of 0.5 ends at a zero)",
                              minimum=0.5, maximum=10000.0)

    SHAPE: ClassVar[str] = "sine"
    def _check_together(self) -> None:
        if abs(2.0 * self.cycles - round(2.0 * self.cycles)) > 1e-9:
            raise ScenarioError("expected a whole number of half periods (0.5, 1, 1.5, ...) so "
                                "the sine ends at a zero", key="steer.cycles", value=tidy(self.cycles))

    @property
    def duration(self) -> float:
        """Length of the input N/f [s]."""
        return self.cycles / self.frequency

    def steer_angle(self, t, ops=NUMPY):
        tau = ops.minimum(ops.maximum(t - self.start, 0.0), self.duration)
        return self.angle * ops.sin((2.0 * math.pi * self.frequency) * tau)

    def breakpoints(self) -> tuple[float, ...]:
        return (self.start, self.start + self.duration)

    @property
    def final_angle(self) -> float:
        """0: the sine ends at a zero (whole or half periods, validated) and stays there; its
        computed end, sin(2πf·N/f), leaves a residue ~N·1e-15 of the amplitude, not a held angle."""
        return 0.0

    def describe(self) -> str:
        return (f"{degrees(self.angle)} sine at {self.frequency:g} Hz, {self.cycles:g} "
                f"period{'s' if self.cycles != 1 else ''} from {self.start:g} s")
