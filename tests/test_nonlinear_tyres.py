"""Nonlinear tyres in the Exudyn model: the independent ODE with each tyre law, the Magic
Formula's linear limit and its saturation, spin-out detection, and runs that stop early."""
import math

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle import load_scenario, read_csv
from exu_bicycle.result import SolverFailure
from tests.conftest import SCENARIOS
from tests.references.bicycle_ode import solve_reference

# Yaw-rate tolerance against the ODE [deg/s], per tyre law, over the whole 7 s run (which
# includes the spin of tyre_mf.toml). Measured at h = 0.01 s: linear (under.toml) 0.009,
# magic_formula (tyre_mf.toml) 0.061 at the steer ramp, report (tyre.toml) 0.136 - its car
# weaves with yaw accelerations of ~300 deg/s^2 and the phase error of the step accumulates
# over five cycles. Both fall ~10x at h = 0.002 s (0.008, 0.012), so they are the step's
# discretisation error; the tolerances are ~2x the measured values, while a modelling slip
# (a swapped axle load, B = C_alpha / D) moves these answers by degrees per second.
ODE_TOLERANCE_DEG_S = {"under": 0.02, "tyre_mf": 0.12, "tyre": 0.25}
# Below the limit the nonlinear cars are as accurate as the linear ones (measured 0.009 and
# 0.016 deg/s): the foundation's 0.05 deg/s.
STABLE_CASES = {"tyre": 2.0, "tyre_mf": 3.0}
STABLE_TOLERANCE_DEG_S = 0.05


@pytest.mark.parametrize("user_functions", ["symbolic", "python"])
@pytest.mark.parametrize("stem", sorted(ODE_TOLERANCE_DEG_S))
def test_each_tyre_model_matches_the_independent_ode(stem, user_functions):
    scenario = load_scenario(SCENARIOS / f"{stem}.toml",
                             {"simulation.user_functions": user_functions})
    result = exu_bicycle.simulate(scenario)
    reference = solve_reference(scenario)
    error = np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"])
    assert error.max() < ODE_TOLERANCE_DEG_S[stem], f"{stem}: max error {error.max():.4f} deg/s"
    assert np.abs(result["sideslip_deg"] - reference["sideslip_deg"]).max() < 0.05
    # the spin, where there is one, happens within two samples of the ODE's
    ode_beyond = np.flatnonzero(np.abs(reference["sideslip_deg"]) > 30.0)
    assert result.info["spun_out"] == bool(ode_beyond.size)
    if ode_beyond.size:
        assert abs(result.info["spin_time_s"] - reference["time_s"][ode_beyond[0]]) <= 0.02 + 1e-9


@pytest.mark.parametrize("stem", sorted(STABLE_CASES))
def test_nonlinear_tyres_below_the_limit_match_the_ode(stem):
    scenario = load_scenario(SCENARIOS / f"{stem}.toml", {"steer.angle_deg": STABLE_CASES[stem]})
    result = exu_bicycle.simulate(scenario)
    error = np.abs(result["yaw_rate_deg_s"] - solve_reference(scenario)["yaw_rate_deg_s"])
    assert error.max() < STABLE_TOLERANCE_DEG_S, f"max error {error.max():.4f} deg/s"
    assert not result.info["spun_out"] and result.info["spin_time_s"] is None


@pytest.mark.parametrize("stem", ["tyre", "tyre_mf"])
def test_symbolic_and_python_agree_with_nonlinear_tyres(stem):
    scenario = load_scenario(SCENARIOS / f"{stem}.toml", {"speed.mode": "constant"})
    symbolic = exu_bicycle.simulate(scenario)
    python = exu_bicycle.simulate(scenario.updated({"simulation.user_functions": "python"}))
    for column in ("yaw_rate_deg_s", "sideslip_deg", "lateral_force_rear_N"):
        np.testing.assert_allclose(symbolic[column], python[column], rtol=1e-9, atol=1e-8)
    assert symbolic.info["spin_time_s"] == python.info["spin_time_s"]


def test_magic_formula_at_small_steer_is_the_linear_tyre():
    # 0.05 deg: slip angles ~0.1 deg, where the Magic Formula departs from its tangent by
    # ~(B alpha)^2 ~ 1e-4 (measured 3e-5 of steady); the bar is 0.5 %.
    scenario = load_scenario(SCENARIOS / "tyre_mf.toml", {"steer.angle_deg": 0.05})
    magic = exu_bicycle.simulate(scenario)["yaw_rate_deg_s"]
    linear = exu_bicycle.simulate(scenario.updated({"tyres.model": "linear"}))["yaw_rate_deg_s"]
    steady = abs(linear[-1])
    assert steady > 0.2  # deg/s: it does turn
    assert np.abs(magic - linear).max() < 5e-3 * steady


