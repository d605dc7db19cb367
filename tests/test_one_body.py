"""The one-body formulation (``simulation.formulation = "one_body"``, issue 18 item 3): one planar
rigid body with every force in one connector, explicit RK4 on the step schedule.

References, independent of the package's model code:
- tests/references/bicycle_ode.py ``solve_reference`` (the planar bicycle as six ODEs, scipy
  DOP853 at rtol = atol = 1e-10, integrated segment by segment between the input's corners);
- its ``solve_driven_reference`` for the closed-loop (driver) scenarios: the same ODEs step by
  step, the driver sampled once per solver step and its command held (as both models do);
- a three-block run at a fine fixed step (0.001 s), model against model.

The bars, from the measured errors (``pytest -s`` prints them): against the ODE the one-body
model is at most 6.0e-4 deg/s off on every shipped scenario (critical.toml, whose steps the
one-body rotation bound lengthens: 1.0e-4 at the implicit schedule's; then under.toml 2.5e-4,
the controlled-speed ramp.toml 2.3e-4) and 4.3e-4 m/s in speed (ramp.toml); the bar is
0.001 deg/s (the largest and its error growth at 1.25x longer steps, 1.1e-3 at 1.75x the
implicit rotation bound; a fifth of the issue's 0.005) and 0.002 m/s. The three-block model at its default
steps is 0.008-0.016 deg/s off the same ODE on the study's cars, at the fine fixed step still
up to 0.004 deg/s (its Newton tolerance, not the step), so a model-against-model bar is
0.005 deg/s, on scenarios where the fine three-block run is within 0.001 of the ODE.
"""
from __future__ import annotations

import pathlib

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle import Scenario, ScenarioError
from exu_bicycle.model import build_model, linearise
from exu_bicycle.model.driver import closed_loop
from exu_bicycle.model.info import SOLVER
from tests.references.bicycle_ode import loaded, solve_driven_reference, solve_reference

SCENARIOS = pathlib.Path(__file__).resolve().parents[1] / "scenarios"
SHIPPED = sorted(path.stem for path in SCENARIOS.glob("*.toml"))
PLANAR = [name for name in SHIPPED
          if not loaded(exu_bicycle.load_scenario(SCENARIOS / f"{name}.toml"))]
"""The shipped scenarios the one-body formulation runs: not those with load transfer or a
driven axle (van_tir.toml), which the three-block model's loaded item carries (one_body is
refused there, tests/test_loaded_multibody.py)."""
SHORTER = {"iso4138_constant_radius": 20.0, "iso4138_constant_speed": 20.0,
           "iso4138_constant_steer": 20.0}
"""End times [s] for the long ISO runs (151-189 s): the first 20 s hold every phase of their
input (the speed ramp and its corner, the steer's start)."""
ONE_BODY = {"simulation.formulation": "one_body"}
FINE = {"simulation.step_schedule": "fixed", "simulation.max_solver_step": 0.001}
YAW_RATE_BAR = 0.001  # deg/s against the ODE (module docstring)
SPEED_BAR = 0.002  # m/s
SPEED_BARS = {"straight_stop": 0.012}
"""Wider speed bars [m/s]: the straight stop's output sample just after the brake's end (the
kink of u(t), where du/dt jumps from -7 m/s^2 to 0) is interpolated from the solver's steps
with the slope before the kink, about d h / 8 = 0.009 m/s at h = 0.01 s (measured 0.0095, the
same in both formulations); every other sample is within 1e-8 m/s."""


def _scenario(name: str, overrides: dict | None = None) -> Scenario:
    scenario = exu_bicycle.load_scenario(SCENARIOS / f"{name}.toml", overrides or {})
    if name in SHORTER:
        scenario = scenario.updated({"simulation.end_time": SHORTER[name]})
    return scenario


def _reference(scenario: Scenario) -> dict:
    return solve_driven_reference(scenario) if closed_loop(scenario) else solve_reference(scenario)


def test_every_manoeuvre_shape_is_shipped():
    shapes = {_scenario(name).steer.shape for name in SHIPPED}
    assert shapes >= {"step", "ramp", "sine", "pulse", "swept_sine", "sine_with_dwell", "table",
                      "path", "lane_change"}, shapes
    assert {_scenario(name).speed.mode for name in SHIPPED} == {"drive", "constant", "ramp", "brake",
                                                                "lift_off"}


