"""Seeing the car move: the top-view animation (``animate``), the path figure of ``compare`` and
``report``, and Exudyn's own solution file (``run --exudyn-solution``, ``replay``).

The runs are short (3 s: the study's 5 deg step at 2 s and one second of the turn) and the GIFs
small (16 frames) to keep the file cheap; one 7 s run with a spin draws 8 frames."""
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import exu_bicycle
from exu_bicycle.cli import main
from exu_bicycle.export.tables import columns_text, csv_text
from tests.conftest import ROOT, SCENARIOS

SHORT = {"simulation.end_time": 3.0}
SHORT_ARGS = ["--set", "simulation.end_time=3.0"]
FRAME_SIZE = (640, 360)  # the documented frame size (plotting.animation: 8 x 4.5 in at 80 dpi)


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """critical.toml for 3 s through ``run`` (CSV) and ``run --exudyn-solution``."""
    out = tmp_path_factory.mktemp("run")
    assert main(["run", str(SCENARIOS / "critical.toml"), "--out", str(out), *SHORT_ARGS,
                 "--exudyn-solution"]) == 0
    return out, exu_bicycle.read_csv(out / "critical.csv")


def _frames(path):
    """Every frame of a GIF as an RGB array, and each frame's duration [ms]."""
    image = Image.open(path)
    frames, durations = [], []
    for k in range(image.n_frames):
        image.seek(k)
        durations.append(image.info["duration"])
        frames.append(np.asarray(image.convert("RGB"), dtype=int))
    return frames, durations


