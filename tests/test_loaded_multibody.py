"""Load transfer and the driven axle's combined slip in the multibody model (model/loaded.py: one
ObjectGenericODE2 on the body and a massless node carrying the two lagged accelerations)
against an independent ODE with the same loads, tyres, friction ellipse and lag states
(tests/references/bicycle_ode.py, written from the equations); the lag's effect at its default;
the sliding car at constant speed; the default car unchanged."""
import pathlib

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle.errors import ScenarioError
from exu_bicycle.model import build_model
from exu_bicycle.simulate import simulate
from tests.references.bicycle_ode import solve_reference

ROOT = pathlib.Path(__file__).resolve().parents[1]
VAN = str(ROOT / "data" / "tyres" / "mf_185_80R14.tir")
ON_VAN = {"tyres.model": "tir", "tyres.front_file": VAN, "tyres.rear_file": VAN}
"""Chrono's 185/80 R14 file on both axles: the file's own combined slip (the slip ratios as
node coordinates, physics/file_combined_axles), not the friction ellipse."""


FAST = {"simulation.user_functions": "python"}
"""The loaded runs of these tests take the Python user functions: the loaded force function
recorded as Exudyn symbolic code gives the same run to the last bit
(test_both_user_function_paths_give_the_same_run, a tir car among them) but costs 1.3-5x the
time (0.22 s of CPU against 0.17 s for the tir sedan, 1.6 s against 0.34 s for braking in a
turn: Exudyn's recorded expression repeats every shared subexpression that the node's
coordinates do not hold)."""


def _car(name, **overrides):
    return exu_bicycle.load_scenario(ROOT / "scenarios" / f"{name}.toml", {**FAST, **overrides})


def _ramp(name, angle, end, **overrides):
    """A steer ramp of 1 °/s from 1 s up to ``angle`` [deg], held to ``end`` [s]."""
    return _car(name, **{"steer.shape": "ramp", "steer.start": 1.0, "steer.rate_deg_s": 1.0,
                         "steer.angle_deg": angle, "simulation.end_time": end, **overrides})


def _types(model):
    mbs = model.mbs
    return ([str(mbs.GetObject(i)["objectType"]) for i in range(mbs.systemData.NumberOfObjects())],
            [str(mbs.GetNode(i)["nodeType"]) for i in range(mbs.systemData.NumberOfNodes())])


@pytest.mark.parametrize("name", ["critical", "tyre_mf", "tir_sedan"])
def test_the_default_car_gets_no_item(name):
    """cog_height = 0 and driven_axle = "body" (the defaults): no lag node, no GenericODE2,
    the tyre connectors as before; with h > 0 one node of 4 coordinates (the two lagged
    accelerations, the two axles' pure-slip forces) and one item more."""
    objects, nodes = _types(build_model(_car(name)))
    assert "loaded" not in build_model(_car(name)).parts
    assert not any("GenericODE2" in kind for kind in objects + nodes)
    loaded = build_model(_car(name, **{"vehicle.cog_height": 0.5}))
    objects_h, nodes_h = _types(loaded)
    assert [kind for kind in nodes_h if "GenericODE2" in kind] == ["GenericODE2"]
    assert loaded.mbs.GetNode(loaded.parts["loaded"])["numberOfODE2Coordinates"] == 4
    # the three force connectors give way to the one item on the body and the node
    assert len(objects_h) == len(objects) - 3 + 1


STEPS = {
    "tir_h055": ("tir_sedan", {"vehicle.cog_height": 0.55}),
    "tir_h055_rear": ("tir_sedan", {"vehicle.cog_height": 0.55, "vehicle.driven_axle": "rear"}),
    "mf_h05_front": ("tyre_mf", {"vehicle.cog_height": 0.5, "vehicle.driven_axle": "front",
                                 "steer.angle_deg": 2.0}),
    "mf_h05_all": ("tyre_mf", {"vehicle.cog_height": 0.5, "vehicle.driven_axle": "all",
                               "vehicle.roll_centre_height_front": 0.1, "steer.angle_deg": 2.0}),
    "linear_h055": ("under", {"vehicle.cog_height": 0.55, "vehicle.driven_axle": "rear",
                              "steer.angle_deg": 1.0}),
    "van_front": ("van_tir", {}),
    "van_rear_speed_ramp": ("van_tir", {"vehicle.driven_axle": "rear", "speed.mode": "ramp",
                                        "speed.ramp_rate": 2.0, "speed.ramp_start": 1.5,
                                        "speed.ramp_end_speed": 30.0}),
}


