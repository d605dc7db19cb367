"""Sine with dwell (FMVSS 126, 49 CFR 571.126 S7.9; UN R140): the ESC test input.

A sine of frequency f (0.7 Hz) and amplitude A, from ``start`` (the beginning of steer,
BOS) up to its second peak at 3/(4f), held there for ``dwell`` (0.5 s), then the sine's
last quarter period back to 0 at the completion of steer, COS = t_s + 1/f + dwell:

.. math:: δ(t) = A \\sin(2π f\\,τ_e), \\quad
          τ_e = \\min(τ_c, \\tfrac{3}{4f}) + \\max(τ_c - \\tfrac{3}{4f} - t_d, 0), \\quad
          τ_c = \\min(\\max(t - t_s, 0), \\tfrac{1}{f} + t_d)

Its metrics (S5.2.1-S5.2.3 of the standard: the yaw-rate ratios and the lateral
displacement) are registered in :mod:`exu_bicycle.analysis.dwell_metrics`; its run figure in
:mod:`exu_bicycle.plotting.manoeuvres`.

A simulated input is exact: BOS is ``start`` and COS is ``start + 1/f + dwell``, not found
from a measured, filtered steering trace with thresholds as for a real car; the standard's
filters do not apply.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from ..mathops import NUMPY
from ..schema import key_field, keys_from_fields
from .base import OpenLoop, angle_field, degrees


@keys_from_fields
@dataclass(frozen=True)
class SineWithDwell(OpenLoop):
    """FMVSS 126 sine with dwell.

    Attributes
    ----------
    angle : float
        Amplitude A [rad] (positive: left, i.e. counter-clockwise, first).
    frequency : float
        f [Hz] (0.7 in the standard).
    dwell : float
        Hold at the second peak [s] (0.5 in the standard).
    """

    angle: float = angle_field("amplitude, + turns left first")
    frequency: float = key_field(0.7, "Hz", "frequency of the sine", name="frequency_hz",
                                 minimum=0.0, open_minimum=True, maximum=50.0)
    dwell: float = key_field(0.5, "s", "hold at the second peak", minimum=0.0)

    SHAPE: ClassVar[str] = "sine_with_dwell"

    @property
    def completion_time(self) -> float:
        """COS, the completion of steer: t_s + 1/f + dwell [s]."""
        return self.start + 1.0 / self.frequency + self.dwell

    def steer_angle(self, t, ops=NUMPY):
        quarter3 = 0.75 / self.frequency
        tau = ops.minimum(ops.maximum(t - self.start, 0.0), 1.0 / self.frequency + self.dwell)
        effective = ops.minimum(tau, quarter3) + ops.maximum(tau - (quarter3 + self.dwell), 0.0)
        return self.angle * ops.sin((2.0 * math.pi * self.frequency) * effective)

    def breakpoints(self) -> tuple[float, ...]:
        quarter3 = self.start + 0.75 / self.frequency
        return (self.start, quarter3, quarter3 + self.dwell, self.completion_time)

    def describe(self) -> str:
        return (f"{degrees(self.angle)} sine with dwell, {self.frequency:g} Hz, {self.dwell:g} s "
                f"dwell, from {self.start:g} s")
