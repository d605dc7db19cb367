"""Command line: ``exu-bicycle COMMAND ...``.

Commands (one function each, registered in :data:`COMMANDS`):

- ``run SCENARIO.toml ... [--out DIR] [--set table.key=value ...]``: multibody runs, CSV and
  ADAMS-style files.
- ``linear SCENARIO.toml ...``: the linear theory's derivation table and response.
- ``compare SCENARIO.toml ...``: multibody vs theory, metrics and the study's figures.
- ``report SCENARIO.toml ...``: all of it plus the reconciliation runs and report.md.

Exit codes: 0 success; 1 a solver failure; 2 bad input (file, key or value), with a
one-line message and nothing written for that run.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
from typing import Callable

from .parameters import ScenarioError
from .scenario import load_scenario

EXIT_OK, EXIT_SOLVER, EXIT_INPUT = 0, 1, 2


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


def load_all(args) -> list:
    """Every scenario validated before anything runs; duplicate names would overwrite."""
    scenarios = [load_scenario(path, args.overrides) for path in args.scenarios]
    seen: dict[str, pathlib.Path] = {}
    for path, scenario in zip(args.scenarios, scenarios):
        if scenario.name in seen:
            raise ScenarioError(f"the same name as {seen[scenario.name]}; outputs would overwrite "
                                "each other", key="name", value=scenario.name, source=str(path))
        seen[scenario.name] = path
    if args.out.exists() and not args.out.is_dir():
        raise ScenarioError("is not a directory", key="--out", value=str(args.out))
    return scenarios


def summary_line(result) -> str:
    """One line of headline numbers for a multibody Result."""
    s = result.summary()
    return (f"{result.scenario.name}: steady yaw rate {s['steady_yaw_rate_deg_s']:.3f} deg/s, "
            f"peak {s['peak_yaw_rate_deg_s']:.3f} deg/s at {s['peak_time_s']:.2f} s, "
            f"final speed {s['final_speed_m_s']:.3f} m/s, solve {1e3 * s['solve_time_s']:.0f} ms")


def _run(args) -> int:
    from .model import SolverFailure
    from .simulate import simulate
    status = EXIT_OK
    for scenario in load_all(args):
        try:
            result = simulate(scenario)
        except SolverFailure as failure:
            print(f"exu-bicycle: error: {failure}", file=sys.stderr)
            status = EXIT_SOLVER
            continue
        csv_path = result.to_csv(args.out / f"{scenario.name}.csv")
        tab_path = result.to_adams(args.out / f"{scenario.name}.tab")
        print(f"{summary_line(result)} -> {csv_path}, {tab_path}", flush=True)
    return status


def _add_run(commands) -> None:
    run = commands.add_parser("run", help="simulate scenarios; write CSV and ADAMS-style files",
                              description="Simulate scenario files with the multibody model; "
                                          "write DIR/<name>.csv and DIR/<name>.tab.")
    scenario_arguments(run)


def _linear(args) -> int:
    from .compare import write_derivation
    from .linear import derivation, simulate_linear
    for scenario in load_all(args):
        result = simulate_linear(scenario)
        print(f"{scenario.name}: linear bicycle at V = {scenario.speed.initial:g} m/s, "
              f"steer {scenario.to_mapping()['steer']['angle_deg']:g} deg")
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


def print_comparison(comparison) -> None:
    """The metrics of one comparison side by side."""
    from .linear import damping_class
    zeta = comparison.damping_ratio
    print(f"{comparison.scenario.name}: zeta = {zeta if zeta is None else round(zeta, 3)} "
          f"({damping_class(zeta)})")
    print(f"  {'metric':38s} {'multibody':>11s} {'theory':>11s}  unit")
    for name, mb, th, unit in comparison.metric_rows():
        print(f"  {name:38s} {mb:11.4g} {th:11.4g}  {unit}")
    for kind, metrics in (("multibody", comparison.multibody_metrics),
                          ("theory", comparison.theory_metrics)):
        if not metrics.settled:
            print(f"  note: the {kind} yaw rate has not settled by the end of the run")


def _compare(args) -> int:
    from .compare import compare, write_comparison, write_figures
    comparisons = []
    for scenario in load_all(args):
        comparison = compare(scenario)
        comparisons.append(comparison)
        paths = write_comparison(comparison, args.out)
        print_comparison(comparison)
        print("  -> " + ", ".join(map(str, paths)), flush=True)
    figures = write_figures(comparisons, args.out)
    print("figures -> " + ", ".join(map(str, figures.values())))
    return EXIT_OK


def _report(args) -> int:
    from .report import write_report
    scenarios = load_all(args)
    report, paths = write_report(scenarios, args.out)
    print(f"{len(paths)} files and {report} written to {args.out}/")
    return EXIT_OK


def _add_report(commands) -> None:
    command = commands.add_parser(
        "report", help="the whole study: runs, theory, comparison, figures and report.md",
        description="Run multibody and theory for each scenario, the reconciliation runs "
                    "(constant vs drive speed, 0.05/0.5/5 deg, steer ramp) and write every "
                    "CSV, ADAMS-style file and figure with DIR/report.md.")
    scenario_arguments(command)


def _add_linear(commands) -> None:
    linear = commands.add_parser(
        "linear", help="linear bicycle theory: derivation table and closed-form response",
        description="Print the linear bicycle's derivation table; write DIR/<name>_linear.csv "
                    "and DIR/<name>_derivation.csv.")
    scenario_arguments(linear)


def _add_compare(commands) -> None:
    command = commands.add_parser(
        "compare", help="multibody vs linear theory: metrics, CSV and the study's figures",
        description="Run multibody and theory; write DIR/<name>_compare.csv, "
                    "DIR/<name>_metrics.csv, DIR/<name>_overlay.png and the figures "
                    "fig2_speed.png, fig3_yaw_rate_multibody.png, fig4_yaw_rate_theory.png.")
    scenario_arguments(command)


#: command name -> (add its parser, run it)
COMMANDS: dict[str, tuple[Callable, Callable]] = {
    "run": (_add_run, _run),
    "linear": (_add_linear, _linear),
    "compare": (_add_compare, _compare),
    "report": (_add_report, _report),
}


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="exu-bicycle",
                     description="Three-block Exudyn bicycle model of a car's steering response.")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for add, _ in COMMANDS.values():
        add(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``exu-bicycle`` console script."""
    args = _parser().parse_args(argv)
    try:
        return COMMANDS[args.command][1](args)
    except ScenarioError as error:
        print(f"exu-bicycle: error: {error}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("exu-bicycle: interrupted", file=sys.stderr)
        return 130