@pytest.mark.parametrize("case", list(STEPS))
def test_a_step_is_the_ode_with_load_transfer(case):
    """Yaw rate within 0.05 °/s of the ODE (DOP853, 1e-10) with the same wheel loads at the
    same lagged accelerations, load-sensitive tyres and driven-axle friction ellipse; forward
    speed within 0.03 m/s. Measured: 0.002 (tir), 0.002 (tir rear-driven), 0.003 (MF front and
    all), 0.0015 °/s (linear); the van on the file's own combined slip (h = 0.75 m, 2° at
    80 km/h): 0.0021 °/s front-driven, 0.0056 °/s and 0.0034 m/s rear-driven accelerating at
    2 m/s² in the turn (the drive's slip ratio taking side force from the rear tyres)."""
    name, keys = STEPS[case]
    scenario = _car(name, **keys)
    result, reference = simulate(scenario), solve_reference(scenario)
    assert np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"]).max() <= 0.05
    assert np.abs(result["forward_speed_m_s"] - reference["forward_speed_m_s"]).max() <= 0.03


@pytest.mark.parametrize("tyres", [{}, ON_VAN], ids=["magic_formula", "file_combined_slip"])
def test_braking_in_a_turn_is_the_ode_with_load_transfer(tyres):
    """ISO 7975 braking in a turn (the shipped scenario: Magic Formula tyres, a 4 m/s² brake
    step from the 103 m circle) with load transfer (h = 0.55 m) and the brakes shared by
    vehicle.brake_front_share, the drive on the rear axle: the longitudinal transfer of the
    deceleration loads the front axle, the brake forces reduce both axles' lateral forces
    (the friction ellipse; on Chrono's 185/80 R14 file its own combined slip, each tyre's slip
    ratio solved by brentq in the ODE). Yaw rate within 0.05 °/s and forward speed within
    0.03 m/s of the ODE (the steps' bars); measured 0.0051 °/s and 0.0014 m/s (ellipse),
    0.0051 °/s and 0.0032 m/s (the file)."""
    scenario = _car("braking_in_turn", **{"vehicle.cog_height": 0.55,
                                          "vehicle.driven_axle": "rear", **tyres})
    result, reference = simulate(scenario), solve_reference(scenario)
    assert result.info["spin_time_s"] is None
    assert np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"]).max() <= 0.05
    assert np.abs(result["forward_speed_m_s"] - reference["forward_speed_m_s"]).max() <= 0.03


RAMPS = {
    "tir_h055_rear": (("tir_sedan", 10.0, 11.0),
                      {"vehicle.cog_height": 0.55, "vehicle.driven_axle": "rear"}),
    "mf_h05_front": (("tyre_mf", 8.0, 9.0),
                     {"vehicle.cog_height": 0.5, "vehicle.driven_axle": "front"}),
}


@pytest.mark.parametrize("case", list(RAMPS))
def test_a_ramp_to_the_limit_is_the_ode_with_load_transfer(case):
    """Steer ramp 1 °/s until the lateral acceleration stops rising (the limit: the front
    axle saturates: tir a_y peaks at 8.70 m/s² at 9 s and falls, the MF car's yaw rate peaks
    at 15.6 °/s near 8 s): the yaw rate within 0.05 °/s of the ODE all the way (measured
    0.0003 °/s on both)."""
    (name, angle, end), keys = RAMPS[case]
    scenario = _ramp(name, angle, end, **keys)
    result, reference = simulate(scenario), solve_reference(scenario)
    assert np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"]).max() <= 0.05
    ay = result["lateral_acceleration_m_s2"]
    slope = np.gradient(ay, scenario.simulation.output_step)
    assert slope[-int(1.0 / scenario.simulation.output_step):].max() < 0.15  # flat or falling


