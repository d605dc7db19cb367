"""The modes of the multibody car from Exudyn's linearisation, beside the linear theory's.

- :func:`straight_running`: the car running straight at a speed, linearised by Exudyn at
  t = 0 with the steer held at 0 (an equilibrium in any frame); :func:`straight_running_of`
  the same from the model of a scenario's own run (a sweep point: no second build);
- :func:`steady_turn`: the car run at a constant steer angle until the turn is steady,
  then linearised at the end of the run (its state and time) and taken into the body
  frame, where a steady turn is an equilibrium (:func:`exu_bicycle.analysis.modes.body_frame_jacobian`);
- :func:`theory_modes`: the eigenvalues of the linear theory's state matrix
  (:func:`exu_bicycle.theory.bicycle.state_space`).

The method, the speed controller's pole and why the ground frame is wrong about a turn:
docs/modes.md. Exudyn is imported (by :mod:`exu_bicycle.model`) when a model is built. The
straight-running modes of a model (:func:`straight_running_of`, the sweep's mode row) use
:func:`exu_bicycle.model.linearise`: Exudyn's matrices, the constraint nullspace by numpy's SVD.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .analysis.modes import (
    Modes,
    body_frame_jacobian,
    body_frame_modes,
    ground_frame_matrix,
    lagged_body_frame_jacobian,
    lagged_body_frame_modes,
    pair_modes,
)
from .parameters import Scenario
from .theory.bicycle import state_matrices, state_space

SETTLE_TIME = 60.0
"""[s] run time before a steady turn is linearised (the steer ramp included): at a decay of
Re λ = -0.2 1/s the transient is e^-11 of its start. Lighter-damped turns need longer
(``exu-bicycle modes --settle-time``); the ``settling_rad_s2`` of the state says."""
STEER_RAMP = 5.0
"""[s] the steer rises to its held angle over this time (from t = 0; the step's cubic). A
1 s rise spun the Magic Formula understeer car (tyre_mf) from 4.25 deg on, although a stable
turn exists there; over 5 s it reaches the turn up to 8 deg."""


@dataclass(frozen=True)
class Linearised:
    """Modes of one linearisation of the multibody car.

    Attributes
    ----------
    modes : Modes
        The lateral pair in the body frame, the speed pole excluded.
    jacobian : numpy.ndarray
        The 3×3 body-frame Jacobian in (u, v, r); with tyre lag (3 + n)×(3 + n) in
        (u, v, r, α'...) (:func:`exu_bicycle.analysis.modes.lagged_body_frame_jacobian`).
    ground_eigenvalues : numpy.ndarray
        The six eigenvalues of the ground-frame first-order matrix (for comparison: the
        modes only at straight running; docs/modes.md); with tyre lag those of ``jacobian``.
    state : dict
        ``time_s``, ``forward_speed_m_s`` u, ``lateral_speed_m_s`` v, ``yaw_rate_rad_s`` r,
        ``lateral_acceleration_m_s2`` u r (the steady turn's a_y), ``sideslip_deg``.
    """

    modes: Modes
    jacobian: np.ndarray
    ground_eigenvalues: np.ndarray
    state: dict


def _modes(linearisation, scenario: Scenario | None = None) -> Linearised:
    heading = float(linearisation.position[2])
    c, s = math.cos(heading), math.sin(heading)
    xd, yd, r = linearisation.velocity
    u, v = c * xd + s * yd, -s * xd + c * yd
    if linearisation.lags:  # tyre lag states (model.lag): the pair nearest the theory's
        jacobian = lagged_body_frame_jacobian(linearisation.mass, linearisation.stiffness,
                                              linearisation.damping, heading,
                                              linearisation.velocity)
        near = np.linalg.eigvals(state_matrices(scenario, max(abs(float(u)), 0.1))[0])
        state = {"time_s": linearisation.time, "forward_speed_m_s": float(u),
                 "lateral_speed_m_s": float(v), "yaw_rate_rad_s": float(r),
                 "lateral_acceleration_m_s2": float(u * r),
                 "sideslip_deg": math.degrees(math.atan2(v, u))}
        return Linearised(modes=lagged_body_frame_modes(jacobian, near), jacobian=jacobian,
                          ground_eigenvalues=np.linalg.eigvals(jacobian), state=state)
    jacobian = body_frame_jacobian(linearisation.mass, linearisation.damping, heading,
                                   linearisation.velocity)
    ground = np.linalg.eigvals(ground_frame_matrix(linearisation.mass, linearisation.stiffness,
                                                   linearisation.damping))
    state = {"time_s": linearisation.time, "forward_speed_m_s": float(u),
             "lateral_speed_m_s": float(v), "yaw_rate_rad_s": float(r),
             "lateral_acceleration_m_s2": float(u * r),
             "sideslip_deg": math.degrees(math.atan2(v, u))}
    return Linearised(modes=body_frame_modes(jacobian), jacobian=jacobian,
                      ground_eigenvalues=ground, state=state)


def straight_running(scenario: Scenario, speed: float | None = None) -> Linearised:
    """Exudyn's linearisation of the car running straight at ``speed`` [m/s] (default
    ``speed.initial``): the scenario's car, tyres and speed control, its steer held at 0."""
    from .model import build_model, linearise
    overrides = {"steer.shape": "step", "steer.angle_deg": 0.0}
    if speed is not None:
        overrides["speed.initial"] = speed
    model = build_model(scenario.updated(overrides))
    return _modes(linearise(model, "initial", 0.0), model.scenario)


def straight_running_of(model) -> Linearised | None:
    """:func:`straight_running` of a scenario from the model of its own run, without a second
    build: Exudyn's linearisation of ``model`` (:func:`exu_bicycle.model.build.build_model` of the
    scenario, not yet solved) at its initial state and t = 0.

    That state is the scenario's straight running at ``speed.initial`` (every block heading
    along x at that speed), and at t = 0 the model is the straight-running one wherever its
    steer is 0 there: the user functions (tyres, speed control) then see the same state, time
    and steer, so the matrices are the same to the last bit (a test). Returns None where the
    steer at t = 0 is not 0 (a table or path that starts turned): build the straight model
    then (:func:`straight_running`).
    """
    from .model import linearise
    from .model.driver import closed_loop
    if not closed_loop(model.scenario) and float(model.scenario.steer.steer_angle(0.0)) != 0.0:
        return None  # closed loop: the driver's command is 0 until its first step
    return _modes(linearise(model), model.scenario)


def steady_turn(scenario: Scenario, steer_deg: float, settle_time: float = SETTLE_TIME) -> Linearised:
    """Exudyn's linearisation about the steady turn at a road-wheel steer angle [deg].

    The scenario's car runs from straight ahead, the steer rising to ``steer_deg`` over
    :data:`STEER_RAMP` from t = 0 and held, for ``settle_time`` [s]; it is linearised at
    the end of the run (state and time) and the modes are taken in the body frame. The
    ``state`` also holds ``settling_rad_s2``: |r(T) - r(T - 1 s)| / 1 s, how far the turn
    still was from steady.

    Raises
    ------
    exu_bicycle.result.SolverFailure
        If the run did not reach the end (the car spun: no steady turn at this angle).
    """
    from .model import build_model, linearise, solve
    overrides = {"steer.shape": "step", "steer.start": 0.0, "steer.duration": STEER_RAMP,
                 "steer.angle_deg": steer_deg, "simulation.end_time": settle_time,
                 "simulation.output_step": 0.5}
    model = build_model(scenario.updated(overrides))
    histories, _ = solve(model)
    time, rate = histories["time"], histories["body_angular_velocity"][:, 2]
    linearised = _modes(linearise(model, "current"), model.scenario)
    # per 1 s: the rows are the output samples (fixed step) or every solver step (a schedule)
    settling = abs(rate[-1] - np.interp(time[-1] - 1.0, time, rate))
    return Linearised(modes=linearised.modes, jacobian=linearised.jacobian,
                      ground_eigenvalues=linearised.ground_eigenvalues,
                      state={**linearised.state, "steer_deg": float(steer_deg),
                             "settling_rad_s2": float(settling)})


def theory_modes(scenario: Scenario, speed: float | None = None) -> Modes:
    """The linear theory's pair: the eigenvalues of its 2×2 state matrix in (β, r) at
    ``speed`` [m/s] (default ``speed.initial``).

    With a tyre lag (:func:`exu_bicycle.theory.bicycle.lag_state_space`) the lateral pair is the
    two of its eigenvalues nearest the pair without lag (the others are the tyres' own, near
    -V/σ), and ``stable`` says whether every eigenvalue decays."""
    v = scenario.speed.initial if speed is None else speed
    A = state_space(scenario, v)[0]
    if len(A) == 2:
        return pair_modes(np.linalg.eigvals(A))
    values = list(np.linalg.eigvals(A).astype(complex))
    pair = []
    for target in np.linalg.eigvals(state_matrices(scenario, v)[0]):
        nearest = min(range(len(values)), key=lambda i: abs(values[i] - target))
        pair.append(values.pop(nearest))
    return replace(pair_modes(pair), stable=bool(max(pair + values, key=lambda z: z.real).real < 0.0))


THEORY_LOCUS_SAMPLES = 400
"""Speeds at which the root locus draws the theory's poles (closed form, microseconds each)."""


def theory_locus(scenario, low: float, high: float, samples: int = THEORY_LOCUS_SAMPLES) -> dict:
    """The linear theory's lateral poles at ``samples`` speeds from ``low`` to ``high`` [m/s]:
    ``speed_m_s`` and ``lateral_1``, ``lateral_2`` (complex arrays, [1/s]) for the root locus."""
    speeds = np.linspace(low, high, samples)
    poles = np.array([theory_modes(scenario, float(v)).lateral for v in speeds])
    return {"speed_m_s": speeds, "lateral_1": poles[:, 0], "lateral_2": poles[:, 1]}


__all__ = ["Linearised", "SETTLE_TIME", "STEER_RAMP", "THEORY_LOCUS_SAMPLES", "steady_turn",
           "straight_running", "straight_running_of", "theory_locus", "theory_modes"]
