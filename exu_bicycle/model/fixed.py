"""The fixed-step solve: Exudyn's ``SolveDynamic`` over the run, the sensors written every
output step (or every solver step)."""
from __future__ import annotations

import contextlib
import io
import time

import numpy as np

from ..result import SolverFailure
from .engine import exu
from .info import histories_of, solver_info
from .settings import sensor_write_period


def solve_fixed(model, every_solver_step: bool = False) -> tuple[dict[str, np.ndarray], dict]:
    """:func:`exu_bicycle.model.run.solve` of a model on the fixed schedule.

    The sensors write every output step (:func:`exu_bicycle.model.settings.sensor_write_period`)
    or, with ``every_solver_step``, at every completed solver step. A driver's pre-step
    function is reset first (it starts from its initial state). Returns the histories and the
    solver info (:func:`exu_bicycle.model.info.solver_info`); raises SolverFailure with the
    rows so far if the solver stopped early (Exudyn's banner on stdout swallowed).
    """
    simulation = model.scenario.simulation
    model.settings.solution.sensors.writePeriod = (
        0.0 if every_solver_step else sensor_write_period(simulation))
    for function in model.user_functions:  # a driver starts from its initial state
        getattr(function, "reset", lambda: None)()
    started = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        try:
            ok = model.mbs.SolveDynamic(model.settings, showHints=False, showCausingItems=False)
        except exu.SolverError:
            ok = False
    solve_time = time.perf_counter() - started
    stats = model.mbs.sys["dynamicSolver"].it
    columns = {}
    for name, sensor in model.sensors.items():
        data = np.asarray(model.mbs.GetSensorStoredData(sensor), dtype=float)
        columns[name] = data if data.ndim == 2 else data.reshape(0, 1)  # nothing stored yet
    histories = histories_of(columns)
    info = solver_info(model, solver_step=simulation.solver_step,
                       solver_steps=max(int(stats.currentStepIndex) - 1, 0),
                       sensor_rows=("every solver step" if every_solver_step
                                    else "every output step"),
                       solve_time=solve_time, newton=int(stats.newtonStepsCount),
                       jacobians=int(stats.newtonJacobiCount))
    if not ok:
        raise SolverFailure(f"{model.scenario.name}: the Exudyn solver stopped at "
                            f"t = {stats.currentTime:.4g} s of {simulation.end_time:g} s",
                            histories=histories, info=info)
    return histories, info
