"""Sweep throughput: a CoG sweep end to end, serial and on all local cores.

Runs ``exu_bicycle.sweep`` over ``--points`` CoG positions (0.70 ... 1.50 m, the study's
baseline car: 5° step, drive mode, 7 s) into a fresh CSV, once in this process and once on
a warmed ``ProcessPoolExecutor`` with every core, and prints runs per second for both and
the parallel efficiency (parallel rate / (workers x serial rate)). Also prints where the
time of one point goes.

    python -m benchmarks.bench_sweep [--points 1000] [--workers N] [--set simulation.formulation=one_body]
"""
from __future__ import annotations

import argparse
import functools
import importlib
import json
import os
import pathlib
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import exu_bicycle
from exu_bicycle.sweeps.executors import open_engine
from exu_bicycle.sweeps.store import SweepFile, header

ROOT = pathlib.Path(__file__).resolve().parents[1]


def breakdown(scenario, repeat=21):
    """Median time [ms] of the parts of one point."""
    from exu_bicycle.analysis.metrics import step_metrics
    from exu_bicycle.model import build_model, solve
    from exu_bicycle.simulate import simulate
    from exu_bicycle.sweeps.point import evaluate
    from exu_bicycle.theory.derivation import derivation
    from exu_bicycle.theory.step import simulate_linear
    parts = {
        "build": lambda: build_model(scenario),
        "build+solve": lambda: solve(build_model(scenario)),
        "simulate (all)": lambda: simulate(scenario),
        "theory": lambda: step_metrics(simulate_linear(scenario)) and derivation(scenario),
        "evaluate (one point)": lambda: evaluate(scenario.to_mapping(), {}),
    }
    out = {}
    for name, function in parts.items():
        times = []
        for _ in range(repeat):
            started = time.perf_counter()
            function()
            times.append(time.perf_counter() - started)
        out[name] = 1e3 * statistics.median(times)
    return out


PARTS = [  # (module, attribute, part): the functions a point's instructions are cut at
    ("exu_bicycle.model", "build_model", "model build"),
    ("exu_bicycle.model", "solve", "solve"),
    ("exu_bicycle.simulate", "_result", "output grid + columns (Hermite)"),
    ("exu_bicycle.sweeps.point", "mode_row", "mode row (linearisation)"),
    ("exu_bicycle.sweeps.point", "car_row", "theory: car table"),
    ("exu_bicycle.sweeps.point", "theory_frequency_row", "theory: frequency values"),
    ("exu_bicycle.sweeps.point", "linear_response", "theory: manoeuvre response"),
    ("exu_bicycle.manoeuvres.step", "Step.theory", "theory: manoeuvre response"),
    ("exu_bicycle.sweeps.point", "measure", "metrics (run and theory)"),
    ("exu_bicycle.manoeuvres.step", "Step.metrics", "metrics (run and theory)"),
    ("exu_bicycle.sweeps.point", "frequency_row", "metrics (run and theory)"),
    ("exu_bicycle.sweeps.point", "_steady_state_row", "metrics (run and theory)"),
    ("exu_bicycle.sweeps.point", "scenario_from_mapping", "scenario of the point"),
    ("exu_bicycle.sweeps.point", "input_hash", "input hash"),
    ("exu_bicycle.sweeps.point", "_missing_as_none", "row"),
    ("exu_bicycle.sweeps.store", "SweepFile.append", "store write (main process)"),
    ("exu_bicycle.sweeps.grid", "prepare", "grid: scenario and hash (main process)"),
]
"""Where :func:`instruction_parts` cuts a point; what is not in one of these is "rest"."""
REST = "rest"


def _cut_points(labels: list, measuring: list):
    """Wrap each function of :data:`PARTS` so that entering and leaving it calls the marker;
    ``labels`` gets, per marker, the part the instructions since the last marker belong to
    (the outermost part running, :data:`REST` if none; None while not ``measuring``)."""
    stack: list[str] = []

    def marker():
        labels.append((stack[0] if stack else REST) if measuring else None)
        os.getpgrp()  # callgrind dumps its counters here (--dump-before=getpgrp)

    def cut(function, part):
        @functools.wraps(function)
        def wrapped(*args, **kwargs):
            marker()
            stack.append(part)
            try:
                return function(*args, **kwargs)
            finally:
                marker()
                stack.pop()
        return wrapped
    for module_name, attribute, part in PARTS:
        owner = importlib.import_module(module_name)
        *outer, name = attribute.split(".")
        for step in outer:
            owner = getattr(owner, step)
        if hasattr(owner, name):  # a part an older version has not: skipped
            setattr(owner, name, cut(getattr(owner, name), part))
    return marker


def with_settings(scenario, items):
    """The scenario with ``--set`` items (``TABLE.KEY=VALUE``) applied (none: as it is)."""
    return scenario.updated(dict(item.split("=", 1) for item in items)) if items else scenario


def _measured_process(points: int, labels_file: str, settings: str = "") -> None:
    """What valgrind runs: a warm-up point, then ``points`` points, cut by markers;
    ``settings``: ``--set`` items (KEY=VALUE, comma-separated) on the baseline car."""
    from exu_bicycle.sweeps import grid as grids
    from exu_bicycle.sweeps.point import evaluate, evaluate_chunk
    scenario = exu_bicycle.load_scenario(ROOT / "scenarios" / "baseline.toml")
    if settings:
        scenario = with_settings(scenario, settings.split(","))
    base = scenario.to_mapping()
    labels: list = []
    measuring: list = []
    marker = _cut_points(labels, measuring)
    evaluate(base, {"vehicle.cog_to_front_axle": 1.0})  # imports, caches
    measuring.append(True)
    marker()  # the measurement starts here
    positions = [float(a) for a in np.linspace(0.70, 1.50, points)]
    grid = grids.prepare(scenario, {"vehicle.cog_to_front_axle": positions})  # main process
    rows = evaluate_chunk(base, grid)  # as a worker gets them (with their hashes)
    with tempfile.TemporaryDirectory() as folder:  # the main process's part: one chunk
        store = SweepFile(pathlib.Path(folder) / "sweep.csv",
                          header(["vehicle.cog_to_front_axle"]), {"base": "", "keys": []})
        store.append(rows)
    marker()
    pathlib.Path(labels_file).write_text(json.dumps(labels))