def _blue_dot(frame):
    """Centre (column, row) of the overview's current-position dot: matplotlib's C0 blue
    (31, 119, 180) in the top-right panel (right of 62 % of the width, above half the height)."""
    height, width, _ = frame.shape
    panel = frame[: height // 2, int(0.62 * width):]
    rows, cols = np.nonzero(np.abs(panel - (31, 119, 180)).sum(axis=2) < 60)
    assert rows.size, "no position dot in the overview"
    return cols.mean() + int(0.62 * width), rows.mean()


@pytest.mark.parametrize("fps, speed_up", [(10, 2.0), (25, 5.0)])
def test_gif_from_the_result_csv_has_the_requested_timing(short_run, tmp_path, capsys, fps, speed_up):
    out, result = short_run
    assert main(["animate", str(out / "critical.csv"), "--out", str(tmp_path), "--fps", str(fps),
                 "--speed-up", str(speed_up)]) == 0
    frames, durations = _frames(tmp_path / "critical.gif")
    # frame k shows t = k X / f: floor(T f / X) + 1 frames for T = 3 s (16 for both cases)
    assert len(frames) == math.floor(3.0 * fps / speed_up + 1e-9) + 1 == 16
    assert all(f.shape[:2] == FRAME_SIZE[::-1] for f in frames)
    # a GIF stores 1/100 s: 1000 / f ms exactly at 10 and 25 fps
    assert durations == [1000 / fps] * len(frames)
    # played back: (frames - 1) / f seconds of animation cover the 3 s run X times faster
    assert (len(frames) - 1) / fps * speed_up == pytest.approx(3.0)
    first, last = frames[0], frames[-1]
    assert np.any(first != last)
    # where the car moved: the overview's dot went forward (+x: right) and, turning left
    # after the step, up (+y: smaller rows)
    (x0, y0), (x1, y1) = _blue_dot(first), _blue_dot(last)
    assert result["x_m"][-1] > 90.0 and result["y_m"][-1] > 5.0  # 3 s at 33 m/s, 1 s of the turn
    assert x1 > x0 + 50 and y1 < y0 - 2
    assert "16 frames" in capsys.readouterr().out
    assert not list(tmp_path.glob(".*"))  # no temporary left behind


def test_a_spin_is_marked_and_long_runs_skip_frames(tmp_path):
    """tyre_mf.toml spins at 5.02 s (physics.spin). With at most 8 frames at 10 fps, ×1: one
    frame in 10 is kept (t = 0, 1, ..., 7 s), each shown 1 s, so the GIF still plays in real
    time; the spin text (C3 red, bottom of the car view) appears from t = 6 s on."""
    from exu_bicycle.plotting.animation import write_animation
    result = exu_bicycle.simulate(exu_bicycle.load_scenario(SCENARIOS / "tyre_mf.toml"))
    assert result.info["spin_time_s"] == pytest.approx(5.02)
    paths, plan = write_animation(result, tmp_path / "mf.gif", fps=10, speed_up=1.0, max_frames=8,
                                  mp4=False)
    assert plan.skip == 10 and len(plan) == 8
    frames, durations = _frames(paths[0])
    assert len(frames) == 8 and durations == [1000] * 8
    assert (len(frames) - 1) * durations[0] / 1000 == pytest.approx(result.time[-1])

    def red_in_the_spin_corner(frame):
        height, width, _ = frame.shape
        corner = frame[int(0.8 * height):int(0.9 * height), int(0.3 * width):int(0.55 * width)]
        return int((np.abs(corner - (214, 39, 40)).sum(axis=2) < 60).sum())
    counts = [red_in_the_spin_corner(f) for f in frames]
    assert counts[:6] == [0] * 6 and min(counts[6:]) > 50, counts


def test_frame_plan_keeps_long_runs_under_the_limit():
    """A 3600 s run at 20 fps, ×1 would be 72001 frames: skipping keeps MAX_FRAMES or fewer and
    the playback speed (frames × duration = run time)."""
    from exu_bicycle.plotting.animation import MAX_FRAMES, frame_plan
    time = np.arange(360001) * 0.01
    plan = frame_plan(time, fps=20, speed_up=1.0)
    assert len(plan) <= MAX_FRAMES and plan.skip == math.ceil(72000 / (MAX_FRAMES - 1))
    assert (len(plan) - 1) * plan.frame_duration_s == pytest.approx(3600.0, abs=plan.frame_duration_s)
    assert np.all(np.diff(plan.samples) == plan.skip * 5)  # 0.05 s a frame = 5 samples
    short = frame_plan(time[:301], fps=20, speed_up=1.0)
    assert short.skip == 1 and len(short) == 61 and short.frame_duration_s == 0.05


def _old_csv(result, path, drop=(), scenario=True):
    """A result CSV as an older version (or a hand edit) would leave it."""
    columns = {k: v for k, v in result.columns.items() if k not in drop}
    meta = {"scenario": result.scenario.to_mapping()} if scenario else {}
    path.write_text(columns_text(columns, "exu_bicycle result", meta))
    return path


@pytest.mark.parametrize("case, named", [
    ("missing columns", "heading_deg"),
    ("no scenario metadata", "not a result CSV"),
    ("old scenario key", "vehicle.wheel_radius"),
    ("not a CSV", "not a result CSV"),
    ("--set on a CSV", "--set"),
    ("--fps 0", "--fps"),
    ("--speed-up -1", "--speed-up"),
])
def test_bad_inputs_exit_2_with_one_line_and_write_nothing(short_run, tmp_path, capsys, case, named):
    out, result = short_run
    source = tmp_path / "in" / "old.csv"
    source.parent.mkdir()
    options = []
    if case == "missing columns":
        _old_csv(result, source, drop=("heading_deg", "lateral_force_rear_N"))
    elif case == "no scenario metadata":
        _old_csv(result, source, scenario=False)
    elif case == "old scenario key":
        text = csv_text(result).replace('"vehicle": {', '"vehicle": {"wheel_radius": 0.3, ', 1)
        source.write_text(text)
    elif case == "not a CSV":
        source.write_text("time,yaw\nfast,slow\n")
    else:
        source = out / "critical.csv"
        options = {"--set on a CSV": ["--set", "steer.angle_deg=1"], "--fps 0": ["--fps", "0"],
                   "--speed-up -1": ["--speed-up", "-1"]}[case]
    target = tmp_path / "out"
    assert main(["animate", str(source), "--out", str(target), *options]) == 2
    err = capsys.readouterr().err
    assert named in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not target.exists() or not any(target.iterdir())


def test_animate_runs_a_scenario_first(tmp_path, cli):
    args = ["animate", str(SCENARIOS / "critical.toml"), "--out", str(tmp_path), *SHORT_ARGS,
            "--fps", "10", "--speed-up", "3"]
    p = cli(*args)
    assert p.returncode == 0, p.stderr
    assert Image.open(tmp_path / "critical.gif").n_frames == 11  # floor(3 x 10 / 3) + 1
    if shutil.which("ffmpeg"):
        assert (tmp_path / "critical.mp4").stat().st_size > 0
    else:  # a one-line note, the GIF only
        assert "no MP4" in p.stderr and len(p.stderr.strip().splitlines()) == 1
        assert sorted(f.name for f in tmp_path.iterdir()) == ["critical.gif"]


# --- the path figure ----------------------------------------------------------------------------

def test_path_figure_axes(short_run):
    from exu_bicycle.geometry import (
        DRAWING_BODY_WIDTH_M,
        DRAWING_FRONT_OVERHANG_M,
        DRAWING_REAR_OVERHANG_M,
    )
    from exu_bicycle.plotting.path import path_figure
    _, result = short_run
    figure = path_figure(result, spacing=20.0)
    (axes,) = figure.axes
    assert axes.get_aspect() == 1.0  # equal axes
    assert "[m]" in axes.get_xlabel() and "[m]" in axes.get_ylabel()
    (path,) = [line for line in axes.lines if line.get_gid() == "path"]
    assert np.array_equal(path.get_xdata(), result["x_m"]) and np.array_equal(path.get_ydata(), result["y_m"])
    # one outline (and one heading mark) at each 20 m along the path, from the start
    length = np.sum(np.hypot(np.diff(result["x_m"]), np.diff(result["y_m"])))
    outlines = [p for p in axes.patches if p.get_gid() == "outline"]
    assert len(outlines) == int(length // 20.0) + 1 == 6  # 103 m
    assert len([line for line in axes.lines if line.get_gid() == "heading"]) == len(outlines)
    # the first outline, at the start (heading 0): the car to scale, a + b + overhangs long
    vehicle = result.scenario.vehicle
    xy = outlines[0].get_xy()
    assert xy[:, 0].min() == pytest.approx(-vehicle.cog_to_rear_axle - DRAWING_REAR_OVERHANG_M)
    assert xy[:, 0].max() == pytest.approx(vehicle.cog_to_front_axle + DRAWING_FRONT_OVERHANG_M)
    assert np.ptp(xy[:, 1]) == pytest.approx(DRAWING_BODY_WIDTH_M)
    # the last outline sits on the path at the sample where 100 m is first reached
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(result["x_m"]), np.diff(result["y_m"])))])
    k = int(np.argmax(s >= 100.0 - 1e-9))
    ahead = 0.5 * (DRAWING_FRONT_OVERHANG_M + vehicle.cog_to_front_axle - vehicle.cog_to_rear_axle
                   - DRAWING_REAR_OVERHANG_M)  # the body's middle, ahead of the CoG
    psi = math.radians(result["heading_deg"][k])
    assert outlines[-1].get_xy()[:4].mean(axis=0) == pytest.approx(
        [result["x_m"][k] + ahead * math.cos(psi), result["y_m"][k] + ahead * math.sin(psi)], abs=1e-9)
    figure.draw_without_rendering()  # the equal aspect sets the limits at drawing
    x0, x1 = axes.get_xlim()
    y0, y1 = axes.get_ylim()
    assert x0 <= result["x_m"].min() and x1 >= result["x_m"].max()
    assert y0 <= result["y_m"].min() and y1 >= result["y_m"].max()


