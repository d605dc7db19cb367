"""The ``frequency`` command: the multibody car's frequency response (chirp, stepped sine or
pulse) beside the linear theory's, with the ISO 7401 frequency characteristic values."""
from __future__ import annotations

import argparse
import sys

from ..errors import ScenarioError
from ..export.atomic import OutputSet
from .common import EXIT_OK, check_output_directory, check_workers, derived_error, load_all


def frequency_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("--method", default="chirp", choices=("chirp", "stepped", "pulse"),
                         help="chirp: H1 of the scenario's swept sine (one run); pulse: H1 of "
                              "its pulse (one short run); stepped: one sine run per frequency, "
                              "fitted (exact; default frequencies from the swept sine's band)")
    command.add_argument("--frequencies", default=None, metavar="F1,F2,...",
                         help="stepped-sine frequencies [Hz] (only with --method stepped)")
    command.add_argument("--workers", type=int, default=None, metavar="N",
                         help="local worker processes for the stepped sine (default: all cores)")
    command.add_argument("--quiet", action="store_true", help="no progress bar")


def _check_stepped(scenario, frequencies, args) -> None:
    """Every stepped-sine run validated before anything runs; a value the frequencies derived
    (a run's length from the lowest one) names ``--frequencies``."""
    from ..study.frequency import stepped_base, stepped_frequencies, stepped_length
    grid = stepped_frequencies(scenario, frequencies)
    try:
        for frequency in grid:
            stepped_base(scenario, frequency, stepped_length(grid))
    except ScenarioError as error:
        if frequencies is None:
            raise error.with_source(str(args.scenarios[0])) from None
        raise derived_error(error, "--frequencies", args.frequencies) from None


def frequency_command(args) -> int:
    from ..study.frequency import (
        check_method,
        frequency_files,
        parse_frequencies,
        run_frequency,
        summary_text,
        write_frequency,
    )
    frequencies = parse_frequencies(args.frequencies)
    check_workers(args.workers)
    (scenario,) = load_all(args, make_out=False)
    check_method(scenario, args.method, frequencies)  # before anything runs
    if args.method == "stepped":
        _check_stepped(scenario, frequencies, args)
    check_output_directory(args.out)
    if scenario.speed.mode != "constant":
        print(f"exu-bicycle: note: speed.mode is {scenario.speed.mode}: the theory runs at "
              "speed.initial, the multibody car at the speed its mode gives; add --set "
              "speed.mode=constant to compare like with like", file=sys.stderr)
    progress = not args.quiet and sys.stderr.isatty()
    with OutputSet(frequency_files(scenario.name, args.out)):  # checked now, in place together
        if args.method == "stepped":
            from ..study.frequency import stepped_frequencies
            from ..sweeps.executors import open_engine
            tasks = len(stepped_frequencies(scenario, frequencies))
            with open_engine("local", args.workers, tasks=tasks) as engine:
                study = run_frequency(scenario, "stepped", frequencies, engine.executor,
                                      engine.workers, args.out, progress)
        else:
            study = run_frequency(scenario, args.method)
        paths = write_frequency(study, args.out)
    print(f"{summary_text(study)} -> " + ", ".join(map(str, paths)), flush=True)
    return EXIT_OK