@pytest.mark.parametrize("mu", [1.0, 0.7])
def test_large_steer_saturates_near_mu_g(mu):
    # |a_y| = |F_yf cos(delta) + F_yr| / m <= mu (F_zf + F_zr) / m = mu g: the bound is exact;
    # the car reaches it within 1 % (measured 0.3 %) before it slides (tyres past their peak).
    scenario = load_scenario(SCENARIOS / "tyre_mf.toml", {"tyres.friction_coefficient": mu})
    result = exu_bicycle.simulate(scenario)
    peak = np.abs(result["lateral_acceleration_m_s2"]).max()
    assert 0.99 * mu * 9.81 < peak < 1.002 * mu * 9.81
    linear = exu_bicycle.simulate(scenario.updated({"tyres.model": "linear"}))
    assert np.abs(linear["lateral_acceleration_m_s2"]).max() > 1.5 * 9.81  # unsaturated


def test_forward_cog_car_with_a_large_steer_spins_and_stable_cases_do_not():
    spun = exu_bicycle.simulate(load_scenario(SCENARIOS / "tyre_mf.toml"))
    assert spun.info["spun_out"] is True
    t = spun.info["spin_time_s"]
    assert spun.scenario.steer.start < t < spun.scenario.simulation.end_time
    beta = np.abs(spun["sideslip_deg"])
    first = int(np.flatnonzero(np.isclose(spun.time, t, rtol=0, atol=1e-9))[0])
    assert beta[:first].max() <= 30.0 < beta[first]
    assert beta[-1] > 45.0  # it keeps sliding: a spin, not a blip
    assert len(spun) == 701  # the run finishes with its whole history
    # same car, small steer; and the study's linear cars, the over car at 24 deg of sideslip
    for scenario in (load_scenario(SCENARIOS / "tyre_mf.toml", {"steer.angle_deg": 2.0}),
                     load_scenario(SCENARIOS / "under.toml"), load_scenario(SCENARIOS / "over.toml")):
        result = exu_bicycle.simulate(scenario)
        assert result.info["spun_out"] is False and result.info["spin_time_s"] is None
    # the threshold is a scenario key: at 20 deg the same spin is reported earlier
    earlier = exu_bicycle.simulate(spun.scenario.updated({"simulation.spin_sideslip_deg": 20.0}))
    assert earlier.info["spin_time_s"] < t


def test_spin_record_goes_to_the_csv_metadata(tmp_path):
    result = exu_bicycle.simulate(load_scenario(SCENARIOS / "tyre_mf.toml"))
    lines = result.to_csv(tmp_path / "tyre_mf.csv").read_text().splitlines()
    assert "# spun_out: true" in lines
    assert f"# spin_time_s: {result.info['spin_time_s']!r}" in lines
    back = read_csv(tmp_path / "tyre_mf.csv")
    assert back.info["spun_out"] is True and back.info["spin_time_s"] == result.info["spin_time_s"]
    assert back.info["spin_sideslip_deg"] == 30.0 and back.info["solver_failure"] is None
    assert back.scenario == result.scenario


def test_solver_failure_keeps_the_history_so_far(failing_solver, capfd):
    # the fixed 0.01 s steps (the scheduled solve's failure: tests/test_schedule.py)
    scenario = load_scenario(SCENARIOS / "tyre_mf.toml", {"simulation.step_schedule": "fixed",
                                                          "simulation.max_solver_step": 0.01})
    with pytest.raises(SolverFailure, match=r"stopped at t = 2\.01 s of 7 s") as failure:
        exu_bicycle.simulate(scenario)
    partial = failure.value.result
    assert partial is not None and len(partial) == 201  # 0 ... 2.00 s, the steps completed
    np.testing.assert_allclose(partial.time, np.arange(201) * 0.01, atol=1e-12)
    assert partial.info["solver_failure"] == str(failure.value)
    assert partial.info["spun_out"] is False
    assert partial["forward_speed_m_s"][-1] == pytest.approx(math.sqrt(60000 / 53), abs=0.01)
    assert "SOLVER FAILED" not in capfd.readouterr().out  # Exudyn's banner is swallowed


def test_halved_solver_steps_do_not_add_output_rows():
    # a coarse step at 45 deg of steer: the solver halves steps to converge and writes rows
    # between the output samples; the Result keeps exactly the output grid
    # (a 0.5 s solver step, max_solver_step; the default 0.01 s needs no halving here. It no
    # longer spins: that was the unbounded speed controller pumping it, test_speed_bound)
    scenario = exu_bicycle.Scenario(name="coarse").updated({
        "steer.angle_deg": 45.0, "speed.mode": "constant", "simulation.output_step": 0.5,
        "simulation.max_solver_step": 0.5, "simulation.end_time": 20.0})
    result = exu_bicycle.simulate(scenario)
    np.testing.assert_allclose(result.time, np.arange(41) * 0.5)
    assert result.info["solver_steps"] > 40  # halved steps