@pytest.mark.xdist_group("study_report")  # one worker draws the study once
def test_compare_and_report_write_path_figures_and_the_report_links_the_animation(tmp_path,
                                                                                 study_report):
    """One of the study's cars (critical, 3 s): compare writes its path figure; the study's
    report (conftest.study_report: 7 s runs) embeds each car's and links its animation."""
    scenario = str(SCENARIOS / "critical.toml")
    assert main(["compare", scenario, "--out", str(tmp_path / "c"), *SHORT_ARGS]) == 0
    assert Image.open(tmp_path / "c" / "critical_path.png").format == "PNG"
    process, out = study_report
    assert process.returncode == 0, process.stderr
    text = (out / "report.md").read_text()
    for name in ("critical", "under", "over"):
        assert f"![{name} path]({name}_path.png)" in text and f"[{name}.gif]({name}.gif)" in text
        assert Image.open(out / f"{name}_path.png").format == "PNG"
        assert Image.open(out / f"{name}.gif").n_frames == 71  # 10 fps, real time, 7 s


# --- Exudyn's solution file -----------------------------------------------------------------------

def test_exudyn_solution_file_loads_with_one_row_per_output_step(short_run):
    """Exudyn's loader reads it; one row per output step from t = 0; the body's coordinates
    are the CSV's CoG path and heading. The file keeps 10 significant digits (Exudyn's
    ``solution.precision``): over |x| <= 103 m that is <= 1e-7 m of rounding (measured 5e-8 m
    on the 7 s run); 1e-6 m allows 10 times that."""
    from exudyn.utilities import LoadSolutionFile
    out, result = short_run
    solution = LoadSolutionFile(str(out / "critical_exudyn_solution.txt"), verbose=False)
    data = solution["data"]
    assert solution["nRows"] == len(result) == 301
    assert np.allclose(data[:, 0], np.arange(301) * 0.01, rtol=0, atol=1e-12)
    assert solution["columnsExported"][0] == 9  # x, y, yaw of body, front and rear block
    assert np.allclose(data[:, 1], result["x_m"], rtol=0, atol=1e-6)
    assert np.allclose(data[:, 2], result["y_m"], rtol=0, atol=1e-6)
    assert np.allclose(np.degrees(data[:, 3]), result["heading_deg"], rtol=0, atol=1e-6)


