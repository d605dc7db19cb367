"""The solver step and the output grid are separate: ``simulation.max_solver_step`` bounds
the solver's step, the sensors write every ``output_step``; and the step's accuracy against
the independent ODE falls at generalized-alpha's second order."""
import importlib
import math
import sys

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle import model as exudyn_model
from exu_bicycle.cli import main
from exu_bicycle.errors import ScenarioError
from exu_bicycle.model import fixed, settings
from tests.conftest import ROOT, SCENARIOS
from tests.references.bicycle_ode import solve_reference

sys.path.insert(0, str(ROOT / "benchmarks"))
from step_size_accuracy import observed_orders, yaw_rate_errors  # noqa: E402

simulate_module = importlib.import_module("exu_bicycle.simulate")  # the package exports the function

# These tests are about the fixed schedule (step_schedule = "fixed"): its solver step from
# output_step and max_solver_step and the sensors' write period; max_solver_step = 0.01 is the
# former default. The step schedule's own (its steps do not depend on the output grid, rows
# every solver step interpolated onto it): tests/test_schedule.py.
FIXED = {"simulation.step_schedule": "fixed", "simulation.max_solver_step": 0.01}

# the bar: a coarse output grid gives the default run's answer at its samples to
# 0.01 deg/s. Both take the same 0.01 s solver steps, so they agree to round-off (measured
# 0 deg/s); the old coarse step (solver step = output step = 1 s) is 430 deg/s off.
GRID_TOLERANCE_DEG_S = 0.01


@pytest.fixture(scope="module")
def baseline_default():
    return exu_bicycle.simulate(exu_bicycle.load_scenario(SCENARIOS / "baseline.toml", FIXED))


def _at(result, times):
    index = np.rint(np.asarray(times) / result.scenario.simulation.output_step).astype(int)
    np.testing.assert_allclose(result.time[index], times, atol=1e-12)
    return index


@pytest.mark.parametrize("output_step", [0.5, 1.0])
def test_coarse_output_grid_gives_the_default_answer_at_its_samples(baseline_default, output_step):
    scenario = exu_bicycle.load_scenario(SCENARIOS / "baseline.toml",
                                         {**FIXED, "simulation.output_step": output_step})
    coarse = exu_bicycle.simulate(scenario)
    assert len(coarse) == round(7.0 / output_step) + 1
    np.testing.assert_allclose(coarse.time, np.arange(len(coarse)) * output_step, atol=1e-12)
    index = _at(baseline_default, coarse.time)
    for column in ("yaw_rate_deg_s", "sideslip_deg"):
        difference = np.abs(coarse[column] - baseline_default[column][index]).max()
        assert difference < GRID_TOLERANCE_DEG_S, f"{column}: {difference:.3g}"
    np.testing.assert_allclose(coarse["speed_m_s"], baseline_default["speed_m_s"][index], atol=1e-6)
    assert coarse["yaw_rate_deg_s"][-1] == pytest.approx(90.306, abs=0.001)  # the "right" value
    assert not coarse.info["spun_out"]  # 0.5 s used to give a false spin-out
    assert coarse.info["solver_step_s"] == 0.01 and coarse.info["output_step_s"] == output_step
    assert coarse.info["solver_steps"] == 700 and not coarse.info["resampled"]


def test_the_old_coarse_step_is_reproduced_and_wrong(baseline_default):
    # solver step = output step = 1 s is what every run at output_step 1 did before: the
    # issue's 520.969 deg/s. It must stay far outside the grid tolerance, so the test above
    # would have failed on it.
    old = exu_bicycle.simulate(exu_bicycle.load_scenario(
        SCENARIOS / "baseline.toml", {**FIXED, "simulation.output_step": 1.0,
                                      "simulation.max_solver_step": 1.0}))
    assert old.info["solver_step_s"] == 1.0 and old.info["solver_steps"] == 7
    assert old["yaw_rate_deg_s"][-1] == pytest.approx(520.969, abs=0.001)
    index = _at(baseline_default, old.time)
    assert np.abs(old["yaw_rate_deg_s"] - baseline_default["yaw_rate_deg_s"][index]).max() > 100.0