@pytest.mark.parametrize("name", PLANAR)
def test_one_body_matches_the_independent_ode_on_every_shipped_scenario(name):
    scenario = _scenario(name)
    one = exu_bicycle.simulate(scenario.updated(ONE_BODY))
    reference = _reference(scenario)
    yaw = np.abs(one["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"]).max()
    speed = np.abs(one["forward_speed_m_s"] - reference["forward_speed_m_s"]).max()
    print(f"{name}: one body - ODE {yaw:.2e} deg/s, {speed:.1e} m/s, "
          f"{one.info['solver_steps']} steps")
    assert one.info["solver"].startswith("Exudyn RK44")
    assert yaw <= YAW_RATE_BAR, yaw
    assert speed <= SPEED_BARS.get(name, SPEED_BAR), speed


@pytest.mark.parametrize("name", ["critical", "under", "over"])
def test_the_study_cars_are_ten_times_closer_to_the_ode_than_the_three_block_model(name):
    scenario = _scenario(name)
    reference = solve_reference(scenario)["yaw_rate_deg_s"]
    one = np.abs(exu_bicycle.simulate(scenario.updated(ONE_BODY))["yaw_rate_deg_s"] - reference)
    three = np.abs(exu_bicycle.simulate(scenario)["yaw_rate_deg_s"] - reference)
    print(f"{name}: one body {one.max():.2e}, three blocks {three.max():.2e} deg/s")
    assert one.max() <= 0.005 and one.max() <= 0.1 * three.max(), (one.max(), three.max())


@pytest.mark.parametrize("name", ["critical", "iso4138_constant_steer", "sine_with_dwell"])
def test_one_body_agrees_with_a_fine_three_block_run(name):
    # the drive car, a speed ramp under a held steer, Magic Formula tyres past their peak;
    # measured 6.5e-4, 4.9e-4, 1.4e-4 deg/s
    scenario = _scenario(name)
    one = exu_bicycle.simulate(scenario.updated(ONE_BODY))
    three = exu_bicycle.simulate(scenario.updated(FINE))
    yaw = np.abs(one["yaw_rate_deg_s"] - three["yaw_rate_deg_s"]).max()
    speed = np.abs(one["speed_m_s"] - three["speed_m_s"]).max()
    assert yaw <= 0.005 and speed <= SPEED_BAR, (yaw, speed)
    assert list(one.columns) == list(three.columns)


def test_with_a_driver_the_two_models_differ_to_first_order_in_the_step():
    # Both sample the driver once per step. The one-body RK4 holds the command over the step
    # (its ODE, solve_driven_reference, to 2e-6 deg/s above); the implicit three-block solve
    # meets the jump of the prescribed steer only at the step's end, a first-order lag:
    # measured over 4 s: 0.475 deg/s apart at 0.01 s steps, 0.044 at 0.001 s, 0.0087 at
    # 0.0002 s; over 3 s (here) 0.0887 at 0.002 s, 0.0219 at 0.0005 s: 4.05x for 4x.
    scenario = _scenario("double_lane_change", {"simulation.end_time": 3.0,
                                                "simulation.step_schedule": "fixed"})
    apart = []
    for step in (0.002, 0.0005):
        stepped = scenario.updated({"simulation.max_solver_step": step})
        one = exu_bicycle.simulate(stepped.updated(ONE_BODY))["yaw_rate_deg_s"]
        three = exu_bicycle.simulate(stepped)["yaw_rate_deg_s"]
        apart.append(np.abs(one - three).max())
    assert 3.5 < apart[0] / apart[1] < 4.5 and apart[1] < 0.03, apart


def test_the_default_is_the_three_block_model():
    scenario = Scenario()
    assert scenario.simulation.formulation == "three_block"
    model = build_model(scenario)
    assert model.formulation == "three_block" and set(model.parts) == {"body", "front", "rear"}
    assert exu_bicycle.simulate(scenario).info["solver"] == SOLVER
    one = build_model(scenario.updated(ONE_BODY))
    assert one.formulation == "one_body" and set(one.parts) == {"body"} and one.scheduled


def test_a_formulation_that_does_not_exist_is_refused():
    with pytest.raises(ScenarioError, match="simulation.formulation"):
        exu_bicycle.load_scenario(SCENARIOS / "critical.toml",
                                  {"simulation.formulation": "two_body"})


