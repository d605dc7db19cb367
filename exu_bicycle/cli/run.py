"""The commands of one scenario's own files: ``run`` (multibody; ``--exudyn-solution`` also
writes Exudyn's own solution file), ``linear`` (theory) and ``tyre-curve``."""
from __future__ import annotations

import argparse
import pathlib
import sys

from ..errors import OutputError
from ..export import write_result_files
from ..export.atomic import OutputSet, check_target
from ..export.tables import write_columns
from ..physics.axle_characteristics import (
    CURVE_RANGE_DEG,
    axle_curve_table,
    axle_limits,
    has_axle_characteristics,
)
from ..physics.tyre_file_curves import axle_lines, load_table, slip_table
from ..physics.tyres import TYRE_CURVE_RANGE_DEG, tyre_curve_table
from ..result import SolverFailure
from ..simulate import simulate
from .common import EXIT_FAILURE, EXIT_OK, load_all


def result_paths(out: pathlib.Path, scenario) -> tuple[pathlib.Path, pathlib.Path]:
    """``DIR/<name>.csv`` and ``DIR/<name>.tab``; raises OutputError, before anything runs, if
    something other than a file is in the way of either."""
    return (check_target(out / f"{scenario.name}.csv"), check_target(out / f"{scenario.name}.tab"))


def run_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("--exudyn-solution", action="store_true",
                         help="also write Exudyn's own solution file DIR/<name>_exudyn_solution.txt "
                              "(the model with graphics; replay it in Exudyn's SolutionViewer); "
                              "the run then takes fixed solver steps, so the file holds a row "
                              "at every output step and the CSV is the same run")


def solution_path(out: pathlib.Path, scenario) -> pathlib.Path:
    """``DIR/<name>_exudyn_solution.txt``, checked like :func:`result_paths`."""
    return check_target(out / f"{scenario.name}_exudyn_solution.txt")


def write_exudyn_solution(scenario, target: pathlib.Path, outputs=None,
                          progress: bool = False) -> pathlib.Path:
    """Exudyn's solution file of a scenario (:func:`exu_bicycle.model.solution.write_solution_file`),
    written beside its target and renamed into place when complete — with the run's other
    files when ``outputs`` (an open :class:`~exu_bicycle.export.atomic.OutputSet` holding
    ``target``) is given; a solver failure leaves nothing (it raises :class:`SolverFailure`)."""
    from ..model import write_solution_file
    own = outputs is None
    outputs = OutputSet([target]) if own else outputs
    temporary = outputs.temporary(target)
    try:
        write_solution_file(scenario, str(temporary), progress)
        if not temporary.is_file():
            raise OutputError(target, "Exudyn wrote no solution file")
    except BaseException as error:
        outputs.discard()
        if isinstance(error, OSError):
            raise OutputError.from_os_error(error, target) from None
        raise
    if own:
        outputs.commit()
    return target


def run_command(args) -> int:
    from ..analysis.summary import drive_speed_note, summary_line
    status = EXIT_OK
    scenarios = load_all(args)
    if getattr(args, "exudyn_solution", False):  # the file is this run's: both at the fixed step
        scenarios = [s.updated({"simulation.step_schedule": "fixed"}) for s in scenarios]
    targets = [result_paths(args.out, scenario) for scenario in scenarios]
    solutions = [solution_path(args.out, scenario) if getattr(args, "exudyn_solution", False)
                 else None for scenario in scenarios]
    for scenario, (csv_target, tab_target), solution in zip(scenarios, targets, solutions):
        # a run's files (with --exudyn-solution its solution file too) in place together
        with OutputSet([csv_target, tab_target, *([solution] if solution else [])]) as outputs:
            try:
                result = simulate(scenario)
            except SolverFailure as failure:
                written = ""
                if failure.result is not None:  # keep what was computed
                    partial = failure.result
                    files = write_result_files(partial, csv_target, tab_target)
                    if solution is not None:  # an earlier run's file would not match
                        outputs.remove(solution)
                    written = (f"; partial results to t = {partial.time[-1]:g} s written to "
                               f"{files[0]}, {files[1]}")
                failed = f"exu-bicycle: error: {failure}{written}"
            else:
                failed = None
                csv_path, tab_path = write_result_files(result, csv_target, tab_target)
                written = f"{csv_path}, {tab_path}"
                if solution is not None:  # a second solve of the same model, with graphics
                    solution_file = write_exudyn_solution(scenario, solution, outputs,
                                                          progress=sys.stderr.isatty())
                    written += f", {solution_file}"
        if failed is not None:
            print(failed, file=sys.stderr, flush=True)
            status = EXIT_FAILURE
            continue
        print(f"{summary_line(result)} -> {written}", flush=True)
        note = drive_speed_note(result)
        if note:
            print(f"exu-bicycle: note: {note}", file=sys.stderr, flush=True)
    return status


