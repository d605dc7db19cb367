"""What the commands share: exit codes, SIGTERM as an interrupt, the scenario arguments, and
the checks made before anything runs (scenarios, ``--out``, ``--workers``)."""
from __future__ import annotations

import argparse
import math
import os
import pathlib
import re

from ..errors import InputError, OptionError, ScenarioError, Terminated
from ..program import EXIT_INTERRUPTED, EXIT_TERMINATED, raise_interrupt  # 130, 143
from ..scenario import load_scenario

EXIT_OK, EXIT_FAILURE, EXIT_INPUT = 0, 1, 2
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE (shell convention)
__all__ = ["EXIT_BROKEN_PIPE", "EXIT_FAILURE", "EXIT_INPUT", "EXIT_INTERRUPTED", "EXIT_OK",
           "EXIT_TERMINATED", "Terminated", "check_output_directory", "check_workers", "load_all",
           "derived_error", "parse_speed", "raise_interrupted", "raise_terminated",
           "refuse_set_keys", "scenario_arguments"]


raise_terminated = raise_interrupted = raise_interrupt
"""The SIGTERM and SIGINT handlers of a running command
(:func:`exu_bicycle.program.raise_interrupt`): note the signal and raise
:class:`Terminated` / KeyboardInterrupt in the main thread (the first signal only)."""


def scenario_arguments(command: argparse.ArgumentParser, many: bool = True) -> None:
    """SCENARIO.toml positional(s), ``--out DIR`` and ``--set`` shared by the commands."""
    command.add_argument("scenarios", nargs="+" if many else 1, type=pathlib.Path,
                         metavar="SCENARIO.toml", help="scenario files" if many else "scenario file")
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


def check_workers(workers: int | None) -> None:
    """Refuse a ``--workers`` count below 1."""
    if workers is not None and workers < 1:
        raise OptionError("expected a worker count >= 1", key="--workers", value=workers)


_SPEED = re.compile(r"\s*([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*(km/h|kmh|m/s)?\s*")


def parse_speed(text: str | None, option: str, bare: str = "m/s", to: str = "m/s") -> float | None:
    """A speed option's value in ``to`` (m/s or km/h), the one syntax of every command:
    ``"80km/h"``, ``"80 kmh"``, ``"22.2m/s"``, or a bare number in ``bare`` (m/s; km/h for
    ``--speed-kmh``); a value already in ``to`` is not converted. None stays None.
    OptionError (exit 2) naming ``option`` otherwise.

    >>> (parse_speed("72km/h", "--speed"), parse_speed("20", "--speed"),
    ...  parse_speed("72", "--speed-kmh", "km/h"))
    (20.0, 20.0, 20.0)
    """
    if text is None:
        return None
    match = _SPEED.fullmatch(str(text))
    if not match:
        raise OptionError("expected a speed: a number with km/h, kmh or m/s, e.g. 80km/h or "
                          f"22.2m/s (a bare number is {bare})", key=option, value=text)
    unit = "km/h" if (match.group(2) or bare) in ("km/h", "kmh") else "m/s"
    value = float(match.group(1))
    if unit != to:
        value = value * 3.6 if to == "km/h" else value / 3.6
    if not (math.isfinite(value) and value > 0.0):
        raise OptionError("expected a positive speed", key=option, value=text)
    return value


def derived_error(error: InputError, option: str, value) -> OptionError:
    """The error of a scenario value an option derived, naming the option (the scenario file
    did not give that value): ``--radius = 1000000.0: gives speed.ramp_end_speed = 3431: ...``."""
    what = f"gives {error.key} = {error.value!r}: " if error.key else ""
    return OptionError(what + error.reason, key=option, value=value)


def refuse_set_keys(overrides: dict, set_by: dict[str, str], command: str) -> None:
    """Refuse a ``--set`` of a key the command itself sets (``set_by``: key -> the option that
    sets it, or a description): it would be overridden or silently ignored."""
    for key, value in overrides.items():
        if key in set_by:
            raise OptionError(f"{key} = {value!r} is set by {command} itself ({set_by[key]})",
                              key="--set", value=f"{key}={value}")
