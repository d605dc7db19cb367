"""Solve-time benchmark: the Exudyn model against a user's own scipy ODE of the same equations.

For each scenario, in one process, median of ``--repeat`` runs each:

- the multibody model with symbolic (C++) user functions: build (incl. symbolic recording
  and Assemble), solve (``SolveDynamic``), post-processing into columns, and end to end
  (``exu_bicycle.simulate``);
- the same model with plain-Python user functions (solve only);
- scipy ``solve_ivp`` (RK45, rtol 1e-6, atol 1e-8, one call with ``t_eval`` on the output
  grid) of the same six-state planar equations (``tests/references/bicycle_ode.py``);

with each one's max yaw-rate error against a tight reference (DOP853, rtol = atol = 1e-10,
break points at the steer ramp) and the ratio Exudyn (build + solve) / RK45.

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


def timed(function, repeat):
    """(median seconds, last value) of ``repeat`` calls."""
    times, value = [], None
    for _ in range(repeat):
        started = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - started)
    return statistics.median(times), value


def exudyn_run(scenario, repeat):
    """Median build, solve and post-processing times [s], the yaw rate and solver info."""
    builds, solves, posts = [], [], []
    for _ in range(repeat):
        model = exudyn_model.build_model(scenario)
        histories, info = exudyn_model.solve(model)
        started = time.perf_counter()
        columns = columns_from_histories(scenario, histories)
        posts.append(time.perf_counter() - started)
        builds.append(info["build_time_s"])
        solves.append(info["solve_time_s"])
    return (statistics.median(builds), statistics.median(solves), statistics.median(posts),
            columns["yaw_rate_deg_s"], info)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=pathlib.Path,
                        default=[ROOT / "scenarios" / f"{n}.toml" for n in ("critical", "under", "over")])
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args(argv)
    exu = exudyn_model.exu
    print(f"# {platform.machine()}, {platform.python_implementation()} {platform.python_version()}, "
          f"Exudyn {exu.__version__} ({getattr(exu, '_compiledModuleName', '?')}), "
          f"numpy {np.__version__}, median of {args.repeat}; times in ms, errors in deg/s")
    header = (f"{'scenario':9s} {'build':>6s} {'solve':>6s} {'post':>5s} {'simulate':>8s} "
              f"{'error':>7s} {'newton':>6s} | {'python':>6s} {'error':>7s} | {'RK45':>5s} "
              f"{'error':>7s} | {'ratio':>5s}")
    print(header)
    for path in args.scenarios:
        scenario = exu_bicycle.load_scenario(path)
        reference = solve_reference(scenario)["yaw_rate_deg_s"]
        build, solve, post, yaw, info = exudyn_run(scenario, args.repeat)
        end_to_end, _ = timed(lambda: exu_bicycle.simulate(scenario), args.repeat)
        python = scenario.updated({"simulation.user_functions": "python"})
        _, python_solve, _, python_yaw, _ = exudyn_run(python, args.repeat)
        rk45, ode = timed(lambda: solve_reference(scenario, method="RK45", rtol=1e-6, atol=1e-8,
                                                  break_points=False), args.repeat)
        error = lambda y: np.abs(y - reference).max()  # noqa: E731
        print(f"{scenario.name:9s} {1e3 * build:6.2f} {1e3 * solve:6.2f} {1e3 * post:5.2f} "
              f"{1e3 * end_to_end:8.2f} {error(yaw):7.4f} {info['newton_iterations']:6d} | "
              f"{1e3 * python_solve:6.1f} {error(python_yaw):7.4f} | {1e3 * rk45:5.2f} "
              f"{error(ode['yaw_rate_deg_s']):7.5f} | {(build + solve) / rk45:5.2f}")


if __name__ == "__main__":
    main()
