"""Animation benchmark: how long ``exu-bicycle animate`` takes for the study's 7 s run.

Runs a scenario once (critical.toml by default), writes its result CSV, then times, median of
``--repeat`` each (the solve is not part of it):

- reading the CSV back and checking it (what ``animate RESULT.csv`` does first);
- the GIF at the command's defaults (20 fps, real time: 141 frames) and at the report's
  (10 fps, real time: 71 frames), each with frames, ms a frame and file size;
- the path figure (``<name>_path.png``).

    python -m benchmarks.bench_animate [--repeat 3] [SCENARIO.toml]
"""
from __future__ import annotations

import argparse
import pathlib
import platform
import statistics
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
import exu_bicycle
from exu_bicycle.cli.animate import load_result_csv
from exu_bicycle.plotting import save
from exu_bicycle.plotting.animation import ffmpeg_available, write_animation
from exu_bicycle.plotting.path import path_figure
from exu_bicycle.study.report_motion import REPORT_ANIMATION


def timed(function, repeat):
    """(median seconds, last value) of ``repeat`` calls."""
    times, value = [], None
    for _ in range(repeat):
        started = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - started)
    return statistics.median(times), value


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default=str(ROOT / "scenarios" / "critical.toml"))
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    scenario = exu_bicycle.load_scenario(args.scenario)
    result = exu_bicycle.simulate(scenario)
    print(f"{scenario.name}: {result.time[-1]:g} s run, {len(result)} samples; "
          f"{platform.machine()}, Python {platform.python_version()}, "
          f"ffmpeg {'on' if ffmpeg_available() else 'not on'} the PATH (GIF only timed)")
    with tempfile.TemporaryDirectory() as scratch:
        out = pathlib.Path(scratch)
        csv = result.to_csv(out / f"{scenario.name}.csv")
        seconds, _ = timed(lambda: load_result_csv(csv), args.repeat)
        print(f"  read + check the CSV            {1e3 * seconds:8.1f} ms")
        for label, options in (("animate (20 fps, x1)", {"fps": 20, "speed_up": 1.0}),
                               (f"report  ({REPORT_ANIMATION['fps']:g} fps, "
                                f"x{REPORT_ANIMATION['speed_up']:g})", REPORT_ANIMATION)):
            gif = out / "animation.gif"
            seconds, (paths, plan) = timed(lambda gif=gif, options=options:
                                           write_animation(result, gif, mp4=False, **options),
                                           args.repeat)
            print(f"  GIF {label:28s} {seconds:8.2f} s  {len(plan):4d} frames  "
                  f"{1e3 * seconds / len(plan):6.1f} ms/frame  {gif.stat().st_size / 1e6:5.2f} MB")
        seconds, _ = timed(lambda: save(path_figure(result), out / "path.png"), args.repeat)
        print(f"  path figure                     {1e3 * seconds:8.1f} ms")


if __name__ == "__main__":
    main()
