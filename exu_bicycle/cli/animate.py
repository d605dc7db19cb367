"""``animate``: the top-view animation of a run (:mod:`exu_bicycle.plotting.animation`), from
the result CSV that ``run`` wrote (nothing is run again) or from a scenario (run first);
``replay``: Exudyn's own viewer on the solution file of ``run --exudyn-solution``."""
from __future__ import annotations

import argparse
import pathlib
import sys

from ..errors import InputError, OptionError
from ..export.atomic import check_target
from ..export.tables import read_csv
from ..files import NotRegularFile, check_regular
from ..result import SolverFailure
from ..scenario import load_scenario
from ..simulate import simulate
from .common import EXIT_FAILURE, EXIT_OK, check_output_directory

#: defaults of the options (the plotting module's, repeated here so --help needs no matplotlib)
DEFAULT_FPS, MAX_FPS, DEFAULT_SPEED_UP = 20, 50, 1.0


def animate_arguments(command: argparse.ArgumentParser) -> None:
    for action in command._actions:  # the shared positional also takes result CSVs here
        if action.dest == "scenarios":
            action.metavar, action.help = "RESULT.csv|SCENARIO.toml", (
                "result CSV(s) written by `run` (animated as they are) or scenario file(s) (run first)")
    command.add_argument("--speed-up", type=float, default=DEFAULT_SPEED_UP, metavar="X",
                         help="simulated seconds per second of animation (default: 1, real time)")
    command.add_argument("--fps", type=int, default=DEFAULT_FPS, metavar="N",
                         help=f"frames per second, 1-{MAX_FPS} (default: {DEFAULT_FPS}; a GIF is "
                              "exact at 10, 20, 25, 50)")
    command.add_argument("--quiet", action="store_true", help="no progress bar")


MAX_RESULT_BYTES = 1024 * 1024 * 1024
"""Largest result CSV ``animate`` reads [bytes] (1 GiB: a 3600-s run at 0.001 s, ~3.6 million
rows; :data:`exu_bicycle.plotting.animation.MAX_FRAMES` of them are drawn)."""

GIF_MAX_FRAME_S = 655.35
"""Longest frame a GIF can hold [s]: its frame delay is a 16-bit count of 1/100 s."""


def load_result_csv(path: pathlib.Path):
    """A result CSV written by ``run`` (or :meth:`Result.to_csv`), checked for what the
    animation needs; raises :class:`InputError` (one line naming the file and what is wrong)
    if it is not one, is truncated, comes from an older version without those columns, has
    fewer than two rows, non-finite values in the animated columns, or times that do not
    run evenly from 0."""
    import numpy as np

    from ..plotting.animation import NEEDED
    source = str(path)
    try:
        check_regular(path)  # a FIFO would block the reader
        size = path.stat().st_size
        if size > MAX_RESULT_BYTES:
            raise InputError(f"{size / 2 ** 20:.0f} MiB: larger than the "
                             f"{MAX_RESULT_BYTES // 2 ** 30} GiB a result CSV may be here",
                             source=source)
        result = read_csv(path)
    except NotRegularFile as error:
        raise InputError(f"not a result CSV: it {error.strerror}", source=source) from None
    except OSError as error:
        raise InputError(f"cannot read the result CSV ({error.strerror or error})",
                         source=source) from None
    except InputError as error:  # its scenario metadata no longer validates
        if error.source == source:
            raise
        raise InputError(f"the scenario in its metadata is not valid for this version "
                         f"({error}); run the scenario again", source=source) from None
    except (KeyError, ValueError, StopIteration, UnicodeDecodeError, TypeError,
            AttributeError):
        raise InputError(f"not a result CSV of exu-bicycle run: {_what_is_wrong(path)}",
                         source=source) from None
    missing = [name for name in NEEDED if name not in result.columns]
    if missing:
        raise InputError(f"missing column(s) {', '.join(missing)} (a CSV of an older version "
                         "or edited); run the scenario again", source=source)
    if len(result) < 2:
        raise InputError(f"{len(result)} row(s): an animation needs at least two samples",
                         source=source)
    for name in NEEDED:
        bad = np.flatnonzero(~np.isfinite(np.asarray(result[name], dtype=float)))
        if bad.size:
            raise InputError(f"{name} is not a finite number in data row {bad[0] + 1} "
                             f"({result[name][bad[0]]!r}; {bad.size} such rows)", source=source)
    problem = _time_problem(np.asarray(result["time_s"], dtype=float))
    if problem:
        raise InputError(problem, source=source)
    return result


