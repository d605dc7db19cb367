"""The fishhook, braking in a turn (ISO 7975), power-off in a turn (ISO 9816) and the
straight-line stop: the speed modes against their closed forms, the metrics on constructed
histories with known values, the new shapes through every command, bad input."""
import math

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle.analysis.manoeuvre_metrics import measure
from exu_bicycle.cli import main
from exu_bicycle.physics.speed_control import SPEED_GAIN
from exu_bicycle.result import COLUMNS, Result
from exu_bicycle.schema import GRAVITY
from exu_bicycle.theory.manoeuvres import linear_theory
from tests.conftest import SCENARIOS, not_rendered
from tests.conftest import csv_rows as _rows

NEW = ["fishhook", "braking_in_turn", "lift_off_in_turn", "straight_stop"]


# --- the speed modes against closed forms --------------------------------------------------

def test_the_braked_car_follows_u0_minus_d_t_and_stops_in_u0_squared_over_2d():
    """u(t) = u0 - d (t - t_b) while the controller holds the target (it feeds -d forward from
    t_b on, so it has no lag of its own; the bound d/k = 0.35 m/s is what feedback alone would
    lag). Measured: 1e-10 m/s at the solver's steps, 0.0095 m/s at the output sample after the
    brake's end (interpolated across the kink, d h / 8 at h = 0.01 s; test 0.05), 6e-11 m/s
    0.3 s from the kinks (test 1e-3). The distance to the brake's end is
    u0 t_b + (u0^2 - u_e^2)/(2d) within d/k^2 = 0.0175 m (measured 5e-5)."""
    scenario = exu_bicycle.load_scenario(SCENARIOS / "straight_stop.toml")
    speed = scenario.speed
    result = exu_bicycle.simulate(scenario)
    t, u = result.time, result["forward_speed_m_s"]
    target = speed.initial - np.minimum(speed.deceleration * np.maximum(t - speed.brake_start, 0.0),
                                        speed.initial - speed.brake_end_speed)
    error = np.abs(u - target)
    d = speed.deceleration
    assert error.max() <= d / SPEED_GAIN and error.max() < 0.05
    settled = ((t > speed.brake_start + 0.3) & (t < speed.brake_end)) | (t > speed.brake_end + 0.3)
    assert error[settled].max() < 1e-3  # 0.3 s after each corner of the target
    assert not result.info["speed_force_limited"]  # 7 m/s^2 < mu g
    distance = np.interp(speed.brake_end, t, result["x_m"])
    closed = speed.initial * speed.brake_start + (speed.initial ** 2 - speed.brake_end_speed ** 2) / (2 * d)
    assert abs(distance - closed) < d / SPEED_GAIN ** 2
    metrics = measure(scenario.steer, result)
    assert metrics["stopping_distance_m"] == pytest.approx(speed.initial ** 2 / (2 * d), abs=0.05)
    assert metrics["mean_fully_developed_deceleration_m_s2"] == pytest.approx(d, rel=1e-3)
    assert metrics["lateral_deviation_m"] == 0.0 and metrics["peak_yaw_rate_deg_s"] == 0.0


def test_a_brake_beyond_the_tyres_is_bounded_and_recorded():
    scenario = exu_bicycle.load_scenario(SCENARIOS / "straight_stop.toml",
                                         {"speed.deceleration": 12.0})
    result = exu_bicycle.simulate(scenario)
    assert result.info["speed_force_limited"]
    mean = measure(scenario.steer, result)["mean_fully_developed_deceleration_m_s2"]
    assert mean == pytest.approx(scenario.tyres.friction_coefficient * GRAVITY, rel=1e-3)


