"""Sine with dwell (FMVSS 126, 49 CFR 571.126 S7.9; UN R140): the ESC test input.

A sine of frequency f (0.7 Hz) and amplitude A, from ``start`` (the beginning of steer,
BOS) up to its second peak at 3/(4f), held there for ``dwell`` (0.5 s), then the sine's
last quarter period back to 0 at the completion of steer, COS = t_s + 1/f + dwell:

.. math:: δ(t) = A \\sin(2π f\\,τ_e), \\quad
          τ_e = \\min(τ_c, \\tfrac{3}{4f}) + \\max(τ_c - \\tfrac{3}{4f} - t_d, 0), \\quad
          τ_c = \\min(\\max(t - t_s, 0), \\tfrac{1}{f} + t_d)

Metrics (S5.2.1-S5.2.3 of the standard):

- ``peak_yaw_rate_after_reversal_deg_s`` — ψ̇_peak, the first peak of the yaw rate after
  the steer changes sign (at t_s + 1/(2f)), i.e. between the input's first and second peaks;
- ``yaw_rate_ratio_1_00_s``, ``yaw_rate_ratio_1_75_s`` — the yaw rate 1.00 s and 1.75 s after
  COS over ψ̇_peak (limits: at most 0.35 and 0.20, S5.2.1 and S5.2.2);
- ``lateral_displacement_1_07_s_m`` — the CoG's displacement from its initial straight path
  (the line through its position at BOS along its heading there) 1.07 s after BOS, from the
  path itself, positive towards the first steer; ``lateral_displacement_1_07_s_integrated_m``
  — the standard's way (S7.11.6 of the 2007 rule): a_y integrated twice from BOS. The limit is
  at least 1.83 m for vehicles up to 3500 kg GVWR (S5.2.3; the standard applies it to runs at
  amplitudes of 5A and more, which the ``sine-with-dwell`` procedure knows and a single run
  does not);
- ``passes_yaw_rate_ratio_1_00_s``, ``passes_yaw_rate_ratio_1_75_s``,
  ``passes_lateral_displacement`` — the three limits.

A simulated input is exact: BOS is ``start`` and COS is ``start + 1/f + dwell``, not found
from a measured, filtered steering trace with thresholds as for a real car; the standard's
filters do not apply.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ..mathops import NUMPY
from ..schema import key_field, keys_from_fields
from .base import Manoeuvre, angle_field, degrees
from .signals import first_peak, value_at

RATIO_LIMITS = {"yaw_rate_ratio_1_00_s": (1.00, 0.35), "yaw_rate_ratio_1_75_s": (1.75, 0.20)}
"""ratio -> (seconds after COS, largest allowed ratio) (S5.2.1, S5.2.2)."""
DISPLACEMENT_TIME_S = 1.07
DISPLACEMENT_LIMIT_M = 1.83
"""Lateral displacement 1.07 s after BOS must reach 1.83 m (S5.2.3, GVWR <= 3500 kg)."""


@keys_from_fields
@dataclass(frozen=True)
class SineWithDwell(Manoeuvre):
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
    METRICS: ClassVar[dict[str, str]] = {
        "peak_yaw_rate_after_reversal_deg_s": "deg/s", "yaw_rate_ratio_1_00_s": "-",
        "yaw_rate_ratio_1_75_s": "-", "lateral_displacement_1_07_s_m": "m",
        "lateral_displacement_1_07_s_integrated_m": "m", "passes_yaw_rate_ratio_1_00_s": "-",
        "passes_yaw_rate_ratio_1_75_s": "-", "passes_lateral_displacement": "-"}
    SWEEP_PANELS: ClassVar[tuple[str, ...]] = ("yaw_rate_ratio_1_00_s", "yaw_rate_ratio_1_75_s",
                                               "lateral_displacement_1_07_s_m")
    HEADLINE: ClassVar[str] = "yaw_rate_ratio_1_00_s"
    FIGURES: ClassVar[dict[str, str]] = {"instants": "sine_with_dwell_run_figure"}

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

    def metrics(self, result) -> dict[str, Any]:
        time, yaw = result.time, result["yaw_rate_deg_s"]
        sign = 1.0 if self.angle >= 0.0 else -1.0
        reversal = self.start + 0.5 / self.frequency
        _, peak = first_peak(time, yaw, reversal, -sign, stop=self.completion_time + 1.75)
        out: dict[str, Any] = {"peak_yaw_rate_after_reversal_deg_s": peak}
        for name, (after, limit) in RATIO_LIMITS.items():
            ratio = value_at(time, yaw, self.completion_time + after) / peak if peak else math.nan
            out[name] = ratio
            out[f"passes_{name}"] = bool(ratio <= limit) if math.isfinite(ratio) else None
        out["lateral_displacement_1_07_s_m"] = value_at(
            result.time, self.lateral_offset(result), self.start + DISPLACEMENT_TIME_S)
        out["lateral_displacement_1_07_s_integrated_m"] = sign * self._integrated_displacement(result)
        displacement = out["lateral_displacement_1_07_s_m"]
        out["passes_lateral_displacement"] = (bool(displacement >= DISPLACEMENT_LIMIT_M)
                                              if math.isfinite(displacement) else None)
        return out

    def lateral_offset(self, result):
        """The CoG's distance from the straight line it was on at BOS [m] over the whole run,
        positive towards the first steer: the line through its position at BOS along its
        heading there."""
        time = result.time
        x0, y0 = value_at(time, result["x_m"], self.start), value_at(time, result["y_m"], self.start)
        heading = math.radians(value_at(time, result["heading_deg"], self.start))
        sign = 1.0 if self.angle >= 0.0 else -1.0
        return sign * (-(result["x_m"] - x0) * math.sin(heading)
                       + (result["y_m"] - y0) * math.cos(heading))

    def _integrated_displacement(self, result) -> float:
        """∫∫ a_y dt dt from BOS with zero initial values [m] (the standard's estimate)."""
        time = result.time
        keep = time >= self.start
        if not keep.any():
            return math.nan
        from scipy.integrate import cumulative_trapezoid  # here: scipy.integrate costs 0.5 s to import
        t = time[keep]
        t = np.concatenate([[self.start], t]) if t[0] > self.start else t
        ay = np.interp(t, time, result["lateral_acceleration_m_s2"])
        velocity = cumulative_trapezoid(ay, t, initial=0.0)
        displacement = cumulative_trapezoid(velocity, t, initial=0.0)
        return value_at(t, displacement, self.start + DISPLACEMENT_TIME_S)
