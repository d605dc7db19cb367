"""Start-up cost of the command line: ``exu-bicycle run scenarios/critical.toml`` as a whole
process against the floor ``python -c "import exudyn, numpy"`` (what any Exudyn script pays).

Two measures, both ratios within one run of this script, so the machine's load moves them
little:

- wall time, the median of ``--repeat`` runs of each, interleaved;
- with ``--instructions``, valgrind's callgrind instruction count of one process of each
  (machine-state independent; ~1 min each).

``--tree DIR`` measures another checkout of the package (its ``exu_bicycle/`` put first on
``PYTHONPATH``, this interpreter), e.g. a worktree of the commit before a change.

    python -m benchmarks.bench_start [--repeat 7] [--instructions] [--tree DIR]
"""
from __future__ import annotations

import argparse
import os
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
FLOOR = [sys.executable, "-c", "import exudyn, numpy"]


def command(tree: pathlib.Path, out: str) -> list[str]:
    return [sys.executable, "-m", "exu_bicycle", "run", str(ROOT / "scenarios" / "critical.toml"),
            "--out", out]


def environment(tree: pathlib.Path) -> dict:
    return {**os.environ, "PYTHONPATH": str(tree)}


def wall(argv: list[str], env: dict) -> float:
    started = time.perf_counter()
    subprocess.run(argv, env=env, check=True, capture_output=True, cwd=tempfile.gettempdir())
    return time.perf_counter() - started


def instructions(argv: list[str], env: dict, folder: str) -> int:
    out = pathlib.Path(folder) / "callgrind.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", *argv],
                   env=env, check=True, capture_output=True, cwd=folder)
    return int(re.search(r"^summary: (\d+)", out.read_text(), re.M).group(1))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--instructions", action="store_true")
    parser.add_argument("--tree", type=pathlib.Path, default=ROOT)
    args = parser.parse_args(argv)
    env = environment(args.tree.resolve())
    with tempfile.TemporaryDirectory() as folder:
        run = command(args.tree, folder)
        wall(run, env)  # warm the file cache
        floors, runs = [], []
        for _ in range(args.repeat):
            floors.append(wall(FLOOR, env))
            runs.append(wall(run, env))
        floor, total = statistics.median(floors), statistics.median(runs)
        print(f"tree {args.tree}: wall, median of {args.repeat}: import exudyn, numpy "
              f"{floor:.3f} s; run critical {total:.3f} s; ratio {total / floor:.2f}")
        if args.instructions:
            i_floor, i_run = instructions(FLOOR, env, folder), instructions(run, env, folder)
            print(f"instructions: import exudyn, numpy {i_floor / 1e6:.0f} M; run critical "
                  f"{i_run / 1e6:.0f} M; ratio {i_run / i_floor:.2f}")


if __name__ == "__main__":
    main()
