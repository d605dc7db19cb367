"""Costs that must not grow with the input (issue 19, item 3): Exudyn's ground graphics with
the run's length, a steer table's symbolic form with its rows, ``modes --vary`` with its
count; and the progress bars of long work.

References: ``numpy.interp`` for the table's symbolic form (an independent implementation);
the cost of one evaluation is compared as a ratio of times in one process (both sizes timed
alike, best of several repeats), which load on the machine scales together.
"""
import math
import time

import numpy as np
import pytest

import exu_bicycle


def _ground(end_time: float, speed: float = 33.3):
    from exu_bicycle.model import graphics
    scenario = exu_bicycle.Scenario().updated({"simulation.end_time": end_time,
                                               "speed.initial": speed})
    return graphics.part_graphics(scenario)["ground"][0]


def test_ground_graphics_do_not_grow_with_the_run():
    """A fixed tile count: 3 s and 3600 s runs draw as many triangles (the 5-m tiles grew to
    800 x 800 and minutes of building); the ground still reaches as far as the car gets at its
    initial speed (bounded at 2 km)."""
    from exu_bicycle.model.graphics import GROUND_TILES
    short, long_run = _ground(3.0), _ground(3600.0)
    assert len(short["triangles"]) == len(long_run["triangles"])
    assert len(long_run["points"]) // 3 <= 4 * (GROUND_TILES + 1) ** 2
    for ground, reach in ((short, 3.0 * 33.3), (long_run, 2000.0)):
        corners = np.asarray(ground["points"], dtype=float).reshape(-1, 3)
        assert corners[:, 0].max() == pytest.approx(reach, rel=1e-9)
        assert corners[:, 1].min() == pytest.approx(-reach, rel=1e-9)