def instruction_parts(points: int, settings: str = "", tree: str | None = None) -> dict[str, float]:
    """Instructions of one sweep point [M], per part (:data:`PARTS`), averaged over ``points``
    points of the CoG range, counted by callgrind in one run; ``settings`` as
    :func:`_measured_process`, ``tree``: the package from another checkout."""
    environment = dict(os.environ)  # the package of this checkout (or ``tree``), not an installed one
    environment["PYTHONPATH"] = os.pathsep.join([str(pathlib.Path(tree or ROOT).resolve()), str(ROOT)])
    with tempfile.TemporaryDirectory() as folder:
        out, labels_file = pathlib.Path(folder) / "callgrind.out", pathlib.Path(folder) / "labels.json"
        subprocess.run(["valgrind", "--tool=callgrind", "--dump-before=getpgrp",
                        f"--callgrind-out-file={out}", sys.executable, __file__,
                        "--measured-process", str(points), str(labels_file), settings],
                       cwd=ROOT, check=True, capture_output=True, env=environment)
        labels = json.loads(labels_file.read_text())
        parts: dict[str, float] = {}
        for number, label in enumerate(labels, start=1):  # dump n: up to the n-th marker
            if label is None:
                continue
            count = int(re.search(r"^summary: (\d+)", (out.parent / f"{out.name}.{number}").read_text(),
                                  re.M).group(1))
            parts[label] = parts.get(label, 0.0) + count / points / 1e6
    return parts


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=None,
                        help="sweep points (default 1000; with --instructions the points "
                             "measured, default 8)")
    parser.add_argument("--workers", type=int, default=os.cpu_count())
    parser.add_argument("--repeat", type=int, default=3,
                        help="serial and parallel sweeps alternate this often; medians reported")
    parser.add_argument("--instructions", action="store_true",
                        help="count the instructions of one point by part (callgrind; --points "
                             "points, default 8) instead of timing sweeps")
    parser.add_argument("--set", action="append", default=[], metavar="TABLE.KEY=VALUE",
                        help="a scenario key on the baseline car, e.g. "
                             "simulation.formulation=one_body (repeatable)")
    parser.add_argument("--tree", default=None, metavar="DIR",
                        help="with --instructions: measure the package of another checkout")
    parser.add_argument("--measured-process", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.measured_process:
        return _measured_process(int(args.measured_process[0]), *args.measured_process[1:])
    if args.instructions:
        if shutil.which("valgrind") is None:
            sys.exit("bench_sweep: valgrind is not on the PATH")
        points = args.points or 8
        parts = instruction_parts(points, ",".join(args.set), args.tree)
        total = sum(parts.values())
        print(f"# instructions of one sweep point (callgrind, mean of {points} CoG points "
              f"0.70-1.50 m after a warm-up point{''.join(', ' + item for item in args.set)})")
        for label, count in sorted(parts.items(), key=lambda item: -item[1]):
            print(f"  {label:34s} {count:7.2f} M  {100 * count / total:5.1f} %")
        print(f"  {'one point':34s} {total:7.2f} M")
        return None
    args.points = args.points or 1000
    base = exu_bicycle.load_scenario(ROOT / "scenarios" / "baseline.toml")
    base = with_settings(base, args.set)
    positions = [float(x) for x in np.linspace(0.70, 1.50, args.points)]
    variations = {"vehicle.cog_to_front_axle": positions}
    print(f"# {platform.machine()}, {os.cpu_count()} cores, CPython {platform.python_version()}, "
          f"exu_bicycle {exu_bicycle.__version__}; {args.points}-point CoG sweep, 7 s runs"
          f"{''.join(', ' + item for item in args.set)}")
    for name, ms in breakdown(base).items():
        print(f"  {name:22s} {ms:7.2f} ms")
    rates: dict[str, list[float]] = {"serial": [], "parallel": []}
    with tempfile.TemporaryDirectory() as folder:
        for attempt in range(args.repeat):  # alternate, so slow spells of the VM hit both
            for label, workers in (("serial", 1), ("parallel", args.workers)):
                with open_engine("local", workers) as engine:  # pool started and warmed here
                    if engine.executor is not None:  # wait until every worker has warmed up
                        list(engine.executor.map(abs, range(4 * workers)))
                    path = pathlib.Path(folder) / f"{label}{attempt}.csv"
                    started = time.perf_counter()
                    rows = exu_bicycle.sweep(base, variations, executor=engine.executor,
                                             workers=engine.workers, path=path)
                    elapsed = time.perf_counter() - started
                assert len(rows) == args.points and all(r["status"] == "ok" for r in rows)
                rates[label].append(args.points / elapsed)
                print(f"  {label:9s} {engine.description:28s} {elapsed:7.2f} s "
                      f"{rates[label][-1]:7.1f} runs/s")
    serial, parallel = statistics.median(rates["serial"]), statistics.median(rates["parallel"])
    print(f"median: serial {serial:.1f} runs/s, parallel {parallel:.1f} runs/s on {args.workers} "
          f"workers, parallel efficiency {100 * parallel / (args.workers * serial):.0f} %")


if __name__ == "__main__":
    main()