def test_the_lifted_off_car_coasts_on_the_closed_form():
    """Straight (0° held), after lift-off m du/dt = -F_c - c u^2, whose solution is
    u = s tan(atan(u0/s) - c s (t - t_l)/m), s = sqrt(F_c/c); before it u = u0. The tyres carry
    nothing straight ahead. Measured 8e-7 m/s (test: 1e-5)."""
    scenario = exu_bicycle.load_scenario(SCENARIOS / "lift_off_in_turn.toml", {"steer.angle_deg": 0.0})
    speed, m = scenario.speed, scenario.vehicle.mass
    result = exu_bicycle.simulate(scenario)
    s = math.sqrt(speed.coast_force / speed.coast_drag_coefficient)
    tau = np.maximum(result.time - speed.lift_off_time, 0.0)
    closed = s * np.tan(np.arctan(speed.initial / s) - speed.coast_drag_coefficient * s * tau / m)
    assert np.abs(result["forward_speed_m_s"] - closed).max() < 1e-5


@pytest.mark.parametrize("stem", ["braking_in_turn", "lift_off_in_turn"])
def test_the_multibody_turn_and_the_varying_speed_theory_agree_on_linear_tyres(stem):
    """Two implementations of the same equations (linear tyres, the speed law): the Exudyn
    three-block model and the theory's RK4 of the linear bicycle at the varying speed. Measured
    0.0029 °/s and 0.0017 m/s (braking), 0.0028 °/s and 0.0003 m/s (lift-off); test 0.05 °/s,
    0.05 m/s (the model's step-size bar)."""
    scenario = exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml", {"tyres.model": "linear"})
    multibody, theory = exu_bicycle.simulate(scenario), linear_theory(scenario)
    assert np.abs(multibody["yaw_rate_deg_s"] - theory["yaw_rate_deg_s"]).max() < 0.05
    assert np.abs(multibody["forward_speed_m_s"] - theory["forward_speed_m_s"]).max() < 0.05


@pytest.mark.parametrize("user_functions", ["symbolic", "python"])
@pytest.mark.parametrize("stem", NEW)
def test_the_new_scenarios_match_the_independent_ode(stem, user_functions):
    """The three-block model against tests/references/bicycle_ode.py (the equations written
    out, the brake and lift-off modes included) on the shipped files, before any spin.
    Measured: 0.016 °/s (the fishhook at 0.95 g, before its spin), 0.0007 °/s in the turns;
    speed 0.0095 m/s (the straight stop's interpolated sample after the brake's end, see
    test_one_body.SPEED_BARS), else 3e-4 m/s. Test: 0.05 °/s, 0.012 m/s."""
    from tests.references.bicycle_ode import solve_reference
    scenario = exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml",
                                         {"simulation.user_functions": user_functions})
    result, reference = exu_bicycle.simulate(scenario), solve_reference(scenario)
    spin = result.info["spin_time_s"]
    keep = result.time <= (spin if spin is not None else result.time[-1])
    assert np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"])[keep].max() < 0.05
    assert np.abs(result["forward_speed_m_s"] - reference["forward_speed_m_s"])[keep].max() < 0.012


# --- metrics on constructed histories ------------------------------------------------------

def _result(scenario, time, **columns):
    full = {name: np.zeros_like(time) for name in COLUMNS}
    full["time_s"] = time
    full.update(columns)
    return Result(columns=full, scenario=scenario, info={})


def _braking(t0=3.0, end=5.0):
    return exu_bicycle.Scenario().updated({
        "steer.shape": "braking_in_turn", "steer.start": 0.5, "speed.mode": "brake",
        "speed.initial": 20.0, "speed.brake_start": t0, "simulation.end_time": end})


