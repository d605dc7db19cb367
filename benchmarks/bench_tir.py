"""A car on a tyre property file against the same car on the Magic Formula (issue 21).

``scenarios/tir_sedan.toml`` and the same car with ``tyres.model = "magic_formula"`` at the
file's axle cornering stiffnesses: ``exu_bicycle.simulate`` ``--repeat`` times each, both user
function paths, interleaved, median wall time and the solver's own ``solve_time_s``.

    python -m benchmarks.bench_tir [--repeat 7]
"""
from __future__ import annotations

import argparse
import math
import pathlib
import statistics
import time

import exu_bicycle
from exu_bicycle.physics.tyres import slope_at_zero

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    tir = exu_bicycle.load_scenario(ROOT / "scenarios" / "tir_sedan.toml")
    stiffness = {f"tyres.cornering_stiffness_{axle}_N_per_deg":
                 math.radians(slope_at_zero(tir.tyres, axle, tir.vehicle))
                 for axle in ("front", "rear")}
    magic = tir.updated({"tyres.model": "magic_formula", "tyres.friction_coefficient": 1.04,
                         **stiffness})
    cases = {(name, path): car.updated({"simulation.user_functions": path})
             for name, car in (("tir", tir), ("magic_formula", magic))
             for path in ("symbolic", "python")}
    wall = {case: [] for case in cases}
    solve = {case: [] for case in cases}
    for _ in range(args.repeat):
        for case, scenario in cases.items():
            start = time.perf_counter()
            result = exu_bicycle.simulate(scenario)
            wall[case].append(time.perf_counter() - start)
            solve[case].append(result.info["solve_time_s"])
    for case in cases:
        print(f"{case[0]:14s} {case[1]:9s} wall {statistics.median(wall[case]):.4f} s, "
              f"solve {statistics.median(solve[case]):.4f} s")


if __name__ == "__main__":
    main()