def _time_problem(time) -> str | None:
    """Why ``time_s`` is not the even grid from 0 a run writes (None: it is)."""
    import numpy as np
    if abs(time[0]) > 1e-9:
        return f"time_s starts at {time[0]:g} s, not 0"
    steps = np.diff(time)
    back = np.flatnonzero(~(steps > 0.0))
    if back.size:
        i = int(back[0])
        return f"time_s does not increase (data rows {i + 1}-{i + 2}: {time[i]:g}, {time[i + 1]:g} s)"
    step = steps[0]
    uneven = np.flatnonzero(np.abs(steps - step) > 1e-6 * step)
    if uneven.size:
        i = int(uneven[0])
        return (f"time_s is not evenly spaced (data rows {i + 1}-{i + 2}: {time[i]:g}, "
                f"{time[i + 1]:g} s; the step is {step:g} s)")
    return None


def _what_is_wrong(path: pathlib.Path) -> str:
    """What in a file that :func:`exu_bicycle.export.tables.read_csv` refused is not a result
    CSV, in words (the first problem found)."""
    import csv
    import json
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        return "it is not UTF-8 text"
    if not text.strip():
        return "the file is empty"
    scenario, header, width = False, None, 0
    for number, line in enumerate(text.splitlines(), start=1):
        if line.startswith("#"):
            key, sep, value = line[1:].strip().partition(": ")
            if sep:
                try:
                    parsed = json.loads(value)
                except ValueError:
                    return f"line {number}: metadata '{key}' is not valid JSON (cut short or edited)"
                scenario = scenario or (key == "scenario" and isinstance(parsed, dict))
            continue
        if not scenario:
            return f"no '# scenario: {{...}}' metadata line before the data (line {number})"
        cells = next(csv.reader([line]), [])
        if header is None:
            header, width = cells, len(cells)
            continue
        if len(cells) != width:
            return (f"line {number} has {len(cells)} fields, the header {width} (the file is "
                    "cut short or edited)")
        for name, cell in zip(header, cells):
            try:
                float(cell)
            except ValueError:
                return f"line {number}: {name} = {cell!r} is not a number"
    if not scenario:
        return "no '# scenario: {...}' metadata line"
    if header is None:
        return "no header line after the metadata"
    return "its metadata do not describe a scenario"


def _inputs(args) -> list[tuple[str, object]]:
    """(output name, Result or Scenario) of each input, all validated before anything runs."""
    csvs = [path for path in args.scenarios if path.suffix.lower() == ".csv"]
    if csvs and args.overrides:
        raise OptionError("applies to scenarios, not to a result CSV (it is animated as it was "
                          "run)", key="--set", value=args.overrides[0])
    inputs, seen = [], {}
    for path in args.scenarios:
        if path.suffix.lower() == ".csv":
            item = load_result_csv(path)
            name = path.stem
        else:
            item = load_scenario(path, args.overrides)
            name = item.name
        if name in seen:
            raise OptionError(f"gives the same output name as {seen[name]}; the animations would "
                              "overwrite each other", key="input", value=str(path))
        seen[name] = path
        inputs.append((name, item))
    return inputs


def animate_command(args) -> int:
    if not 1 <= args.fps <= MAX_FPS:
        raise OptionError(f"expected whole frames per second from 1 to {MAX_FPS}", key="--fps",
                          value=args.fps)
    if not args.speed_up > 0.0 or args.speed_up == float("inf"):
        raise OptionError("expected a positive, finite speed-up", key="--speed-up",
                          value=args.speed_up)
    inputs = _inputs(args)
    check_output_directory(args.out)
    from ..plotting.animation import MAX_FRAMES, ffmpeg_available
    for name, item in inputs:
        check_target(args.out / f"{name}.gif")
        _check_frame_length(name, item, args.fps, args.speed_up)
    if not ffmpeg_available():
        print("exu-bicycle: note: ffmpeg is not on the PATH: GIF only, no MP4", file=sys.stderr,
              flush=True)
    status = EXIT_OK
    for name, item in inputs:
        if not hasattr(item, "columns"):  # a scenario: run it first
            try:
                item = simulate(item)
            except SolverFailure as failure:
                print(f"exu-bicycle: error: {failure}; nothing animated", file=sys.stderr, flush=True)
                status = EXIT_FAILURE
                continue
        paths, plan = _animate_one(item, args.out / f"{name}.gif", args, name)
        rate = 1.0 / plan.frame_duration_s
        skipped = (f", frame skipping: 1 frame in {plan.skip} kept (at most {MAX_FRAMES})"
                   if plan.skip > 1 else "")
        print(f"{name}: {len(plan)} frames at {rate:g} fps, x{args.speed_up:g} real time "
              f"({len(plan) * plan.frame_duration_s:.1f} s){skipped} -> "
              + ", ".join(map(str, paths)), flush=True)
    return status