def test_turn_metrics_of_a_car_that_stays_on_its_circle_while_it_slows():
    """On a circle of 100 m at V = 20 - 4 (t - t0): ψ̇ = V/R, so the ratio at 1 s is 16/20, the
    yaw-rate deviation against the circle and the path deviation are 0."""
    scenario, R, t0 = _braking(), 100.0, 3.0
    t = np.linspace(0.0, 5.0, 5001)
    v = 20.0 - 4.0 * np.maximum(t - t0, 0.0)
    angle = (20.0 * t - 2.0 * np.maximum(t - t0, 0.0) ** 2) / R  # ∫ V dt / R
    result = _result(scenario, t, yaw_rate_deg_s=np.degrees(v / R), speed_m_s=v,
                     forward_speed_m_s=v, heading_deg=np.degrees(angle),
                     x_m=R * np.sin(angle), y_m=R * (1.0 - np.cos(angle)),
                     lateral_acceleration_m_s2=v ** 2 / R)
    m = measure(scenario.steer, result)
    assert m["yaw_rate_ratio_1_0_s"] == pytest.approx(16.0 / 20.0, rel=1e-9)
    assert m["yaw_rate_ratio_0_5_s"] == pytest.approx(18.0 / 20.0, rel=1e-9)
    assert abs(m["yaw_rate_deviation_1_0_s_deg_s"]) < 1e-9
    assert abs(m["path_deviation_1_0_s_m"]) < 1e-6 and abs(m["path_deviation_0_5_s_m"]) < 1e-6
    assert m["mean_deceleration_1_0_s_m_s2"] == pytest.approx(4.0, rel=1e-9)
    assert m["initial_radius_m"] == pytest.approx(R, rel=1e-9)
    assert m["initial_lateral_acceleration_m_s2"] == pytest.approx(4.0, rel=1e-9)


@pytest.mark.parametrize("turn", [1.0, -1.0])
def test_turn_metrics_of_a_car_that_tightens_onto_a_smaller_circle(turn):
    """At t0 the car leaves the 100 m circle for the tangent 80 m one at the same 20 m/s: the
    ratio is R0/R1, the yaw-rate deviation V/R1 - V/R0 (+: turning in, either direction), the
    path deviation R0 - |p - c0| from the geometry of two tangent circles."""
    scenario, t0, V, R0, R1 = _braking(), 3.0, 20.0, 100.0, 80.0
    if turn < 0:
        scenario = scenario.updated({"steer.angle_deg": -2.0})
    t = np.linspace(0.0, 5.0, 5001)
    before = np.minimum(t, t0) * V / R0
    after = np.maximum(t - t0, 0.0) * V / R1
    # on the first circle (centre (0, R0)) to p0, then on the second (centre p0 + R1 n)
    phi0 = t0 * V / R0
    p0 = np.array([R0 * np.sin(phi0), R0 * (1 - np.cos(phi0))])
    normal = np.array([-np.sin(phi0), np.cos(phi0)])
    x = np.where(t <= t0, R0 * np.sin(before), p0[0] + R1 * (np.sin(phi0 + after) - np.sin(phi0)))
    y = np.where(t <= t0, R0 * (1 - np.cos(before)), p0[1] - R1 * (np.cos(phi0 + after) - np.cos(phi0)))
    heading = before + after
    yaw = np.where(t <= t0, V / R0, V / R1)
    result = _result(scenario, t, yaw_rate_deg_s=turn * np.degrees(yaw), speed_m_s=np.full_like(t, V),
                     forward_speed_m_s=np.full_like(t, V), heading_deg=turn * np.degrees(heading),
                     x_m=x, y_m=turn * y)
    m = measure(scenario.steer, result)
    assert m["yaw_rate_ratio_1_0_s"] == pytest.approx(R0 / R1, rel=1e-6)
    assert m["yaw_rate_deviation_1_0_s_deg_s"] == pytest.approx(math.degrees(V / R1 - V / R0), rel=1e-6)
    for after_s in (0.5, 1.0):
        phi = V * after_s / R1  # on the second circle, seen from the first circle's centre
        c0 = p0 + R0 * normal
        p = np.array([p0[0] + R1 * (np.sin(phi0 + phi) - np.sin(phi0)),
                      p0[1] - R1 * (np.cos(phi0 + phi) - np.cos(phi0))])
        expected = R0 - math.hypot(*(p - c0))
        tag = f"{after_s:.1f}".replace(".", "_")
        assert expected > 0.0
        assert m[f"path_deviation_{tag}_s_m"] == pytest.approx(expected, rel=1e-4)
    # the same tangent-circle geometry in closed form: |p - c0|^2 = (R0 - R1)^2 + R1^2
    # + 2 (R0 - R1) R1 cos(phi) ... at 1 s, phi = 0.25: checked against it
    phi = V * 1.0 / R1
    closed = R0 - math.sqrt((R0 - R1) ** 2 + R1 ** 2 + 2 * (R0 - R1) * R1 * math.cos(phi))
    assert m["path_deviation_1_0_s_m"] == pytest.approx(closed, rel=1e-4)


