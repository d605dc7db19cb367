"""The solver's settings: generalized-alpha with modified Newton, its tolerances, and the
sensors' write period that gives one row per output sample."""
from __future__ import annotations

from ..parameters import Scenario
from .engine import exu

NEWTON_RELATIVE_TOLERANCE = 1e-5
"""Newton relative tolerance. Exudyn's default 1e-8 costs ~1.7x the iterations for no
accuracy at h = 0.01 s (the step's discretisation error dominates); 1e-4 already costs
accuracy on the overdamped car (0.029 deg/s from the converged ODE), 1e-5 does not."""

NEWTON_ABSOLUTE_TOLERANCE = 0.01
"""Newton absolute tolerance of a scheduled solve of a linear-tyre car (Exudyn's
``newton.absoluteTolerance`` on its residual norm; default 1e-10): a step whose residual is that
small after an update stops there. Measured: 1.4-3.4 % fewer Newton iterations on the study's
cars (critical 537 -> 523, over 1001 -> 987, under 412 -> 398) at the same error from the
independent ODE (to 1e-4 deg/s); a constant-speed car at 0.05 deg steer keeps its speed within
2.7e-7 m/s (default 5.4e-9; 0.1: 2.8e-6; 1: 1.8e-5: the residual left is a force the speed
controller has to hold). 1-2 saves 20-28 % but leaves the constant speed drifting and moved
the study's tyre function from 0.059 to 0.118 deg/s. The fixed schedule and nonlinear tyres
keep Exudyn's default (the fixed step bit for bit as before the schedule)."""

JACOBIAN_CONTRACTIVITY = 0.2
JACOBIAN_AFTER_ITERATIONS = 2
"""Modified Newton keeps its Jacobian across steps; the tyre forces' Jacobian turns with
the car's heading, so a stale one slows convergence. Updating it when an iteration
contracts the error by less than 0.2, or after two iterations, measured 1700-1900
iterations per 7 s run (Exudyn's defaults 0.5 and 8: 2000-3100) at unchanged accuracy."""


def solver_settings(scenario: Scenario, absolute: bool = False):
    """Generalized-alpha (index 3) with modified Newton, ``solver_substeps`` steps per output
    sample (steps of ``simulation.solver_step`` <= ``max_solver_step``); the sensors write
    every output step (:func:`sensor_write_period`). ``absolute``: Newton also stops at
    :data:`NEWTON_ABSOLUTE_TOLERANCE` (a scheduled solve of a car whose modes decay, linear
    tyres).

    Modified Newton is Exudyn's default and is kept on purpose: on the first, 3D-node version
    of this model (Exudyn 1.13), full Newton or a Jacobian update every step gave wrong yaw
    rates; on the planar model full Newton is right but slower (855 Jacobians a run).
    """
    simulation = scenario.simulation
    settings = exu.SimulationSettings()
    integration = settings.timeIntegration
    integration.endTime = simulation.end_time
    integration.numberOfSteps = (simulation.sample_count - 1) * simulation.solver_substeps
    integration.verboseMode = 0
    integration.newton.useModifiedNewton = True
    integration.newton.relativeTolerance = NEWTON_RELATIVE_TOLERANCE
    integration.newton.modifiedNewtonContractivity = JACOBIAN_CONTRACTIVITY
    integration.newton.maxModifiedNewtonIterations = JACOBIAN_AFTER_ITERATIONS
    if absolute:
        integration.newton.absoluteTolerance = NEWTON_ABSOLUTE_TOLERANCE
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = sensor_write_period(simulation)
    settings.show.statistics = False
    settings.show.computationTime = False
    return settings


def sensor_write_period(simulation) -> float:
    """Exudyn's sensor write period [s] that gives one row at each output sample.

    Exudyn writes the sensors at the first step with time t >= t_w - 1e-10 and then advances
    t_w by the write period. Its clock t is the running sum of the steps: after 3600 s at
    h = 0.01 s it is 3e-8 s off the grid (measured), past the 1e-10 s tolerance from ~270 s
    on, and a period of exactly ``output_step`` then writes each sample one solver step late.
    The period used is shorter by the fraction h / (2 T) (h the solver step, T the end time):
    t_w falls behind the grid by t h / (2 T) <= h / 2, ahead of the clock's drift (~ t^2 eps / h)
    yet less than one step, so each write lands on the solver step at the sample. When the
    solver has halved steps and regrown them off the grid no period can do it; the rows then
    miss samples and :func:`exu_bicycle.simulate.simulate` solves again writing every step.
    """
    return simulation.output_step * (1.0 - 0.5 * simulation.solver_step / simulation.end_time)
