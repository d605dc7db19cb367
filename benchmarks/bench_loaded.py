"""The cost of load transfer and the driven axle's combined slip in the multibody model (issue
22, model/loaded.py: one ObjectGenericODE2 on the body and a massless node of the two lagged
accelerations): each car as shipped, with h = 0.55 m, and with h = 0.55 m rear-driven, both
user-function paths, interleaved; median wall time, the solver's ``solve_time_s``, its steps.

``--instructions``: valgrind's callgrind instead (symbolic path; independent of the machine's
load): a warm-up run and then 0 or ``--runs`` runs; the difference over ``--runs`` is one
``exu_bicycle.simulate``.

    python -m benchmarks.bench_loaded [--repeat 5]
    python -m benchmarks.bench_loaded --instructions [--runs 3] [--car NAME ...]
"""
from __future__ import annotations

import argparse
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
CARS = ("critical", "tyre_mf", "tir_sedan")
CASES = {"shipped": {}, "h055": {"vehicle.cog_height": 0.55},
         "h055_rear": {"vehicle.cog_height": 0.55, "vehicle.driven_axle": "rear"}}


def _scenario(name: str, case: str, path: str = "symbolic"):
    sys.path.insert(0, str(ROOT))
    import exu_bicycle
    return exu_bicycle.load_scenario(ROOT / "scenarios" / f"{name}.toml",
                                     {**CASES[case], "simulation.user_functions": path})


def timed(repeat: int) -> None:
    import exu_bicycle
    cases = {(name, case, path): _scenario(name, case, path)
             for name in CARS for case in CASES for path in ("symbolic", "python")}
    wall = {key: [] for key in cases}
    solve = {key: [] for key in cases}
    steps = {}
    for _ in range(repeat):
        for key, scenario in cases.items():
            start = time.perf_counter()
            result = exu_bicycle.simulate(scenario)
            wall[key].append(time.perf_counter() - start)
            solve[key].append(result.info["solve_time_s"])
            steps[key] = result.info["solver_steps"]
    print("| car | case | path | wall [s] | solve [s] | solver steps |")
    print("|---|---|---|---|---|---|")
    for (name, case, path), values in wall.items():
        print(f"| {name} | {case} | {path} | {statistics.median(values):.4f} | "
              f"{statistics.median(solve[(name, case, path)]):.4f} | {steps[(name, case, path)]} |")


def one_case(name: str, case: str, runs: int) -> None:
    """The process callgrind measures: a warm-up run, then ``runs`` runs."""
    import exu_bicycle
    scenario = _scenario(name, case)
    for _ in range(runs + 1):
        exu_bicycle.simulate(scenario)


def instructions(name: str, case: str, runs: int, folder: pathlib.Path) -> int:
    out = folder / f"{name}.{case}.{runs}.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable,
                    "-m", "benchmarks.bench_loaded", "--case", name, "--variant", case,
                    "--runs", str(runs)], cwd=ROOT, check=True, capture_output=True)
    return int(re.search(r"^summary: (\d+)", out.read_text(), re.M).group(1))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--instructions", action="store_true")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--car", action="append", choices=CARS, help="only these cars")
    parser.add_argument("--case", help=argparse.SUPPRESS)
    parser.add_argument("--variant", choices=tuple(CASES), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        return one_case(args.case, args.variant, args.runs)
    if not args.instructions:
        return timed(args.repeat)
    print(f"| car | case | instructions of one run (callgrind, {args.runs} runs after a warm-up) |")
    print("|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        for name in args.car or CARS:
            for case in CASES:
                counts = [instructions(name, case, n, pathlib.Path(folder)) for n in (0, args.runs)]
                print(f"| {name} | {case} | {(counts[1] - counts[0]) / args.runs / 1e6:.1f} M |")
    return None


if __name__ == "__main__":
    main()
