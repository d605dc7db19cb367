"""What the commands share: exit codes, SIGTERM as an interrupt, the scenario arguments, and
the checks made before anything runs (scenarios, ``--out``, ``--workers``)."""
from __future__ import annotations

import argparse
import os
import pathlib

from ..errors import OptionError, ScenarioError, Terminated
from ..program import EXIT_INTERRUPTED, EXIT_TERMINATED, raise_interrupt  # 130, 143
from ..scenario import load_scenario

EXIT_OK, EXIT_FAILURE, EXIT_INPUT = 0, 1, 2
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE (shell convention)
__all__ = ["EXIT_BROKEN_PIPE", "EXIT_FAILURE", "EXIT_INPUT", "EXIT_INTERRUPTED", "EXIT_OK",
           "EXIT_TERMINATED", "Terminated", "check_output_directory", "check_workers", "load_all",
           "raise_interrupted", "raise_terminated", "scenario_arguments"]


def raise_terminated(signum, frame):
    """The SIGTERM handler of a running command (:func:`exu_bicycle.program.raise_interrupt`):
    note it and raise :class:`Terminated` in the main thread (the first signal only)."""
    raise_interrupt(signum, frame)


def raise_interrupted(signum, frame):
    """The SIGINT handler (Ctrl-C) of a running command: note it and raise KeyboardInterrupt,
    as Python's own (the first signal only)."""
    raise_interrupt(signum, frame)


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


def check_workers(workers: int | None) -> None:
    """Refuse a ``--workers`` count below 1."""
    if workers is not None and workers < 1:
        raise OptionError("expected a worker count >= 1", key="--workers", value=workers)
