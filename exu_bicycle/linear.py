"""The linear two-degree-of-freedom bicycle model ("the spreadsheet"), pure numpy.

Source: Milliken & Milliken, *Race Car Vehicle Dynamics* (1995), ch. 5, in the notation
of the study (DESIGN.md, "The linear reference model"), with its errata corrected. The
cornering stiffnesses enter with the study's SAE sign, C = -C_alpha < 0 [N/rad].

Body-frame equations at constant forward speed V, sideslip β and yaw rate r:

.. math::

    m V (\\dot\\beta + r) = Y_\\beta \\beta + Y_r r + Y_\\delta \\delta, \\qquad
    I_z \\dot r = N_\\beta \\beta + N_r r + N_\\delta \\delta

with :math:`Y_\\beta = C_f + C_r`, :math:`Y_r = (a C_f - b C_r)/V`, :math:`Y_\\delta = -C_f`,
:math:`N_\\beta = a C_f - b C_r`, :math:`N_r = (a^2 C_f + b^2 C_r)/V`,
:math:`N_\\delta = -a C_f`. Eliminating β gives the yaw equation

.. math:: I_z \\ddot r + c \\dot r + k r = C_1 \\dot\\delta + C_2 \\delta
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .parameters import Scenario


@dataclass(frozen=True)
class StabilityDerivatives:
    """Lateral-force and yaw-moment derivatives [N/rad, N s/rad, N m/rad, N m s/rad]."""

    Y_beta: float
    Y_r: float
    Y_delta: float
    N_beta: float
    N_r: float
    N_delta: float


def stability_derivatives(scenario: Scenario, speed: float | None = None) -> StabilityDerivatives:
    """Stability derivatives of the scenario's car at forward speed V [m/s].

    ``speed`` defaults to ``scenario.speed.initial``. N_r carries the plus sign (the study
    prints a minus; the plus reproduces its own damping-ratio column).
    """
    v = scenario.speed.initial if speed is None else speed
    a, b = scenario.vehicle.cog_to_front_axle, scenario.vehicle.cog_to_rear_axle
    cf, cr = -scenario.tyres.cornering_stiffness_front, -scenario.tyres.cornering_stiffness_rear
    return StabilityDerivatives(
        Y_beta=cf + cr, Y_r=(a * cf - b * cr) / v, Y_delta=-cf,
        N_beta=a * cf - b * cr, N_r=(a * a * cf + b * b * cr) / v, N_delta=-a * cf)


@dataclass(frozen=True)
class YawEquation:
    """Coefficients of I r'' + c r' + k r = C1 δ' + C2 δ (SI).

    Attributes
    ----------
    inertia : float
        I = I_z [kg m^2].
    damping : float
        c = -(N_r + I Y_β / (m V)) [N m s].
    stiffness : float
        k = N_β + (Y_β N_r - N_β Y_r) / (m V) [N m].
    C1 : float
        N_δ [N m/rad], multiplies the steer rate δ' [rad/s].
    C2 : float
        (Y_δ N_β - N_δ Y_β) / (m V) [N m/rad].
    """

    inertia: float
    damping: float
    stiffness: float
    C1: float
    C2: float

    @property
    def natural_frequency(self) -> float:
        """ω_n = sqrt(k / I) [rad/s] (k > 0)."""
        return float(np.sqrt(self.stiffness / self.inertia))

    @property
    def damping_ratio(self) -> float:
        """ζ = c / (2 I ω_n)."""
        return self.damping / (2.0 * self.inertia * self.natural_frequency)


def yaw_equation(scenario: Scenario, speed: float | None = None) -> YawEquation:
    """The yaw equation of the linear bicycle at forward speed V [m/s] (module docstring)."""
    v = scenario.speed.initial if speed is None else speed
    d = stability_derivatives(scenario, v)
    mv = scenario.vehicle.mass * v
    inertia = scenario.vehicle.yaw_inertia
    return YawEquation(
        inertia=inertia,
        damping=-(d.N_r + inertia * d.Y_beta / mv),
        stiffness=d.N_beta + (d.Y_beta * d.N_r - d.N_beta * d.Y_r) / mv,
        C1=d.N_delta,
        C2=(d.Y_delta * d.N_beta - d.N_delta * d.Y_beta) / mv)


def yaw_rate_step_response(scenario: Scenario, time, speed: float | None = None) -> np.ndarray:
    """Yaw rate r(t) [rad/s] of the linear bicycle for an ideal step steer.

    The step of ``scenario.steer.angle`` is applied at t0 = ``steer.start + duration/2``,
    the instant the real (ramped) steer reaches 50 %. With τ = t - t0, r(0⁺) = 0 and
    ṙ(0⁺) = N_δ δ / I (the δ' impulse), σ = c / (2I), λ² = σ² - k/I:

    .. math:: r(τ) = r_∞ + e^{-στ}\\left[-r_∞ C(τ) + (\\dot r_0 - σ r_∞) S(τ)\\right]

    with C = cosh(λτ), S = sinh(λτ)/λ (overdamped), C = cos(ωτ), S = sin(ωτ)/ω with
    ω² = -λ² (underdamped), and C = 1, S = τ at ζ = 1. S is evaluated through sinc-type
    functions that are exact at λ = 0, so there is no 0/0 as ζ -> 1.

    Parameters
    ----------
    scenario : Scenario
    time : array_like
        Times [s].
    speed : float, optional
        Forward speed [m/s]; default ``scenario.speed.initial``.
    """
    eq = yaw_equation(scenario, speed)
    delta = scenario.steer.angle
    tau = np.asarray(time, dtype=float) - scenario.steer.reference_time
    after = tau >= 0.0
    tau = np.where(after, tau, 0.0)
    r_inf = eq.C2 * delta / eq.stiffness
    rdot0 = eq.C1 * delta / eq.inertia
    sigma = eq.damping / (2.0 * eq.inertia)
    lam2 = sigma * sigma - eq.stiffness / eq.inertia
    lam = np.sqrt(abs(lam2))
    x = lam * tau
    if lam2 >= 0.0:  # overdamped or critical: cosh, sinh(x)/x
        cosine = np.cosh(x)
        sine = tau * np.where(x > 1e-4, np.sinh(x) / np.where(x > 1e-4, x, 1.0), 1.0 + x * x / 6.0)
    else:  # underdamped: cos, sin(x)/x
        cosine = np.cos(x)
        sine = tau * np.sinc(x / np.pi)
    r = r_inf + np.exp(-sigma * tau) * (-r_inf * cosine + (rdot0 - sigma * r_inf) * sine)
    return np.where(after, r, 0.0)