@pytest.mark.parametrize("output_step, max_solver_step, substeps", [
    (0.01, 0.01, 1), (0.5, 0.01, 50), (1.0, 0.01, 100), (0.07, 0.01, 7),  # 0.07/0.01 = 7.000000000000001
    (0.05, 0.02, 3), (0.01, 0.5, 1), (1.0, 0.3, 4), (0.002, 0.01, 1)])
def test_solver_step_is_output_step_over_a_whole_number(output_step, max_solver_step, substeps):
    simulation = exu_bicycle.Scenario().updated({
        "simulation.output_step": output_step, "simulation.max_solver_step": max_solver_step,
        "simulation.end_time": 7.0}).simulation
    assert simulation.solver_substeps == substeps == math.ceil(round(output_step / max_solver_step, 9))
    assert simulation.solver_step == pytest.approx(output_step / substeps, rel=1e-15)
    assert simulation.solver_step <= max_solver_step * (1 + 1e-9)


@pytest.mark.parametrize("output_step, max_solver_step", [(0.5, 0.01), (0.07, 0.01), (0.01, 0.01)])
def test_sensors_write_every_output_step_at_the_samples(output_step, max_solver_step):
    scenario = exu_bicycle.Scenario().updated({
        **FIXED, "simulation.output_step": output_step, "simulation.max_solver_step": max_solver_step})
    model = exudyn_model.build_model(scenario)
    histories, info = exudyn_model.solve(model)
    count = scenario.simulation.sample_count
    assert info["sensor_rows"] == "every output step"
    assert info["solver_steps"] == (count - 1) * scenario.simulation.solver_substeps
    assert len(histories["time"]) == count  # one row a sample, none per solver step
    np.testing.assert_allclose(histories["time"], np.arange(count) * output_step, rtol=0, atol=1e-12)


@pytest.fixture(scope="module")
def long_run():
    """600 s at a 1 s output step (the fixed schedule's 0.01 s steps): (scenario, its model,
    simulate()'s Result of it), solved once for the two tests of a long run; the model's
    sensors hold the rows of that solve."""
    scenario = exu_bicycle.Scenario().updated({**FIXED, "simulation.end_time": 600.0,
                                               "simulation.output_step": 1.0})
    model = exudyn_model.build_model(scenario)
    return scenario, model, exu_bicycle.simulate(scenario, model)


@pytest.mark.xdist_group("long_run")  # its module fixture computed once
def test_long_run_rows_stay_on_the_grid(long_run):
    # Exudyn's clock is the running sum of the steps and drifts past its 1e-10 s write
    # tolerance after ~270 s at h = 0.01 s: a write period of exactly output_step then puts
    # each row one solver step late (measured from 270.01 s on). The period used
    # (model.settings.sensor_write_period) keeps every row on its sample, with no second solve.
    scenario, model, result = long_run
    assert result.info["sensor_rows"] == "every output step"  # one solve, rows on the grid
    times = np.asarray(model.mbs.GetSensorStoredData(model.sensors["body_position"]))[:, 0]
    rows = simulate_module.grid_rows(scenario, times)
    assert rows is not None and len(rows) == 601
    # each sample's row is the clock's own drift (~1e-8 s) off it, not a solver step; the
    # clock reaching 600 s 4e-10 s short adds one more step and row at the end time
    assert np.abs(times[rows] - np.arange(601)).max() < 1e-6
    assert len(times) <= 602
    # the naive period misses samples: those rows are a solver step late
    model.settings.solution.sensors.writePeriod = 1.0
    model.mbs.SolveDynamic(model.settings)
    naive = np.asarray(model.mbs.GetSensorStoredData(model.sensors["body_position"]))[:, 0]
    assert np.abs(naive - np.rint(naive)).max() == pytest.approx(0.01, abs=1e-6)
    assert simulate_module.grid_rows(scenario, naive) is None


@pytest.mark.xdist_group("long_run")  # its module fixture computed once
def test_rows_that_miss_the_grid_are_solved_again_every_solver_step(long_run, monkeypatch):
    # a write period of exactly output_step (the naive choice) misses samples in a long run;
    # simulate() notices, solves again writing every solver step and gets the same answer
    scenario, _, good = long_run
    monkeypatch.setattr(fixed, "sensor_write_period", lambda simulation: simulation.output_step)
    again = exu_bicycle.simulate(scenario)
    assert (good.info["sensor_rows"], again.info["sensor_rows"]) == ("every output step", "every solver step")
    assert len(again) == 601
    for column in ("yaw_rate_deg_s", "x_m", "speed_m_s"):
        np.testing.assert_allclose(again[column], good[column], rtol=0, atol=1e-9)