def test_the_acceleration_lag_is_small_at_its_default():
    """τ = 0.05 s against τ/2 on the tir sedan's 1° step with h = 0.55 m: the yaw rate moves
    by at most 0.03 °/s (measured 0.018, of 8.76 °/s peak), less than a tenth of what the
    load transfer itself does there (r at 5 s 8.973 °/s without, 8.469 with)."""
    keys = {"vehicle.cog_height": 0.55}
    runs = {tau: simulate(_car("tir_sedan", **keys,
                               **{"vehicle.load_transfer_time_constant": tau}))
            for tau in (0.05, 0.025)}
    lag_effect = np.abs(runs[0.05]["yaw_rate_deg_s"] - runs[0.025]["yaw_rate_deg_s"]).max()
    transfer_effect = abs(simulate(_car("tir_sedan"))["yaw_rate_deg_s"][-1]
                          - runs[0.05]["yaw_rate_deg_s"][-1])
    assert lag_effect <= 0.03
    assert transfer_effect >= 0.3 and lag_effect < transfer_effect / 10.0


SLIDES = {
    "linear": ("over", {"vehicle.cog_height": 0.5}),
    "magic_formula": ("tyre_mf", {"simulation.end_time": 7.0}),
    "tir": ("tir_sedan", {"steer.angle_deg": 8.0}),
    "tir_combined_slip": ("tir_sedan", {**ON_VAN, "steer.angle_deg": 8.0,
                                        "vehicle.cog_to_front_axle": 1.9}),
}
"""tir_combined_slip: the sedan made tail-heavy (30/70) on the van's file, whose own combined
slip bounds the drive (the file's F_x(α, κ) at the bracket's end, physics/file_combined_axles):
the tyres' G_xα leaves a sliding tyre some drive (0.5 of its peak at α = 10°), so the
front-heavy sedan on this file ploughs with u held instead of sliding (27.78 -> 27.93 m/s
front-driven: docs/limit.md, "What it does not cover")."""


@pytest.mark.parametrize("axle", ["rear", "front", "all"])
@pytest.mark.parametrize("family", list(SLIDES))
def test_a_sliding_car_at_constant_speed_never_ends_faster(family, axle):
    """A big step at speed with the speed controller holding u: the car slides (spins or
    ploughs) and its total speed hypot(u, v) ends no faster than it started (+ 1e-3 m/s), on
    the three tyre families and each driven axle. Before the slip-angle bound on the drive
    (docs/limit.md) all-wheel drive gained: tyre_mf 33.3 -> 33.9 m/s (peak 44.6), the linear
    over car with h = 0.5 m 33.3 -> 37.6 m/s. Measured now: over 15.5, 15.4, 15.5; tyre_mf
    12.2, 18.2, 14.1; tir_sedan 8° 21.9, 22.2, 23.7 m/s; on the file's combined slip (from
    27.78) 4.1, 3.7, 11.5 m/s (rear, front, all)."""
    name, keys = SLIDES[family]
    keys = {**keys, "speed.mode": "constant", "vehicle.driven_axle": axle}
    speed = simulate(_car(name, **keys))["speed_m_s"]
    assert speed[-1] <= speed[0] + 1e-3
    assert speed[-1] < 0.9 * speed[0]  # it did slide: a car that only turns keeps its u


def test_the_sliding_magic_formula_car_gained_speed_on_the_body_drive():
    """The issue's defect, still there with the default driven_axle = "body" (tyre_mf at
    constant speed, 7 s: 33.3 -> 39.4 m/s), gone with the rear axle driving (12.2 m/s) and
    its spin to 5 s within 0.05 °/s of the ODE (measured 0.0029 °/s; 0.057 °/s to 7 s)."""
    keys = {"simulation.end_time": 7.0, "speed.mode": "constant"}
    assert simulate(_car("tyre_mf", **keys))["speed_m_s"][-1] > 39.0
    scenario = _car("tyre_mf", **keys, **{"vehicle.driven_axle": "rear"})
    result, reference = simulate(scenario), solve_reference(scenario)
    assert result["speed_m_s"][-1] < 33.0
    first_spin = result["time_s"] <= 5.0
    error = np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"])
    assert error[first_spin].max() <= 0.05