def test_the_one_body_linearisation_is_the_three_block_one():
    # mass and damping are exact at straight running (model.linear): the same to rounding
    scenario = _scenario("critical")
    three = linearise(build_model(scenario))
    one = linearise(build_model(scenario.updated(ONE_BODY)))
    for name in ("mass", "damping"):
        a, b = getattr(three, name), getattr(one, name)
        assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max(), name


def test_a_driven_one_body_run_records_the_applied_steer():
    scenario = _scenario("double_lane_change", {"simulation.end_time": 3.0})
    one = exu_bicycle.simulate(scenario.updated(ONE_BODY))
    three = exu_bicycle.simulate(scenario)
    assert np.abs(one["steer_deg"]).max() > 1.0  # the driver steered
    assert np.abs(one["steer_deg"] - three["steer_deg"]).max() < 0.2  # the same lane change
    model = build_model(scenario.updated(ONE_BODY))  # its steer is the driver's: Exudyn's
    assert model.derived is None and "body_acceleration" in model.sensors  # accelerations
    assert model.settings.timeIntegration.explicit.computeEndOfStepAccelerations


@pytest.mark.parametrize("name", ["critical", "double_lane_change"])
def test_plain_python_user_functions_give_the_symbolic_answer(name):
    scenario = _scenario(name, {**ONE_BODY, "simulation.end_time": 3.0})
    symbolic = exu_bicycle.simulate(scenario)["yaw_rate_deg_s"]
    python = exu_bicycle.simulate(scenario.updated({"simulation.user_functions": "python"}))
    assert np.abs(python["yaw_rate_deg_s"] - symbolic).max() <= 1e-9


OPEN_LOOP = [name for name in PLANAR
             if not closed_loop(exu_bicycle.load_scenario(SCENARIOS / f"{name}.toml"))]


@pytest.mark.parametrize("name", OPEN_LOOP)
def test_the_accelerations_from_the_states_are_exudyns_to_rounding(name):
    """An open-loop one-body run does not let RK4 evaluate the forces once more at the end of
    each step for the accelerations (a fifth of the evaluations); ``Model.derived`` computes
    them from the recorded states. Here the same model also records Exudyn's own (its sensors,
    the end-of-step evaluation switched back on): the two agree to 1e-12 of their largest
    value (measured at most 1.3e-13, iso4138_constant_speed's small yaw acceleration; a wrong
    sign or lever arm is off by O(1)) in every speed mode and tyre model shipped, and the
    states are unchanged. (The ISO runs over their first 20 s.)"""
    import exudyn as exu
    import exudyn.itemInterface as items

    from exu_bicycle.model import solve
    scenario = exu_bicycle.load_scenario(SCENARIOS / f"{name}.toml")
    scenario = scenario.updated({"simulation.formulation": "one_body",
                                 "simulation.end_time": min(scenario.simulation.end_time, 20.0)})
    model = build_model(scenario)
    assert model.derived is not None and "body_acceleration" not in model.sensors
    plain, _ = solve(model)
    checked = build_model(scenario)
    checked.settings.timeIntegration.explicit.computeEndOfStepAccelerations = True
    for label, kind in (("exudyn_acceleration", exu.OutputVariableType.Acceleration),
                        ("exudyn_angular_acceleration", exu.OutputVariableType.AngularAcceleration)):
        checked.sensors[label] = checked.mbs.AddSensor(items.SensorBody(
            bodyNumber=checked.parts["body"], storeInternal=True, writeToFile=False,
            outputVariableType=kind))
    checked.mbs.Assemble()
    histories, _ = solve(checked)
    for derived, exudyns in (("body_acceleration", "exudyn_acceleration"),
                             ("body_angular_acceleration", "exudyn_angular_acceleration")):
        scale = np.abs(histories[exudyns]).max()  # 0: a straight stop's yaw acceleration
        print(name, derived, "off by", np.abs(histories[derived] - histories[exudyns]).max(),
              "of", scale)
        np.testing.assert_allclose(histories[derived], histories[exudyns], rtol=0,
                                   atol=1e-12 * scale)
    for state in ("body_position", "body_velocity", "body_angular_velocity"):
        assert np.array_equal(histories[state], plain[state]), state
