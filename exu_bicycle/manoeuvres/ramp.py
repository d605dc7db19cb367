"""Ramp steer: the slowly increasing steer of ISO 4138 (constant-speed method) and FMVSS 126.

.. math:: δ(t) = \\operatorname{sign}(δ_1)\\,\\min(\\dot δ\\,\\max(t - t_s, 0), |δ_1|)

δ rises at ``rate_deg_s`` from ``start`` until it reaches ``angle_deg``, then is held.

Metrics (quasi-steady, so the car must be driven at constant speed for them to mean what
they say):

- ``understeer_gradient_deg_g`` — ISO 4138's understeer gradient
  U = d(δ - l/R)/d a_y with R = u/r, i.e. the slope of δ - l·r/u against a_y, fitted by
  least squares over :data:`GRADIENT_FIT_M_S2` (0.5 ≤ |a_y| ≤ 3 m/s², the linear range of a
  passenger car), in degrees of road-wheel angle per g (g = 9.81 m/s²). For linear tyres
  it is the theory's K = W_f/C_αf - W_r/C_αr, up to the lag of the transient behind the
  ramp (the response trails a ramp of rate δ' by about δ'·T_lag, which shifts the line,
  not its slope, once the transient has died out).
- ``steer_at_0_3g_deg`` — the road-wheel angle at |a_y| = 0.3 g from a straight line fitted
  to δ against a_y over :data:`REFERENCE_FIT_G` (0.1-0.375 g). FMVSS 126 (49 CFR 571.126,
  S7.6.1) defines its reference angle A as the steering-wheel angle that produces 0.3 g in
  the slowly increasing steer test, found by linear regression; the standard does not fix the
  fit range in S7.6.1 — 0.1-0.375 g is this project's choice, bracketing 0.3 g inside the
  car's linear range. Multiply by ``vehicle.steering_ratio`` for steering-wheel degrees.
- ``max_lateral_acceleration_m_s2`` — the largest |a_y| before any spin.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, ClassVar

import numpy as np

from ..mathops import NUMPY
from ..schema import DEG, GRAVITY, key_field, keys_from_fields
from .base import Manoeuvre, angle_field, degrees
from .signals import before_spin, slope

GRADIENT_FIT_M_S2 = (0.5, 3.0)
"""|a_y| range [m/s^2] of the understeer-gradient fit."""
REFERENCE_FIT_G = (0.1, 0.375)
"""|a_y| range [g] of the fit that gives the steer angle at 0.3 g."""
REFERENCE_G = 0.3


@keys_from_fields
@dataclass(frozen=True)
class Ramp(Manoeuvre):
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
    METRICS: ClassVar[dict[str, str]] = {
        "understeer_gradient_deg_g": "deg/g", "steer_at_0_3g_deg": "deg",
        "max_lateral_acceleration_m_s2": "m/s^2"}
    SWEEP_PANELS: ClassVar[tuple[str, ...]] = ("understeer_gradient_deg_g", "steer_at_0_3g_deg",
                                               "max_lateral_acceleration_m_s2")
    HEADLINE: ClassVar[str] = "understeer_gradient_deg_g"
    FIGURES: ClassVar[dict[str, str]] = {"handling": "ramp_figure"}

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

    def understeer_curve(self, result, end: float | None = None):
        """(a_y [m/s^2], δ [rad], δ − l r/u [rad]) of a Result from the ramp's start to ``end``
        [s] (default: the end of the run): the data of the handling diagram, ISO 4138's
        understeer δ − l/R with R = u/r (:func:`understeer_curve`)."""
        return understeer_curve(result, self.start, end)


    def metrics(self, result) -> dict[str, Any]:
        ay, delta, understeer = self.understeer_curve(result, before_spin(result))
        fit = (np.abs(ay) >= GRADIENT_FIT_M_S2[0]) & (np.abs(ay) <= GRADIENT_FIT_M_S2[1])
        gradient, _ = slope(np.abs(ay[fit]), np.sign(self.angle) * understeer[fit])
        reference = ((np.abs(ay) >= REFERENCE_FIT_G[0] * GRAVITY)
                     & (np.abs(ay) <= REFERENCE_FIT_G[1] * GRAVITY))
        steer_slope, steer_offset = slope(np.abs(ay[reference]), np.abs(delta[reference]))
        covered = reference.any() and np.abs(ay[reference]).max() >= 0.95 * REFERENCE_FIT_G[1] * GRAVITY
        at_03g = steer_offset + steer_slope * REFERENCE_G * GRAVITY if covered else math.nan
        return {"understeer_gradient_deg_g": math.degrees(gradient * GRAVITY)
                if np.abs(ay[fit]).max(initial=0.0) >= 0.95 * GRADIENT_FIT_M_S2[1] else math.nan,
                "steer_at_0_3g_deg": math.degrees(at_03g) * (1.0 if self.angle >= 0 else -1.0),
                "max_lateral_acceleration_m_s2": float(np.abs(ay).max()) if ay.size else math.nan}


def understeer_curve(result, start: float, end: float | None = None):
    """(a_y [m/s^2], δ [rad], δ − l r/u [rad]) of a Result's samples from ``start`` to ``end``
    [s] (default: the end of the run): ISO 4138's understeer δ − l/R with the path radius
    R = u/r (u forward speed, r yaw rate, l wheelbase), whatever input produced the run (the
    steady-state methods of :mod:`exu_bicycle.analysis.steady_state` use it too)."""
    time = result.time
    keep = (time >= start) & (time <= (time[-1] if end is None else end))
    delta = np.radians(result["steer_deg"][keep])
    r = np.radians(result["yaw_rate_deg_s"][keep])
    with np.errstate(divide="ignore", invalid="ignore"):
        understeer = delta - result.scenario.vehicle.wheelbase * r / result["forward_speed_m_s"][keep]
    return result["lateral_acceleration_m_s2"][keep], delta, understeer
