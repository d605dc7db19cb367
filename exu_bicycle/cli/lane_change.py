"""The ``lane-change`` command: the ISO 3888-1 double lane change of one car at an entry speed,
and with ``--find-limit`` the highest passing entry speed (bisection through the sweep engine)."""
from __future__ import annotations

import argparse
import time

from ..errors import OptionError, ScenarioError
from ..export.atomic import OutputSet
from ..export.tables import write_path_csv
from ..result import SolverFailure
from ..scenario import load_scenario, parse_overrides
from ..simulate import simulate
from .common import EXIT_FAILURE, EXIT_OK, check_output_directory, derived_error, refuse_set_keys
from .common import parse_speed as common_speed

SET_BY = {"speed.mode": "constant: the entry speed is held", "speed.initial": "--speed",
          "steer.shape": "the lane change", "simulation.end_time": "the course length / --speed"}
"""The scenario keys the command sets itself: a ``--set`` of one is refused, not ignored."""


def parse_speed(text: str) -> float:
    """``"80km/h"``, ``"80 kmh"``, ``"22.2m/s"`` or ``"22.2"`` (m/s) -> m/s, 1 to 150 m/s;
    OptionError (exit 2) otherwise (:func:`exu_bicycle.cli.common.parse_speed`).

    >>> round(parse_speed("72km/h"), 6)
    20.0
    """
    value = common_speed(text, "--speed")
    if not 1.0 <= value <= 150.0:
        raise OptionError("expected 1 to 150 m/s (3.6 to 540 km/h)", key="--speed", value=text)
    return value


def lane_change_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("--speed", required=True, metavar="SPEED",
                         help="entry speed, e.g. 80km/h, 22.2m/s or 22.2 (m/s) (held constant)")
    command.add_argument("--find-limit", action="store_true",
                         help="also find the highest passing entry speed by bisection "
                              "(18-216 km/h, to 0.9 km/h)")


def lane_change_command(args) -> int:
    from ..analysis.manoeuvre_metrics import measure, summary_text
    from ..plotting import save
    from ..plotting.lane_change import lane_change_figure
    from ..study.lane_change import find_limit, lane_change_scenario
    speed = parse_speed(args.speed)
    overrides = parse_overrides(args.overrides)
    refuse_set_keys(overrides, SET_BY, "lane-change")
    steer = {key: value for key, value in overrides.items() if key.startswith("steer.")}
    (path,) = args.scenarios
    base = load_scenario(path, {k: v for k, v in overrides.items() if k not in steer})
    try:  # validated before anything runs; the steer keys are the lane change's
        scenario = lane_change_scenario(base, speed)
        if steer:
            scenario = lane_change_scenario(scenario.updated(steer), speed)
    except ScenarioError as error:
        if error.key in SET_BY:  # a value the entry speed derived
            raise derived_error(error, "--speed", args.speed) from None
        raise error.with_source(str(path)) from None
    check_output_directory(args.out)
    stem = args.out / f"{scenario.name}_lane_change"
    targets = [stem.with_suffix(".csv"), stem.with_suffix(".png"),
               args.out / f"{scenario.name}_lane_change_path.csv"]
    started = time.perf_counter()
    status = EXIT_OK
    with OutputSet(targets):  # checked now, in place together after the run
        try:
            result = simulate(scenario)
        except SolverFailure as failure:
            if failure.result is None:
                raise
            result, status = failure.result, EXIT_FAILURE
        steer = scenario.steer
        metrics = measure(steer, result)
        path = steer.reference_path(scenario)
        files = [result.to_csv(targets[0]), save(lane_change_figure(result, metrics), targets[1]),
                 write_path_csv(targets[2], path.points(),
                                f"ISO 3888-1 centre line the driver follows, vehicle.width = "
                                f"{scenario.vehicle.width:g} m")]
    elapsed = time.perf_counter() - started
    print(f"{scenario.name}: ISO 3888-1 double lane change at {speed * 3.6:.1f} km/h "
          f"({speed:.2f} m/s): {summary_text(steer, metrics)}, max lateral error "
          f"{abs(metrics['max_lateral_error_m']):.3f} m; {elapsed:.2f} s -> "
          + ", ".join(map(str, files)), flush=True)
    if args.find_limit:
        started = time.perf_counter()
        limit, rows = find_limit(scenario)
        elapsed = time.perf_counter() - started
        if limit is None:
            text = f"fails already at {rows[0]['speed.initial'] * 3.6:.1f} km/h"
        else:
            text = f"highest passing entry speed {limit * 3.6:.1f} km/h ({limit:.2f} m/s)"
        print(f"{scenario.name}: {text}; bisection of {len(rows)} "
              f"run{'' if len(rows) == 1 else 's'} through the sweep engine, "
              f"{elapsed:.2f} s", flush=True)
    return status
