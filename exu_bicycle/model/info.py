"""The solver info of a solve, written once for the fixed and the scheduled solve."""
from __future__ import annotations

import numpy as np

from .engine import exu

SOLVER = "Exudyn GeneralizedAlpha (index 3), modified Newton"
"""The integrator both solves of the three-block model run
(:func:`exu_bicycle.model.settings.solver_settings`)."""
SOLVERS = {"three_block": SOLVER,
           "one_body": "Exudyn RK44 (explicit Runge-Kutta, 4th order), one rigid body"}
"""The solver info's ``solver`` of each ``simulation.formulation``: integrator and model."""


def solver_info(model, *, solver_step: float, solver_steps: int, sensor_rows: str,
                solve_time: float, newton: int, jacobians: int,
                schedule: dict | None = None) -> dict:
    """The solver statistics of a solve of ``model``.

    Parameters
    ----------
    model : exu_bicycle.model.build.Model
    solver_step : float
        The (largest) solver step [s].
    solver_steps : int
        Completed solver steps.
    sensor_rows : str
        How the sensors wrote ("every output step", "every solver step", "every solver step
        (schedule)").
    solve_time : float
        [s] wall time of the solve.
    newton, jacobians : int
        Newton iterations and Jacobian updates.
    schedule : dict, optional
        A scheduled solve's own entries (``step_schedule``, ``segments``, ...), placed after
        ``sensor_rows``.

    Returns
    -------
    dict
        ``solver`` (:data:`SOLVERS`: the formulation's integrator and model), ``user_functions``,
        ``exudyn_version``, ``exudyn_module``,
        ``solver_step_s``, ``output_step_s``, ``solver_steps``, ``sensor_rows``, the schedule's
        entries, ``build_time_s``, ``solve_time_s``, ``newton_iterations``, ``jacobian_updates``.
    """
    simulation = model.scenario.simulation
    return {
        "solver": SOLVERS[model.formulation],
        "user_functions": simulation.user_functions,
        "exudyn_version": exu.__version__,
        "exudyn_module": getattr(exu, "_compiledModuleName", "exudynCPP"),
        "solver_step_s": solver_step,
        "output_step_s": simulation.output_step,
        "solver_steps": solver_steps,
        "sensor_rows": sensor_rows,
        **(schedule or {}),
        "build_time_s": model.build_time_s,
        "solve_time_s": solve_time,
        "newton_iterations": newton,
        "jacobian_updates": jacobians,
    }


def histories_of(columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Sensor data (name -> (n, 1 + k) array, time first) as histories: ``time`` [s] (the
    first sensor's) and each sensor's (n, k) values."""
    histories = {}
    for name, data in columns.items():
        histories.setdefault("time", data[:, 0])
        histories[name] = data[:, 1:]
    return histories