def test_linear_tyres_feel_the_loads_only_through_the_drive():
    """Linear tyres have no load sensitivity: with the drive on the body, h = 0.55 m changes
    the yaw rate only by the new formulation's solver difference (<= 0.015 °/s, measured 0.012
    on the critical car's 5° step, where r reaches 63 °/s)."""
    base = simulate(_car("critical"))["yaw_rate_deg_s"]
    loaded = simulate(_car("critical", **{"vehicle.cog_height": 0.55}))["yaw_rate_deg_s"]
    assert np.abs(base - loaded).max() <= 0.015


LAGGED = {
    "tir_h055": ("tir_sedan", {"vehicle.cog_height": 0.55, "tyres.relaxation_length_front": 0.4,
                               "tyres.relaxation_length_rear": 0.4}),
    "mf_h05_front_lag_front": ("tyre_mf", {"vehicle.cog_height": 0.5,
                                           "vehicle.driven_axle": "front", "steer.angle_deg": 2.0,
                                           "tyres.relaxation_length_front": 0.5}),
    "braking_rear_lag_rear": ("braking_in_turn", {"vehicle.cog_height": 0.55,
                                                  "vehicle.driven_axle": "rear",
                                                  "tyres.relaxation_length_rear": 0.4}),
}


@pytest.mark.parametrize("case, path", [*((case, "python") for case in LAGGED),
                                        ("mf_h05_front_lag_front", "symbolic")])
def test_a_tyre_lag_with_load_transfer_is_the_ode(case, path):
    """A relaxation length with load transfer: the node's coordinates after ã_x, ã_y are the
    lagged slip angles (model/loaded.py; σ/|v_x| dα'/dt + α' = α, the axle's load-sensitive
    pure-slip force at α'), against the ODE with the same lag states (DOP853, 1e-10): yaw rate
    within 0.05 °/s (the bar of the loaded model's other runs; measured 0.0027, 0.0022,
    0.0035 °/s, the same on both user-function paths; the symbolic one on the cheapest car:
    a lagged car's node has no room for the held forces, so its symbolic function costs
    3-6 s a run), and the lag is in the run (the yaw rate moves by more than 0.05 °/s against
    σ = 0; measured 0.37, 0.83, 0.44 °/s)."""
    name, keys = LAGGED[case]
    scenario = _car(name, **keys, **{"simulation.user_functions": path})
    lags = (keys.get("tyres.relaxation_length_front", 0.0),
            keys.get("tyres.relaxation_length_rear", 0.0))
    result, reference = simulate(scenario), solve_reference(scenario, lags=lags)
    error = np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"]).max()
    assert error <= 0.05
    unlagged = simulate(_car(name, **{k: v for k, v in keys.items()
                                      if not k.startswith("tyres.relaxation")}))
    assert np.abs(result["yaw_rate_deg_s"] - unlagged["yaw_rate_deg_s"]).max() > 0.05


@pytest.mark.parametrize("keys, key", [
    ({"simulation.formulation": "one_body"}, "simulation.formulation"),
])
def test_what_is_not_wired_is_refused(keys, key):
    with pytest.raises(ScenarioError) as error:
        build_model(_car("critical", **{"vehicle.cog_height": 0.5, **keys}))
    assert error.value.key == key


@pytest.mark.parametrize("keys", [{}, {"vehicle.driven_axle": "rear", "steer.angle_deg": 6.0},
                                  {"simulation.step_schedule": "fixed"}],
                         ids=["h055", "h055_rear_6deg", "h055_fixed_step"])
