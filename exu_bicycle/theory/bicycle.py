"""The linear two-degree-of-freedom bicycle: stability derivatives, yaw equation, state space
and steady state (pure numpy).

Source: Milliken & Milliken, *Race Car Vehicle Dynamics* (1995), ch. 5, in the notation
of the study (the coursework report "Steering response of a system", which evaluated these
closed forms in a spreadsheet), with the errors in its printed formulas corrected (listed in
:func:`exu_bicycle.theory.derivation.derivation`). The cornering stiffnesses enter with the
study's SAE sign, C = -C_alpha < 0 [N/rad].

Body-frame equations at constant forward speed V, sideslip β and yaw rate r:

.. math::

    m V (\\dot\\beta + r) = Y_\\beta \\beta + Y_r r + Y_\\delta \\delta, \\qquad
    I_z \\dot r = N_\\beta \\beta + N_r r + N_\\delta \\delta

with :math:`Y_\\beta = C_f + C_r`, :math:`Y_r = (a C_f - b C_r)/V`, :math:`Y_\\delta = -C_f`,
:math:`N_\\beta = a C_f - b C_r`, :math:`N_r = (a^2 C_f + b^2 C_r)/V` (the study prints a
minus; the plus reproduces its own ζ column), :math:`N_\\delta = -a C_f`. Eliminating β
gives the yaw equation

.. math:: I_z \\ddot r + c \\dot r + k r = C_1 \\dot\\delta + C_2 \\delta

with c = -(N_r + I_z Y_β/(mV)) (the study prints its magnitude), k = N_β + (Y_β N_r -
N_β Y_r)/(mV), C_1 = N_δ, C_2 = (Y_δ N_β - N_δ Y_β)/(mV). For a step of δ at τ = 0 the
initial conditions are r(0⁺) = 0 and ṙ(0⁺) = N_δ δ / I_z (the δ' impulse; the study's
"initial yaw acceleration" C_f δ a / l is not one).

The responses are in :mod:`.step` (closed-form step), :mod:`.forced` (any input) and the
study's derivation table in :mod:`.derivation`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..parameters import Scenario
from ..schema import GRAVITY
from ..physics.tyres import axle_load, slope_at_zero


@dataclass(frozen=True)
class StabilityDerivatives:
    """Lateral-force and yaw-moment derivatives.

    Units: Y_beta, Y_delta [N/rad]; Y_r [N s/rad]; N_beta, N_delta [N m/rad];
    N_r [N m s/rad].
    """

    Y_beta: float
    Y_r: float
    Y_delta: float
    N_beta: float
    N_r: float
    N_delta: float


def cornering_stiffnesses(scenario: Scenario) -> tuple[float, float]:
    """Front and rear C_α [N/rad] of the linearised tyres: the slope at zero slip of the
    scenario's tyre model (the keys' values for ``linear`` and ``magic_formula``, 150 M for
    the study's function)."""
    return (slope_at_zero(scenario.tyres, "front", scenario.vehicle),
            slope_at_zero(scenario.tyres, "rear", scenario.vehicle))


