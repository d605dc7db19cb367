"""Exudyn's own solution file of a scenario (:func:`write_solution_file`) and its replay in
Exudyn's ``SolutionViewer`` (:func:`replay_solution`), both on the model built with graphics."""
from __future__ import annotations

import contextlib
import io
import sys

from ..errors import InputError
from ..parameters import Scenario
from .build import build_model, track_body
from .run import solve
from .settings import sensor_write_period

PROGRESS_FORMAT = "{desc}: {percentage:3.0f}%|{bar}| {n:.3g}/{total:g} s [{elapsed}<{remaining}]"
"""The tqdm bar of :func:`write_solution_file` (the simulated time)."""


def write_solution_file(scenario: Scenario, path: str, progress: bool = False) -> dict:
    """Solve the scenario with graphics (``build_model(scenario, graphics=True)``) and let
    Exudyn write its own solution file (``settings.solution.file``: every coordinate of the
    three nodes, one row per output step from t = 0, as the sensors: the write period of
    :func:`exu_bicycle.model.settings.sensor_write_period`).

    The file replays in Exudyn's ``SolutionViewer`` on a model built the same way. This is a
    solve of its own: the default run's model has no graphics and writes no file. It takes
    fixed steps (``simulation.step_schedule = "fixed"``), so that Exudyn writes a row at every
    output step; a scheduled run's steps may be longer than the output step.

    Parameters
    ----------
    scenario : Scenario
    path : str
        The solution file.
    progress : bool
        Show a tqdm bar of the simulated time on stderr (a pre-step function that only reads
        the time and then runs the driver's, if any: the solve is the same).

    Returns
    -------
    dict
        The solver info of :func:`exu_bicycle.model.run.solve`.

    Raises
    ------
    SolverFailure
        As :func:`exu_bicycle.model.run.solve` (the file then ends at the last completed step).
    """
    model = build_model(scenario.updated({"simulation.step_schedule": "fixed"}), graphics=True)
    file = model.settings.solution.file
    file.write, file.name = True, str(path)
    file.writePeriod = sensor_write_period(scenario.simulation)
    file.writeInitialValues = True
    if not progress:
        return solve(model)[1]
    from tqdm import tqdm  # only with a progress bar (tqdm is not loaded by a run)
    end = scenario.simulation.end_time
    driver = next((f for f in model.user_functions if hasattr(f, "reset")), None)
    with tqdm(total=end, unit="s", desc=f"{scenario.name} (Exudyn solution file)", leave=True,
              dynamic_ncols=True, file=sys.stderr, bar_format=PROGRESS_FORMAT) as bar:
        def pre_step(mbs, t):
            ok = driver(mbs, t) if driver is not None else True
            if t - bar.n >= 0.01 * end or t >= end:
                bar.update(min(t, end) - bar.n)
            return ok
        model.mbs.SetPreStepUserFunction(pre_step)
        model.user_functions.append(pre_step)
        info = solve(model)[1]
        bar.update(end - bar.n)  # reached the end (a failure raised above)
        return info


def replay_solution(scenario: Scenario, path: str) -> int:
    """Replay a solution file of :func:`write_solution_file` in Exudyn's ``SolutionViewer``
    (``exudyn.interactive.SolutionViewer``) on the same model with graphics, the view
    following the body. Needs a display (the caller checks: without one Exudyn's renderer
    aborts the process). Returns the file's row count.

    Raises
    ------
    exu_bicycle.errors.InputError
        If the file cannot be read or its coordinates are not this model's (another
        scenario's model has the same coordinates, so that is not caught).
    """
    from exudyn.interactive import SolutionViewer  # the renderer: only to replay
    from exudyn.utilities import LoadSolutionFile
    model = build_model(scenario, graphics=True)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            solution = LoadSolutionFile(str(path), safeMode=True, verbose=False)
    except (OSError, ValueError, IndexError) as error:
        raise InputError(f"not an Exudyn solution file ({error})", source=str(path)) from None
    coordinates = model.mbs.systemData.ODE2Size()
    if solution["nRows"] < 1 or solution["columnsExported"][0] != coordinates:
        raise InputError(f"{solution['nRows']} rows of {solution['columnsExported'][0]} "
                         f"coordinates; this model has {coordinates}", source=str(path))
    track_body(model)
    SolutionViewer(model.mbs, solution)
    return int(solution["nRows"])