def test_the_force_columns_are_the_applied_forces(keys):
    """With load transfer the lateral-force columns are the forces the model applied (at the
    wheel loads of the lagged accelerations, after the ellipse), not the static-load law: in
    the steady turn at the end F_yf cos δ + F_yr = m a_y within 1e-5 relative (measured 1e-8
    to 1e-6; the static-load law at the same slip angles is 4.3 % off on the 1° step)."""
    scenario = _car("tir_sedan", **{"vehicle.cog_height": 0.55, **keys})
    result = simulate(scenario)
    steer = np.radians(result["steer_deg"][-1])
    lateral = (result["lateral_force_front_N"][-1] * np.cos(steer)
               + result["lateral_force_rear_N"][-1])
    inertial = scenario.vehicle.mass * result["lateral_acceleration_m_s2"][-1]
    assert abs(lateral - inertial) <= 1e-5 * abs(inertial)


@pytest.mark.parametrize("name, keys", [
    ("tyre_mf", {"vehicle.cog_height": 0.5, "vehicle.driven_axle": "front",
                 "steer.angle_deg": 2.0}),
    ("double_lane_change", {"vehicle.cog_height": 0.5, "vehicle.driven_axle": "rear"}),
    ("tir_sedan", {"vehicle.cog_height": 0.55, "vehicle.driven_axle": "rear"}),
    ("van_tir", {"vehicle.tyres_per_axle": 1}),
    ("van_tir", {}),
], ids=["mf_front", "driver_rear", "tir_rear", "file_combined_slip", "file_combined_python"])
def test_both_user_function_paths_give_the_same_run(name, keys):
    """The loaded force function recorded as an Exudyn symbolic function and run as Python
    give the same yaw rate (within 1e-9 °/s; measured bit-identical), with a driver too, and
    on the file's own combined slip: with one tyre an axle (a node of 4: ã and a slip ratio
    an axle) recorded as symbolic; with two (6 coordinates, past Exudyn's symbolic limit) the
    item runs as Python on both paths (model/loaded.py symbolic_fits) and the rest of the model
    as asked."""
    runs = [simulate(_car(name, **keys, **{"simulation.user_functions": path}))
            for path in ("symbolic", "python")]
    assert np.abs(runs[0]["yaw_rate_deg_s"] - runs[1]["yaw_rate_deg_s"]).max() <= 1e-9


@pytest.mark.parametrize("keys, key", [({"vehicle.cog_height": 0.5}, "vehicle.cog_height"),
                                       ({"vehicle.driven_axle": "rear"}, "vehicle.driven_axle")])
def test_the_modes_of_the_loaded_model_are_refused(keys, key):
    """Exudyn's linearisation of the loaded model (two massless lag coordinates) is not
    projected yet: a one-line error naming the key, not numpy's LinAlgError."""
    from exu_bicycle.model import linearise
    with pytest.raises(ScenarioError) as error:
        linearise(build_model(_car("critical", **keys)))
    assert error.value.key == key


@pytest.mark.parametrize("path", ["symbolic", "python"])
def test_the_node_holds_the_pure_slip_forces_it_is_given(path):
    """The node's two force coordinates (model/loaded.py: each axle's pure-slip F_y0, read by
    the rest of the force function) are the pure-slip forces of the state at every output
    sample, recomputed here on numpy from the body's sensors and the lagged accelerations:
    within 2e-5 of the axle's peak force |F_y0| (the modified Newton iteration stops at a
    relative residual of 1e-5, newton.relativeTolerance; measured 6e-6 front, 3e-6 rear, in
    the step's transient, 3e-8 in the steady turn), on the rear-driven tir sedan's 6° step
    (front axle near its limit)."""
    from exu_bicycle.model import solve
    from exu_bicycle.physics.loaded_axles import pure_slip
    from exu_bicycle.simulate import on_output_grid
    scenario = _car("tir_sedan", **{"vehicle.cog_height": 0.55, "vehicle.driven_axle": "rear",
                                    "steer.angle_deg": 6.0, "simulation.step_schedule": "fixed",
                                    "simulation.user_functions": path})
    histories, _ = solve(build_model(scenario))
    grid = on_output_grid(scenario, histories)[0]
    held = grid["loaded_accelerations"]
    u, v = grid["body_velocity_local"][:, 0], grid["body_velocity_local"][:, 1]
    steer = scenario.steer.steer_angle(grid["time"])
    state = pure_slip(scenario, u, v, grid["body_angular_velocity"][:, 2], steer, held[:, 0],
                      held[:, 1])
    for k, force in enumerate(state["lateral"]):
        assert np.abs(held[:, 2 + k] - force).max() <= 2e-5 * np.abs(force).max()
    assert np.abs(state["lateral"][0]).max() > 3000.0  # the step does load the tyres


