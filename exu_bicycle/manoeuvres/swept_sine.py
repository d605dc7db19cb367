"""Swept-sine steer (ISO 7401, continuous sinusoidal input of varying frequency): a
constant-amplitude chirp from ``frequency_start_hz`` f_0 to ``frequency_end_hz`` f_1 over
``duration`` T, then 0.

With τ = t - t_s clamped to [0, T], the phase is

.. math:: φ(τ) = 2π\\left(f_0 τ + \\frac{f_1 - f_0}{2T} τ^2\\right) \\quad\\text{(linear)},
          \\qquad φ(τ) = \\frac{2π f_0 T}{\\ln k}\\left(k^{τ/T} - 1\\right),\\ k = f_1/f_0
          \\quad\\text{(logarithmic)}

(the instantaneous frequency φ'/2π runs linearly, or geometrically, from f_0 to f_1;
``scipy.signal.chirp`` uses the same phases) and δ = A sin φ(τ). The sweep stops at the last
zero of the sine at or before T, τ_e with φ(τ_e) = π·floor(φ(T)/π) (at most half a period
early), and δ is 0 after it: so δ stays continuous, as a steering robot's input does — a
sweep cut off at T itself would step back to 0 there, an infinite steer rate that neither
a car nor an implicit solver follows. Its metrics (peak yaw rate and
lateral acceleration) are registered in :mod:`exu_bicycle.analysis.input_metrics`; the
frequency analysis is a separate step.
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
class SweptSine(OpenLoop):
    """Constant-amplitude chirp.

    Attributes
    ----------
    angle : float
        Amplitude A [rad].
    frequency_start, frequency_end : float
        f_0, f_1 [Hz].
    duration : float
        T [s].
    spacing : str
        ``"linear"`` or ``"logarithmic"`` frequency sweep.
    """

    angle: float = angle_field("amplitude, + turns left first", default=0.5)
    frequency_start: float = key_field(0.2, "Hz", "frequency at the start",
                                       name="frequency_start_hz", minimum=0.0,
                                       open_minimum=True, maximum=50.0)
    frequency_end: float = key_field(2.0, "Hz", "frequency at the end", name="frequency_end_hz",
                                     minimum=0.0, open_minimum=True, maximum=50.0)
    duration: float = key_field(20.0, "s", "length of the sweep", minimum=0.0,
                                open_minimum=True)
    spacing: str = key_field("logarithmic", "", "how the frequency runs from start to end",
                             choices=("linear", "logarithmic"))

    SHAPE: ClassVar[str] = "swept_sine"
    def _check_together(self) -> None:
        if self.frequency_end == self.frequency_start:
            raise ScenarioError("equals frequency_start_hz: a sweep needs two frequencies "
                                "(shape = \"sine\" is the one-frequency input)",
                                key="steer.frequency_end_hz", value=tidy(self.frequency_end))

    def phase(self, tau, ops=NUMPY):
        """φ(τ) [rad] of the module docstring, τ in [0, T]."""
        f0, f1, big_t = self.frequency_start, self.frequency_end, self.duration
        if self.spacing == "linear":
            return (2.0 * math.pi) * (f0 * tau + (f1 - f0) / (2.0 * big_t) * tau * tau)
        log_k = math.log(f1 / f0)
        return (2.0 * math.pi * f0 * big_t / log_k) * (ops.exp(tau * (log_k / big_t)) - 1.0)

    @property
    def sweep_end(self) -> float:
        """τ_e [s]: the last zero of sin φ at or before T (module docstring)."""
        f0, f1, big_t = self.frequency_start, self.frequency_end, self.duration
        half_periods = math.floor(float(self.phase(big_t)) / math.pi + 1e-12)
        if self.spacing == "linear":
            c = (f1 - f0) / (2.0 * big_t)      # 2π (f0 τ + c τ²) = n π
            return (-f0 + math.sqrt(f0 * f0 + 2.0 * c * half_periods)) / (2.0 * c)
        scale = 2.0 * math.pi * f0 * big_t / math.log(f1 / f0)   # φ = scale (k^(τ/T) - 1)
        return big_t * math.log(1.0 + half_periods * math.pi / scale) / math.log(f1 / f0)

    def steer_angle(self, t, ops=NUMPY):
        tau = ops.minimum(ops.maximum(t - self.start, 0.0), self.sweep_end)
        chirp = self.angle * ops.sin(self.phase(tau, ops))
        return ops.where(t > self.start + self.sweep_end, 0.0 * chirp, chirp)  # exactly 0 after

    def breakpoints(self) -> tuple[float, ...]:
        return (self.start, self.start + self.sweep_end)

    def describe(self) -> str:
        return (f"{degrees(self.angle)} {self.spacing} sweep {self.frequency_start:g}-"
                f"{self.frequency_end:g} Hz over {self.duration:g} s from {self.start:g} s")
