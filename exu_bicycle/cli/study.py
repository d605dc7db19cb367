"""The study's commands: ``compare`` (multibody against theory), ``report`` (the whole study)
and ``sine-with-dwell`` (the FMVSS 126 procedure)."""
from __future__ import annotations

import argparse
import pathlib
import sys

from ..errors import OptionError, ScenarioError
from ..export.atomic import OutputSet
from .common import (
    EXIT_OK,
    check_output_directory,
    check_workers,
    derived_error,
    load_all,
    parse_speed,
)


def compare_command(args) -> int:
    from ..study.compare import compare, comparison_lines, write_comparison, write_figures
    comparisons, written = [], []
    scenarios = load_all(args, make_out=False)
    if args.against is not None:
        from ..export.external import read_external
        if len(scenarios) != 1:
            raise OptionError("lays one external run over one scenario: give one SCENARIO.toml",
                              key="--against", value=str(args.against))
        read_external(args.against, args.column, scenarios[0].vehicle.steering_ratio)  # checked first
    check_output_directory(args.out)
    with OutputSet([], directory=args.out):  # every file in place together at the end, or none
        for scenario in scenarios:
            comparison = compare(scenario)
            comparisons.append(comparison)
            run = None
            if args.against is not None:
                from ..study.against import against, write_against
                run = against(comparison, args.against, args.column)
            paths = write_comparison(comparison, args.out, run)
            if run is not None:
                paths += write_against(comparison, run, args.out)
            written.append("  -> " + ", ".join(map(str, paths)))
            print("\n".join(comparison_lines(comparison, run)), flush=True)
        figures = write_figures(comparisons, args.out)
    print("\n".join(written))
    print("figures -> " + ", ".join(map(str, figures.values())))
    return EXIT_OK


def compare_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("--against", type=pathlib.Path, default=None, metavar="FILE",
                         help="lay an external run over this one: exu_bicycle's CSV, its "
                              "ADAMS-style .tab, or any CSV (map its columns with --column)")
    command.add_argument("--column", action="append", default=[], metavar="CHANNEL=COL[:UNIT]",
                         help="map a channel of the --against CSV to its column and unit, e.g. "
                              "yaw_rate=r:rad/s; repeatable")


def report_command(args) -> int:
    from ..study.report import write_report
    from ..study.report_sweep import load_report_sweep
    scenarios = load_all(args, make_out=False)
    if args.sweep is not None:
        load_report_sweep(args.sweep)  # validate it before anything runs
    check_output_directory(args.out)
    # every file in place together at the end, or none (a sweep's own file aside: it resumes)
    with OutputSet([args.out / "report.md"], directory=args.out):
        report, paths = write_report(scenarios, args.out, args.sweep,
                                     progress=not args.quiet and sys.stderr.isatty())
    print(f"{len(paths)} files and {report} written to {args.out}/")
    return EXIT_OK


def report_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("--sweep", type=pathlib.Path, default=None, metavar="SWEEP.toml",
                         help="also run this sweep definition and show its curve "
                              "(e.g. scenarios/sweeps/cog.toml)")
    command.add_argument("--quiet", action="store_true", help="no progress bar")


def sine_with_dwell_command(args) -> int:
    from ..study.fmvss126 import (
        MAX_RUNS,
        procedure_files,
        procedure_scenarios,
        run_procedure,
        summary_text,
        write_procedure,
    )
    from ..sweeps.executors import open_engine
    speed_kmh = parse_speed(args.speed_kmh, "--speed-kmh", bare="km/h", to="km/h")
    check_workers(args.workers)
    (scenario,) = load_all(args, make_out=False)
    try:  # the procedure's runs at that speed, before anything runs
        procedure_scenarios(scenario, speed_kmh)
    except ScenarioError as error:
        raise derived_error(error, "--speed-kmh", args.speed_kmh) from None
    check_output_directory(args.out)
    with OutputSet(procedure_files(scenario.name, args.out)):  # checked before the 24 runs
        with open_engine("local", args.workers, tasks=MAX_RUNS) as engine:
            procedure = run_procedure(scenario, args.out, engine.executor, engine.workers,
                                      speed_kmh, progress=not args.quiet and sys.stderr.isatty())
        paths = write_procedure(procedure, args.out)
    print(f"{summary_text(procedure, speed_kmh)} -> " + ", ".join(map(str, paths)), flush=True)
    return EXIT_OK


def sine_with_dwell_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("--speed-kmh", default="80", metavar="SPEED",
                         help="test speed, held constant: a bare number is km/h (default: the "
                              "standard's 80), or with its unit, e.g. 22.2m/s")
    command.add_argument("--workers", type=int, default=None, metavar="N",
                         help="local worker processes for the series (default: all cores)")
    command.add_argument("--quiet", action="store_true", help="no progress bar")
