"""The closed-form response of the linear bicycle to an ideal step steer.

The model is that of :mod:`exu_bicycle.theory.bicycle`; the step is applied at t0, the instant
the scenario's real (ramped) steer reaches 50 % of its final value, where the ISO 7401 metrics'
times start. The response is exact in closed form at any sample time, for every damping ratio
(no 0/0 at ζ = 1), so it is the reference the multibody step runs are compared with.
"""
from __future__ import annotations

import math

import numpy as np

from ..parameters import Scenario
from ..result import Result
from .bicycle import (
    LAG_OUTPUTS,
    lagged,
    stability_derivatives,
    state_matrices,
    state_space,
    yaw_equation,
)
from .response import finish_linear


def _propagator_terms(A: np.ndarray, tau: np.ndarray):
    """e^{Aτ} of a 2x2 matrix as E_c(τ) I + E_s(τ) (A - m I) (Putzer / Cayley-Hamilton).

    m = tr(A)/2, q² = m² - det(A). For q² > 0 (overdamped): E_c = e^{mτ} cosh(qτ),
    E_s = e^{mτ} sinh(qτ)/q, evaluated from e^{(m ± q)τ} so that a long run does not
    overflow; for q² < 0 (underdamped): E_c = e^{mτ} cos(ωτ), E_s = e^{mτ} sin(ωτ)/ω,
    ω² = -q². The sinc-type factors are exact at q = 0 (critical damping): nothing divides
    by zero as ζ -> 1. Returns (E_c, E_s, m).
    """
    m = 0.5 * np.trace(A)
    q2 = m * m - np.linalg.det(A)
    q = math.sqrt(abs(q2))
    x = q * tau
    if q2 >= 0.0:
        fast, slow = np.exp((m + q) * tau), np.exp((m - q) * tau)
        small = x < 1e-4
        e_c = 0.5 * (fast + slow)
        e_s = np.where(small, np.exp(m * tau) * tau * (1.0 + x * x / 6.0),
                       (fast - slow) / (2.0 * q if q > 0.0 else 1.0))
    else:
        growth = np.exp(m * tau)
        e_c = growth * np.cos(x)
        e_s = growth * tau * np.sinc(x / np.pi)
    return e_c, e_s, m


def step_response(scenario: Scenario, time, speed: float | None = None) -> dict[str, np.ndarray]:
    """Sideslip β [rad], yaw rate r [rad/s] and lateral acceleration a_y [m/s^2] for an
    ideal step steer, in closed form.

    The step of ``scenario.steer.angle`` is applied at t0 = ``steer.start + duration/2``,
    the instant the real (ramped) steer reaches 50 % of its final value; before t0 all are 0.
    With x = (β, r), ẋ = A x + b δ, x(t0) = 0 and τ = t - t0:

    .. math:: x(τ) = x_∞ - e^{Aτ} x_∞, \\quad x_∞ = -A^{-1} b δ,
              \\quad a_y = V(\\dot β + r) = (Y_β β + Y_r r + Y_δ δ)/m

    with e^{Aτ} in the closed form of :func:`_propagator_terms`. Its second row is the
    solution of the yaw equation with r(0⁺) = 0, ṙ(0⁺) = N_δ δ / I_z, the same function as
    the study's three branch formulas (:func:`exu_bicycle.theory.derivation.derivation`) but
    without their 0/0 at ζ = 1.

    With a tyre lag (:func:`exu_bicycle.theory.bicycle.lag_state_space`) the same solution of
    the larger system, e^{Aτ} by ``scipy.linalg.expm`` at every sample (:func:`_lag_step`).

    Raises
    ------
    ValueError
        If k = 0 exactly (neutral stability: no steady state to expand about).
    """
    v = scenario.speed.initial if speed is None else speed
    if lagged(scenario):
        return _lag_step(scenario, time, v)
    A, b = state_matrices(scenario, v)
    if np.linalg.det(A) == 0.0:
        raise ValueError("k = 0: the car is exactly at its stability limit; no steady state")
    delta = scenario.steer.angle
    x_inf = -np.linalg.solve(A, b * delta)
    tau = np.asarray(time, dtype=float) - scenario.steer.reference_time
    after = tau >= 0.0
    tau = np.where(after, tau, 0.0)
    with np.errstate(over="ignore", invalid="ignore"):  # an unstable car overflows: see simulate_linear
        e_c, e_s, m = _propagator_terms(A, tau)
        shifted = (A - m * np.eye(2)) @ x_inf
        beta = np.where(after, x_inf[0] - (e_c * x_inf[0] + e_s * shifted[0]), 0.0)
        r = np.where(after, x_inf[1] - (e_c * x_inf[1] + e_s * shifted[1]), 0.0)
    d = stability_derivatives(scenario, v)
    steer = np.where(after, delta, 0.0)
    with np.errstate(over="ignore", invalid="ignore"):
        lateral = (d.Y_beta * beta + d.Y_r * r + d.Y_delta * steer) / scenario.vehicle.mass
    return {"sideslip": beta, "yaw_rate": r, "lateral_acceleration": lateral, "steer": steer}