def _animate_one(result, gif: pathlib.Path, args, name: str):
    """:func:`exu_bicycle.plotting.animation.write_animation` with a tqdm bar of the frames on
    stderr (on a terminal, without ``--quiet``)."""
    from tqdm import tqdm

    from ..plotting.animation import ffmpeg_available, frame_plan, write_animation
    frames = len(frame_plan(result["time_s"], args.fps, args.speed_up))
    files = 2 if ffmpeg_available() else 1
    show = not getattr(args, "quiet", False) and sys.stderr.isatty()
    with tqdm(total=frames * files, unit="frame", desc=name, disable=not show, leave=True,
              dynamic_ncols=True, file=sys.stderr) as bar:
        return write_animation(result, gif, args.fps, args.speed_up, progress=bar.update)


def _check_frame_length(name: str, item, fps: int, speed_up: float) -> None:
    """Refuse a speed-up so slow that a frame would last longer than a GIF can hold
    (:data:`GIF_MAX_FRAME_S`): OptionError naming ``--speed-up`` and the slowest it allows."""
    import math

    import numpy as np

    from ..plotting.animation import MAX_FRAMES, frame_plan
    end = (float(item["time_s"][-1]) if hasattr(item, "columns")
           else item.simulation.end_time)
    shortest = end / (speed_up * (MAX_FRAMES - 1))  # a frame lasts at least this [s]
    if shortest <= GIF_MAX_FRAME_S:  # then the plan is finite: its own frame length decides
        length = frame_plan(np.array([0.0, end]), fps, speed_up).frame_duration_s
        if length <= GIF_MAX_FRAME_S:
            return
    else:
        length = shortest
    slowest = end / ((MAX_FRAMES - 1) * math.floor(GIF_MAX_FRAME_S * fps) / fps)
    digits = 10.0 ** (math.floor(math.log10(slowest)) - 1)
    frames = f"frames of {length:.4g} s" if math.isfinite(length) else "frames beyond 1e308 s"
    raise OptionError(f"{frames} for the {end:g}-s run of {name}; "
                      f"a GIF frame lasts at most {GIF_MAX_FRAME_S:g} s: use at least "
                      f"{math.ceil(slowest / digits) * digits:.2g}", key="--speed-up",
                      value=speed_up)


def display_problem() -> str | None:
    """Why no window can open here (None: it can). On Linux and the BSDs a window needs an X
    display (``DISPLAY``, opened here with Xlib's ``XOpenDisplay`` through ctypes, as Exudyn's
    GLFW renderer will) or a Wayland socket (``WAYLAND_DISPLAY`` in ``XDG_RUNTIME_DIR``);
    without one Exudyn's renderer aborts the whole process (exit 134), so the command refuses
    first. Other systems have a desktop."""
    import os
    if not sys.platform.startswith(("linux", "freebsd", "openbsd", "netbsd")):
        return None
    hint = "Exudyn's SolutionViewer needs a window; use `exu-bicycle animate` for a GIF instead"
    display, wayland = os.environ.get("DISPLAY"), os.environ.get("WAYLAND_DISPLAY")
    if not (display or wayland):
        return f"no display (DISPLAY and WAYLAND_DISPLAY are not set): {hint}"
    if display:
        problem = _x_display_problem(display)
        if problem is None:
            return None
        if not wayland:
            return f"{problem}: {hint}"
    socket = pathlib.Path(os.environ.get("XDG_RUNTIME_DIR", "")) / wayland
    if socket.is_socket():
        return None
    return f"cannot open the Wayland display {wayland!r} (no socket {socket}): {hint}"


def _x_display_problem(display: str) -> str | None:
    """Why the X display cannot be opened (None: it opens; it is closed again)."""
    import ctypes
    import ctypes.util
    name = ctypes.util.find_library("X11")
    if name is None:
        return f"cannot open the X display DISPLAY={display!r} (no libX11 on this system)"
    try:
        xlib = ctypes.CDLL(name)
    except OSError as error:
        return f"cannot open the X display DISPLAY={display!r} ({error})"
    xlib.XOpenDisplay.restype = ctypes.c_void_p
    xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    connection = xlib.XOpenDisplay(display.encode())
    if not connection:
        return f"cannot open the X display DISPLAY={display!r} (no X server answers there)"
    xlib.XCloseDisplay(connection)
    return None


def replay_command(args) -> int:
    (path,) = args.scenarios
    scenario = load_scenario(path, args.overrides)
    solution = args.out / f"{scenario.name}_exudyn_solution.txt"
    if not solution.is_file():
        raise InputError("no such file; write it with `exu-bicycle run SCENARIO "
                         "--exudyn-solution` (same --out and --set)", source=str(solution))
    problem = display_problem()
    if problem:
        raise OptionError(problem)
    from ..model import replay_solution
    rows = replay_solution(scenario, solution)
    print(f"{scenario.name}: replayed {rows} rows of {solution}", flush=True)
    return EXIT_OK
