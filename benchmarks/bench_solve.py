"""Solve-time benchmark: the Exudyn model against a user's own scipy ODE of the same equations.

Prints, for each study scenario, the median build and solve time of the multibody model
(``exu_bicycle.model``) and of scipy ``solve_ivp`` (RK45, rtol 1e-6, atol 1e-8) of the same
six-state planar equations, both run in this process, their max yaw-rate error against a
tight reference (DOP853, rtol = atol = 1e-10) and the time ratio.

    python benchmarks/bench_solve.py [--repeat 7] [SCENARIO.toml ...]
"""
from __future__ import annotations

import argparse
import pathlib
import platform
import statistics
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import exu_bicycle  # noqa: E402
from exu_bicycle.model import build_model, solve  # noqa: E402
from exu_bicycle.simulate import columns_from_histories  # noqa: E402

from bicycle_ode import solve_reference  # noqa: E402


def median_time(function, repeat):
    times, value = [], None
    for _ in range(repeat):
        started = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - started)
    return statistics.median(times), value


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=pathlib.Path,
                        default=[ROOT / "scenarios" / f"{n}.toml" for n in ("critical", "under", "over")])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args(argv)
    print(f"# {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
          f"Exudyn {exu_bicycle.model.exu.__version__}, median of {args.repeat}")
    print(f"{'scenario':10s} {'build ms':>9s} {'solve ms':>9s} {'error deg/s':>12s} "
          f"{'RK45 ms':>8s} {'RK45 err':>9s} {'ratio':>6s}")
    for path in args.scenarios:
        scenario = exu_bicycle.load_scenario(path)
        reference = solve_reference(scenario)["yaw_rate_deg_s"]
        build, model = median_time(lambda: build_model(scenario), args.repeat)
        solve_s, (histories, _) = median_time(lambda: solve(build_model(scenario)), args.repeat)
        solve_s -= build  # solve() was timed on a fresh model each time
        yaw = columns_from_histories(scenario, histories)["yaw_rate_deg_s"]
        rk45, ode = median_time(lambda: solve_reference(scenario, method="RK45", rtol=1e-6,
                                                        atol=1e-8), args.repeat)
        error = np.abs(yaw - reference).max()
        rk45_error = np.abs(ode["yaw_rate_deg_s"] - reference).max()
        print(f"{scenario.name:10s} {1e3 * build:9.2f} {1e3 * solve_s:9.2f} {error:12.5f} "
              f"{1e3 * rk45:8.2f} {rk45_error:9.5f} {(build + solve_s) / rk45:6.1f}")


if __name__ == "__main__":
    main()
