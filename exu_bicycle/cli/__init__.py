"""Command line: ``exu-bicycle COMMAND ...``.

Commands (one function each, registered in :data:`COMMANDS`):

- ``run SCENARIO.toml ... [--out DIR] [--set table.key=value ...] [--exudyn-solution]``:
  multibody runs, CSV and ADAMS-style files (and Exudyn's own solution file).
- ``linear SCENARIO.toml ...``: the linear theory's derivation table and response.
- ``compare SCENARIO.toml ... [--against FILE]``: multibody vs theory (and an external run),
  metrics and the study's figures.
- ``report SCENARIO.toml ...``: all of it plus the reconciliation runs and report.md.
- ``sine-with-dwell SCENARIO.toml [--speed-kmh KMH]``: the FMVSS 126 procedure.
- ``tyre-curve SCENARIO.toml [--out DIR] [--set ...]``: lateral force vs slip angle of each
  tyre model, front and rear, as CSV and PNG.
- ``steady-state SCENARIO.toml --method constant-radius|constant-steer|constant-speed``: ISO
  4138's handling diagram and understeer gradient.
- ``lane-change SCENARIO.toml --speed SPEED [--find-limit]``: the ISO 3888-1 double lane change
  with the path-following driver.
- ``animate RESULT.csv|SCENARIO.toml ... [--speed-up X] [--fps N]``: the top-view animation
  of a run (GIF; MP4 too with ffmpeg), from its result CSV or by running the scenario.
- ``fit LOG.csv --scenario BASE.toml [--params KEY,...] [--validate LOG2.csv] [--column
  CHANNEL=COL:UNIT]``: the car's parameters from a logged run, with 95 % intervals.
- ``replay SCENARIO.toml [--out DIR] [--set ...]``: Exudyn's SolutionViewer on the solution
  file of ``run --exudyn-solution`` (needs a display).
- ``sweep SCENARIO.toml --vary table.key=... [--workers N] [--executor local|mpi|dask]``:
  a parameter study, one CSV row per grid point.
- ``modes SCENARIO.toml [--vary speed.initial=...] [--steady-steer DEG,...]``: the modes of
  Exudyn's linearisation beside the theory's, a root locus, the modes about steady turns.
- ``frequency SCENARIO.toml [--method chirp|stepped|pulse] [--frequencies F1,...] [--workers N]``:
  the frequency response, multibody beside theory, and its characteristic values.

Exit codes: 0 success (a spin is a result); 1 a solver failure (the history computed so far
is written, and the message says so); 2 bad input (file, key or value) or an output file
that cannot be written, with a one-line message and nothing written for that run; 130
interrupted (Ctrl-C); 141 the reader of the output went away (a closed pipe); 143 terminated
(SIGTERM).

This module is the program (parser, command registry, exit codes); each command is a function
in one module of this package per command family (:mod:`.run`, :mod:`.study`, :mod:`.sweep`,
:mod:`.modes`, :mod:`.frequency`, :mod:`.steady_state`, :mod:`.lane_change`, :mod:`.animate`), with what they
share in :mod:`.common`. The
commands import the library's modules when they run, so ``exu-bicycle --help`` stays fast.
"""
from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass

from ..errors import InputError, cause_of, forget_interrupts, noted_interrupt
from ..program import finish
from ..result import SolverFailure
from . import animate, fit, frequency, lane_change, modes, run, steady_state, study, sweep
from .common import (
    EXIT_BROKEN_PIPE,
    EXIT_FAILURE,
    EXIT_INPUT,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_TERMINATED,
    Terminated,
    raise_interrupted,
    raise_terminated,
    scenario_arguments,
)


class _Parser(argparse.ArgumentParser):
    """argparse with the project's exit code for bad input."""

    def error(self, message):
        self.print_usage(sys.stderr)
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message}\n")


@dataclass(frozen=True)
class Command:
    """A subcommand: what runs it and its help texts."""

    run: Callable
    help: str
    description: str
    many: bool = True
    arguments: Callable | None = None  # adds the command's own options
    scenario_positional: bool = True  # SCENARIO.toml ..., --out, --set (else: all its own)


