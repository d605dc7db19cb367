"""``exu-bicycle steady-state SCENARIO --method constant-radius|constant-steer|constant-speed``:
ISO 4138 steady-state circular driving on the scenario's car (:mod:`exu_bicycle.study.steady_state`)."""
from __future__ import annotations

import argparse

from ..errors import OptionError, ScenarioError
from ..export.atomic import OutputSet
from ..scenario import load_scenario, parse_overrides
from .common import EXIT_OK, check_output_directory, derived_error, parse_speed, refuse_set_keys

_RAMP = {"speed.initial": "--speed-from", "speed.ramp_rate": "--speed-rate",
         "speed.ramp_start": "the method: 3 s", "speed.ramp_end_speed": "--speed-to"}
_ALWAYS = {"speed.mode": "--method", "steer.shape": "--method",
           "simulation.end_time": "1 s after the method's ramp", "name": "<name>_<method>"}
SET_BY = {
    "constant-radius": {**_ALWAYS, **_RAMP, "steer.radius": "--radius"},
    "constant-steer": {**_ALWAYS, **_RAMP, "steer.start": "the method: 1 s",
                       "steer.angle_deg": "--steer-deg"},
    "constant-speed": {**_ALWAYS, "speed.initial": "--speed", "steer.start": "the method: 1 s",
                       "steer.rate_deg_s": "--steer-rate", "steer.angle_deg": "--steer-deg",
                       **{key: "unused at the constant --speed" for key in
                          ("speed.ramp_rate", "speed.ramp_start", "speed.ramp_end_speed")}},
}
"""The scenario keys each method sets itself (key -> the option that sets it): a ``--set`` of
one is refused, not overridden or ignored."""
DERIVED_FROM = {"speed.ramp_end_speed": ("speed_to", "radius"), "speed.initial": ("speed_from", "speed"),
                "speed.ramp_rate": ("speed_rate",), "steer.radius": ("radius",),
                "steer.angle_deg": ("steer_deg",), "steer.rate_deg_s": ("steer_rate",),
                "simulation.end_time": ("speed_rate", "steer_rate", "speed_to", "speed_from",
                                        "steer_deg", "radius", "speed")}
"""The options a refused scenario value may come from, the likeliest first."""


def steady_state_command(args) -> int:
    from ..analysis.steady_state import METHODS
    from ..study.steady_state import (
        OPTION_NAMES,
        MethodOptions,
        method_scenario,
        run_method,
        steady_state_files,
        summary_text,
        write_steady_state,
    )
    if args.method not in METHODS:
        raise OptionError("expected one of " + ", ".join(METHODS), key="--method", value=args.method)
    (path,) = args.scenarios
    scenario = load_scenario(path)
    options = MethodOptions(radius=args.radius, speed_from=parse_speed(args.speed_from, "--speed-from"),
                            speed_to=parse_speed(args.speed_to, "--speed-to"),
                            speed_rate=args.speed_rate, steer_deg=args.steer_deg,
                            steer_rate=args.steer_rate, speed=parse_speed(args.speed, "--speed"))
    overrides = parse_overrides(args.overrides)
    refuse_set_keys(overrides, SET_BY[args.method], f"steady-state --method {args.method}")
    try:  # the method's own run first: a value it refuses came from an option
        method_scenario(scenario, args.method, options)
    except ScenarioError as error:
        given = [name for name in DERIVED_FROM.get(error.key, ()) if getattr(options, name) is not None]
        if not given:  # the scenario's own value
            raise (error if error.source else error.with_source(str(path))) from None
        raise derived_error(error, OPTION_NAMES[given[0]], getattr(options, given[0])) from None
    try:
        run = method_scenario(scenario, args.method, options, overrides)  # validated before it runs
    except ScenarioError as error:  # a --set value, or an option the scenario refuses
        raise (error if error.source else error.with_source(str(path))) from None
    check_output_directory(args.out)
    if args.roll_share is not None:
        return _roll_share(args, scenario, options, overrides, run)
    # write_steady_state's files: checked now, in place together after the run
    with OutputSet(steady_state_files(scenario.name, args.out)):
        state, _ = run_method(scenario, args.method, options, overrides)
        paths = write_steady_state(state, run, scenario.name, args.out)
    print(f"{summary_text(scenario.name, state, run)} -> " + ", ".join(map(str, paths)), flush=True)
    return EXIT_OK


def _roll_share(args, scenario, options, overrides, run) -> int:
    """``--roll-share``: the limit balance per share (:mod:`exu_bicycle.study.roll_share`)."""
    from ..study.roll_share import (
        SHARE_KEY,
        check_balance_car,
        parse_shares,
        roll_share_files,
        roll_share_lines,
        roll_share_table,
        write_roll_share,
    )
    shares = parse_shares(args.roll_share)
    refuse_set_keys(overrides, {SHARE_KEY: "--roll-share"}, "steady-state --roll-share")
    check_balance_car(run)
    with OutputSet(roll_share_files(run.name, args.out)):
        columns, kinds = roll_share_table(scenario, args.method, options, shares, overrides)
        paths = write_roll_share(columns, kinds, run, args.method, args.out)
    print(f"{scenario.name}: ISO 4138 {args.method}, limit against the front roll-stiffness "
          f"share -> " + ", ".join(map(str, paths)), flush=True)
    for line in roll_share_lines(columns, kinds):
        print(f"  {line}", flush=True)
    return EXIT_OK


def steady_state_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("--method", required=True, metavar="METHOD",
                         help="constant-radius, constant-steer or constant-speed")
    command.add_argument("--radius", type=float, default=None, metavar="M",
                         help="constant-radius: circle radius [m] (default 100)")
    command.add_argument("--speed-from", default=None, metavar="SPEED",
                         help="constant-radius/-steer: speed at the start of the ramp, e.g. "
                              "18km/h or 5m/s; a bare number is m/s (default 5 / 3 m/s)")
    command.add_argument("--speed-to", default=None, metavar="SPEED",
                         help="constant-radius/-steer: speed at the end of the ramp, e.g. "
                              "144km/h, 40m/s or 40 (default sqrt(1.2 mu g R) / 40 m/s)")
    command.add_argument("--speed-rate", type=float, default=None, metavar="M_S2",
                         help="constant-radius/-steer: du/dt of the ramp [m/s^2] (default 0.2)")
    command.add_argument("--steer-deg", type=float, default=None, metavar="DEG",
                         help="constant-steer: held road-wheel angle (default 2); constant-speed: "
                              "angle the steer ramp stops at (default 15) [deg]")
    command.add_argument("--steer-rate", type=float, default=None, metavar="DEG_S",
                         help="constant-speed: road-wheel steer rate [deg/s] (default 0.1)")
    command.add_argument("--speed", default=None, metavar="SPEED",
                         help="constant-speed: the constant speed, e.g. 80km/h, 22.22m/s or "
                              "22.22 (m/s) (default 22.22 m/s, 80 km/h)")
    command.add_argument("--roll-share", default=None, metavar="LIST",
                         help="front shares of the roll stiffness, e.g. 0.4,0.5,0.6,0.7: one run "
                              "each, the axles' quasi-static limit a_y beside the run's; writes "
                              "DIR/<name>_<method>_roll_share.csv and .png (needs "
                              "vehicle.cog_height > 0 and tir or magic_formula tyres)")
