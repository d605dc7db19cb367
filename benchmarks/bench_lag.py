"""The tyre relaxation lag's cost in the multibody model (issue 21): each car with σ = 0 and with
σ = 0.4 m on both axles (model/lag.py: one massless lag rotor per axle), both user-function
paths, interleaved; median wall time, the solver's own ``solve_time_s`` and its steps.

    python -m benchmarks.bench_lag [--repeat 5]
"""
from __future__ import annotations

import argparse
import pathlib
import statistics
import time

import exu_bicycle

ROOT = pathlib.Path(__file__).resolve().parents[1]
CARS = ("critical", "tyre_mf", "tir_sedan")
LENGTHS = (0.0, 0.4)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    cases = {}
    for name in CARS:
        for sigma in LENGTHS:
            for path in ("symbolic", "python"):
                cases[(name, sigma, path)] = exu_bicycle.load_scenario(
                    ROOT / "scenarios" / f"{name}.toml",
                    {"tyres.relaxation_length_front": sigma,
                     "tyres.relaxation_length_rear": sigma, "simulation.user_functions": path})
    wall = {case: [] for case in cases}
    solve = {case: [] for case in cases}
    steps = {}
    for _ in range(args.repeat):
        for case, scenario in cases.items():
            start = time.perf_counter()
            result = exu_bicycle.simulate(scenario)
            wall[case].append(time.perf_counter() - start)
            solve[case].append(result.info["solve_time_s"])
            steps[case] = result.info["solver_steps"]
    print("| car | σ [m] | path | wall [s] | solve [s] | solver steps |")
    print("|---|---|---|---|---|---|")
    for case in cases:
        name, sigma, path = case
        print(f"| {name} | {sigma:g} | {path} | {statistics.median(wall[case]):.4f} | "
              f"{statistics.median(solve[case]):.4f} | {steps[case]} |")


if __name__ == "__main__":
    main()
