"""The ``tyre-curve`` command and the spin / solver-failure reporting of ``run``."""
import csv
import math

import numpy as np
import pytest

from exu_bicycle import load_scenario
from exu_bicycle.cli import main
from tests.conftest import SCENARIOS
from tests.references.bicycle_ode import axle_force
from tests.test_cli import _assert_clean_failure

CURVE_COLUMNS = ["slip_angle_deg", "linear_front_N", "linear_rear_N", "report_front_N",
                 "report_rear_N", "magic_formula_front_N", "magic_formula_rear_N"]


def _read(path):
    with open(path) as stream:
        lines = stream.read().splitlines()
    meta = [line for line in lines if line.startswith("#")]
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    return meta, rows


def test_tyre_curve_writes_csv_and_png(tmp_path, cli):
    p = cli("tyre-curve", SCENARIOS / "tyre_mf.toml", "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("tyre_mf: tyre model magic_formula")
    assert sorted(x.name for x in tmp_path.iterdir()) == [
        "tyre_mf_tyre_curve.csv", "tyre_mf_tyre_curve.png"]
    assert (tmp_path / "tyre_mf_tyre_curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    meta, rows = _read(tmp_path / "tyre_mf_tyre_curve.csv")
    assert '# tyre_model: "magic_formula"' in meta
    assert list(rows[0]) == CURVE_COLUMNS
    slip = np.array([float(r["slip_angle_deg"]) for r in rows])
    assert slip[0] == -12.0 and slip[-1] == 12.0 and np.all(np.diff(slip) > 0)
    # every force against the ODE module's own tyre laws
    scenario = load_scenario(SCENARIOS / "tyre_mf.toml")
    for model in ("linear", "report", "magic_formula"):
        car = scenario.updated({"tyres.model": model})
        for axle in ("front", "rear"):
            expected = [axle_force(car, axle == "front", math.radians(s)) for s in slip]
            got = [float(r[f"{model}_{axle}_N"]) for r in rows]
            np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-9)


def test_tyre_curve_bad_input_exits_2_and_writes_nothing(tmp_path, cli):
    p = cli("tyre-curve", SCENARIOS / "tyre.toml", "--out", tmp_path / "out",
            "--set", "tyres.shape_factor=0.5")
    _assert_clean_failure(p, "tyres.shape_factor", "0.5")
    assert not (tmp_path / "out").exists()
    p = cli("tyre-curve", SCENARIOS / "tyre.toml", SCENARIOS / "under.toml")
    assert p.returncode == 2 and "unrecognized arguments" in p.stderr


@pytest.mark.parametrize("stem", ["tyre", "tyre_mf"])
def test_tyre_curve_figure_shows_the_scenario_model_bold(stem):
    from exu_bicycle.physics.tyres import tyre_curve_table
    from exu_bicycle.plotting.tyres import tyre_curve_figure
    scenario = load_scenario(SCENARIOS / f"{stem}.toml")
    figure = tyre_curve_figure(tyre_curve_table(scenario), scenario)
    axes = figure.axes
    assert len(axes) == 2
    for ax, axle in zip(axes, ("front", "rear")):
        assert ax.get_title().startswith(f"{axle} axle")
        assert ax.get_xlabel() == "slip angle α [deg]"
        lines = {line.get_label(): line for line in ax.get_lines() if not line.get_label().startswith("_")}
        chosen = f"{scenario.tyres.model} (scenario)"
        assert sorted(lines) == sorted([chosen] + [m for m in ("linear", "report", "magic_formula")
                                                   if m != scenario.tyres.model])
        bold = lines.pop(chosen)
        assert all(bold.get_linewidth() > 2 * other.get_linewidth() for other in lines.values())
        assert bold.get_alpha() in (None, 1.0) and all(o.get_alpha() < 0.5 for o in lines.values())
        x = bold.get_xdata()
        assert (x.min(), x.max()) == (-12.0, 12.0)
        # the drawn force is the scenario's own law, with the right axle's load
        np.testing.assert_allclose(bold.get_ydata(),
                                   [axle_force(scenario, axle == "front", math.radians(s)) for s in x])
    assert "[N]" in axes[0].get_ylabel()
    legend = [t.get_text() for t in axes[0].get_legend().get_texts()]
    assert f"{scenario.tyres.model} (scenario)" in legend and len(legend) == 3


def test_run_reports_a_spin_and_exits_0(tmp_path, cli):
    p = cli("run", SCENARIOS / "tyre_mf.toml", SCENARIOS / "under.toml", "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    spun, stable = p.stdout.strip().splitlines()
    assert spun.startswith("tyre_mf:") and "SPUN OUT at 5.02 s (|sideslip| > 30 deg)" in spun
    assert stable.startswith("under:") and "no spin" in stable
    meta, rows = _read(tmp_path / "tyre_mf.csv")
    assert "# spun_out: true" in meta and "# spin_time_s: 5.02" in meta
    assert len(rows) == 701


def test_run_writes_partial_files_and_exits_1_on_a_solver_failure(tmp_path, failing_solver, capsys):
    # the fixed 0.01 s steps (a scheduled solve fails elsewhere: tests/test_schedule.py)
    status = main(["run", str(SCENARIOS / "tyre_mf.toml"), "--out", str(tmp_path),
                   "--set", "simulation.step_schedule=fixed", "--set", "simulation.max_solver_step=0.01"])
    out, err = capsys.readouterr()
    assert status == 1 and out == ""
    message = err.strip().splitlines()
    assert len(message) == 1 and "Traceback" not in err
    assert message[0].startswith("exu-bicycle: error: tyre_mf: the Exudyn solver stopped at t = 2.01 s")
    assert "partial results to t = 2 s written to" in message[0]
    meta, rows = _read(tmp_path / "tyre_mf.csv")
    assert len(rows) == 201 and float(rows[-1]["time_s"]) == 2.0
    assert any(line.startswith("# solver_failure: \"tyre_mf: the Exudyn solver stopped") for line in meta)
    assert (tmp_path / "tyre_mf.tab").exists()
