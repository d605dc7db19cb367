"""The FMVSS 126 procedure (49 CFR 571.126 S7.6, S7.9, S5.2) as one command."""
import math

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle.analysis.manoeuvre_metrics import measure
from exu_bicycle.cli import main
from exu_bicycle.study.fmvss126 import COLUMNS, amplitude_series, procedure_scenarios
from exu_bicycle.theory.forced import forced_response
from tests.conftest import SCENARIOS
from tests.conftest import csv_rows as _rows


def test_amplitude_series_follows_s7_9_4():
    """1.5A in 0.5A steps to 6.5A; the last run the greater of 6.5A and 270 deg; never above
    300 deg (the series ends at 300 if a step passes it). Values typed from those rules."""
    assert amplitude_series(40.0) == pytest.approx(
        [60, 80, 100, 120, 140, 160, 180, 200, 220, 240, 260, 270])
    assert amplitude_series(50.0) == pytest.approx(
        [75, 100, 125, 150, 175, 200, 225, 250, 275, 300])          # 6.5A = 325 > 300
    assert amplitude_series(70.0) == pytest.approx([105, 140, 175, 210, 245, 280, 300])
    assert amplitude_series(41.6)[-2:] == pytest.approx([249.6, 270.4])  # 6.5A > 270: no extra run
    with pytest.raises(ValueError):
        amplitude_series(0.0)


def test_the_procedures_inputs():
    ramp, dwell = procedure_scenarios(exu_bicycle.load_scenario(SCENARIOS / "critical.toml"))
    assert ramp.steer.shape == "ramp" and dwell.steer.shape == "sine_with_dwell"
    assert math.degrees(ramp.steer.rate) * ramp.vehicle.steering_ratio == pytest.approx(13.5)
    for s in (ramp, dwell):
        assert s.speed.mode == "constant" and s.speed.initial == pytest.approx(80 / 3.6)
    assert (dwell.steer.frequency, dwell.steer.dwell) == (0.7, 0.5)
    assert dwell.simulation.end_time >= dwell.steer.completion_time + 1.75


@pytest.mark.parametrize("stem", ["critical", "under", "over"])
def test_reference_angle_against_the_theory(stem):
    """A from the multibody ramp against A from the linear theory's own response to the same
    ramp (lsim), linear tyres: they differ by the model's nonlinearity at 0.375 g (kinematics,
    atan slip), measured under 0.3 %; bar 1 %."""
    ramp, _ = procedure_scenarios(exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml"))
    measured = measure(ramp.steer, exu_bicycle.simulate(ramp))["steer_at_0_3g_deg"]
    theory = measure(ramp.steer, forced_response(ramp))["steer_at_0_3g_deg"]
    assert measured == pytest.approx(theory, rel=0.01)


def test_the_procedure_on_the_critical_car_with_magic_formula_tyres(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["sine-with-dwell", str(SCENARIOS / "critical.toml"), "--set",
                 "tyres.model=magic_formula", "--workers", "1", "--out", str(out), "--quiet"]) == 0
    line = capsys.readouterr().out
    rows = _rows(out / "critical_sine_with_dwell.csv")
    assert list(rows[0]) == COLUMNS
    reference = float(rows[0]["amplitude_steering_wheel_deg"]) / 1.5
    expected = amplitude_series(reference)
    assert len(rows) == 2 * len(expected)
    np.testing.assert_allclose([float(r["amplitude_steering_wheel_deg"]) for r in rows[::2]], expected)
    assert {r["direction"] for r in rows} == {"counter-clockwise", "clockwise"}
    by = {(float(r["amplitude_steering_wheel_deg"]), r["direction"]): r for r in rows}
    for amplitude in expected:  # the model is symmetric: both directions alike
        left, right = by[(amplitude, "counter-clockwise")], by[(amplitude, "clockwise")]
        assert float(left["yaw_rate_ratio_1_00_s"]) == pytest.approx(
            float(right["yaw_rate_ratio_1_00_s"]), abs=1e-6)
    for r in rows:  # the verdicts follow the limits
        assert (r["passes_yaw_rate_ratio_1_00_s"] == "True") == (float(r["yaw_rate_ratio_1_00_s"]) <= 0.35)
        assert (r["passes_yaw_rate_ratio_1_75_s"] == "True") == (float(r["yaw_rate_ratio_1_75_s"]) <= 0.20)
        below_5a = float(r["multiple_of_A"]) < 5.0 - 1e-9
        assert (r["passes_lateral_displacement"] == "") == below_5a
    small = by[(expected[0], "counter-clockwise")]
    assert small["passes"] == "True" and small["spun_out"] == "False"
    assert "FMVSS 126" in line and (out / "critical_sine_with_dwell.png").exists()
    assert ("PASSES" in line) == all(r["passes"] == "True" for r in rows)
    # the runs went through the sweep engine: resumable, so a second call runs nothing new
    assert (out / "critical_sine_with_dwell_sweep.csv").exists()