def test_the_lift_off_metrics_take_t0_from_the_lift_off():
    scenario = exu_bicycle.Scenario().updated({
        "steer.shape": "lift_off_in_turn", "steer.start": 0.5, "speed.mode": "lift_off",
        "speed.initial": 20.0, "speed.lift_off_time": 2.0, "simulation.end_time": 5.0})
    t = np.linspace(0.0, 5.0, 501)
    yaw = np.where(t < 2.0, 10.0, 10.0 - 2.0 * (t - 2.0))  # falls 2 deg/s per s from t0 = 2 s
    result = _result(scenario, t, yaw_rate_deg_s=yaw, speed_m_s=np.full_like(t, 20.0))
    m = measure(scenario.steer, result)
    assert m["yaw_rate_ratio_1_0_s"] == pytest.approx(0.8) and m["yaw_rate_ratio_0_5_s"] == pytest.approx(0.9)
    assert m["yaw_rate_deviation_1_0_s_deg_s"] == pytest.approx(-2.0)


def test_the_stop_metrics_of_a_constant_deceleration():
    """u = 25 - 5 (t - 1) to 1 m/s: MFDD 5 m/s^2, stopping distance 25^2/10 = 62.5 m and time
    5 s exactly (the extrapolation uses the same deceleration)."""
    scenario = exu_bicycle.Scenario().updated({
        "steer.shape": "straight_stop", "speed.mode": "brake", "speed.initial": 25.0,
        "speed.brake_start": 1.0, "speed.deceleration": 5.0, "simulation.end_time": 6.0})
    t = np.linspace(0.0, 6.0, 60001)
    tau = np.clip(t - 1.0, 0.0, 4.8)
    u = 25.0 - 5.0 * tau
    x = 25.0 * np.minimum(t, 1.0) + 25.0 * tau - 2.5 * tau ** 2 + 1.0 * np.maximum(t - 5.8, 0.0)
    result = _result(scenario, t, speed_m_s=u, forward_speed_m_s=u, x_m=x, y_m=np.full_like(t, 0.3))
    m = measure(scenario.steer, result)
    assert m["mean_fully_developed_deceleration_m_s2"] == pytest.approx(5.0, rel=1e-6)
    assert m["stopping_distance_m"] == pytest.approx(62.5, rel=1e-6)
    assert m["stopping_time_s"] == pytest.approx(5.0, rel=1e-6)
    assert m["lateral_deviation_m"] == pytest.approx(0.0, abs=1e-12)


def _fishhook(extra=None):
    return exu_bicycle.Scenario().updated({"steer.shape": "fishhook", "steer.start": 1.0,
                                           "steer.angle_deg": 6.0, "speed.mode": "constant",
                                           "speed.initial": 22.0, "simulation.end_time": 6.0,
                                           **(extra or {})})


def test_the_fishhook_input_at_its_corners():
    """6° at 45 °/s: T = 2/15 s; +6° from T to T + 0.25 s, -6° from 3T + 0.25 s for 3 s, 0 after
    4T + 3.25 s."""
    steer = _fishhook().steer
    T = 6.0 / 45.0
    times = [1.0, 1.0 + T / 2, 1.0 + T, 1.0 + T + 0.25, 1.0 + 2 * T + 0.25, 1.0 + 3 * T + 0.25,
             1.0 + 3 * T + 3.25, 1.0 + 3.5 * T + 3.25, 1.0 + 4 * T + 3.25, 5.9]
    expected = [0.0, 3.0, 6.0, 6.0, 0.0, -6.0, -6.0, -3.0, 0.0, 0.0]
    np.testing.assert_allclose(np.degrees(steer.steer_angle(np.array(times))), expected, atol=1e-12)
    assert steer.breakpoints() == pytest.approx([times[0], times[2], times[3], times[5], times[6], times[8]])


