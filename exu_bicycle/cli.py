"""Command line: ``exu-bicycle COMMAND ...``.

Commands (one function each, registered in :data:`COMMANDS`):

- ``run SCENARIO.toml ... [--out DIR] [--set table.key=value ...]``: multibody runs, CSV and
  ADAMS-style files.
- ``linear SCENARIO.toml ...``: the linear theory's derivation table and response.
- ``compare SCENARIO.toml ...``: multibody vs theory, metrics and the study's figures.
- ``report SCENARIO.toml ...``: all of it plus the reconciliation runs and report.md.
- ``tyre-curve SCENARIO.toml [--out DIR] [--set ...]``: lateral force vs slip angle of each
  tyre model, front and rear, as CSV and PNG.
- ``sweep SCENARIO.toml --vary table.key=... [--workers N] [--executor local|mpi|dask]``:
  a parameter study, one CSV row per grid point.

Exit codes: 0 success (a spin is a result); 1 a solver failure (the history computed so far
is written, and the message says so); 2 bad input (file, key or value) or an output file
that cannot be written, with a one-line message and nothing written for that run; 130
interrupted (Ctrl-C); 141 the reader of the output went away (a closed pipe).
"""
from __future__ import annotations

import argparse
import os
import pathlib
import sys
from dataclasses import dataclass
from typing import Callable

from .errors import InputError, OptionError, ScenarioError, cause_of
from .result import SolverFailure
from .scenario import load_scenario

EXIT_OK, EXIT_FAILURE, EXIT_INPUT = 0, 1, 2
EXIT_INTERRUPTED, EXIT_BROKEN_PIPE = 130, 141  # 128 + SIGINT, 128 + SIGPIPE (shell convention)


class _Parser(argparse.ArgumentParser):
    """argparse with the project's exit code for bad input."""

    def error(self, message):
        self.print_usage(sys.stderr)
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message}\n")


def scenario_arguments(command: argparse.ArgumentParser, many: bool = True) -> None:
    """SCENARIO.toml positional(s), ``--out DIR`` and ``--set`` shared by the commands."""
    command.add_argument("scenarios", nargs="+" if many else 1, type=pathlib.Path,
                         metavar="SCENARIO.toml", help="scenario file(s)")
    command.add_argument("--out", type=pathlib.Path, default=pathlib.Path("output"), metavar="DIR",
                         help="output directory (default: output/)")
    command.add_argument("--set", dest="overrides", action="append", default=[],
                         metavar="TABLE.KEY=VALUE",
                         help="override a scenario key, e.g. --set steer.angle_deg=0.5 "
                              "(TOML value; a bare word is a string); repeatable")


def load_all(args, make_out: bool = True) -> list:
    """Every scenario validated before anything runs (duplicate names would overwrite), then
    the output directory made (unless ``make_out`` is False: the caller validates more first)."""
    scenarios = [load_scenario(path, args.overrides) for path in args.scenarios]
    seen: dict[str, pathlib.Path] = {}
    for path, scenario in zip(args.scenarios, scenarios):
        if scenario.name in seen:
            other = ("given twice" if seen[scenario.name] == path
                     else f"has the same name as {seen[scenario.name]}")
            raise ScenarioError(f"{other}; outputs would overwrite each other", key="name",
                                value=scenario.name, source=str(path))
        seen[scenario.name] = path
    if make_out:
        check_output_directory(args.out)
    return scenarios