def test_halved_steps_regrown_off_the_grid_are_resampled_from_every_solver_step():
    # a 0.5 s solver step at 45 deg of steer: the solver halves steps to converge and regrows
    # them off the grid, so with rows every output step some samples have none
    scenario = exu_bicycle.Scenario(name="coarse").updated({**FIXED,
        "steer.angle_deg": 45.0, "speed.mode": "constant", "simulation.output_step": 0.5,
        "simulation.max_solver_step": 0.5, "simulation.end_time": 20.0})
    model = exudyn_model.build_model(scenario)
    sparse, _ = exudyn_model.solve(model)
    assert simulate_module.grid_rows(scenario, sparse["time"]) is None
    with pytest.raises(ValueError, match="miss output samples"):
        simulate_module.on_output_grid(scenario, sparse)  # never interpolated across samples
    result = exu_bicycle.simulate(scenario)
    np.testing.assert_allclose(result.time, np.arange(41) * 0.5)
    assert result.info["sensor_rows"] == "every solver step" and result.info["resampled"]
    assert result.info["solver_steps"] > 40  # the halved steps


@pytest.mark.parametrize("value", [0.0, -0.01, 1.5, "fine", True])
def test_bad_max_solver_step_is_refused(value):
    with pytest.raises(ScenarioError, match=r"simulation\.max_solver_step = .*: expected a finite "
                                            r"number > 0 and <= 1 \[s\]"):
        exu_bicycle.Scenario().updated({"simulation.max_solver_step": value})


def test_too_many_solver_steps_is_refused_on_the_command_line(tmp_path, capsys):
    code = main(["run", str(SCENARIOS / "baseline.toml"), "--out", str(tmp_path / "out"),
                 "--set", "simulation.end_time=3600", "--set", "simulation.max_solver_step=1e-4"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "simulation.max_solver_step = 0.0001" in err[0]
    assert "1e7 solver steps" in err[0] and not (tmp_path / "out").exists()


# Convergence against the independent ODE (max yaw-rate error on the 0.01 s output grid).
# Generalized-alpha is second order: measured order 2.11-2.31 from h = 0.01 to 0.005 s on the
# three study cars. Below that the Newton tolerance (relative 1e-5, NEWTON_RELATIVE_TOLERANCE)
# sets a floor of 0.0006-0.003 deg/s (the over car: 0.0031 at 0.005 s, 0.0028 at 0.002 s);
# with 1e-8 the order stays 1.81-1.99 down to h = 0.002 s (measured; 1.96-1.99 to 0.001 s).
ORDER_RANGE = (1.6, 2.6)


@pytest.mark.parametrize("stem", ["critical", "under", "over"])
def test_step_error_falls_at_second_order(stem):
    errors = yaw_rate_errors(exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml"), (0.01, 0.005))
    (order,) = observed_orders(errors)
    assert ORDER_RANGE[0] < order < ORDER_RANGE[1], f"{stem}: order {order:.2f}, errors {errors}"
    assert errors[0.01][0] < 0.02  # the study tolerance of test_multibody_vs_references


@pytest.mark.parametrize("stem", ["critical", "over"])
def test_step_error_keeps_second_order_with_a_tight_newton_tolerance(stem, monkeypatch):
    monkeypatch.setattr(settings, "NEWTON_RELATIVE_TOLERANCE", 1e-8)
    errors = yaw_rate_errors(exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml"), (0.01, 0.005, 0.002))
    for order in observed_orders(errors):
        assert ORDER_RANGE[0] < order < ORDER_RANGE[1], f"{stem}: orders {observed_orders(errors)}"


def test_ode_reference_is_converged_far_below_the_errors():
    # the reference (rtol 1e-10) must be far better than the smallest error it measures
    # (0.0004 deg/s): measured 4e-7 deg/s from a 1e-12 solve
    scenario = exu_bicycle.load_scenario(SCENARIOS / "over.toml")
    reference = solve_reference(scenario)["yaw_rate_deg_s"]
    tighter = solve_reference(scenario, rtol=1e-12, atol=1e-12)["yaw_rate_deg_s"]
    assert np.abs(reference - tighter).max() < 1e-5
