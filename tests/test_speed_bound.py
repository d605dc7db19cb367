"""The constant-speed controller's force is bounded by what the tyres can transmit, mu m g:
a spun car is no longer pumped up to thousands of m/s, the run records when the bound was
reached, normal runs and drive mode are unchanged."""
import math

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle.analysis.summary import summary_line
from tests.conftest import SCENARIOS
from tests.references.bicycle_ode import solve_reference

G = 9.81

#: the issue's two cases: (file, constant speed [m/s]); before the bound they ended at
#: 8383 and 1518 m/s
SPUN_CASES = [("baseline", 150.0), ("over", 60.0)]


def _constant(stem, speed, **extra):
    return exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml",
                                     {"speed.mode": "constant", "speed.initial": speed, **extra})


def _applied_force(result):
    """F_x [N] from the body's motion, m (du/dt - r v) + F_yf sin(delta): the body-frame
    equation, central differences of the sampled u - not the controller's code."""
    m = result.scenario.vehicle.mass
    u, v = result["forward_speed_m_s"], result["lateral_speed_m_s"]
    r = np.radians(result["yaw_rate_deg_s"])
    pull = result["lateral_force_front_N"] * np.sin(np.radians(result["steer_deg"]))
    return m * (np.gradient(u, result.time) - r * v) + pull


@pytest.mark.parametrize("stem, speed", SPUN_CASES)
def test_a_spun_car_never_ends_faster_than_it_started(stem, speed):
    # no tolerance needed: the bounded car ends at 6.0 and 27.0 m/s (measured), the
    # unbounded one at 8383 and 1518 m/s
    result = exu_bicycle.simulate(_constant(stem, speed))
    assert result.info["spun_out"]
    assert result["speed_m_s"][-1] <= speed, f"ends at {result['speed_m_s'][-1]:.3f} m/s"
    # and never faster than the start after the spin either (measured max 148.3 / 57.4 m/s)
    after = result.time >= result.info["spin_time_s"]
    assert result["speed_m_s"][after].max() <= speed
    # the bound was reached, before the spin, and is recorded
    assert result.info["speed_force_limited"] is True
    assert 2.0 < result.info["speed_force_limit_time_s"] < result.info["spin_time_s"]
    assert result.info["speed_force_limit_N"] == pytest.approx(906.0 * G)


@pytest.mark.parametrize("stem, speed", SPUN_CASES)
def test_the_applied_force_stays_within_mu_m_g(stem, speed):
    # from the motion, at h = 0.002 s: central differences of u in the spin are within
    # 0.6 % of the applied force there (12.8 % at 0.01 s), so 2 %; the unbounded controller
    # pushed with up to 3900 mu m g
    result = exu_bicycle.simulate(_constant(stem, speed, **{"simulation.output_step": 0.002,
                                                            "simulation.max_solver_step": 0.002}))
    limit = result.info["speed_force_limit_N"]
    force = _applied_force(result)
    assert np.abs(force).max() < 1.02 * limit, f"{np.abs(force).max() / limit:.3f} mu m g"
    # the recorded time is when the force reached the bound (within a sample)
    first = np.flatnonzero(np.abs(force) > 0.99 * limit)[0]
    assert abs(result.time[first] - result.info["speed_force_limit_time_s"]) <= 0.002 + 1e-9


def test_friction_coefficient_sets_the_bound():
    # mu = 0.5: half the force, reached earlier; the over car at 60 m/s still ends slower
    half = exu_bicycle.simulate(_constant("over", 60.0, **{"tyres.friction_coefficient": 0.5}))
    full = exu_bicycle.simulate(_constant("over", 60.0))
    assert half.info["speed_force_limit_N"] == pytest.approx(0.5 * 906.0 * G)
    assert half.info["speed_force_limit_time_s"] < full.info["speed_force_limit_time_s"]
    assert half["speed_m_s"][-1] <= 60.0


# Bounded runs against the independent ODE, which carries the same bound (tests/references/bicycle_ode.py,
# written from the equations). Before the spin the yaw rates agree as on the study cars
# (measured 0.008-0.013 deg/s; bar 0.05, test_multibody_vs_references); the forward speed
# agrees over the whole run, spin included (measured 0.0003 / 0.028 / 0.017 m/s; bar 0.1 m/s,
# while the unbounded model is thousands of m/s off).
@pytest.mark.parametrize("stem, speed", [("critical", 33.3), *SPUN_CASES])
def test_bounded_runs_match_the_bounded_ode(stem, speed):
    scenario = _constant(stem, speed)
    result = exu_bicycle.simulate(scenario)
    reference = solve_reference(scenario)
    assert result.info["speed_force_limited"]
    before = result.time < (result.info["spin_time_s"] or math.inf)
    yaw = np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"])[before].max()
    assert yaw < 0.05, f"{yaw:.4f} deg/s"
    forward = np.abs(result["forward_speed_m_s"] - reference["forward_speed_m_s"]).max()
    assert forward < 0.1, f"{forward:.4f} m/s"