def check_output_directory(out: pathlib.Path) -> None:
    """Create --out (an empty directory) or refuse it, before anything runs."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OptionError(f"cannot be made a directory ({error.strerror})", key="--out",
                            value=str(out)) from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise OptionError("is not writable", key="--out", value=str(out))


def _result_paths(out: pathlib.Path, scenario) -> tuple[pathlib.Path, pathlib.Path]:
    """``DIR/<name>.csv`` and ``DIR/<name>.tab``; raises OutputError, before anything runs, if
    something other than a file is in the way of either."""
    from .export.atomic import check_target
    return (check_target(out / f"{scenario.name}.csv"), check_target(out / f"{scenario.name}.tab"))


def _run(args) -> int:
    from .export import write_result_files
    from .analysis.summary import drive_speed_note, summary_line
    from .simulate import simulate
    status = EXIT_OK
    scenarios = load_all(args)
    targets = [_result_paths(args.out, scenario) for scenario in scenarios]
    for scenario, (csv_target, tab_target) in zip(scenarios, targets):
        try:
            result = simulate(scenario)
        except SolverFailure as failure:
            written = ""
            if failure.result is not None:  # keep what was computed
                partial = failure.result
                files = write_result_files(partial, csv_target, tab_target)
                written = (f"; partial results to t = {partial.time[-1]:g} s written to "
                           f"{files[0]}, {files[1]}")
            print(f"exu-bicycle: error: {failure}{written}", file=sys.stderr, flush=True)
            status = EXIT_FAILURE
            continue
        csv_path, tab_path = write_result_files(result, csv_target, tab_target)  # both or neither
        print(f"{summary_line(result)} -> {csv_path}, {tab_path}", flush=True)
        note = drive_speed_note(result)
        if note:
            print(f"exu-bicycle: note: {note}", file=sys.stderr, flush=True)
    return status


def _linear(args) -> int:
    from .study.compare import write_derivation
    from .theory.derivation import derivation
    for scenario in load_all(args):
        result = scenario.steer.theory(scenario)
        print(f"{scenario.name}: linear bicycle at V = {scenario.speed.initial:g} m/s, "
              f"{scenario.steer.describe()} ({result.info['model']})")
        for row in derivation(scenario):
            value = "-" if row.value is None else f"{row.value:.6g}"
            print(f"  {row.symbol:20s} {value:>14s} {row.unit:12s} {row.quantity}"
                  + (f" ({row.note})" if row.note else ""))
        if not result.info["stable"]:
            print(f"  WARNING: {result.info['warning']}")
        linear_csv = result.to_csv(args.out / f"{scenario.name}_linear.csv")
        derivation_csv = write_derivation(scenario, args.out)
        print(f"  -> {linear_csv}, {derivation_csv}", flush=True)
    return EXIT_OK


def _compare(args) -> int:
    from .study.compare import compare, comparison_lines, write_comparison, write_figures
    comparisons = []
    for scenario in load_all(args):
        comparison = compare(scenario)
        comparisons.append(comparison)
        paths = write_comparison(comparison, args.out)
        print("\n".join(comparison_lines(comparison)))
        print("  -> " + ", ".join(map(str, paths)), flush=True)
    figures = write_figures(comparisons, args.out)
    print("figures -> " + ", ".join(map(str, figures.values())))
    return EXIT_OK


def _report(args) -> int:
    from .study.report import write_report
    from .study.report_sweep import load_report_sweep
    scenarios = load_all(args, make_out=False)
    if args.sweep is not None:
        load_report_sweep(args.sweep)  # validate it before anything runs
    check_output_directory(args.out)
    report, paths = write_report(scenarios, args.out, args.sweep)
    print(f"{len(paths)} files and {report} written to {args.out}/")
    return EXIT_OK


def _check_workers(workers: int | None) -> None:
    if workers is not None and workers < 1:
        raise OptionError("expected a worker count >= 1", key="--workers", value=workers)


def _sine_with_dwell(args) -> int:
    from .sweeps.executors import open_engine
    from .study.fmvss126 import run_procedure, summary_text, write_procedure
    if not args.speed_kmh > 0.0:
        raise OptionError("expected a positive speed", key="--speed-kmh", value=args.speed_kmh)
    _check_workers(args.workers)
    (scenario,) = load_all(args)
    with open_engine("local", args.workers) as engine:
        procedure = run_procedure(scenario, args.out, engine.executor, engine.workers,
                                  args.speed_kmh, progress=not args.quiet and sys.stderr.isatty())
    paths = write_procedure(procedure, args.out)
    print(f"{summary_text(procedure, args.speed_kmh)} -> " + ", ".join(map(str, paths)), flush=True)
    return EXIT_OK


def _sine_with_dwell_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("--speed-kmh", type=float, default=80.0, metavar="KMH",
                         help="test speed (default: the standard's 80 km/h), held constant")
    command.add_argument("--workers", type=int, default=None, metavar="N",
                         help="local worker processes for the series (default: all cores)")
    command.add_argument("--quiet", action="store_true", help="no progress bar")


def _tyre_curve(args) -> int:
    from .export.tables import write_columns
    from .plotting import save
    from .plotting.tyres import tyre_curve_figure
    from .physics.tyres import TYRE_CURVE_RANGE_DEG, tyre_curve_table
    scenario = load_all(args)[0]
    columns = tyre_curve_table(scenario)
    stem = args.out / f"{scenario.name}_tyre_curve"
    meta = {"scenario_name": scenario.name, "tyre_model": scenario.tyres.model,
            "slip_range_deg": TYRE_CURVE_RANGE_DEG, "scenario": scenario.to_mapping()}
    csv_path = write_columns(stem.with_suffix(".csv"), columns, "exu_bicycle tyre curve", meta)
    png_path = save(tyre_curve_figure(columns, scenario), stem.with_suffix(".png"))
    print(f"{scenario.name}: tyre model {scenario.tyres.model}, front and rear over "
          f"+-{TYRE_CURVE_RANGE_DEG:g} deg -> {csv_path}, {png_path}", flush=True)
    return EXIT_OK


@dataclass(frozen=True)
class Command:
    """A subcommand: what runs it and its help texts."""

    run: Callable
    help: str
    description: str
    many: bool = True
    arguments: Callable | None = None  # adds the command's own options


def _report_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("--sweep", type=pathlib.Path, default=None, metavar="SWEEP.toml",
                         help="also run this sweep definition and show its curve "
                              "(e.g. scenarios/sweeps/cog.toml)")


def _sweep_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("--vary", action="append", default=[], required=True,
                         metavar="TABLE.KEY=START:STOP:COUNT|v1,v2,...",
                         help="a key to vary: evenly spaced START:STOP:COUNT or a list; repeat "
                              "for a grid")
    command.add_argument("--workers", type=int, default=None, metavar="N",
                         help="local worker processes (default: all cores; 1 = this process); "
                              "only with --executor local")
    command.add_argument("--executor", default="local", choices=("local", "mpi", "dask"),
                         help="where the points run (default: local)")
    command.add_argument("--scheduler", default=None, metavar="ADDRESS",
                         help="Dask scheduler address, e.g. tcp://127.0.0.1:8786")
    command.add_argument("--timeout", type=float, default=600.0, metavar="SECONDS",
                         help="give up if one task takes longer (mpi, dask; default 600)")
    command.add_argument("--name", default=None, metavar="NAME",
                         help="name the results DIR/NAME_sweep.csv (default: the scenario's "
                              "name), e.g. to keep two grids of one scenario in one DIR")
    command.add_argument("--quiet", action="store_true", help="no progress bar")


class Terminated(KeyboardInterrupt):
    """SIGTERM (``kill``, ``timeout``, Slurm's ``scancel``), raised in the main thread so that
    it is handled like Ctrl-C: finished work kept, workers stopped; exit 143 (128 + 15)."""


EXIT_TERMINATED = 143


def _raise_terminated(signum, frame):
    raise Terminated()


def _sweep(args) -> int:
    import time
    import warnings
    from .sweeps.executors import open_engine
    from .sweeps.grid import parse_variations, prepare, shapes_of
    from .sweeps.run import run_sweep
    from .sweeps.store import SweepFile, SweepWarning, finished_points, header, identity
    (scenario,) = load_all(args, make_out=False)
    variations = parse_variations(args.vary)
    _check_workers(args.workers)
    if args.workers is not None and args.executor != "local":
        raise OptionError("only for --executor local; with mpi the workers are the ranks but "
                            "rank 0 (mpiexec -n K+1), with dask the cluster's", key="--workers",
                            value=args.workers)
    if not args.timeout > 0:
        raise OptionError("expected a positive number of seconds", key="--timeout", value=args.timeout)
    name = scenario.name
    if args.name is not None:
        try:
            name = scenario.renamed(args.name).name  # the rule of scenario names (file names)
        except ScenarioError as error:
            raise OptionError(error.reason, key="--name", value=args.name) from None
    points = prepare(scenario, variations)  # every point validated before anything starts
    check_output_directory(args.out)
    path = args.out / f"{name}_sweep.csv"
    keys = list(variations)
    shown: set[str] = set()

    def show(message, *_, **__):  # a row that does not parse: one line, once (read twice)
        if str(message) not in shown:
            shown.add(str(message))
            print(f"exu-bicycle: warning: {message}", file=sys.stderr)
    with warnings.catch_warnings():
        warnings.simplefilter("always", SweepWarning)
        warnings.showwarning = show
        already = SweepFile(path, header(keys, shapes_of(points)),
                            identity(scenario, keys, points)).done  # refuses another sweep's file
        if len(variations.get("speed.initial", ())) > 1 and scenario.speed.mode == "drive":
            print("exu-bicycle: warning: speed.initial is varied in drive mode: the multibody car "
                  "settles at sqrt(drive_force/drag_coefficient) before the steer whatever its "
                  "initial speed, the theory runs at speed.initial; add --set speed.mode=constant "
                  "to compare like with like", file=sys.stderr)
        skipped = sum(point["hash"] in already for point in points)
        progress = not args.quiet and sys.stderr.isatty()
        started = time.perf_counter()
        try:
            with open_engine(args.executor, args.workers, args.scheduler) as engine:
                try:
                    rows = run_sweep(scenario, variations, executor=engine.executor, path=path,
                                     progress=progress, workers=engine.workers,
                                     timeout=None if args.executor == "local" else args.timeout)
                except TimeoutError as error:
                    print(f"exu-bicycle: error: {error}; the finished points are in {path}", file=sys.stderr)
                    return EXIT_FAILURE
        except KeyboardInterrupt as interrupt:  # Ctrl-C or SIGTERM; open_engine stopped the workers
            warnings.simplefilter("ignore", SweepWarning)
            kept = finished_points(path, points)
            terminated = isinstance(interrupt, Terminated)
            print(f"exu-bicycle: {'terminated (SIGTERM)' if terminated else 'interrupted'}; {kept} "
                  f"finished points kept in {path} (the same command resumes)", file=sys.stderr)
            return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED
    elapsed = time.perf_counter() - started
    failed = [row for row in rows if row["status"] != "ok"]
    try:  # matplotlib only now, after the run
        from .plotting.sweeps import save_sweep_figures
        figures = save_sweep_figures(rows, keys, args.out / name, scenario.steer)
    except Exception as error:  # a figure must not turn a finished sweep into a failure
        print(f"exu-bicycle: warning: no sweep figure ({type(error).__name__}: {error})", file=sys.stderr)
        figures = []
    print(f"{scenario.name}: {len(points)} points ({skipped} already in the file), "
          f"{len(points) - skipped} run on {engine.description} in {elapsed:.2f} s; "
          f"{len(failed)} failed, {sum(bool(r['spun_out']) for r in rows)} spun out -> {path}"
          + "".join(f", {f}" for f in figures), flush=True)
    for row in failed[:5]:
        print(f"  point {row['point']}: {row['error']}", file=sys.stderr)
    return EXIT_FAILURE if rows and len(failed) == len(rows) else EXIT_OK


#: command name -> Command
COMMANDS: dict[str, Command] = {
    "run": Command(
        _run, "simulate scenarios; write CSV and ADAMS-style files",
        "Simulate scenario files with the multibody model; write DIR/<name>.csv and "
        "DIR/<name>.tab."),
    "linear": Command(
        _linear, "linear bicycle theory: derivation table and closed-form response",
        "Print the linear bicycle's derivation table; write DIR/<name>_linear.csv and "
        "DIR/<name>_derivation.csv."),
    "compare": Command(
        _compare, "multibody vs linear theory: metrics, CSV and the study's figures",
        "Run multibody and theory; write DIR/<name>_compare.csv, DIR/<name>_metrics.csv, "
        "DIR/<name>_overlay.png and the figures fig2_speed.png, fig3_yaw_rate_multibody.png, "
        "fig4_yaw_rate_theory.png."),
    "report": Command(
        _report, "the whole study: runs, theory, comparison, figures and report.md",
        "Run multibody and theory for each scenario, the reconciliation runs (constant vs "
        "drive speed, 0.05/0.5/5 deg, steer ramp) and write every CSV, ADAMS-style file and "
        "figure with DIR/report.md.", arguments=_report_arguments),
    "sine-with-dwell": Command(
        _sine_with_dwell, "the FMVSS 126 procedure: slowly increasing steer, then the sine-with-dwell series",
        "Find A from a slowly increasing steer (13.5 deg/s at the steering wheel, 0.3 g), run "
        "the sine-with-dwell series from 1.5A in 0.5A steps both ways (through the sweep "
        "engine), score it against the standard's limits; writes "
        "DIR/<name>_sine_with_dwell.csv and DIR/<name>_sine_with_dwell.png.", many=False,
        arguments=_sine_with_dwell_arguments),
    "tyre-curve": Command(
        _tyre_curve, "plot and tabulate lateral force vs slip angle of the tyre models",
        "Lateral force vs slip angle over the study's +-12 deg, front and rear axle, for the "
        "scenario's tyre model (bold) and the others (faint); writes "
        "DIR/<name>_tyre_curve.csv and DIR/<name>_tyre_curve.png.", many=False),
    "sweep": Command(
        _sweep, "parameter study over any scenario keys (CoG position, speed, ...)",
        "Run the grid of the varied keys, multibody and theory at each point; append one row "
        "per point to DIR/<name>_sweep.csv as points finish (a rerun skips the points already "
        "there) and plot the curves (one key) or the damping-ratio map (two keys).",
        many=False, arguments=_sweep_arguments),
}


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="exu-bicycle",
                     description="Three-block Exudyn bicycle model of a car's steering response.")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, command in COMMANDS.items():
        sub = commands.add_parser(name, help=command.help, description=command.description)
        scenario_arguments(sub, command.many)
        if command.arguments:
            command.arguments(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``exu-bicycle`` console script."""
    args = _parser().parse_args(argv)
    import signal
    import threading
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _raise_terminated) if main_thread else None
    try:
        return COMMANDS[args.command].run(args)
    except Terminated:
        print("exu-bicycle: terminated (SIGTERM)", file=sys.stderr)
        return EXIT_TERMINATED
    except InputError as error:  # a scenario, an option, an output that cannot be written, ...
        print(f"exu-bicycle: error: {error}", file=sys.stderr)
        return EXIT_INPUT
    except SolverFailure as failure:  # compare, report: a run the solver could not finish
        print(f"exu-bicycle: error: {failure}", file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        print("exu-bicycle: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except SystemError as error:  # Exudyn hands a signal inside its solver back as SystemError
        if cause_of(error, Terminated):
            print("exu-bicycle: terminated (SIGTERM)", file=sys.stderr)
            return EXIT_TERMINATED
        if not cause_of(error, KeyboardInterrupt):
            raise
        print("exu-bicycle: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # the reader of our output went away (| head)
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except OSError as error:  # anything else of the system (e.g. no processes for the workers)
        where = f"{error.filename}: " if error.filename else ""
        print(f"exu-bicycle: error: {where}{error.strerror or error}", file=sys.stderr)
        return EXIT_FAILURE
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _silence_stdout() -> None:
    """Point stdout at the null device: the interpreter's final flush into the closed pipe
    would otherwise print "Exception ignored ... BrokenPipeError" and exit 120."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):
        pass
