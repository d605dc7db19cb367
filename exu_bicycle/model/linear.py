"""Exudyn's linearisation of the assembled model (the steps of ``mbs.ComputeLinearizedSystem``,
with numpy's SVD) at a state and time, in the body's planar coordinates (:func:`linearise`).
The modes from it: :mod:`exu_bicycle.linearisation`."""
from __future__ import annotations

import contextlib
import io
from dataclasses import dataclass

import numpy as np

from ..errors import ScenarioError
from ..schema import tidy
from .engine import exu


@dataclass
class Linearisation:
    """Exudyn's linearisation of the assembled model, in the body's planar coordinates.

    The equations of the small motion δq = (δx, δy, δψ) of the body (its CoG position in
    the ground frame and its heading; the tyre blocks follow it through the joints) are
    ``mass @ δq'' + damping @ δq' + stiffness @ δq = 0``.

    Attributes
    ----------
    time : float
        Time of the linearisation [s] (the steer offset is read at it).
    mass, stiffness, damping : numpy.ndarray
        3×3 in x [m], y [m], ψ [rad] of the body (SI: kg, kg m², N/m, N m/rad, N s/m, ...);
        with tyre lag (``lags``) the lagged slip angles α' [rad] follow.
    position : numpy.ndarray
        (x [m], y [m], ψ [rad]) of the body at the linearisation.
    velocity : numpy.ndarray
        (ẋ [m/s], ẏ [m/s], ψ̇ [rad/s]) of the body in the ground frame.
    """

    time: float
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    lags: tuple = ()
    """The lagged axles (:mod:`exu_bicycle.model.lag`): then the matrices are (3 + n)×(3 + n)
    in (x, y, ψ, α'_axle ...), the lagged slip angles' rows first order (no mass)."""


def _refuse_loaded(model) -> None:
    """A :class:`~exu_bicycle.errors.ScenarioError` for the loaded model
    (:mod:`.loaded`): its two massless lag coordinates are not projected yet."""
    if "loaded" not in model.parts:
        return
    vehicle = model.scenario.vehicle
    if vehicle.cog_height > 0.0:
        raise ScenarioError("the modes of a car with load transfer are not computed yet; "
                            "expected 0", key="vehicle.cog_height", value=tidy(vehicle.cog_height))
    raise ScenarioError("the modes of a car with a driven tyre axle are not computed yet; "
                        "expected \"body\"", key="vehicle.driven_axle", value=vehicle.driven_axle)


def linearise(model, state: str | list = "initial", time: float | None = None) -> Linearisation:
    """Linearise the Exudyn model at a state and time (``mbs.ComputeLinearizedSystem``).

    Exudyn's ``ComputeLinearizedSystem(settings, projectIntoConstraintNullspace=True)``
    linearises the model at its *initial* values and at the static solver's start time
    (``staticSolver.loadStepStart``), with the nine coordinates of the three blocks projected
    into the nullspace of the six joint equations (an SVD of the constraint Jacobian):
    M z'' + D z' + K z = 0 in three nullspace coordinates z, with δq_all = Nᵀ z. So the
    state is written into the initial values and the time into ``loadStepStart`` first, and
    both are put back afterwards, as is the current state, which Exudyn's static solver
    overwrites with the initial values (the model solves and linearises as before). The result
    is expressed in the body's own coordinates, δq_body = N_bᵀ z (N_b the body's three
    columns of N): M_b = N_b⁻¹ M N_b⁻ᵀ, and the same for K and D (one body, no joints: N = I,
    :mod:`exu_bicycle.model.one_body`). Lag rotors' yaws φ = ψ + α' (:mod:`.lag`) kept: (x, y, ψ, α'_f, α'_r).

    Parameters
    ----------
    model : exu_bicycle.model.build.Model
    state : "initial", "current" or list
        The model's initial values (the scenario's straight running at t = 0), its current
        state (after :func:`exu_bicycle.model.run.solve`: the end of the run), or an Exudyn
        system state list ``[ODE2, ODE2_t, ODE1, AE, data]``.
    time : float, optional
        [s]; default 0 for "initial", the current time for "current" (required for a list).

    Returns
    -------
    Linearisation

    Notes
    -----
    Only ``mass`` and ``damping`` are exact away from straight running: about a loaded
    state (a steady turn), the projection with a constant nullspace leaves out the change of
    the joint reactions' directions with the configuration (∂(C_qᵀλ)/∂q, λ the joint forces)
    and the change of the blocks' velocities with the heading at a given yaw rate; both
    vanish in straight running. :func:`exu_bicycle.analysis.modes.body_frame_jacobian` needs
    only ``mass`` and ``damping`` (docs/modes.md).
    """
    _refuse_loaded(model)
    mbs = model.mbs
    chosen, time = _state_and_time(mbs, state, time)
    node = mbs.GetObject(model.parts["body"])["nodeNumber"]
    body = list(mbs.systemData.GetNodeLTGODE2(node))
    rotors, yaws = _rotor_yaws(model)
    mass, stiffness, damping, nullspace = _nullspace_matrices(model, chosen, time)
    to_body = np.linalg.inv(np.asarray(nullspace)[:, body + yaws])  # N_b^-1
    if yaws:  # phi = psi_block + alpha' (model.lag): delta phi = delta psi + delta alpha'
        lagged = np.eye(3 + len(yaws))
        lagged[3:, 2] = 1.0
        to_body = lagged.T @ to_body

    def in_body(matrix):
        return to_body @ np.asarray(matrix) @ to_body.T

    reference = np.asarray(mbs.GetNode(node)["referenceCoordinates"], dtype=float)
    return Linearisation(time=float(time), mass=in_body(mass), stiffness=in_body(stiffness),
                         damping=in_body(damping),
                         position=reference + np.asarray(chosen[0], dtype=float)[body],
                         velocity=np.asarray(chosen[1], dtype=float)[body],
                         lags=tuple(name[len("lag_"):] for name in rotors))


