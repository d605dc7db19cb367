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

Relaxation length (tyre lag, :func:`lag_state_space`): with σ_f or σ_r > 0 the axle's force
follows a lagged slip angle α' instead of α, σ/V dα'/dt + α' = α (Pacejka, *Tire and Vehicle
Dynamics*, 2nd ed., sec. 7.2, the first-order "straight tangent" model, per axle), which adds
one state per lagged axle; :func:`state_space` is then that system. At σ = 0 it is the
two-state bicycle above, the same matrices to the last bit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..parameters import Scenario
from ..physics.tyres import axle_load, relaxation_lengths, slope_at_zero
from ..schema import GRAVITY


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

    With a relaxation length on either axle, :func:`lag_state_space` instead.
    """
    lengths = relaxation_lengths(scenario.tyres, scenario.vehicle)
    if any(length > 0.0 for length in lengths):
        return lag_state_space(scenario, speed, lengths)
    A, b = state_matrices(scenario, speed)
    d = stability_derivatives(scenario, speed)
    m = scenario.vehicle.mass
    C = np.array([[1.0, 0.0], [0.0, 1.0], [d.Y_beta / m, d.Y_r / m]])
    D = np.array([[0.0], [0.0], [d.Y_delta / m]])
    return A, b.reshape(2, 1), C, D


# --- tyre lag (relaxation length) ---------------------------------------------------------------

LAG_OUTPUTS = ("sideslip", "yaw_rate", "lateral_acceleration", "lagged_slip_front",
               "lagged_slip_rear")
"""Outputs of :func:`lag_state_space`, in the rows of its C and D."""


def lagged(scenario: Scenario) -> bool:
    """Whether the theory carries a tyre lag (a relaxation length > 0 on either axle)."""
    return any(length > 0.0 for length in relaxation_lengths(scenario.tyres, scenario.vehicle))


def car_modes(scenario: Scenario, speed: float) -> np.ndarray:
    """The linear bicycle's (β, r) eigenvalues [1/s] at ``speed`` [m/s] (complex)."""
    return np.linalg.eigvals(state_matrices(scenario, speed)[0]).astype(complex)


def lag_poles(scenario: Scenario, speed: float) -> np.ndarray:
    """The pole −u/σ [1/s] of each axle's lag σ/u dα'/dt + α' = α alone (σ > 0), at forward
    speed u = ``speed`` [m/s]: the rate its transient decays at for any tyre (the equation is
    linear in α'), which the step schedule resolves (:func:`exu_bicycle.schedule.time_scales`)."""
    lengths = relaxation_lengths(scenario.tyres, scenario.vehicle)
    return np.array([-speed / length for length in lengths if length > 0.0], dtype=complex)


def lag_state_space(scenario: Scenario, speed: float, lengths: tuple[float, float]):
    """(A, B, C, D) of the bicycle with first-order tyre lag on the axles with σ > 0.

    States x = (β, r, α'_f, α'_r), the lagged slip angle of each axle with σ_i > 0 (an axle
    with σ_i = 0 has none: its α'_i is its slip angle α_i). With the slip angles of the
    two-state bicycle (SAE signs, C_i = -C_αi < 0)

    .. math::
        α_f = β + a r / V - δ, \\quad α_r = β - b r / V, \\quad F_i = C_i α'_i

        m V (\\dot β + r) = F_f + F_r, \\quad I_z \\dot r = a F_f - b F_r,
        \\quad \\frac{σ_i}{V} \\dot α'_i + α'_i = α_i

    (Pacejka 2nd ed. sec. 7.2; Milliken & Milliken ch. 5 for the body). Outputs
    :data:`LAG_OUTPUTS`: β, r, a_y = (F_f + F_r)/m and α'_f, α'_r.

    Parameters
    ----------
    scenario : Scenario
    speed : float
        Forward speed V [m/s].
    lengths : (float, float)
        σ_f, σ_r [m], >= 0.
    """
    v, vehicle = speed, scenario.vehicle
    m, iz = vehicle.mass, vehicle.yaw_inertia
    a, b = vehicle.cog_to_front_axle, vehicle.cog_to_rear_axle
    stiffness = [-c for c in cornering_stiffnesses(scenario)]
    lags = [i for i, length in enumerate(lengths) if length > 0.0]
    n = 2 + len(lags)
    slip = np.zeros((2, n))  # alpha_i = slip[i] x + slip_input[i] delta
    slip[0, :2], slip[1, :2] = (1.0, a / v), (1.0, -b / v)
    slip_input = np.array([-1.0, 0.0])
    lagged_slip, lagged_input = slip.copy(), slip_input.copy()  # alpha'_i in x and delta
    for state, axle in enumerate(lags, start=2):
        lagged_slip[axle], lagged_input[axle] = 0.0, 0.0
        lagged_slip[axle, state] = 1.0
    force = np.diag(stiffness) @ lagged_slip
    force_input = np.array(stiffness) * lagged_input
    A, B = np.zeros((n, n)), np.zeros(n)
    A[0], B[0] = (force[0] + force[1]) / (m * v), (force_input[0] + force_input[1]) / (m * v)
    A[0, 1] -= 1.0
    A[1] = (a * force[0] - b * force[1]) / iz
    B[1] = (a * force_input[0] - b * force_input[1]) / iz
    for state, axle in enumerate(lags, start=2):
        rate = v / lengths[axle]
        A[state], B[state] = rate * slip[axle], rate * slip_input[axle]
        A[state, state] -= rate
    C, D = np.zeros((5, n)), np.zeros((5, 1))
    C[0, 0] = C[1, 1] = 1.0
    C[2], D[2, 0] = (force[0] + force[1]) / m, (force_input[0] + force_input[1]) / m
    C[3:], D[3:, 0] = lagged_slip, lagged_input
    return A, B.reshape(n, 1), C, D


def theory_stable(scenario: Scenario, speed: float | None = None) -> bool:
    """Whether the linear theory decays: k > 0 and c > 0 (:class:`YawEquation`) without lag,
    every eigenvalue of :func:`lag_state_space`'s A in the left half-plane with it."""
    v = scenario.speed.initial if speed is None else speed
    if not lagged(scenario):
        return yaw_equation(scenario, v).stable
    return bool(np.max(np.linalg.eigvals(state_space(scenario, v)[0]).real) < 0.0)
