"""The study's outputs: linear/compare/report commands, their files, and the figures' content."""

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle import plotting
from exu_bicycle.analysis.metrics import StepMetrics
from exu_bicycle.plotting.sweeps import SPUN_MARK_HEIGHT, sweep_figure
from exu_bicycle.plotting.time import overlay_figure, speed_figure, yaw_rate_figure
from exu_bicycle.study.compare import compare
from tests.conftest import SCENARIOS
from tests.conftest import csv_rows as rows

STUDY_FILES = [SCENARIOS / f"{n}.toml" for n in ("critical", "under", "over")]


def test_linear_command_writes_derivation_and_response(tmp_path, cli):
    p = cli("linear", *STUDY_FILES, "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    assert "zeta" in p.stdout and "omega_n" in p.stdout
    derivation = {r["symbol"]: r for r in rows(tmp_path / "under_derivation.csv")}
    assert list(rows(tmp_path / "under_derivation.csv")[0]) == ["quantity", "symbol", "value", "unit"]
    assert round(float(derivation["zeta"]["value"]), 2) == 0.65
    assert derivation["r_inf"]["unit"] == "rad/s"
    assert derivation["omega_d"]["value"] != "" and derivation["f"]["value"] == ""
    assert "critical_speed" in {r["symbol"] for r in rows(tmp_path / "over_derivation.csv")}
    linear = rows(tmp_path / "critical_linear.csv")
    assert len(linear) == 701 and set(exu_bicycle.COLUMNS) == set(linear[0])


def test_compare_command_writes_metrics_and_figures(tmp_path, cli):
    p = cli("compare", *STUDY_FILES, "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    metrics = rows(tmp_path / "under_metrics.csv")
    assert [r["metric"] for r in metrics] == [*StepMetrics.UNITS, "spun_out", "spin_time_s"]
    assert list(metrics[0]) == ["metric", "multibody", "theory", "unit"]
    by_name = {r["metric"]: r for r in metrics}
    # the theory's overshoot against the exact 2x2 solution (matrix exponential): 0.01 points
    # covers the peak's parabolic refinement between 10 ms samples (measured 1e-4)
    assert float(by_name["overshoot_percent"]["theory"]) == pytest.approx(
        _exact_overshoot(exu_bicycle.load_scenario(SCENARIOS / "under.toml")), abs=0.01)
    assert float(by_name["overshoot_percent"]["multibody"]) == pytest.approx(
        float(by_name["overshoot_percent"]["theory"]), abs=0.5)
    compared = rows(tmp_path / "critical_compare.csv")
    assert len(compared) == 701
    for r in compared[::50]:
        assert float(r["yaw_rate_difference_deg_s"]) == pytest.approx(
            float(r["yaw_rate_multibody_deg_s"]) - float(r["yaw_rate_theory_deg_s"]))
    pngs = sorted(x.name for x in tmp_path.glob("*.png"))
    assert pngs == sorted(["fig2_speed.png", "fig3_yaw_rate_multibody.png", "fig4_yaw_rate_theory.png",
                           "critical_overlay.png", "under_overlay.png", "over_overlay.png",
                           "critical_path.png", "under_path.png", "over_path.png"])
    assert "multibody" in p.stdout and "theory" in p.stdout


def _exact_overshoot(scenario):
    """Overshoot [%] of the linear step response from the matrix exponential and a root of r'."""
    from scipy.optimize import brentq

    from tests.references.state_space import exact_state, state_matrices
    A, b = state_matrices(scenario)
    taus = np.linspace(0.0, 5.0, 501)
    r = exact_state(scenario, taus)[:, 1]
    i = int(np.argmax(r))
    peak_time = brentq(lambda t: (A @ exact_state(scenario, t) + b)[1], taus[i - 1], taus[i + 1])
    r_inf = -np.linalg.solve(A, b)[1]
    return 100.0 * (exact_state(scenario, peak_time)[1] - r_inf) / r_inf


@pytest.mark.xdist_group("study_report")  # one worker draws the study once
def test_report_command_writes_the_study(study_report):
    p, tmp_path = study_report  # the three cars and the CoG sweep, as `make study` runs it
    assert p.returncode == 0, p.stderr
    report = (tmp_path / "report.md").read_text()
    for name in ("fig2_speed.png", "fig3_yaw_rate_multibody.png", "fig4_yaw_rate_theory.png",
                 "critical_overlay.png", "under_overlay.png", "over_overlay.png"):
        assert f"]({name})" in report and (tmp_path / name).exists()
    assert "## Reconciliation" in report
    # the reconciliation table holds this run's numbers: theory = steady gain x steer
    import math

    from exu_bicycle.theory.bicycle import steady_yaw_gain
    for name in ("critical", "under", "over"):
        scenario = exu_bicycle.load_scenario(SCENARIOS / f"{name}.toml")
        theory = math.degrees(steady_yaw_gain(scenario) * scenario.steer.angle)
        assert f"| {name} | 5° | {theory:.2f} |" in report
    for name in ("critical", "under", "over"):
        for suffix in (".csv", ".tab", "_linear.csv", "_derivation.csv", "_compare.csv", "_metrics.csv"):
            assert (tmp_path / f"{name}{suffix}").exists(), name + suffix
    assert not _forbidden(report), _forbidden(report)  # the whole study's text, as for one car


@pytest.mark.parametrize("overrides, expected", [
    (["speed.initial=45"], "past its critical speed (41.4 m/s)"),
    (["steer.angle_deg=0"], "no steer, nothing to reconcile"),
    (["tyres.model=magic_formula"], "magic formula tyres"),
])
def test_report_text_follows_the_numbers(tmp_path, cli, animations_not_drawn, figures_not_rendered,
                                        overrides, expected):
    args = [a for o in overrides for a in ("--set", o)]
    p = cli("report", SCENARIOS / "over.toml", *args, "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    assert expected in (tmp_path / "report.md").read_text()


@pytest.mark.xdist_group("study_report")  # one worker draws the study once
def test_report_with_the_cog_sweep(study_report):
    p, tmp_path = study_report  # the three cars and the CoG sweep, as `make study` runs it
    assert p.returncode == 0, p.stderr
    report = (tmp_path / "report.md").read_text()
    assert "## The CoG curve" in report and "](cog_sweep.png)" in report
    assert "| under | 0.89 |" in report and len(exu_bicycle.read_sweep(tmp_path / "cog_sweep.csv")) == 81


def test_bad_input_for_study_commands_exits_2(tmp_path, cli):
    for command in ("linear", "compare", "report"):
        p = cli(command, SCENARIOS / "critical.toml", "--set", "vehicle.mas=1", "--out", tmp_path / command)
        assert p.returncode == 2 and "vehicle.mas" in p.stderr and "Traceback" not in p.stderr
        assert not (tmp_path / command).exists()


@pytest.fixture(scope="module")
def comparisons():
    return [compare(exu_bicycle.load_scenario(f)) for f in STUDY_FILES]


def _lines(axes):
    return [line for line in axes.get_lines() if len(line.get_xdata()) > 2]


def test_overlay_figure_holds_both_curves(comparisons):
    c = comparisons[1]
    figure = overlay_figure(c.multibody, c.theory, c.damping_ratio, "underdamped")
    top, bottom = figure.axes
    assert "ζ = 0.649" in top.get_title() and "underdamped" in top.get_title()
    assert "[°/s]" in top.get_ylabel() and "[s]" in bottom.get_xlabel()
    lines = _lines(top)
    assert len(lines) == 2
    np.testing.assert_array_equal(lines[0].get_ydata(), c.multibody["yaw_rate_deg_s"])
    np.testing.assert_array_equal(lines[1].get_ydata(), c.theory["yaw_rate_deg_s"])
    labels = [t.get_text() for t in top.get_legend().get_texts()]
    assert any("multibody" in t for t in labels) and any("theory" in t for t in labels)
    np.testing.assert_allclose(_lines(bottom)[0].get_ydata(),
                               c.multibody["yaw_rate_deg_s"] - c.theory["yaw_rate_deg_s"])


def test_study_figures_have_one_line_per_car_and_units(comparisons):
    zetas = {c.scenario.name: c.damping_ratio for c in comparisons}
    speed = speed_figure([c.multibody for c in comparisons], zetas)
    yaw = yaw_rate_figure([c.theory for c in comparisons], "theory", zetas)
    for figure, unit, column in ((speed, "[m/s]", "speed_m_s"), (yaw, "[°/s]", "yaw_rate_deg_s")):
        (axes,) = figure.axes
        assert unit in axes.get_ylabel() and "[s]" in axes.get_xlabel()
        lines = _lines(axes)
        assert len(lines) == 3
        labels = [t.get_text() for t in axes.get_legend().get_texts()]
        assert [l.split(" ")[0] for l in labels] == ["critical", "under", "over"]
        assert any("ζ = 1.69" in l for l in labels)
        source = [c.multibody if figure is speed else c.theory for c in comparisons]
        for line, result in zip(lines, source):
            np.testing.assert_array_equal(line.get_ydata(), result[column])
    # report-quality: drawn at A4 text width
    assert speed.get_size_inches()[0] == pytest.approx(plotting.A4_WIDTH_IN)
    # drawn without pyplot (no window whatever the user's backend; the package sets none)
    assert speed.canvas.manager is None and yaw.canvas.manager is None


# --- a spun car and an unstable one: empty metrics that say why, no nan anywhere ------------------

@pytest.fixture(scope="module")
def spun():
    """tyre_mf.toml: the Magic Formula car's rear breaks away, spun out at 5.02 s."""
    comparison = compare(exu_bicycle.load_scenario(SCENARIOS / "tyre_mf.toml"))
    assert comparison.multibody.info["spin_time_s"] == 5.02
    return comparison


def test_overlay_figure_marks_the_spin(spun):
    figure = overlay_figure(spun.multibody, spun.theory, spun.damping_ratio, "underdamped")
    top = figure.axes[0]
    marks = [line for line in top.get_lines() if list(line.get_xdata()) == [5.02, 5.02]]
    assert len(marks) == 1
    labels = [t.get_text() for t in top.get_legend().get_texts()]
    assert "multibody spun out at 5.02 s" in labels
    assert "spun out at 5.02 s" in top.get_title()


def test_compare_of_a_spun_car_says_when_it_spun(tmp_path, cli, figures_not_rendered):
    p = cli("compare", SCENARIOS / "tyre_mf.toml", "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    with open(tmp_path / "tyre_mf_metrics.csv") as stream:
        comments = [line for line in stream if line.startswith("#")]
    assert any("multibody car spun out at 5.02 s" in line for line in comments), comments
    by_name = {r["metric"]: r for r in rows(tmp_path / "tyre_mf_metrics.csv")}
    assert by_name["spun_out"]["multibody"] == "True" and by_name["spin_time_s"]["multibody"] == "5.02"
    assert by_name["spin_time_s"]["unit"] == "s"
    for name in StepMetrics.UNITS:  # no steady state after a spin: every metric is empty
        assert by_name[name]["multibody"] == "", name
    assert float(by_name["steady_yaw_rate_deg_s"]["theory"]) == pytest.approx(26.42, abs=0.01)
    assert "SPUN OUT at 5.02 s" in p.stdout and "no steady state" in p.stdout
    assert "nan" not in p.stdout


def _forbidden(text):
    """Python's spellings of missing values and booleans, as whole words."""
    import re
    return re.findall(r"\b(nan|NaN|None|True|False|inf)\b", text)


def test_no_nan_none_or_python_booleans_in_texts(tmp_path, monkeypatch, capsys, animations_not_drawn,
                                                figures_not_rendered):
    # an unstable car (over.toml at 60 m/s, past its 41.4 m/s critical speed, spins) and a spun
    # one (tyre_mf.toml) through compare and report: every text a reader sees
    import matplotlib.text

    from exu_bicycle.cli import main
    texts = []
    real_save = plotting.save

    def save(figure, path, *also):
        texts.extend((path.name, t.get_text()) for t in figure.findobj(matplotlib.text.Text))
        return real_save(figure, path, *also)
    monkeypatch.setattr(plotting, "save", save)
    cars = [str(SCENARIOS / "over.toml"), str(SCENARIOS / "tyre_mf.toml")]
    fast = ["--set", "speed.initial=60", "--set", "speed.mode=constant"]
    assert main(["compare", cars[0], *fast, "--out", str(tmp_path / "c")]) == 0
    assert main(["report", *cars, "--set", "speed.mode=constant", "--out", str(tmp_path / "r")]) == 0
    assert main(["report", cars[0], *fast, "--out", str(tmp_path / "u")]) == 0
    out, err = capsys.readouterr()
    assert "unstable (past the critical speed" in out
    assert not _forbidden(out + err), out + err
    bad = [(name, text) for name, text in texts if _forbidden(text)]
    assert not bad, bad
    assert any("unstable (past the critical speed" in text for _, text in texts)
    for report in (tmp_path / "r" / "report.md", tmp_path / "u" / "report.md"):
        assert not _forbidden(report.read_text()), _forbidden(report.read_text())
    for metrics in (tmp_path / "c").glob("*_metrics.csv"):
        comments = "".join(line for line in metrics.read_text().splitlines(True) if line.startswith("#"))
        assert not _forbidden(comments), comments


def test_report_tables_of_a_spun_car(tmp_path):
    from exu_bicycle.study.report import render
    text = render([compare(exu_bicycle.load_scenario(SCENARIOS / "tyre_mf.toml"))], [])
    table = text[text.index("**tyre_mf**"):]
    assert "| steady_yaw_rate_deg_s | — | 26.42 | deg/s |" in table
    assert "| yaw_gain_1_s | — |" in table and "| overshoot_percent | — |" in table
    assert "spun out at 5.02 s" in table and "4247" not in table


def test_sweep_table_and_plot_of_spun_points():
    import pathlib

    from exu_bicycle.study.report_sweep import SweepSection, sweep_lines
    base = exu_bicycle.load_scenario(SCENARIOS / "over.toml", {"speed.mode": "constant",
                                                               "speed.initial": 38.0})
    rows = exu_bicycle.sweep(base, {"steer.angle_deg": [0.5, 2.0, 5.0]})
    assert [r["spun_out"] for r in rows] == [False, False, True]
    section = SweepSection(rows, "steer.angle_deg", {"small": 0.5, "large": 5.0},
                           pathlib.Path("s.png"), pathlib.Path("s.csv"), base)
    lines = "\n".join(sweep_lines(section))
    assert "| small | 0.5 |" in lines and lines.count("| no |") == 1 and lines.count("| yes |") == 1
    assert not _forbidden(lines), lines
    figure = sweep_figure(rows, "steer.angle_deg")
    for ax in figure.axes[1:]:  # the multibody panels: gain, overshoot, response time
        spun = [line for line in ax.get_lines() if line.get_label() == "multibody, spun out"]
        assert len(spun) == 1 and list(spun[0].get_xdata()) == [5.0]
        # a cross at the foot of the panel, in axes coordinates: it does not scale the axis
        assert list(spun[0].get_ydata()) == [SPUN_MARK_HEIGHT]
        assert spun[0].get_transform() != ax.transData
        calm = [line for line in ax.get_lines() if line.get_label() == "multibody"][0]
        values = np.asarray(calm.get_ydata(), dtype=float)
        low, high = ax.get_ylim()
        assert high < 10 * max(np.nanmax(np.abs(values)), 1.0)


def test_compare_with_a_figure_in_the_way_is_one_line(tmp_path, cli):
    (tmp_path / "under_overlay.png").mkdir()
    p = cli("compare", SCENARIOS / "under.toml", "--out", tmp_path, "--set", "simulation.end_time=2.5")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines() == [
        f"exu-bicycle: error: cannot write {tmp_path / 'under_overlay.png'}: Is a directory"]


def test_report_car_table_has_no_r_inf_for_inputs_that_return():
    """r∞ = C2 δ / k at the held steer (the step car); empty (—) for the table, the lane
    change and the path, which return to straight ahead (issue 19, item 7)."""
    import math
    from types import SimpleNamespace

    from exu_bicycle.study.report import _cars_section
    from exu_bicycle.theory.bicycle import yaw_equation
    from tests.conftest import SCENARIOS
    names = ["critical", "table", "sine", "double_lane_change"]
    cars = [SimpleNamespace(scenario=exu_bicycle.load_scenario(SCENARIOS / f"{n}.toml"))
            for n in names]
    lines = _cars_section(cars)
    cells = {line.split("|")[1].strip(): line.split("|")[9].strip()
             for line in lines if line.startswith("| ") and not line.startswith("| car")}
    critical = cars[0].scenario
    eq = yaw_equation(critical)
    assert float(cells["critical"]) == pytest.approx(
        math.degrees(eq.C2 * critical.steer.angle / eq.stiffness), rel=1e-3)
    for name in names[1:]:
        assert cells[cars[names.index(name)].scenario.name] == "—", (name, cells)
    assert any("returns to straight ahead" in line for line in lines)