def _rotor_yaws(model) -> tuple[list[str], list[int]]:
    """The lag rotors of ``model`` (:mod:`exu_bicycle.model.lag`) and their yaw's index among
    the ODE2 coordinates (the front block's steer offset is not a coordinate)."""
    mbs = model.mbs
    rotors = [name for name in ("lag_front", "lag_rear") if name in model.parts]
    return rotors, [list(mbs.systemData.GetNodeLTGODE2(mbs.GetObject(model.parts[name])["nodeNumber"]))[2]
                    for name in rotors]


def _nullspace_matrices(model, chosen, time: float):
    """Exudyn's M, K, D in the constraint nullspace and the nullspace N at the state list
    ``chosen`` and ``time``; the model's initial values, current state and time and the
    static solver's start put back afterwards."""
    mbs, configuration = model.mbs, exu.ConfigurationType
    initial = mbs.systemData.GetSystemState(configuration.Initial)
    current = mbs.systemData.GetSystemState(configuration.Current)  # the solver resets it
    current_time = mbs.systemData.GetTime(configuration.Current)
    statics = model.settings.staticSolver
    start = statics.loadStepStart
    try:
        mbs.systemData.SetSystemState(chosen, configuration.Initial)
        statics.loadStepStart = float(time)
        with contextlib.redirect_stdout(io.StringIO()):  # Exudyn's messages
            mass, stiffness, damping, nullspace = _projected_matrices(mbs, model.settings)
    finally:
        statics.loadStepStart = start
        mbs.systemData.SetSystemState(initial, configuration.Initial)
        mbs.systemData.SetSystemState(current, configuration.Current)
        mbs.systemData.SetTime(current_time, configuration.Current)
    return mass, stiffness, damping, nullspace


def _state_and_time(mbs, state, time):
    """The system state list and time [s] that :func:`linearise` is asked for."""
    configuration = exu.ConfigurationType
    if not isinstance(state, str):
        if time is None:
            raise ValueError("a state list needs its time")
        return state, time
    if state not in ("initial", "current"):
        raise ValueError(f"state must be 'initial', 'current' or a state list, not {state!r}")
    chosen = mbs.systemData.GetSystemState(getattr(configuration, state.capitalize()))
    if time is None:
        time = 0.0 if state == "initial" else mbs.systemData.GetTime(configuration.Current)
    return chosen, time


def _projected_matrices(mbs, settings):
    """M, K, D in the constraint nullspace and N (identity without joints) at the model's
    initial values and the static solver's start time: the steps of Exudyn 1.13's
    ``exudyn.solver.ComputeLinearizedSystem`` (``projectIntoConstraintNullspace=True``,
    ``returnConstraintNullspace=True``) with ``numpy.linalg.svd`` instead of scipy's.

    Exudyn's function takes the nullspace of the joints' Jacobian C (∂g/∂q, 6 × 9) from
    ``scipy.linalg.svd``: the rows of Uᵀ past the nonzero singular values (> 1e-12) of
    C = U Σ Vᵀ, and projects M_z = N M Nᵀ (the same for K and D). Importing ``scipy.linalg``
    costs a sweep worker 0.3-0.5 s (its array-API shim imports ``numpy.f2py``); numpy's
    ``linalg.svd`` is the same LAPACK routine (gesdd) and gives the same matrices to the last
    bit (tests/test_sweeps.py compares them with Exudyn's own function)."""
    from exudyn.solver import DeactivateWritingOfSolvers, RestoreSimulationSettings
    store = DeactivateWritingOfSolvers(settings)
    solver = exu.MainSolverStatic()
    solver.InitializeSolver(mbs, settings)
    n2, n1, constraints = solver.GetODE2size(), solver.GetODE1size(), solver.GetAEsize()
    solver.ComputeMassMatrix(mbs)
    mass = solver.GetSystemMassMatrix()[0:n2, 0:n2]
    solver.ComputeJacobianODE2RHS(mbs, scalarFactor_ODE2=-1, scalarFactor_ODE2_t=0,
                                  scalarFactor_ODE1=0)
    if constraints:
        solver.ComputeJacobianAE(mbs, scalarFactor_ODE2=1.0, scalarFactor_ODE2_t=0.0,
                                 scalarFactor_ODE1=0.0, velocityLevel=False)
    jacobian = solver.GetSystemJacobian()
    stiffness = jacobian[0:n2, 0:n2]
    solver.ComputeJacobianODE2RHS(mbs, scalarFactor_ODE2=0, scalarFactor_ODE2_t=-1,
                                  scalarFactor_ODE1=0)
    damping = solver.GetSystemJacobian()[0:n2, 0:n2]
    solver.FinalizeSolver(mbs, settings)
    RestoreSimulationSettings(settings, store)
    if not constraints:  # the one-body formulation: the coordinates are the body's
        return mass, stiffness, damping, np.eye(n2)
    U, singular, _ = np.linalg.svd(jacobian[0:n2, n2 + n1:])
    nullspace = U[:, int((abs(singular) > 1e-12).sum()):].T
    return (nullspace @ mass @ nullspace.T, nullspace @ stiffness @ nullspace.T,
            nullspace @ damping @ nullspace.T, nullspace)
