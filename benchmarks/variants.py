"""The harness of the benchmarks that compare variants of the shipped cars (a key or two set
on top of each scenario file): both user-function paths, interleaved, median wall time, the
solver's own ``solve_time_s`` and its steps; or, with ``--instructions``, valgrind's callgrind
(the symbolic path; a count that does not depend on how busy the machine is): each case under
callgrind with a warm-up run and then 0 or ``--runs`` runs, the difference over ``--runs`` being
one ``exu_bicycle.simulate``. Used by :mod:`benchmarks.bench_lag` and
:mod:`benchmarks.bench_loaded`."""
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
PATHS = ("symbolic", "python")


def scenario(name: str, overrides: dict, path: str = "symbolic"):
    """The shipped scenario ``name`` with ``overrides`` on the user-function ``path``."""
    sys.path.insert(0, str(ROOT))
    import exu_bicycle
    return exu_bicycle.load_scenario(ROOT / "scenarios" / f"{name}.toml",
                                     {**overrides, "simulation.user_functions": path})


def timed(cars, variants: dict, label: str, repeat: int) -> None:
    """Print the wall-time table of every car x variant x path (``repeat`` runs each)."""
    import exu_bicycle
    cases = {(name, variant, path): scenario(name, overrides, path) for name in cars
             for variant, overrides in variants.items() for path in PATHS}
    wall = {case: [] for case in cases}
    solve = {case: [] for case in cases}
    steps = {}
    for _ in range(repeat):
        for case, run in cases.items():
            start = time.perf_counter()
            result = exu_bicycle.simulate(run)
            wall[case].append(time.perf_counter() - start)
            solve[case].append(result.info["solve_time_s"])
            steps[case] = result.info["solver_steps"]
    print(f"| car | {label} | path | wall [s] | solve [s] | solver steps |")
    print("|---|---|---|---|---|---|")
    for case, values in wall.items():
        name, variant, path = case
        print(f"| {name} | {variant} | {path} | {statistics.median(values):.4f} | "
              f"{statistics.median(solve[case]):.4f} | {steps[case]} |")


def one_case(name: str, overrides: dict, runs: int) -> None:
    """The process callgrind measures: a warm-up run, then ``runs`` runs."""
    import exu_bicycle
    run = scenario(name, overrides)
    for _ in range(runs + 1):
        exu_bicycle.simulate(run)


def instructions(module: str, name: str, variant: str, runs: int, folder: pathlib.Path) -> int:
    """Instructions of ``python -m module --case name --variant variant --runs runs``."""
    out = folder / f"{name}.{variant}.{runs}.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable,
                    "-m", module, "--case", name, "--variant", variant, "--runs", str(runs)],
                   cwd=ROOT, check=True, capture_output=True)
    return int(re.search(r"^summary: (\d+)", out.read_text(), re.M).group(1))


def main(doc: str, module: str, cars, variants: dict, label: str) -> None:
    """The command line of a variants benchmark (its module docstring ``doc``)."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--instructions", action="store_true")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--car", action="append", choices=cars, help="only these cars")
    parser.add_argument("--case", help=argparse.SUPPRESS)
    parser.add_argument("--variant", choices=tuple(variants), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        return one_case(args.case, variants[args.variant], args.runs)
    if not args.instructions:
        return timed(args.car or cars, variants, label, args.repeat)
    print(f"| car | {label} | instructions of one run (callgrind, {args.runs} runs after a "
          "warm-up) |")
    print("|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        for name in args.car or cars:
            for variant in variants:
                counts = [instructions(module, name, variant, n, pathlib.Path(folder))
                          for n in (0, args.runs)]
                print(f"| {name} | {variant} | {(counts[1] - counts[0]) / args.runs / 1e6:.1f} M |")
    return None