def test_graphics_only_draw(short_run):
    """The default model has no graphics; the model with graphics computes the same histories
    bit for bit (so the solution file is the run's)."""
    from exu_bicycle import model
    scenario = exu_bicycle.load_scenario(SCENARIOS / "critical.toml", SHORT)
    plain, drawn = model.build_model(scenario), model.build_model(scenario, graphics=True)
    assert not plain.mbs.GetObject(plain.parts["body"])["Vshow"]
    assert drawn.mbs.GetObject(drawn.parts["body"])["Vshow"]
    a, _ = model.solve(plain)
    b, _ = model.solve(drawn)
    assert all(np.array_equal(a[name], b[name]) for name in a)


def test_replay_without_a_display_fails_with_one_line(short_run):
    out, _ = short_run
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    p = subprocess.run([sys.executable, "-m", "exu_bicycle", "replay", str(SCENARIOS / "critical.toml"),
                        "--out", str(out), *SHORT_ARGS], cwd=ROOT, env=env, capture_output=True,
                       text=True, timeout=60)
    assert p.returncode == 2 and "no display" in p.stderr, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr


def test_replay_hands_the_file_to_the_solution_viewer(short_run, monkeypatch):
    """With Exudyn's viewer replaced by a recorder: it gets the model with graphics and every
    row of the file."""
    import exudyn.interactive

    from exu_bicycle import model
    seen = {}
    monkeypatch.setattr(exudyn.interactive, "SolutionViewer",
                        lambda mbs, solution: seen.update(mbs=mbs, rows=solution["nRows"]))
    out, _ = short_run
    scenario = exu_bicycle.load_scenario(SCENARIOS / "critical.toml", SHORT)
    assert model.replay_solution(scenario, out / "critical_exudyn_solution.txt") == 301
    assert seen["rows"] == 301


def test_the_command_states_the_drawing_modules_limits():
    """The command repeats the frame-rate defaults so that ``--help`` needs no matplotlib."""
    from exu_bicycle.cli import animate
    from exu_bicycle.plotting import animation
    assert (animate.DEFAULT_FPS, animate.MAX_FPS) == (animation.DEFAULT_FPS, animation.MAX_FPS)


def _edited(result, edit):
    """The result CSV's text with ``edit(lines)`` applied to its lines."""
    lines = csv_text(result).splitlines(keepends=True)
    return "".join(edit(lines))


def _data_start(lines):
    return next(i for i, line in enumerate(lines) if not line.startswith("#")) + 1