def test_a_symbolic_generic_item_is_recorded_with_sized_vectors():
    """Exudyn records an ObjectGenericODE2 force function with q, q̇ as empty symbolic vectors;
    model/build.py sizes them first, so the range-checked module records the loaded car
    (before: 'VectorExpressionBase::operator[] index out of range', and the fast module read
    past the vector's end; .ci/run runs the symbolic loaded tests on the range-checked module),
    and refuses more coordinates than Exudyn 1.13's symbolic vectors survive (8 crash the
    process) with a message instead of a crash."""
    from exu_bicycle.model.build import SYMBOLIC_VECTOR_LIMIT, _sized
    from exu_bicycle.model.engine import exu
    seen = []

    def record(mbs, t, item, q, q_t):
        seen.append((q.NumberOfItems(), q_t.NumberOfItems()))
        return [q[i] for i in range(7)]
    q, q_t = exu.symbolic.Vector("sized_test_q", []), exu.symbolic.Vector("sized_test_q_t", [])
    _sized(record, 7)(None, 0.0, 0, q, q_t)
    assert seen == [(7, 7)]
    with pytest.raises(RuntimeError, match="record this item as Python"):
        _sized(record, SYMBOLIC_VECTOR_LIMIT + 1)


@pytest.mark.parametrize("keys", [{"vehicle.cog_height": 0.55, "vehicle.driven_axle": "rear"},
                                  {"vehicle.driven_axle": "front"}], ids=["h055_rear", "h0_front"])
def test_the_loaded_columns(keys, tmp_path):
    """A loaded run adds the four wheel loads and the two axles' longitudinal forces
    (result.LOADED_COLUMNS) after the usual columns, in the CSV (with their units) and the ADAMS
    file: the loads sum to m g at every sample (within 1e-9 relative: the transfer moves load,
    never makes it), and in the steady turn at the end the right wheels (outer: a left turn)
    carry more than the left ones with h > 0 and the same without; the rear axle drives
    (F_x > 0, the front's 0) when the rear is driven. Plain cars have none of the columns."""
    from exu_bicycle.result import COLUMNS, LOADED_COLUMNS
    scenario = _car("tir_sedan", **keys)
    result = simulate(scenario)
    assert list(result.columns) == [*COLUMNS, *LOADED_COLUMNS]
    loads = np.array([result[name] for name in list(LOADED_COLUMNS)[:4]])
    weight = scenario.vehicle.mass * 9.81  # the study's g (schema.GRAVITY)
    assert np.abs(loads.sum(axis=0) - weight).max() <= 1e-9 * weight
    front_left, front_right, rear_left, rear_right = loads[:, -1]
    if scenario.vehicle.cog_height > 0.0:
        assert front_right > front_left + 100.0 and rear_right > rear_left + 100.0
        assert result["longitudinal_force_rear_N"][-1] > 0.0
        assert result["longitudinal_force_front_N"][-1] == 0.0
    else:
        assert front_right == pytest.approx(front_left) and rear_right == pytest.approx(rear_left)
    header = [line for line in result.to_csv(tmp_path / "run.csv").read_text().splitlines()
              if not line.startswith("#")][0]
    assert header.split(",")[-6:] == list(LOADED_COLUMNS)
    assert "wheel_load.FRONT_LEFT" in result.to_adams(tmp_path / "run.tab").read_text()
    assert list(simulate(_car("tir_sedan")).columns) == list(COLUMNS)