def test_fishhook_metrics_peaks_spin_and_wheel_loads():
    """Constructed: yaw rate +10 then -30 °/s, sideslip beyond 30° from 4 s (a spin), a_y = 11
    m/s^2 at constant speed. Wheel loads by hand (Milliken ch. 18, roll centres on the ground):
    axle load/2 - m a_y h/t share; the front inner wheel lifts at 11 m/s^2, the rear does not."""
    h, share, track = 0.55, 0.6, 1.4
    scenario = _fishhook({"vehicle.cog_height": h, "vehicle.roll_stiffness_front_share": share,
                          "vehicle.track_front": track, "vehicle.track_rear": track})
    t = np.linspace(0.0, 6.0, 601)
    yaw = np.where(t < 1.5, 10.0 * np.sin(np.pi * (t - 1.0) / 0.5).clip(0),
                   -30.0 * np.sin(np.pi * (t - 1.5) / 2.0).clip(0))
    yaw = np.where(t < 1.0, 0.0, yaw)
    sideslip = np.where(t >= 4.0, 40.0, 5.0 * np.sin(np.pi * t / 4.0))
    ay = np.where(t < 1.0, 0.0, 11.0)
    result = _result(scenario, t, yaw_rate_deg_s=yaw, sideslip_deg=sideslip, lateral_acceleration_m_s2=ay,
                     forward_speed_m_s=np.full_like(t, 22.0))
    m = measure(scenario.steer, result)
    assert m["peak_yaw_rate_deg_s"] == pytest.approx(-30.0, rel=1e-3)
    assert m["peak_yaw_rate_after_reversal_deg_s"] == pytest.approx(-30.0, rel=1e-3)
    assert m["spun_out"] is True and m["spin_time_s"] == pytest.approx(4.0)
    assert m["peak_sideslip_deg"] == pytest.approx(5.0, rel=1e-3)  # before the spin only
    assert m["peak_lateral_acceleration_m_s2"] == pytest.approx(11.0)
    vehicle = scenario.vehicle
    weight = vehicle.mass * GRAVITY
    rear_half = weight * vehicle.cog_to_front_axle / vehicle.wheelbase / 2
    rear_inner = rear_half - vehicle.mass * 11.0 * h / track * (1 - share)
    front_inner = (weight * vehicle.cog_to_rear_axle / vehicle.wheelbase / 2
                   - vehicle.mass * 11.0 * h / track * share)
    assert front_inner < 0.0 < rear_inner
    assert m["minimum_wheel_load_N"] == 0.0 and m["inner_wheels_lift"] is False
    planar = measure(scenario.steer, _result(_fishhook(), t, yaw_rate_deg_s=yaw, sideslip_deg=sideslip,
                                             lateral_acceleration_m_s2=np.where(t < 1.0, 0.0, 5.0)))
    assert math.isnan(planar["minimum_wheel_load_N"]) and planar["inner_wheels_lift"] is None
    lifted = measure(scenario.steer, _result(scenario, t, sideslip_deg=np.zeros_like(t),
                                             lateral_acceleration_m_s2=np.full_like(t, 5.0),
                                             forward_speed_m_s=np.full_like(t, 22.0)))
    inner_at_5 = min(weight * vehicle.cog_to_front_axle / vehicle.wheelbase / 2
                     - vehicle.mass * 5.0 * h / track * (1 - share),
                     weight * vehicle.cog_to_rear_axle / vehicle.wheelbase / 2
                     - vehicle.mass * 5.0 * h / track * share)
    assert lifted["minimum_wheel_load_N"] == pytest.approx(inner_at_5, rel=1e-9)


# --- every command, bad input --------------------------------------------------------------