def _table(rows: int):
    """A non-uniform table with flat parts and a jump in slope: (times, angles) [s, rad]."""
    rng = np.random.default_rng(rows)
    times = np.cumsum(rng.uniform(0.001, 0.01, rows))
    angles = np.radians(3.0 * np.sin(7.0 * times))
    angles[rows // 3: rows // 2] = angles[rows // 3]  # flat: zero slope
    return times.tolist(), angles.tolist()


@pytest.mark.parametrize("rows", [2, 3, 17, 1000])
def test_symbolic_table_is_numpy_interp(rows):
    """The symbolic interpolation equals numpy.interp inside, at every row, and clamped
    beyond both ends (to 1e-15 rad: rounding of one segment's formula)."""
    from exu_bicycle.model.engine import exu
    from exu_bicycle.model.forces import SYMBOLIC
    times, angles = _table(rows)
    x = exu.symbolic.Real("table_test_t", 0.0)  # named: a variable
    expression = SYMBOLIC.interp(x, times, angles)
    probes = np.concatenate([[times[0] - 1.0, times[-1] + 1.0], times,
                             np.linspace(times[0] - 0.01, times[-1] + 0.01, 501)])
    got = []
    for probe in probes:
        x.SetValue(float(probe))
        got.append(expression.Evaluate())
    np.testing.assert_allclose(got, np.interp(probes, times, angles), rtol=0, atol=1e-15)


def test_symbolic_table_cost_does_not_grow_per_row():
    """One evaluation of a 4096-row table costs about what an 8-row one does (log2 n
    comparisons and one segment); a form with one term per row costs ~500x. Bar: 10x (the
    bisection's 12 against 3 comparisons plus the call's own cost, measured ~1.3x)."""
    from exu_bicycle.model.engine import exu
    from exu_bicycle.model.forces import SYMBOLIC
    x = exu.symbolic.Real("table_test_t", 0.0)  # named: a variable

    def cost(rows: int) -> float:
        times, angles = _table(rows)
        expression = SYMBOLIC.interp(x, times, angles)
        probes = np.linspace(times[0], times[-1], 400).tolist()
        best = math.inf
        for _ in range(5):
            started = time.perf_counter()
            for probe in probes:
                x.SetValue(probe)
                expression.Evaluate()
            best = min(best, time.perf_counter() - started)
        return best

    small, large = cost(8), cost(4096)
    assert large < 10.0 * small, (small, large)


def _dense_table(tmp_path, rows: int):
    """A scenario steering a 1.2-deg, 0.4-Hz sine sampled in ``rows`` rows over 2.5 s."""
    t = np.linspace(0.0, 2.5, rows)
    lines = "".join(f"{a:.9f},{b:.9f}\n" for a, b in zip(t, 1.2 * np.sin(2 * np.pi * 0.4 * t)))
    (tmp_path / "dense.csv").write_text("time_s,steer_deg\n" + lines)
    (tmp_path / "dense.toml").write_text(
        '[speed]\nmode = "constant"\ninitial = 22.22\n[steer]\nshape = "table"\nstart = 1.0\n'
        'file = "dense.csv"\n[simulation]\nend_time = 5.0\n')
    return exu_bicycle.load_scenario(tmp_path / "dense.toml")


def test_a_dense_table_takes_the_fixed_step(tmp_path):
    """Up to MAX_KNOTS rows the schedule has a knot at every row; beyond, the fixed step (one
    segment); the table's breakpoints are its rows either way (the manoeuvre is the input, the
    schedule decides)."""
    from exu_bicycle.schedule import MAX_KNOTS, fixed_schedule, step_schedule
    coarse = _dense_table(tmp_path, MAX_KNOTS)
    assert sum(segment.knot for segment in step_schedule(coarse)) > 0.9 * MAX_KNOTS
    dense = _dense_table(tmp_path, MAX_KNOTS + 1)
    assert step_schedule(dense) == fixed_schedule(dense)
    assert len(dense.steer.breakpoints()) == MAX_KNOTS + 1
    assert dense.steer.input_end == pytest.approx(3.5)


def test_a_dense_table_matches_the_ode(tmp_path):
    """A 4000-row table at the fixed step against the independent ODE driven by the same
    δ(t) (DOP853, 1e-10): within the manoeuvre suite's 0.05 deg/s bar (the solver's
    discretisation error at h = 0.01 s is 0.001-0.014 deg/s on these inputs)."""
    from scipy.integrate import solve_ivp

    from exu_bicycle.mathops import MATH
    from tests.references.bicycle_ode import right_hand_side
    scenario = _dense_table(tmp_path, 4000)
    result = exu_bicycle.simulate(scenario)
    rhs = right_hand_side(scenario, lambda t: float(scenario.steer.steer_angle(t, MATH)))
    reference = solve_ivp(rhs, (0.0, 5.0), [0.0, 0.0, 0.0, 22.22, 0.0, 0.0], method="DOP853",
                          rtol=1e-10, atol=1e-10, t_eval=result.time, max_step=0.01)
    error = np.abs(result["yaw_rate_deg_s"] - np.degrees(reference.y[5])).max()
    assert np.abs(result["yaw_rate_deg_s"]).max() > 1.0 and error < 0.05, error


# --- modes --vary: bounded, with a progress bar; progress bars on a terminal ----------------

def _on_a_terminal(tmp_path, *args):
    """``python -m exu_bicycle ARGS`` with stderr on a pseudo-terminal (as a user's shell
    has it; stdout to a file): (exit code, stdout, what the terminal showed)."""
    import fcntl
    import os
    import pty
    import struct
    import subprocess
    import sys
    import termios

    from tests.conftest import ROOT
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))  # 120 columns
    with open(tmp_path / "stdout.txt", "w") as stdout:
        process = subprocess.Popen([sys.executable, "-m", "exu_bicycle", *map(str, args)],
                                   cwd=ROOT, stdin=subprocess.DEVNULL, stdout=stdout,
                                   stderr=slave)
    os.close(slave)
    shown = b""
    while True:
        try:
            chunk = os.read(master, 65536)
        except OSError:  # the other end closed (EIO)
            break
        if not chunk:
            break
        shown += chunk
    os.close(master)
    code = process.wait(timeout=600)
    return code, (tmp_path / "stdout.txt").read_text(), shown.decode(errors="replace")