def linear_command(args) -> int:
    from ..study.compare import write_derivation
    from ..theory.derivation import derivation
    from ..theory.manoeuvres import linear_theory
    for scenario in load_all(args):
        result = linear_theory(scenario)
        print(f"{scenario.name}: linear bicycle at V = {scenario.speed.initial:g} m/s, "
              f"{scenario.steer.describe()} ({result.info['model']})")
        for row in derivation(scenario):
            value = "-" if row.value is None else f"{row.value:.6g}"
            print(f"  {row.symbol:20s} {value:>14s} {row.unit:12s} {row.quantity}"
                  + (f" ({row.note})" if row.note else ""))
        for line in axle_lines(scenario):  # a car on tyre files or with tyre lag
            print(f"  {line}")
        if not result.info["stable"]:
            print(f"  WARNING: {result.info['warning']}")
        with OutputSet([args.out / f"{scenario.name}_{kind}.csv" for kind in ("linear", "derivation")]):
            linear_csv = result.to_csv(args.out / f"{scenario.name}_linear.csv")
            derivation_csv = write_derivation(scenario, args.out)  # both or neither
        print(f"  -> {linear_csv}, {derivation_csv}", flush=True)
    return EXIT_OK


def tyre_curve_command(args) -> int:
    from ..plotting import save
    from ..plotting.tyres import axle_curve_figure, tyre_curve_figure, tyre_file_figure
    scenario = load_all(args)[0]
    columns = tyre_curve_table(scenario)
    stem = args.out / f"{scenario.name}_tyre_curve"
    meta = {"scenario_name": scenario.name, "tyre_model": scenario.tyres.model,
            "slip_range_deg": TYRE_CURVE_RANGE_DEG, "scenario": scenario.to_mapping()}
    files = [stem.with_suffix(".csv"), stem.with_suffix(".png")]
    on_files = scenario.tyres.model == "tir"  # the files' own curves and load laws too
    file_stem = args.out / f"{scenario.name}_tyre_file"
    if on_files:
        files += [file_stem.with_name(f"{file_stem.name}_slip.csv"),
                  file_stem.with_name(f"{file_stem.name}_load.csv"), file_stem.with_suffix(".png")]
    # the axle characteristics with load transfer: a CoG height and load-sensitive tyres
    on_axles = has_axle_characteristics(scenario)
    axle_stem = args.out / f"{scenario.name}_axle_curve"
    axle_files = [axle_stem.with_suffix(".csv"), axle_stem.with_suffix(".png")]
    files += axle_files if on_axles else []
    with OutputSet(files):  # all or none
        written = [write_columns(files[0], columns, "exu_bicycle tyre curve", meta),
                   save(tyre_curve_figure(columns, scenario), files[1])]
        if on_files:
            slip, loads = slip_table(scenario.tyres), load_table(scenario.tyres)
            written += [write_columns(files[2], slip, "exu_bicycle tyre file: lateral force of "
                                      "one tyre at several loads", meta),
                        write_columns(files[3], loads, "exu_bicycle tyre file: load laws of one "
                                      "tyre", meta),
                        save(tyre_file_figure(slip, loads, scenario), files[4])]
        if on_axles:
            table, limits = axle_curve_table(scenario), axle_limits(scenario)
            axle_meta = {**meta, "slip_range_deg": CURVE_RANGE_DEG, "limit_ay_g": limits}
            written += [write_columns(axle_files[0], table, "exu_bicycle axle characteristics "
                                      "with load transfer", axle_meta),
                        save(axle_curve_figure(table, limits, scenario), axle_files[1])]
    print(f"{scenario.name}: tyre model {scenario.tyres.model}, front and rear over "
          f"+-{TYRE_CURVE_RANGE_DEG:g} deg -> {', '.join(str(p) for p in written)}", flush=True)
    for line in axle_lines(scenario):
        print(f"  {line}", flush=True)
    if on_axles:
        print(f"  limit a_y with load transfer: front {limits['front']:.3f} g, rear "
              f"{limits['rear']:.3f} g", flush=True)
    return EXIT_OK
