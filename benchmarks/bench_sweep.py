"""Sweep throughput: a CoG sweep end to end, serial and on all local cores.

Runs ``exu_bicycle.sweep`` over ``--points`` CoG positions (0.70 ... 1.50 m, the study's
baseline car: 5° step, drive mode, 7 s) into a fresh CSV, once in this process and once on
a warmed ``ProcessPoolExecutor`` with every core, and prints runs per second for both and
the parallel efficiency (parallel rate / (workers x serial rate)). Also prints where the
time of one point goes.

    python -m benchmarks.bench_sweep [--points 1000] [--workers N]
"""
from __future__ import annotations

import argparse
import os
import pathlib
import platform
import statistics
import tempfile
import time

import numpy as np

import exu_bicycle
from exu_bicycle.sweeps.executors import open_engine

ROOT = pathlib.Path(__file__).resolve().parents[1]


def breakdown(scenario, repeat=21):
    """Median time [ms] of the parts of one point."""
    from exu_bicycle.theory.derivation import derivation
    from exu_bicycle.theory.step import simulate_linear
    from exu_bicycle.analysis.metrics import step_metrics
    from exu_bicycle.model import build_model, solve
    from exu_bicycle.sweeps.point import evaluate
    from exu_bicycle.simulate import simulate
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


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=os.cpu_count())
    parser.add_argument("--repeat", type=int, default=3,
                        help="serial and parallel sweeps alternate this often; medians reported")
    args = parser.parse_args(argv)
    base = exu_bicycle.load_scenario(ROOT / "scenarios" / "baseline.toml")
    positions = [float(x) for x in np.linspace(0.70, 1.50, args.points)]
    variations = {"vehicle.cog_to_front_axle": positions}
    print(f"# {platform.machine()}, {os.cpu_count()} cores, CPython {platform.python_version()}, "
          f"exu_bicycle {exu_bicycle.__version__}; {args.points}-point CoG sweep, 7 s runs")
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