def test_modes_vary_is_bounded(tmp_path, capsys):
    from exu_bicycle.cli import main
    from exu_bicycle.cli.modes import MAX_SPEEDS
    from tests.conftest import SCENARIOS
    code = main(["modes", str(SCENARIOS / "over.toml"), "--out", str(tmp_path / "out"),
                 "--vary", f"speed.initial=10:50:{MAX_SPEEDS + 1}"])
    err = capsys.readouterr().err
    assert code == 2 and f"at most {MAX_SPEEDS}" in err and "--vary" in err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "out").exists()


def test_modes_vary_shows_progress_on_a_terminal(tmp_path):
    from tests.conftest import SCENARIOS
    args = ["modes", SCENARIOS / "over.toml", "--out", tmp_path / "out",
            "--vary", "speed.initial=10:50:3"]
    code, out, shown = _on_a_terminal(tmp_path, *args)
    assert code == 0 and "3/3" in shown and "speed" in shown, shown
    assert out.count("V = ") == 3 and "3/3" not in out
    code, out, shown = _on_a_terminal(tmp_path, *args, "--quiet")
    assert code == 0 and "3/3" not in shown and out.count("V = ") == 3


SHORT = ["--set", "simulation.end_time=3"]


def test_exudyn_solution_shows_progress_and_solves_the_same(tmp_path, cli):
    """The bar's pre-step function only reads the time: the file is the one written without
    it (every row equal; that run in this process)."""
    from tests.conftest import SCENARIOS
    args = ["run", SCENARIOS / "critical.toml", "--set", "simulation.end_time=3",
            "--exudyn-solution"]
    code, _, shown = _on_a_terminal(tmp_path, *args, "--out", tmp_path / "tty")
    assert code == 0 and "Exudyn solution file): 100%" in shown, shown
    assert cli(*args, "--out", tmp_path / "plain").returncode == 0
    rows = [[line for line in (tmp_path / d / "critical_exudyn_solution.txt").read_text().splitlines()
             if not line.startswith("#")] for d in ("tty", "plain")]
    assert len(rows[0]) == 301 and rows[0] == rows[1]


def test_animate_shows_progress_on_a_terminal(tmp_path):
    from tests.conftest import SCENARIOS
    code, _, shown = _on_a_terminal(tmp_path, "animate", SCENARIOS / "critical.toml", "--out",
                                    tmp_path, *SHORT, "--fps", "10")
    assert code == 0 and "critical: 100%" in shown and "31/31" in shown, shown


def test_report_shows_its_stages(monkeypatch, capsys, tmp_path):
    """write_report's bar names each stage and ends at all of them (the stages themselves are
    replaced by stubs: the report's files are tested in test_study_outputs)."""
    from exu_bicycle.study import report
    monkeypatch.setattr(report, "write_animations", lambda c, o: {})
    monkeypatch.setattr(report, "write_frequency_outputs", lambda s, o: ([], []))
    monkeypatch.setattr(report, "steady_state_section", lambda s, o: ([], []))
    monkeypatch.setattr(report, "write_outputs", lambda s, o: ([], []))
    monkeypatch.setattr(report, "render", lambda c, r: "")
    monkeypatch.setattr(report, "frequency_section", lambda s: [])
    monkeypatch.setattr(report, "motion_lines", lambda c, a: [])
    report.write_report([], tmp_path, progress=True)
    err = capsys.readouterr().err
    assert "report: steady states" in err and "5/5" in err, err
    report.write_report([], tmp_path, progress=False)
    assert capsys.readouterr().err == ""