@pytest.mark.parametrize("schedule, held", [("fixed", 4e-5), ("manoeuvre", 2e-4)])
def test_a_normal_constant_speed_run_is_unchanged(schedule, held):
    # the under car at 5 deg needs at most 0.22 mu m g to hold u (measured): the bound is
    # never reached and u is held as before (fixed 0.01 s steps: measured 1.6e-5 m/s, bar
    # 4e-5; the step schedule's 0.1 s steps in the steady turn: 5.7e-5 m/s, 2e-6 of u, bar 2e-4)
    result = exu_bicycle.simulate(_constant("under", 33.3, **{"simulation.step_schedule": schedule,
                                                              "simulation.max_solver_step": 0.01
                                                              if schedule == "fixed" else 0.1}))
    assert result.info["speed_force_limited"] is False
    assert result.info["speed_force_limit_time_s"] is None
    assert np.abs(result["forward_speed_m_s"] - 33.3).max() < held
    assert np.abs(_applied_force(result)).max() < 0.3 * result.info["speed_force_limit_N"]


def test_the_critical_car_at_5_deg_needs_more_than_the_tyres_give():
    # holding u at 33.3 m/s through its 4 g turn (linear tyres) takes 1.32 mu m g (measured
    # unbounded); bounded, it slows to 31.4 m/s, and the run says so
    result = exu_bicycle.simulate(_constant("critical", 33.3))
    assert result.info["speed_force_limited"] is True
    assert result.info["speed_force_limit_time_s"] == pytest.approx(3.0, abs=0.05)
    assert 31.0 < result["forward_speed_m_s"][-1] < 32.0
    assert ", speed force limited from 3.00 s, solve" in summary_line(result)


def test_drive_mode_is_not_bounded():
    # the study's drive force (60 kN) is 6.7 mu m g: at 20 m/s it accelerates the car at
    # (60000 - 53 * 20^2) / 906 = 42.8 m/s^2, more than mu g = 9.81 m/s^2
    scenario = exu_bicycle.load_scenario(SCENARIOS / "baseline.toml", {"speed.initial": 20.0})
    result = exu_bicycle.simulate(scenario)
    u = result["forward_speed_m_s"]
    acceleration = (u[1] - u[0]) / (result.time[1] - result.time[0])
    assert acceleration == pytest.approx((60000.0 - 53.0 * 20.0**2) / 906.0, rel=0.02)
    assert acceleration > 4.0 * G
    assert result.info["speed_force_limited"] is False
    assert result.info["speed_force_limit_N"] is None
    assert "speed force limited" not in summary_line(result)


# `run` in drive mode notes when speed.initial is not the speed at the steer (> 1 % off)
@pytest.mark.parametrize("overrides, noted", [
    (["speed.initial=20"], "33.64 m/s, not speed.initial = 20 m/s"),
    # the study's own drive (33.3 m/s, 1.05 % below the 33.65 m/s at the steer): no note on
    # every study file, docs/cli.md says it once (a value equal to the default is the default)
    ([], None),
    (["speed.initial=33.65"], None),                       # within 1 %
    (["speed.initial=20", "speed.mode=constant"], None),  # held by the controller
])
def test_run_notes_a_drive_speed_that_is_not_speed_initial(tmp_path, capsys, overrides, noted):
    from exu_bicycle.cli import main
    sets = [arg for value in ["simulation.end_time=2.5", *overrides] for arg in ("--set", value)]
    code = main(["run", str(SCENARIOS / "baseline.toml"), "--out", str(tmp_path), *sets])
    out, err = capsys.readouterr()
    assert code == 0 and len(out.strip().splitlines()) == 1 and out.startswith("baseline: ")
    if noted is None:
        assert err == ""
        return
    (line,) = err.strip().splitlines()
    assert line.startswith("exu-bicycle: note: baseline: in drive mode the speed at the steer (t = 2 s) is ")
    assert noted in line and "sqrt(drive_force/drag_coefficient) = 33.65 m/s" in line
    assert 'speed.mode = "constant"' in line and "error" not in line and "warning" not in line
