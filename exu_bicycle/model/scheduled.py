"""The scheduled solve: the segments of a model's step schedule (:mod:`exu_bicycle.schedule`)
one after another on one implicit solver, each checked against the response and solved again
finer where it is past the bounds (:class:`ScheduledSolve`)."""
from __future__ import annotations

import contextlib
import io
import math
import time

import numpy as np

from ..result import SolverFailure
from ..schedule import RESPONSE_GROWTH, refined, response_bounds, step_excess, turning_step
from .engine import exu
from .info import histories_of, solver_info

ATTEMPTS = 4
"""Times a segment is solved at most: once, and again finer while it is past the bounds."""
CURRENT, INITIAL = exu.ConfigurationType.Current, exu.ConfigurationType.Initial


class ScheduledSolve:
    """:func:`exu_bicycle.model.run.solve` for a scheduled model (``model.scheduled``).

    The segments of ``model.segments`` run one after another on one implicit solver
    (``MainSolverImplicitSecondOrder.SolveSteps`` with the segment's end and step), started
    afresh (``InitializeSolver`` from the current state, which recomputes consistent
    accelerations) at t = 0 and at every breakpoint of the input, where the acceleration
    jumps. The :data:`exu_bicycle.model.build.KINEMATICS` sensors write every solver step.

    The response refines the plan (:mod:`exu_bicycle.schedule`, rules 5 and 6): each
    segment's step is held to the rotation bound at the yaw rate of the segment before and to
    the step the response check last asked for; after each segment both are checked on the
    segment itself (:func:`exu_bicycle.schedule.step_excess`), and a segment past them is
    solved again from its start (the state saved before it, on a fresh solver), 10 % finer
    than they ask (:meth:`_solve_checked`).

    :meth:`run` returns the histories of KINEMATICS (one row per completed solver step, t = 0
    first; ``info["sensor_rows"]`` = "every solver step (schedule)") and the solver info
    summed over the segments; it raises SolverFailure as the fixed solve, with the rows so far.
    """

    def __init__(self, model):
        self.model, self.mbs, self.settings = model, model.mbs, model.settings
        self.integration = model.settings.timeIntegration
        end_time = model.scenario.simulation.end_time
        self.bounds = model.bounds if model.bounds is not None else response_bounds(model.scenario)
        self.late = 1e-12 * max(1.0, end_time)  # a segment ends within this of its end
        self.accepted = {name: [] for name in model.sensors}
        self.totals = {"newton": 0, "jacobians": 0, "redone": 0}
        self.solver = None
        self.rows = []  # the current solver's accepted rows (indices into its stored sensor data)
        self.taken = 0  # the current solver's stored rows already accepted
        self.used = []  # the segments as solved
        self.turning = self.response_step = math.inf  # the steps rules 5 and 6 allow next
        self.yaw_rate = self.response = None  # of the last segment checked
        self.ok, self.stopped = True, 0.0

    def run(self) -> tuple[dict[str, np.ndarray], dict]:
        """Solve every segment; the histories and the solver info (class docstring)."""
        integration = self.integration
        self.settings.solution.sensors.writePeriod = 0.0
        # the run starts from the initial values, which each restart overwrites: kept, put back
        start_state = self._state(INITIAL)
        planned_time = (integration.startTime, integration.endTime, integration.numberOfSteps)
        for function in self.model.user_functions:  # a driver starts from its initial state
            getattr(function, "reset", lambda: None)()
        started = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()):
            for index, planned in enumerate(self.model.segments):
                if not self._solve_planned(index, planned, start_state):
                    break
            if self.solver is not None:
                self._close_solver()
        self._set_initial(start_state)
        integration.startTime, integration.endTime, integration.numberOfSteps = planned_time
        solve_time = time.perf_counter() - started
        histories = histories_of({name: np.concatenate(parts) if parts else np.zeros((0, 2))
                                  for name, parts in self.accepted.items()})
        if self.model.derived is not None:  # what the solver does not record (Model.derived)
            histories.update(self.model.derived(histories))
        info = self._info(histories, solve_time)
        if not self.ok:
            scenario = self.model.scenario
            raise SolverFailure(f"{scenario.name}: the Exudyn solver stopped at "
                                f"t = {self.stopped:.4g} s of {scenario.simulation.end_time:g} s",
                                histories=histories, info=info)
        return histories, info

    def _solve_planned(self, index: int, planned, start_state) -> bool:
        """One segment of the plan, held to the steps rules 5 and 6 allow, checked and its rows
        kept; then the steps allowed next. False if the solver stopped."""
        if planned.knot:  # the input changes there: the response check starts afresh
            self.response_step = math.inf
        segment = refined(planned, min(self.turning, self.response_step))
        state = start_state if index == 0 else self._state(CURRENT)
        fresh = self.solver is None or planned.knot or index == 0
        segment, rate, new = self._solve_checked(segment, state, fresh)
        self.used.append(segment)
        skip = 0 if index == 0 else 1  # its start row is the last segment's end
        if rate.ndim == 2:
            if len(new) > skip:
                self.rows.append(new[skip:])
            self.taken = len(rate)
        if not self.ok:
            self.stopped = float(self.solver.it.currentTime)
            return False
        self.turning = turning_step(self.yaw_rate, self.bounds)
        refined_before = segment.count > planned.count or math.isfinite(self.response_step)
        if self.response > 0.0 and refined_before:
            growth = min(RESPONSE_GROWTH, 0.9 / max(self.response, 1e-12))
            self.response_step = segment.step * growth
        return True

    def _solve_checked(self, segment, state, fresh: bool):
        """Solve ``segment`` (from ``state`` on a fresh solver if ``fresh``) and check it;
        past the bounds, solve it again from ``state``, 10 % finer than they ask, at most
        :data:`ATTEMPTS` times. Returns the segment as solved, the yaw-rate sensor's stored
        rows and the indices of the segment's rows among them (its start included; None if
        nothing is stored)."""
        attempt = 0
        while True:
            if fresh:
                self._restart(segment, state)
                self.taken = 0
            self.ok = self._advance(segment)
            rate = self._stored("body_angular_velocity")  # what the checks need
            if rate.ndim != 2:
                return segment, rate, None
            first = self.taken - 1 if self.taken else 0  # the segment's rows, its start included
            # SolveSteps repeats its start row
            once = np.concatenate([[True], np.diff(rate[first:, 0]) > self.late])
            new = np.arange(first, len(rate))[once]
            if not self.ok:
                return segment, rate, new
            self.yaw_rate = rate[new, 3]
            # the yaw acceleration only for the response check (rule 6), where it applies
            acceleration = (self._angular_acceleration(new) if self.bounds.response is not None
                            else np.zeros(0))
            rotation, self.response = step_excess(segment, self.bounds, self.yaw_rate, acceleration)
            excess = max(rotation, self.response)
            if excess <= 1.0 or attempt == ATTEMPTS - 1:
                return segment, rate, new
            self.totals["redone"] += 1
            segment = refined(segment, segment.step / (1.1 * excess))
            fresh, attempt = True, attempt + 1

    def _advance(self, segment) -> bool:
        """The current solver's steps to the segment's end; whether it got there."""
        solver = self.solver
        solver.it.endTime = segment.end - self.late
        solver.it.currentStepSize = solver.it.maxStepSize = segment.step
        try:
            return bool(solver.SolveSteps(self.mbs, self.settings))
        except exu.SolverError:
            return False

    def _restart(self, segment, state) -> None:
        """A fresh solver at the segment's start, from ``state`` (system state, accelerations)."""
        if self.solver is not None:
            self._close_solver()
        self._set_initial(state)
        self.integration.startTime, self.integration.endTime = segment.start, segment.end
        self.integration.numberOfSteps = segment.count
        explicit = self.model.formulation == "one_body"  # RK4 (settings.timeIntegration)
        self.solver = exu.MainSolverExplicit() if explicit else exu.MainSolverImplicitSecondOrder()
        self.solver.InitializeSolver(self.mbs, self.settings)
        if explicit:  # its start row's accelerations (the implicit solver computes them)
            self.mbs.systemData.SetODE2Coordinates_tt(coordinates=self._accelerations(),
                                                      configuration=CURRENT)

    def _accelerations(self) -> np.ndarray:
        """The one body's accelerations at the current state, q'' = M⁻¹ f(q, q', t), f from
        the explicit solver's right-hand side, M = diag(m, m, I_z) of the one node (x, y, ψ):
        an explicit solver leaves them 0 at its start (the Hermite spline needs them).
        (``ComputeMassMatrix`` would overwrite the solver's factorised mass matrix.)"""
        self.solver.ComputeODE2RHS(self.mbs)
        vehicle = self.model.scenario.vehicle
        return np.asarray(self.solver.GetSystemResidual()) / np.array(
            [vehicle.mass, vehicle.mass, vehicle.yaw_inertia])

    def _close_solver(self) -> None:
        """Keep the current solver's accepted rows (read once: a restart clears them), add its
        iterations to the totals and finalize it."""
        if self.rows:
            index = np.concatenate(self.rows)
            for name in self.model.sensors:
                self.accepted[name].append(self._stored(name)[index])
            self.rows.clear()
        self.totals["newton"] += int(self.solver.it.newtonStepsCount)
        self.totals["jacobians"] += int(self.solver.it.newtonJacobiCount)
        self.solver.FinalizeSolver(self.mbs, self.settings)

    def _angular_acceleration(self, rows) -> np.ndarray:
        """ṙ [rad/s²] at the current solver's stored ``rows``: its sensor's, or derived
        (:attr:`exu_bicycle.model.build.Model.derived`) from the states the rows hold."""
        if self.model.derived is None:
            return self._stored("body_angular_acceleration")[rows, 3]
        states = histories_of({name: self._stored(name)[rows] for name in
                               ("body_velocity", "body_rotation", "body_angular_velocity")})
        return self.model.derived(states)["body_angular_acceleration"][:, 2]

    def _stored(self, name: str) -> np.ndarray:
        """The current solver's stored rows of a sensor (time first)."""
        return np.asarray(self.mbs.GetSensorStoredData(self.model.sensors[name]), dtype=float)

    def _state(self, configuration) -> tuple:
        """(system state, accelerations) of a configuration."""
        data = self.mbs.systemData
        return (data.GetSystemState(configuration=configuration),
                data.GetODE2Coordinates_tt(configuration=configuration))

    def _set_initial(self, state) -> None:
        """``state`` (:meth:`_state`) as the initial values."""
        self.mbs.systemData.SetSystemState(systemStateList=state[0], configuration=INITIAL)
        self.mbs.systemData.SetODE2Coordinates_tt(coordinates=state[1], configuration=INITIAL)

    def _info(self, histories: dict, solve_time: float) -> dict:
        schedule = {"step_schedule": self.model.scenario.simulation.step_schedule,
                    "segments": len(self.used), "segments_solved_again": self.totals["redone"],
                    "smallest_solver_step_s": min(segment.step for segment in self.used)}
        return solver_info(self.model, solver_step=max(segment.step for segment in self.used),
                           solver_steps=max(len(histories["time"]) - 1, 0),
                           sensor_rows="every solver step (schedule)", solve_time=solve_time,
                           newton=self.totals["newton"], jacobians=self.totals["jacobians"],
                           schedule=schedule)
