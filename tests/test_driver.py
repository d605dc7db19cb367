"""The path-following driver (steer.shape = "path", [driver] keys): it holds a 100 m circle at
20 m/s on the study's three cars, its settled steer is the linear theory's steady steer, its
limits hold, both user-function kinds give the same run, and bad [driver] keys are refused."""
import math

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle.analysis.manoeuvre_metrics import measure
from exu_bicycle.cli import main
from exu_bicycle.theory.manoeuvres import linear_theory
from tests.conftest import ROOT, assert_bad_manoeuvre_file

RADIUS, SPEED, G = 100.0, 20.0, 9.81
CIRCLE = {"steer.shape": "path", "steer.radius": RADIUS, "speed.mode": "constant",
          "speed.initial": SPEED, "simulation.end_time": 20.0}


def _scenario(car, **extra):
    return exu_bicycle.load_scenario(ROOT / "scenarios" / f"{car}.toml", {**CIRCLE, **extra})


@pytest.fixture(scope="module")
def circles():
    """The three cars on the circle (20 s each, ~0.1 s a run)."""
    return {car: exu_bicycle.simulate(_scenario(car)) for car in ("critical", "under", "over")}


def _steady_steer_deg(scenario) -> float:
    """l/R + K a_y with a_y = V²/R, K = W_f/C_f - W_r/C_r [rad/g], from the keys alone
    (Milliken & Milliken 1995, ch. 5) — not through exu_bicycle.theory."""
    v = scenario.vehicle
    a, l = v.cog_to_front_axle, v.wheelbase
    front, rear = v.mass * G * (l - a) / l, v.mass * G * a / l
    cf = scenario.tyres.cornering_stiffness_front  # N/rad (the file's N/deg converted)
    cr = scenario.tyres.cornering_stiffness_rear
    k = front / cf - rear / cr
    return math.degrees(l / RADIUS + k * (SPEED ** 2 / RADIUS) / G)


@pytest.mark.parametrize("car", ["critical", "under", "over"])
def test_the_driver_holds_a_100_m_circle_at_20_m_s(circles, car):
    """Settled (last 2 s of 20 s) lateral error of the CoG < 0.05 m (the issue's bound; measured
    0.0001 / 0.012 / 0.000 m: the understeering car's integral mode is the slowest)."""
    result = circles[car]
    assert result.scenario.tyres.model == "linear"
    metrics = measure(result.scenario.steer, result)
    assert metrics["settled_lateral_error_m"] < 0.05
    # the error is the distance from the circle, measured here from the track itself
    window = result.time >= result.time[-1] - 2.0
    distance = np.hypot(result["x_m"][window], result["y_m"][window] - RADIUS)
    assert np.max(np.abs(distance - RADIUS)) < 0.05


@pytest.mark.parametrize("car", ["critical", "under", "over"])
def test_the_settled_steer_is_the_steady_state_steer_of_the_linear_theory(circles, car):
    """Mean steer over the last 2 s within 2 % of l/R + K a_y (the issue's bound; measured
    0.02 / 0.09 / 0.02 %: what is left of the transient)."""
    result = circles[car]
    expected = _steady_steer_deg(result.scenario)
    settled = measure(result.scenario.steer, result)["settled_steer_deg"]
    assert settled == pytest.approx(expected, rel=0.02)
    # the three cars differ by far more than the tolerance: the test can tell them apart
    assert abs(_steady_steer_deg(_scenario("under")) - _steady_steer_deg(_scenario("over"))) > 0.5


def test_the_theory_of_a_circle_is_the_same_driver_on_the_linear_bicycle(circles):
    """The theory Result (linear bicycle + the same driver) settles to l/R + K a_y as well."""
    scenario = circles["under"].scenario
    theory = linear_theory(scenario)
    metrics = measure(scenario.steer, theory)
    assert metrics["settled_steer_deg"] == pytest.approx(_steady_steer_deg(scenario), rel=0.02)
    assert metrics["settled_lateral_error_m"] < 0.05


def test_steer_and_steer_rate_limits_hold_and_the_column_is_the_applied_steer():
    """The circle needs 1.5 deg; limited to 1 deg and 2 deg/s the column never exceeds them
    (the sensor reads the front block's yaw relative to the body: the constraint holds it to
    the solver's tolerance, 1e-9 deg allowed)."""
    scenario = _scenario("critical", **{"driver.steer_limit_deg": 1.0,
                                        "driver.steer_rate_limit_deg_s": 2.0,
                                        "simulation.end_time": 3.0})
    result = exu_bicycle.simulate(scenario)
    steer = result["steer_deg"]
    assert np.max(np.abs(steer)) <= 1.0 + 1e-9
    assert np.max(np.abs(steer)) == pytest.approx(1.0, abs=1e-9)  # the limit is reached
    rate = np.abs(np.diff(steer)) / scenario.simulation.output_step
    assert np.max(rate) <= 2.0 + 1e-6
    assert np.max(rate) == pytest.approx(2.0, rel=1e-6)