@pytest.mark.parametrize("stem", NEW)
def test_each_new_manoeuvre_runs_through_run_compare_report_sweep_and_animate(stem, tmp_path,
                                                                           monkeypatch):
    """Each command on the manoeuvre. ``compare`` renders its figures; ``report`` draws the
    same ones again (and the frequency figures the study's report renders), so there they are
    built but not rendered (:func:`tests.conftest.figures_not_rendered`)."""
    path = SCENARIOS / f"{stem}.toml"
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 0
    assert main(["compare", str(path), "--out", str(out)]) == 0
    metrics = {row["metric"]: row for row in _rows(out / f"{stem}_metrics.csv")}
    first = next(iter(metrics))
    assert metrics[first]["multibody"] != "" and metrics[first]["theory"] != ""
    assert (out / f"{stem}_{'stop' if stem == 'straight_stop' else 'instants'}.png").exists()
    vary = {"fishhook": "steer.angle_deg=2,3", "straight_stop": "speed.deceleration=6,7"}.get(
        stem, "steer.angle_deg=0.8,1.2")
    assert main(["sweep", str(path), "--vary", vary, "--workers", "1", "--out", str(out), "--quiet"]) == 0
    rows = _rows(out / f"{stem}_sweep.csv")
    assert [row["status"] for row in rows] == ["ok", "ok"] and rows[0][first] != ""
    with monkeypatch.context() as patch:
        not_rendered(patch)
        assert main(["report", str(path), "--out", str(out / "report")]) == 0
    assert first in (out / "report" / "report.md").read_text()
    assert main(["animate", str(out / f"{stem}.csv"), "--fps", "2", "--out", str(out), "--quiet"]) == 0
    assert (out / f"{stem}.gif").exists()


@pytest.mark.parametrize("overrides, key", [
    ({"steer.shape": "braking_in_turn"}, "speed.mode"),
    ({"steer.shape": "lift_off_in_turn", "speed.mode": "brake"}, "speed.mode"),
    ({"steer.shape": "straight_stop", "speed.mode": "constant"}, "speed.mode"),
    ({"steer.shape": "braking_in_turn", "speed.mode": "brake", "speed.brake_start": 1.0},
     "speed.brake_start"),
    ({"speed.mode": "brake", "speed.brake_end_speed": 40.0}, "speed.brake_end_speed"),
])
def test_a_shape_without_its_speed_mode_is_one_line_and_exit_2(overrides, key, cli):
    args = ["run", str(SCENARIOS / "baseline.toml"), "--out", "/nonexistent/never"]
    for name, value in overrides.items():
        args += ["--set", f"{name}={value}"]
    p = cli(*args)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and "Traceback" not in p.stderr


def test_the_fishhook_procedure_finds_a_first():
    """A = 6.5 x the 0.3 g angle of the slowly increasing steer at 50 mph: the same number as
    the shipped ramp.toml's fit at that speed on the same car (the fit range 0.1-0.375 g does
    not depend on the ramp's end angle), and the shipped fishhook.toml's 6.79°."""
    from exu_bicycle.study.fishhook import fishhook_scenario
    shipped = exu_bicycle.load_scenario(SCENARIOS / "fishhook.toml")
    fishhook, amplitude = fishhook_scenario(shipped)
    ramp = exu_bicycle.load_scenario(SCENARIOS / "ramp.toml", {
        "tyres.model": "magic_formula", "speed.initial": 50 * 1.609344 / 3.6})
    at_0_3g = measure(ramp.steer, exu_bicycle.simulate(ramp))["steer_at_0_3g_deg"]
    assert amplitude == pytest.approx(6.5 * at_0_3g, rel=1e-4)
    assert math.degrees(fishhook.steer.angle) == pytest.approx(amplitude, rel=1e-12)
    assert math.degrees(shipped.steer.angle) == pytest.approx(amplitude, abs=0.005)
    assert math.degrees(fishhook.steer.rate) * fishhook.vehicle.steering_ratio == pytest.approx(720.0)
    assert fishhook.simulation.end_time >= fishhook.steer.input_end + 1.0
