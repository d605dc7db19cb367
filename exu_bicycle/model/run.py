"""The solve of an assembled model: the fixed-step solve or the scheduled one."""
from __future__ import annotations

import numpy as np

from .fixed import solve_fixed
from .scheduled import ScheduledSolve


def solve(model, every_solver_step: bool = False) -> tuple[dict[str, np.ndarray], dict]:
    """Run the dynamic solver and read the sensors back.

    Parameters
    ----------
    model : exu_bicycle.model.build.Model
    every_solver_step : bool
        Write the sensors at every completed solver step instead of every output step
        (:func:`exu_bicycle.model.fixed.solve_fixed`). A scheduled model (``model.scheduled``:
        :mod:`exu_bicycle.schedule`) always writes its
        :data:`exu_bicycle.model.build.KINEMATICS` every solver step, segment by segment
        (:class:`exu_bicycle.model.scheduled.ScheduledSolve`).

    Returns
    -------
    histories : dict of str -> numpy.ndarray
        ``time`` [s] and each sensor of :data:`exu_bicycle.model.build.SENSORS` as an (n, k)
        array in SI: one row per output sample, at the first solver step at or after it (the
        sample itself while the solver's steps stay on the output grid), or one row per
        completed solver step.
    info : dict
        Solver statistics (:func:`exu_bicycle.model.info.solver_info`): solver and output step
        [s], completed solver steps, how the sensors wrote, solve and build time [s], Newton
        iterations, Jacobian updates.

    Raises
    ------
    SolverFailure
        If the solver did not reach the end time; it carries the histories up to the last
        completed step. Exudyn's own failure banner (printed to stdout) is swallowed.
    """
    if model.scheduled:
        return ScheduledSolve(model).run()
    return solve_fixed(model, every_solver_step)