#: command name -> Command
COMMANDS: dict[str, Command] = {
    "run": Command(
        run.run_command, "simulate scenarios; write CSV and ADAMS-style files",
        "Simulate scenario files with the multibody model; write DIR/<name>.csv and "
        "DIR/<name>.tab (and with --exudyn-solution DIR/<name>_exudyn_solution.txt).",
        arguments=run.run_arguments),
    "linear": Command(
        run.linear_command, "linear bicycle theory: derivation table and closed-form response",
        "Print the linear bicycle's derivation table; write DIR/<name>_linear.csv and "
        "DIR/<name>_derivation.csv."),
    "compare": Command(
        study.compare_command, "multibody vs linear theory: metrics, CSV and the study's figures",
        "Run multibody and theory; write DIR/<name>_compare.csv, DIR/<name>_metrics.csv, "
        "DIR/<name>_overlay.png, DIR/<name>_path.png and the figures fig2_speed.png, "
        "fig3_yaw_rate_multibody.png, fig4_yaw_rate_theory.png; with --against FILE the "
        "external run's metrics beside them, DIR/<name>_against.csv and "
        "DIR/<name>_against.png (the difference traces).", arguments=study.compare_arguments),
    "report": Command(
        study.report_command, "the whole study: runs, theory, comparison, figures and report.md",
        "Run multibody and theory for each scenario, the reconciliation runs (constant vs "
        "drive speed, 0.05/0.5/5 deg, steer ramp) and write every CSV, ADAMS-style file and "
        "figure (each run's path, the study cars' animations <name>.gif) with DIR/report.md.",
        arguments=study.report_arguments),
    "sine-with-dwell": Command(
        study.sine_with_dwell_command,
        "the FMVSS 126 procedure: slowly increasing steer, then the sine-with-dwell series",
        "Find A from a slowly increasing steer (13.5 deg/s at the steering wheel, 0.3 g), run "
        "the sine-with-dwell series from 1.5A in 0.5A steps both ways (through the sweep "
        "engine), score it against the standard's limits; writes "
        "DIR/<name>_sine_with_dwell.csv and DIR/<name>_sine_with_dwell.png.", many=False,
        arguments=study.sine_with_dwell_arguments),
    "tyre-curve": Command(
        run.tyre_curve_command, "plot and tabulate lateral force vs slip angle of the tyre models",
        "Lateral force vs slip angle over the study's +-12 deg, front and rear axle, for the "
        "scenario's tyre model (bold) and the others (faint); writes "
        "DIR/<name>_tyre_curve.csv and DIR/<name>_tyre_curve.png; on a car with a CoG height "
        "and tir or magic_formula tyres also the axle characteristics with load transfer, "
        "DIR/<name>_axle_curve.csv and .png, and each axle's limit a_y.", many=False),
    "steady-state": Command(
        steady_state.steady_state_command,
        "ISO 4138 steady-state circular driving: handling diagram, understeer gradient",
        "Run one ISO 4138 method (constant radius, constant steer or constant speed) on the "
        "scenario's car, slowly enough to be quasi-static; write DIR/<name>_steady_state.csv "
        "(the quasi-steady samples), DIR/<name>_steady_state_metrics.csv (K against the linear "
        "theory's, the limit) and DIR/<name>_handling_diagram.png; --roll-share LIST: one run "
        "per front roll-stiffness share, DIR/<name>_<method>_roll_share.csv and .png.",
        many=False,
        arguments=steady_state.steady_state_arguments),
    "lane-change": Command(
        lane_change.lane_change_command,
        "the ISO 3888-1 double lane change, driven by the path-following driver",
        "Drive the car through the ISO 3888-1 double lane change at --speed (held constant), "
        "the driver following the lane's centre line; pass = no cone touched by the body's "
        "rectangle. Writes DIR/<name>_lane_change.csv, DIR/<name>_lane_change.png and "
        "DIR/<name>_lane_change_path.csv; --find-limit also finds the highest passing entry "
        "speed by bisection through the sweep engine.", many=False,
        arguments=lane_change.lane_change_arguments),
    "sweep": Command(
        sweep.sweep_command, "parameter study over any scenario keys (CoG position, speed, ...)",
        "Run the grid of the varied keys, multibody and theory at each point; append one row "
        "per point to DIR/<name>_sweep.csv as points finish (a rerun skips the points already "
        "there) and plot the curves (one key) or the damping-ratio map (two keys).",
        many=False, arguments=sweep.sweep_arguments),
    "modes": Command(
        modes.modes_command, "modes from Exudyn's linearisation beside the theory's; root locus",
        "Linearise the multibody model at straight running (Exudyn's ComputeLinearizedSystem, "
        "body frame) and write DIR/<name>_modes.csv beside the linear theory's eigenvalues; "
        "with --vary speed.initial=... the root locus DIR/<name>_root_locus.png; with "
        "--steady-steer the modes about steady turns, DIR/<name>_steady_turn_modes.csv and .png.",
        many=False, arguments=modes.modes_arguments),
    "frequency": Command(
        frequency.frequency_command, "frequency response (Bode) of the multibody car beside the theory's",
        "Estimate the multibody car's frequency response from steer to yaw rate, sideslip and "
        "lateral acceleration (--method chirp: a swept_sine scenario; pulse: a pulse one; "
        "stepped: one sine run per frequency through the sweep engine) beside the linear "
        "theory's transfer functions; writes DIR/<name>_frequency_response.csv, "
        "DIR/<name>_frequency_metrics.csv (ISO 7401 characteristic values) and "
        "DIR/<name>_bode.png.", many=False, arguments=frequency.frequency_arguments),
    "animate": Command(
        animate.animate_command, "top-view animation of a run (GIF, MP4 with ffmpeg)",
        "Animate runs from above (car to scale, tyre forces, CoG path, readouts, yaw-rate "
        "trace): from a result CSV as written by `run` (nothing is run again) or from a "
        "scenario (run first); writes DIR/<name>.gif (the CSV's file stem or the scenario's "
        "name) and DIR/<name>.mp4 when ffmpeg is on the PATH.", arguments=animate.animate_arguments),
    "fit": Command(
        fit.fit_command, "fit the car's parameters to a logged run, with 95 %% intervals",
        "Fit scenario keys (default the cornering stiffnesses and the yaw inertia) to a logged "
        "run driven by its own steer, by weighted least squares; print the values with 95 % "
        "intervals, the correlations and NRMSE per channel (and of --validate); write "
        "DIR/<log>_fit.csv, DIR/<log>_fit_correlation.csv, DIR/<log>_fit_traces.csv, "
        "DIR/<log>_fit.png and the fitted scenario DIR/<log>_fitted.toml.", many=False,
        arguments=fit.fit_arguments, scenario_positional=False),
    "replay": Command(
        animate.replay_command, "replay run --exudyn-solution's file in Exudyn's SolutionViewer",
        "Open Exudyn's SolutionViewer on DIR/<name>_exudyn_solution.txt (written by `run "
        "SCENARIO --exudyn-solution` with the same --out and --set), on the scenario's model "
        "with graphics. Needs a display: without one it stops with a one-line message.",
        many=False),
}


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="exu-bicycle",
                     description="Three-block Exudyn bicycle model of a car's steering response.")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, command in COMMANDS.items():
        sub = commands.add_parser(name, help=command.help, description=command.description)
        if command.scenario_positional:
            scenario_arguments(sub, command.many)
        if command.arguments:
            command.arguments(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``exu-bicycle`` console script: the command's exit code (an
    interrupted program exits at once, :func:`exu_bicycle.program.finish`)."""
    try:
        code = _main(argv)
    except KeyboardInterrupt as interrupt:  # a signal just as the command's handlers changed
        terminated = isinstance(interrupt, Terminated)
        print(f"exu-bicycle: {'terminated (SIGTERM)' if terminated else 'interrupted'}",
              file=sys.stderr)
        code = EXIT_TERMINATED if terminated else EXIT_INTERRUPTED
    return finish(code)


def _main(argv: list[str] | None) -> int:
    args = _parser().parse_args(argv)
    import signal
    import threading
    main_thread = threading.current_thread() is threading.main_thread()
    forget_interrupts()
    previous = ((signal.signal(signal.SIGTERM, raise_terminated),
                 signal.signal(signal.SIGINT, raise_interrupted)) if main_thread else None)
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
    except (SystemError, RuntimeError) as error:  # a signal inside Exudyn's C++ code comes
        # back as SystemError (chained to the interrupt) or as another error (not chained)
        if cause_of(error, Terminated) or noted_interrupt() is Terminated:
            print("exu-bicycle: terminated (SIGTERM)", file=sys.stderr)
            return EXIT_TERMINATED
        if not (cause_of(error, KeyboardInterrupt) or noted_interrupt()):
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
        if previous is not None:  # the program's: exit_at_once (exu_bicycle.program)
            signal.signal(signal.SIGTERM, previous[0])
            signal.signal(signal.SIGINT, previous[1])
        forget_interrupts()


def _silence_stdout() -> None:
    """Point stdout at the null device: the interpreter's final flush into the closed pipe
    would otherwise print "Exception ignored ... BrokenPipeError" and exit 120."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):
        pass


__all__ = ["COMMANDS", "EXIT_BROKEN_PIPE", "EXIT_FAILURE", "EXIT_INPUT", "EXIT_INTERRUPTED",
           "EXIT_OK", "EXIT_TERMINATED", "main"]
