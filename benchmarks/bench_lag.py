"""The tyre relaxation lag's cost in the multibody model (issue 21): each car with σ = 0 and with
σ = 0.4 m on both axles (model/lag.py: one massless lag rotor per axle), both user-function
paths, interleaved; median wall time, the solver's own ``solve_time_s`` and its steps.

``--instructions``: valgrind's callgrind instead (the symbolic path; a count that does not depend
on how busy the machine is): each case under callgrind with a warm-up run and then 0 or
``--runs`` runs; the difference over ``--runs`` is one ``exu_bicycle.simulate``.

    python -m benchmarks.bench_lag [--repeat 5]
    python -m benchmarks.bench_lag --instructions [--runs 3] [--car NAME ...]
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
LENGTHS = (0.0, 0.4)


def _scenario(name: str, sigma: float, path: str = "symbolic"):
    sys.path.insert(0, str(ROOT))
    import exu_bicycle
    return exu_bicycle.load_scenario(ROOT / "scenarios" / f"{name}.toml", {
        "tyres.relaxation_length_front": sigma, "tyres.relaxation_length_rear": sigma,
        "simulation.user_functions": path})


def timed(repeat: int) -> None:
    import exu_bicycle
    cases = {(name, sigma, path): _scenario(name, sigma, path)
             for name in CARS for sigma in LENGTHS for path in ("symbolic", "python")}
    wall = {case: [] for case in cases}
    solve = {case: [] for case in cases}
    steps = {}
    for _ in range(repeat):
        for case, scenario in cases.items():
            start = time.perf_counter()
            result = exu_bicycle.simulate(scenario)
            wall[case].append(time.perf_counter() - start)
            solve[case].append(result.info["solve_time_s"])
            steps[case] = result.info["solver_steps"]
    print("| car | σ [m] | path | wall [s] | solve [s] | solver steps |")
    print("|---|---|---|---|---|---|")
    for (name, sigma, path), values in wall.items():
        print(f"| {name} | {sigma:g} | {path} | {statistics.median(values):.4f} | "
              f"{statistics.median(solve[(name, sigma, path)]):.4f} | {steps[(name, sigma, path)]} |")


def one_case(name: str, sigma: float, runs: int) -> None:
    """The process callgrind measures: a warm-up run, then ``runs`` runs."""
    import exu_bicycle
    scenario = _scenario(name, sigma)
    for _ in range(runs + 1):
        exu_bicycle.simulate(scenario)


def instructions(name: str, sigma: float, runs: int, folder: pathlib.Path) -> int:
    out = folder / f"{name}.{sigma}.{runs}.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable,
                    "-m", "benchmarks.bench_lag", "--case", name, "--sigma", str(sigma),
                    "--runs", str(runs)], cwd=ROOT, check=True, capture_output=True)
    return int(re.search(r"^summary: (\d+)", out.read_text(), re.M).group(1))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--instructions", action="store_true")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--car", action="append", choices=CARS, help="only these cars")
    parser.add_argument("--case", help=argparse.SUPPRESS)
    parser.add_argument("--sigma", type=float, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        return one_case(args.case, args.sigma, args.runs)
    if not args.instructions:
        return timed(args.repeat)
    print(f"| car | σ [m] | instructions of one run (callgrind, {args.runs} runs after a warm-up) |")
    print("|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        for name in args.car or CARS:
            for sigma in LENGTHS:
                counts = [instructions(name, sigma, n, pathlib.Path(folder)) for n in (0, args.runs)]
                print(f"| {name} | {sigma:g} | {(counts[1] - counts[0]) / args.runs / 1e6:.1f} M |")
    return None


if __name__ == "__main__":
    main()