def test_python_user_functions_run_the_same_driver():
    symbolic = exu_bicycle.simulate(_scenario("over", **{"simulation.end_time": 3.0}))
    python = exu_bicycle.simulate(_scenario("over", **{"simulation.end_time": 3.0,
                                                       "simulation.user_functions": "python"}))
    assert np.max(np.abs(symbolic["steer_deg"] - python["steer_deg"])) < 1e-9
    assert np.max(np.abs(symbolic["y_m"] - python["y_m"])) < 1e-9
    assert np.max(np.abs(symbolic["steer_deg"])) > 1.0  # the driver did steer


def test_a_polyline_of_the_circle_is_followed_like_the_circle(tmp_path):
    """file = a CSV of points on the circle (2 m apart): same settled steer within 0.5 %,
    settled error < 0.05 m (chord sag of 2 m chords on R = 100 m: 5 mm)."""
    angle = np.arange(0.0, 500.0, 2.0) / RADIUS
    lines = ["x_m,y_m"] + [f"{RADIUS * math.sin(t):.6f},{RADIUS * (1 - math.cos(t)):.6f}" for t in angle]
    (tmp_path / "circle.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "s.toml").write_text('[steer]\nshape = "path"\nfile = "circle.csv"\n')
    scenario = exu_bicycle.load_scenario(tmp_path / "s.toml", {
        k: v for k, v in CIRCLE.items() if not k.startswith("steer.")})
    result = exu_bicycle.simulate(scenario)
    metrics = measure(scenario.steer, result)
    assert metrics["settled_lateral_error_m"] < 0.05
    assert metrics["settled_steer_deg"] == pytest.approx(_steady_steer_deg(scenario), rel=0.005)


@pytest.mark.parametrize("setting, named", [
    ("driver.gain=-1", "driver.gain"),
    ("driver.preview=1", "driver.preview"),
    ("driver.steer_limit_deg=90", "driver.steer_limit_deg"),
    ("driver.steer_rate_limit_deg_s=0", "driver.steer_rate_limit_deg_s"),
    ("driver.integral_time=0.1", "driver.integral_time"),
    ("steer.radius=0", "steer.radius"),
])
def test_bad_driver_keys_exit_2_with_one_line(tmp_path, capsys, setting, named):
    scenario = ROOT / "scenarios" / "critical.toml"
    code = main(["run", str(scenario), "--out", str(tmp_path), "--set", "steer.shape=path",
                 "--set", "steer.radius=100", "--set", setting])
    err = capsys.readouterr().err
    assert code == 2
    assert named in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not list(tmp_path.iterdir())


def test_a_model_solved_again_or_after_another_starts_its_driver_afresh():
    """The driver's memory (integral, previous command) and the shared Exudyn variable are
    reset before each solve: solving another model in between, or the same model twice (what
    simulate does when the solver's steps leave the output grid), gives the same run."""
    from exu_bicycle import model
    scenario = _scenario("critical", **{"simulation.end_time": 3.0})
    first = model.build_model(scenario)
    other = model.build_model(scenario.updated({"steer.radius": -50.0}))
    alone, _ = model.solve(model.build_model(scenario))
    model.solve(other)
    after_other, _ = model.solve(first)
    again, _ = model.solve(first)
    for histories in (after_other, again):
        assert np.array_equal(histories["steer"], alone["steer"])
        assert np.array_equal(histories["body_position"], alone["body_position"])


def test_good_driver_keys_are_taken_and_change_the_run(tmp_path):
    """The counterpart of the refusals above: the same keys with allowed values run (exit 0),
    and a different gain gives a different steer history."""
    scenario = ROOT / "scenarios" / "critical.toml"
    common = ["--set", "steer.shape=path", "--set", "steer.radius=100", "--set",
              "simulation.end_time=2.0"]
    for gain in (1, 3):
        out = tmp_path / f"gain{gain}"
        assert main(["run", str(scenario), "--out", str(out), *common,
                     "--set", f"driver.gain={gain}"]) == 0
    one = exu_bicycle.read_csv(tmp_path / "gain1" / "critical.csv")
    three = exu_bicycle.read_csv(tmp_path / "gain3" / "critical.csv")
    assert np.max(np.abs(one["steer_deg"] - three["steer_deg"])) > 0.01


BAD_PATHS = {
    "the same point twice": ("x_m,y_m\n0,0\n1,0\n1,0\n", "line 4"),
    "not a number": ("x_m,y_m\n0,0\n1,abc\n", "line 3"),
    "no y column": ("x_m,z_m\n0,0\n1,1\n", "line 1"),
    "one point": ("x_m,y_m\n0,0\n", "at least two rows"),
    "longer than 100 km": ("x_m,y_m\n0,0\n1e300,0\n", "the path is 1e+300 m long; at most 100000 m"),
    "overflowing length": ("x_m,y_m\n-1.5e308,0\n1.5e308,0\n", "the path is inf m long"),
}


@pytest.mark.parametrize("case", sorted(BAD_PATHS))
def test_a_bad_path_file_is_one_line_naming_the_file_and_line(case, tmp_path):
    assert_bad_manoeuvre_file(tmp_path, "path", "path.csv", *BAD_PATHS[case])