def _lag_step(scenario: Scenario, time, v: float) -> dict[str, np.ndarray]:
    """:func:`step_response` of the bicycle with tyre lag: y = C (x_∞ - e^{Aτ} x_∞) + D δ
    for τ >= 0, x_∞ = -A⁻¹ B δ; also the lagged slip angles ``lagged_slip_front/_rear``."""
    from scipy.linalg import expm

    A, B, C, D = state_space(scenario, v)
    if np.linalg.det(A) == 0.0:
        raise ValueError("the car is exactly at its stability limit; no steady state")
    delta = scenario.steer.angle
    x_inf = -np.linalg.solve(A, B[:, 0] * delta)
    tau = np.asarray(time, dtype=float) - scenario.steer.reference_time
    after = tau >= 0.0
    tau = np.where(after, tau, 0.0)
    with np.errstate(over="ignore", invalid="ignore"):
        states = x_inf - expm(A * tau[:, None, None]) @ x_inf
        steer = np.where(after, delta, 0.0)
        outputs = states @ C.T + steer[:, None] * D[:, 0]
    outputs[~after] = 0.0
    response = {name: outputs[:, row] for row, name in enumerate(LAG_OUTPUTS)}
    response["steer"] = steer
    return response


def yaw_rate_step_response(scenario: Scenario, time, speed: float | None = None) -> np.ndarray:
    """Yaw rate r(t) [rad/s] of the ideal step (see :func:`step_response`)."""
    return step_response(scenario, time, speed)["yaw_rate"]


def simulate_linear(scenario: Scenario, speed: float | None = None) -> Result:
    """The linear theory of an ideal step as a :class:`Result` on the scenario's output grid.

    Columns as the multibody Result where theory has them. β, r, a_y and the slip angles
    are closed form; the step is ideal, at t0 = start + duration/2 (``steer_deg`` shows it).
    Forward speed is V throughout and v = V β (small angles). Heading and position are
    integrated from the closed-form r and β with the trapezoidal rule on the output grid.
    ``info`` holds the exact steady state (``steady_yaw_rate_deg_s``,
    ``steady_lateral_acceleration_m_s2``), which the step metrics use instead of an
    end-of-run mean. ``info["stable"]`` is False past the critical speed: the response then
    grows without bound, and ``info["warning"]`` says so.
    """
    v = scenario.speed.initial if speed is None else speed
    simulation = scenario.simulation
    time = np.arange(simulation.sample_count) * simulation.output_step
    how = ("exact step response, scipy.linalg.expm" if lagged(scenario)
           else "closed form (Milliken ch. 5)")
    result = finish_linear(scenario, v, time, step_response(scenario, time, v),
                           f"linear 2-DOF bicycle, {how}")
    result.info["step_time_s"] = scenario.steer.reference_time
    eq = yaw_equation(scenario, v)
    # the exact steady state (the lag does not change it), r_inf = C2 delta / k and a_y = V r_inf
    if result.info["stable"]:
        r_inf = eq.C2 * scenario.steer.angle / eq.stiffness
        result.info.update(steady_yaw_rate_deg_s=math.degrees(r_inf),
                           steady_lateral_acceleration_m_s2=v * r_inf)
    return result
