"""Solve-time benchmark: the Exudyn model against a user's own scipy ODE of the same equations.

For each scenario, in one process, median of ``--repeat`` runs each, interleaved (so a slow
spell of the machine hits all alike):

- the multibody model with the step schedule (``simulation.step_schedule = "manoeuvre"``,
  the default; :mod:`exu_bicycle.schedule`): build (incl. the schedule, symbolic recording
  and Assemble), solve (the segments' ``SolveDynamic`` calls), post-processing into columns
  (the cubic Hermite output grid), end to end (``exu_bicycle.simulate``), solver steps;
- the same with the fixed 0.01 s step (``step_schedule = "fixed"``): build, solve;
- the scheduled model with plain-Python user functions (solve only);
- scipy ``solve_ivp`` (RK45, rtol 1e-6, atol 1e-8, one call with ``t_eval`` on the output
  grid) of the same six-state planar equations (``tests/references/bicycle_ode.py``);

with each one's max yaw-rate error against a tight reference (DOP853, rtol = atol = 1e-10,
break points at the steer ramp) and the ratios Exudyn (build + solve) / RK45, scheduled and
fixed.

    python -m benchmarks.bench_solve [--repeat 9] [SCENARIO.toml ...]
"""
from __future__ import annotations

import argparse
import pathlib
import platform
import statistics
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
import exu_bicycle
from exu_bicycle import model as exudyn_model
from exu_bicycle.simulate import columns_from_histories
from tests.references.bicycle_ode import solve_reference


def _run(scenario):
    """(build, solve, post) seconds and the columns of one multibody run."""
    model = exudyn_model.build_model(scenario)
    histories, info = exudyn_model.solve(model)
    started = time.perf_counter()
    columns = columns_from_histories(scenario, histories)
    return info["build_time_s"], info["solve_time_s"], time.perf_counter() - started, columns, info


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=pathlib.Path,
                        default=[ROOT / "scenarios" / f"{n}.toml" for n in ("critical", "under", "over")])
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args(argv)
    from exu_bicycle.model.engine import exu
    print(f"# {platform.machine()}, {platform.python_implementation()} {platform.python_version()}, "
          f"Exudyn {exu.__version__} ({getattr(exu, '_compiledModuleName', '?')}), "
          f"numpy {np.__version__}, median of {args.repeat}; times in ms, errors in deg/s")
    print(f"{'scenario':9s} | {'build':>5s} {'solve':>6s} {'post':>5s} {'simulate':>8s} {'steps':>5s} "
          f"{'error':>6s} | {'fixed':>6s} {'steps':>5s} {'error':>6s} | {'python':>6s} | "
          f"{'RK45':>5s} {'error':>7s} | {'ratio':>5s} {'fixed':>5s}")
    for path in args.scenarios:
        scenario = exu_bicycle.load_scenario(path)
        fixed = scenario.updated({"simulation.step_schedule": "fixed", "simulation.max_solver_step": 0.01})
        python = scenario.updated({"simulation.user_functions": "python"})
        reference = solve_reference(scenario)["yaw_rate_deg_s"]
        times = {key: [] for key in ("build", "solve", "post", "simulate", "fixed", "python", "rk45")}
        for _ in range(args.repeat):
            build, solve, post, columns, info = _run(scenario)
            times["build"].append(build)
            times["solve"].append(solve)
            times["post"].append(post)
            fixed_build, fixed_solve, _, fixed_columns, fixed_info = _run(fixed)
            times["fixed"].append(fixed_build + fixed_solve)
            started = time.perf_counter()
            exu_bicycle.simulate(scenario)
            times["simulate"].append(time.perf_counter() - started)
            started = time.perf_counter()
            ode = solve_reference(scenario, method="RK45", rtol=1e-6, atol=1e-8, break_points=False)
            times["rk45"].append(time.perf_counter() - started)
        for _ in range(max(1, args.repeat // 3)):
            _, python_solve, _, _, _ = _run(python)
            times["python"].append(python_solve)
        ms = {key: 1e3 * statistics.median(values) for key, values in times.items()}
        error = lambda y, reference=reference: np.abs(y - reference).max()  # noqa: E731
        print(f"{scenario.name:9s} | {ms['build']:5.2f} {ms['solve']:6.2f} {ms['post']:5.2f} "
              f"{ms['simulate']:8.2f} {info['solver_steps']:5d} {error(columns['yaw_rate_deg_s']):6.4f} | "
              f"{ms['fixed']:6.2f} {fixed_info['solver_steps']:5d} "
              f"{error(fixed_columns['yaw_rate_deg_s']):6.4f} | "
              f"{ms['python']:6.1f} | {ms['rk45']:5.2f} {error(ode['yaw_rate_deg_s']):7.5f} | "
              f"{(ms['build'] + ms['solve']) / ms['rk45']:5.2f} {ms['fixed'] / ms['rk45']:5.2f}")


if __name__ == "__main__":
    main()