def stability_derivatives(scenario: Scenario, speed: float | None = None) -> StabilityDerivatives:
    """Stability derivatives of the scenario's car at forward speed V [m/s].

    ``speed`` defaults to ``scenario.speed.initial`` (module docstring for the formulas).
    """
    v = scenario.speed.initial if speed is None else speed
    a, b = scenario.vehicle.cog_to_front_axle, scenario.vehicle.cog_to_rear_axle
    cf, cr = (-stiffness for stiffness in cornering_stiffnesses(scenario))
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
        c [N m s].
    stiffness : float
        k [N m]; k <= 0 means the car is unstable (past its critical speed).
    C1 : float
        N_δ [N m/rad], multiplies the steer rate δ' [rad/s].
    C2 : float
        [N m/rad], multiplies the steer angle δ.
    """

    inertia: float
    damping: float
    stiffness: float
    C1: float
    C2: float

    @property
    def stable(self) -> bool:
        """True if both roots have negative real parts (k > 0 and c > 0)."""
        return self.stiffness > 0.0 and self.damping > 0.0

    @property
    def natural_frequency(self) -> float:
        """ω_n = sqrt(k / I) [rad/s]; raises ValueError if k <= 0 (no oscillator)."""
        if self.stiffness <= 0.0:
            raise ValueError(f"k = {self.stiffness:.6g} N m <= 0: unstable, no natural frequency")
        return math.sqrt(self.stiffness / self.inertia)

    @property
    def damping_ratio(self) -> float:
        """ζ = c / c_c, c_c = 2 I ω_n."""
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


# --- steady state ---------------------------------------------------------------------------

def axle_loads(scenario: Scenario) -> tuple[float, float]:
    """Static axle loads W_f = m g b / l, W_r = m g a / l [N]."""
    return axle_load(scenario.vehicle, "front"), axle_load(scenario.vehicle, "rear")


def understeer_gradient(scenario: Scenario) -> float:
    """Understeer gradient K = W_f/C_αf - W_r/C_αr [rad/g] (Milliken & Milliken, ch. 5).

    Positive: understeer; negative: oversteer. K / g is the gradient in rad/(m/s^2).
    """
    front, rear = axle_loads(scenario)
    stiffness_front, stiffness_rear = cornering_stiffnesses(scenario)
    return front / stiffness_front - rear / stiffness_rear


def characteristic_speed(scenario: Scenario) -> tuple[str, float]:
    """("characteristic_speed", sqrt(l g / K)) for K > 0, ("critical_speed", sqrt(-l g / K))
    for K < 0, ("neutral_steer", inf) for K = 0 [m/s].

    The characteristic speed is where the steady yaw gain is half the neutral-steer gain;
    above the critical speed the car is unstable.
    """
    k, lg = understeer_gradient(scenario), scenario.vehicle.wheelbase * GRAVITY
    if k > 0.0:
        return "characteristic_speed", math.sqrt(lg / k)
    if k < 0.0:
        return "critical_speed", math.sqrt(-lg / k)
    return "neutral_steer", math.inf


def steady_yaw_gain(scenario: Scenario, speed: float | None = None) -> float:
    """Steady yaw gain r/δ = (V/l) / (1 + K V² / (g l)) [1/s] (Milliken & Milliken, ch. 5).

    Infinite at the critical speed, negative past it (no steady state there).
    """
    v = scenario.speed.initial if speed is None else speed
    wheelbase = scenario.vehicle.wheelbase
    denominator = 1.0 + understeer_gradient(scenario) * v * v / (GRAVITY * wheelbase)
    return math.inf if denominator == 0.0 else (v / wheelbase) / denominator


# --- state space ------------------------------------------------------------------------------

def state_matrices(scenario: Scenario, speed: float):
    """(A, b) of ẋ = A x + b δ for x = (β, r) at forward speed ``speed`` [m/s] (module docstring)."""
    d = stability_derivatives(scenario, speed)
    mv, iz = scenario.vehicle.mass * speed, scenario.vehicle.yaw_inertia
    A = np.array([[d.Y_beta / mv, d.Y_r / mv - 1.0], [d.N_beta / iz, d.N_r / iz]])
    b = np.array([d.Y_delta / mv, d.N_delta / iz])
    return A, b


def state_space(scenario: Scenario, speed: float):
    """(A, B, C, D) of the linear bicycle: x = (β, r), input δ, outputs (β, r, a_y).

    .. math:: \\dot x = A x + B δ, \\quad y = C x + D δ, \\quad
              a_y = (Y_β β + Y_r r + Y_δ δ)/m
    """
    A, b = state_matrices(scenario, speed)
    d = stability_derivatives(scenario, speed)
    m = scenario.vehicle.mass
    C = np.array([[1.0, 0.0], [0.0, 1.0], [d.Y_beta / m, d.Y_r / m]])
    D = np.array([[0.0], [0.0], [d.Y_delta / m]])
    return A, b.reshape(2, 1), C, D