def _swap_rows(lines):
    i = _data_start(lines) + 5
    lines[i], lines[i + 1] = lines[i + 1], lines[i]
    return lines


def _nan_yaw_rate(lines):
    i = _data_start(lines) + 3
    header = lines[_data_start(lines) - 1].strip().split(",")
    cells = lines[i].rstrip("\n").split(",")
    cells[header.index("yaw_rate_deg_s")] = "nan"
    lines[i] = ",".join(cells) + "\n"
    return lines


BROKEN_CSVS = {  # case -> (the file's text from the run's CSV, what the one line must say)
    "empty": (lambda r: "", "the file is empty"),
    "cut in a row": (lambda r: csv_text(r)[:-40], "fields, the header"),
    "cut in the metadata": (lambda r: csv_text(r)[:csv_text(r).index("# scenario: ") + 60],
                            "metadata 'scenario' is not valid JSON"),
    "another CSV": (lambda r: "point,vehicle.mass\n0,900\n", "no '# scenario: {...}' metadata"),
    "NaN": (lambda r: _edited(r, _nan_yaw_rate), "yaw_rate_deg_s is not a finite number in data row 4"),
    "times out of order": (lambda r: _edited(r, _swap_rows), "time_s does not increase"),
}


@pytest.mark.parametrize("case", sorted(BROKEN_CSVS))
def test_a_broken_result_csv_is_one_line_naming_it(short_run, tmp_path, capsys, case):
    """Truncated, empty, foreign or edited CSVs: exit 2, one line naming the file and what is
    wrong in words (no exception text), nothing written (issue 19, item 8)."""
    _, result = short_run
    text, said = BROKEN_CSVS[case]
    source = tmp_path / "broken.csv"
    source.write_text(text(result))
    target = tmp_path / "out"
    assert main(["animate", str(source), "--out", str(target)]) == 2
    err = capsys.readouterr().err
    assert f"{source}: " in err and said in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    for raw in ("StopIteration", "JSONDecodeError", "inhomogeneous", "ValueError"):
        assert raw not in err
    assert not target.exists() or not any(target.iterdir())


def test_a_speed_up_too_slow_for_a_gif_is_refused(short_run, tmp_path, capsys):
    """--speed-up 1e-6 would make frames longer than a GIF's 655.35 s (its frame delay is a
    16-bit count of 1/100 s): refused before anything is drawn, naming the slowest speed-up
    that fits; that one is accepted by the check."""
    from exu_bicycle.cli.animate import GIF_MAX_FRAME_S
    from exu_bicycle.plotting.animation import frame_plan
    out, result = short_run
    target = tmp_path / "out"
    assert main(["animate", str(out / "critical.csv"), "--out", str(target),
                 "--speed-up", "1e-6"]) == 2
    err = capsys.readouterr().err
    assert "--speed-up = 1e-06" in err and f"at most {GIF_MAX_FRAME_S:g} s" in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not target.exists() or not any(target.iterdir())
    slowest = float(err.rsplit("use at least ", 1)[1])
    for tiny in ("1e-300", "1e-320"):  # frames past any float: still one line
        assert main(["animate", str(out / "critical.csv"), "--out", str(target),
                     "--speed-up", tiny]) == 2
        err = capsys.readouterr().err
        assert f"--speed-up = {float(tiny)!r}" in err and "Traceback" not in err, err
    assert frame_plan(result["time_s"], 20, slowest).frame_duration_s <= GIF_MAX_FRAME_S
    assert frame_plan(result["time_s"], 20, 0.5 * slowest).frame_duration_s > GIF_MAX_FRAME_S


def test_replay_with_a_display_that_does_not_open_fails_with_one_line(short_run):
    """DISPLAY names a display no X server answers on: one line, exit 2, before Exudyn's
    renderer could abort the process (exit 134)."""
    out, _ = short_run
    env = {**{k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"}, "DISPLAY": ":99"}
    p = subprocess.run([sys.executable, "-m", "exu_bicycle", "replay", str(SCENARIOS / "critical.toml"),
                        "--out", str(out), *SHORT_ARGS], cwd=ROOT, env=env, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 2 and "cannot open the X display DISPLAY=':99'" in p.stderr, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
