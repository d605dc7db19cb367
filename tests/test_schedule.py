"""The step schedule (exu_bicycle/schedule.py): its rules, its accuracy against the independent
ODE (tests/references/bicycle_ode.py), its output on the requested grid, and the fixed
schedule bit for bit as before.

Bars (the issue's): the scheduled run within 0.03 deg/s of the ODE's yaw rate with linear and
Magic Formula tyres, 0.1 deg/s with the study's tyre function (at fixed 0.01 s steps that car
is 0.136 deg/s off). Each case's measured error is in CASES.
"""
import math
import subprocess
import sys

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle import schedule
from exu_bicycle.manoeuvres import SHAPES, ClosedLoop
from exu_bicycle.physics import speed_control
from exu_bicycle.result import COLUMNS, SolverFailure
from tests.conftest import ROOT, SCENARIOS
from tests.references.bicycle_ode import solve_reference

LINEAR_BAR_DEG_S = 0.03
REPORT_TYRE_BAR_DEG_S = 0.1

RAMP_CAR = "critical"
RAMP = {"tyres.model": "magic_formula", "speed.mode": "ramp", "speed.initial": 3.0,
        "speed.ramp_rate": 1.0, "speed.ramp_start": 3.0, "speed.ramp_end_speed": 30.0,
        "steer.angle_deg": 2.0, "steer.start": 1.0, "simulation.end_time": 32.0}

#: name -> (scenario file, overrides, measured max |yaw rate - ODE| [deg/s] on this machine).
#: The study's cars, every manoeuvre file, and cars the schedule was not tuned on: other
#: CoG, speed, steer sign and size, a drive-mode car that starts off its speed balance and
#: steers at 0.3 s, a coasting car (no drive force: 6.8 m/s at the steer, its modes 5x
#: quicker than at the start), both nonlinear tyres on transient inputs, Magic Formula spins.
CASES = {
    "critical": ("critical", {}, 0.0130),
    "under": ("under", {}, 0.0078),
    "over": ("over", {}, 0.0156),
    "baseline": ("baseline", {}, 0.0116),
    "tyre": ("tyre", {}, 0.0587),
    "tyre_mf": ("tyre_mf", {}, 0.0066),
    "pulse": ("pulse", {}, 0.0013),
    "ramp": ("ramp", {}, 0.0145),
    "sine": ("sine", {}, 0.0085),
    "sine_with_dwell": ("sine_with_dwell", {}, 0.0035),
    "table": ("table", {}, 0.0007),
    "swept_sine": ("swept_sine", {"steer.duration": 6.0, "steer.frequency_start_hz": 0.5,
                                  "simulation.end_time": 8.0}, 0.0031),
    "cog_1.0_20ms_2deg": ("baseline", {"vehicle.cog_to_front_axle": 1.0, "speed.mode": "constant",
                                       "speed.initial": 20.0, "steer.angle_deg": 2.0}, 0.002),
    "cog_0.95_28ms_-3deg": ("baseline", {"vehicle.cog_to_front_axle": 0.95, "speed.initial": 28.0,
                                         "steer.angle_deg": -3.0}, 0.0046),
    "early_steer_25ms": ("baseline", {"steer.start": 0.3, "speed.initial": 25.0}, 0.0119),
    "coasting": ("baseline", {"speed.drive_force": 0.0}, 0.0019),
    "mf_sine_1hz_4deg": ("sine", {"tyres.model": "magic_formula", "steer.angle_deg": 4.0,
                                  "steer.frequency_hz": 1.0}, 0.0051),
    "report_pulse_3deg": ("pulse", {"tyres.model": "report", "steer.angle_deg": 3.0}, 0.0017),
    "mf_spin_cog_1.4_8deg": ("tyre_mf", {"steer.angle_deg": 8.0, "vehicle.cog_to_front_axle": 1.4}, 0.0147),
    # ISO 4138's constant steer on Magic Formula tyres, the speed ramp shortened (3 -> 30 m/s
    # at 1 m/s^2): the held step follows the rising speed (rule 4)
    "mf_ramp_3_to_30ms": (RAMP_CAR, RAMP, 0.0004),
}


def _bar(scenario) -> float:
    return REPORT_TYRE_BAR_DEG_S if scenario.tyres.model == "report" else LINEAR_BAR_DEG_S


@pytest.fixture(scope="module")
def runs():
    """name -> (scheduled Result, fixed Result, ODE reference), each run once."""
    out = {}
    for name, (stem, overrides, _) in CASES.items():
        scenario = exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml", overrides).renamed(name)
        fixed = scenario.updated({"simulation.step_schedule": "fixed",
                                  "simulation.max_solver_step": 0.01})
        out[name] = (exu_bicycle.simulate(scenario), exu_bicycle.simulate(fixed),
                     solve_reference(scenario))
    return out


@pytest.mark.parametrize("name", list(CASES))
def test_scheduled_run_is_within_the_bar_of_the_independent_ode(runs, name):
    result, fixed, reference = runs[name]
    error = np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"]).max()
    assert error < _bar(result.scenario), f"{name}: {error:.4f} deg/s"
    speed = np.abs(result["forward_speed_m_s"] - reference["forward_speed_m_s"]).max()
    assert speed < 0.01, f"{name}: speed {speed:.2e} m/s"  # measured <= 3e-3 m/s
    # steps where the physics needs them: fewer than the fixed 0.01 s steps except where a
    # nonlinear tyre's response asks for more (the study's cars: 170-380 of 700)
    if result.scenario.tyres.model == "linear":
        assert result.info["solver_steps"] < fixed.info["solver_steps"]
    if name in ("critical", "under", "over"):
        assert result.info["solver_steps"] < 0.6 * fixed.info["solver_steps"]


@pytest.mark.parametrize("name", list(CASES))
def test_results_keep_their_form(runs, name):
    result, fixed, _ = runs[name]
    simulation = result.scenario.simulation
    assert list(result.columns) == list(COLUMNS) == list(fixed.columns)
    assert len(result) == simulation.sample_count == len(fixed)
    np.testing.assert_array_equal(result.time, fixed.time)
    assert set(fixed.info) <= set(result.info)
    assert result.info["sensor_rows"] == "every solver step (schedule)" and result.info["resampled"]
    assert result.info["smallest_solver_step_s"] <= result.info["solver_step_s"] <= simulation.max_solver_step
    assert all(np.isfinite(result[c]).all() for c in COLUMNS)


def test_study_cars_have_701_rows(runs):
    for name in ("critical", "under", "over", "tyre", "tyre_mf"):
        assert len(runs[name][0]) == 701


def test_spins_are_not_hidden(runs):
    # a spin (|sideslip| > 30 deg) at the same instant as the ODE's, to within a sample
    for name in ("tyre_mf", "mf_spin_cog_1.4_8deg"):
        result, _, reference = runs[name]
        crossing = np.flatnonzero(np.abs(reference["sideslip_deg"]) > 30.0)
        assert result.info["spun_out"] and crossing.size
        assert abs(result.info["spin_time_s"] - reference["time_s"][crossing[0]]) <= 0.01 + 1e-9


def test_drive_mode_speed_settles_before_an_early_steer(runs):
    # the speed starts at 25 m/s, 8.6 m/s below the drive/drag balance, and is still
    # settling at the steer (0.3 s): long straight-running steps must follow it (measured
    # 7.4e-4 m/s from the ODE there; fixed 0.01 s steps 2.3e-4)
    result, _, reference = runs["early_steer_25ms"]
    i = int(round(0.3 / 0.01))
    assert abs(result["forward_speed_m_s"][i] - reference["forward_speed_m_s"][i]) < 1e-3
    # rule 4 takes the car's modes at the straight-running speed at the breakpoint: the
    # closed form against the ODE before the steer (measured 1e-11 m/s)
    for name in ("early_steer_25ms", "coasting"):
        result, _, reference = runs[name]
        start = result.scenario.steer.start
        before = reference["time_s"] <= start
        straight = [schedule.straight_speed(result.scenario, t) for t in reference["time_s"][before]]
        np.testing.assert_allclose(straight, reference["forward_speed_m_s"][before], rtol=0, atol=1e-8)
    segments = schedule.step_schedule(exu_bicycle.load_scenario(SCENARIOS / "baseline.toml"))
    straight = [s for s in segments if s.end <= 2.0]
    assert max(s.step for s in straight) > 0.05  # long steps while nothing else moves


def test_the_study_tyre_needs_the_response_check(monkeypatch):
    # rule 6: the study's tyre passes its peak again and again (a weave); without the
    # response check the car-mode steps leave it 0.28 deg/s off (measured; with it 0.058)
    scenario = exu_bicycle.load_scenario(SCENARIOS / "tyre.toml")
    reference = solve_reference(scenario)["yaw_rate_deg_s"]
    checked = exu_bicycle.simulate(scenario)
    from exu_bicycle.model import build
    # patched where it is used
    monkeypatch.setattr(build, "response_bounds", lambda s, scales=None: schedule.Bounds())
    unchecked = exu_bicycle.simulate(scenario)
    assert checked.info["segments_solved_again"] > 0
    assert np.abs(checked["yaw_rate_deg_s"] - reference).max() < REPORT_TYRE_BAR_DEG_S
    assert np.abs(unchecked["yaw_rate_deg_s"] - reference).max() > REPORT_TYRE_BAR_DEG_S


# --- the rules ------------------------------------------------------------------------------

MANOEUVRE_FILES = ["critical", "ramp", "sine", "pulse", "swept_sine", "sine_with_dwell", "table",
                   "fishhook", "braking_in_turn", "lift_off_in_turn", "straight_stop"]


def test_every_shape_states_its_breakpoints():
    files = {exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml").steer.shape: stem
             for stem in MANOEUVRE_FILES}
    closed_loop = {shape for shape, cls in SHAPES.items() if issubclass(cls, ClosedLoop)}
    assert closed_loop == {"path", "lane_change"}
    for shape in closed_loop:  # decided during the run: no breakpoints, the fixed step
        scenario = exu_bicycle.load_scenario(SCENARIOS / "double_lane_change.toml") \
            if shape == "lane_change" else exu_bicycle.Scenario().updated(
                {"steer.shape": "path", "steer.radius": 100.0})
        assert not hasattr(scenario.steer, "breakpoints"), shape
        assert schedule.step_schedule(scenario) == schedule.fixed_schedule(scenario), shape
    assert set(files) == set(SHAPES) - closed_loop  # one file per open-loop shape
    for shape, stem in files.items():
        steer = exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml").steer
        points = steer.breakpoints()
        assert points is not None and list(points) == sorted(points), shape
        assert points[0] == pytest.approx(steer.start), shape


@pytest.mark.parametrize("stem", MANOEUVRE_FILES)
@pytest.mark.parametrize("largest", [0.1, 0.02, 0.003])
def test_segments_are_contiguous_land_on_every_breakpoint_and_respect_max_solver_step(stem, largest):
    scenario = exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml",
                                         {"simulation.max_solver_step": largest})
    segments = schedule.step_schedule(scenario)
    assert segments[0].start == 0.0 and segments[-1].end == scenario.simulation.end_time
    assert all(a.end == b.start for a, b in zip(segments[:-1], segments[1:]))
    assert max(s.step for s in segments) <= largest * (1 + 1e-12)
    times = schedule.solver_times(segments)  # equal steps of neighbouring stretches are merged
    for t in scenario.steer.breakpoints():
        if 0.0 < t < scenario.simulation.end_time:
            assert np.abs(times - t).min() < 1e-9, f"{stem}: no solver step ends at {t}"


def test_the_step_ramp_is_taken_in_fine_steps_and_the_input_sets_the_sine_step():
    critical = schedule.step_schedule(exu_bicycle.load_scenario(SCENARIOS / "critical.toml"))
    ramp = [s for s in critical if 2.0 <= s.start < 2.01]
    assert len(ramp) == 1 and ramp[0].step <= 0.01 / 6  # rule 3: sqrt(6)/T, 0.15 -> T/16
    sine = exu_bicycle.load_scenario(SCENARIOS / "sine.toml")
    inside = [s for s in schedule.step_schedule(sine) if 1.0 <= s.start < 3.0]
    assert max(s.step for s in inside) <= schedule.INPUT_STEP / (2 * math.pi * 0.5) * (1 + 1e-9)



def test_a_speed_ramp_corner_before_the_steer_starts_the_controllers_transient():
    # issue 19 item 10: a ramp from 10 m/s at 1 s, before the critical car's 2 deg step at 2 s.
    # The ramp's corners (1 s and its end, 6 s here) jump the fed-forward acceleration by
    # 0.2 m/s^2; the controller's mode (-k_u = -20 1/s) rings from them and takes rule 4's
    # steps. The reference speed is the closed form the controller holds (u = u_0: the
    # feed-forward and the cancelled r v and front pull leave du/dt = k_u (u_0 - u)). Before
    # the fix the corner at 1 s lay inside a 0.1 s segment: 0.0066 m/s off at 1.07 s. Measured
    # after: 4.3e-4 m/s at the corners, 3e-6 m/s elsewhere; the fixed 0.01 s step gives
    # 0.0009 m/s at the corners, so the bar is that figure.
    scenario = exu_bicycle.load_scenario(SCENARIOS / "critical.toml", {
        "speed.mode": "ramp", "speed.initial": 10.0, "speed.ramp_rate": 0.2,
        "speed.ramp_start": 1.0, "speed.ramp_end_speed": 11.0, "steer.angle_deg": 2.0,
        "simulation.end_time": 8.0})
    result = exu_bicycle.simulate(scenario)
    reference = 10.0 + np.clip(0.2 * (result.time - 1.0), 0.0, 1.0)
    error = np.abs(result["forward_speed_m_s"] - reference)
    assert error.max() < 9e-4, (error.max(), result.time[error.argmax()])
    corners = (np.abs(result.time - 1.0) < 0.3) | (np.abs(result.time - 6.0) < 0.3)
    assert error[~corners].max() < 1e-5, error[~corners].max()
    segments = schedule.step_schedule(scenario)
    for corner in (1.0, 6.0):  # a segment starts there, in the controller's first step
        after = [s for s in segments if abs(s.start - corner) < 1e-9]
        assert after and after[0].knot, (corner, segments[:3])
        assert after[0].step <= schedule.CAR_STEP / speed_control.SPEED_GAIN * (1 + 1e-9), after

def _linear_bicycle_modes(scenario, u: float) -> np.ndarray:
    """The (beta, r) eigenvalues of the linear bicycle at u, written here from its equations
    (C as the scenario holds it, N/rad; massless tyre blocks)."""
    v, t = scenario.vehicle, scenario.tyres
    cf, cr = t.cornering_stiffness_front, t.cornering_stiffness_rear
    m, iz, a = v.mass, v.yaw_inertia, v.cog_to_front_axle
    b = v.wheelbase - a
    matrix = [[-(cf + cr) / (m * u), (b * cr - a * cf) / (m * u * u) - 1.0],
              [(b * cr - a * cf) / iz, -(a * a * cf + b * b * cr) / (iz * u)]]
    return np.linalg.eigvals(np.array(matrix))


def test_the_held_step_of_nonlinear_tyres_follows_a_rising_ramp_speed():
    """Rule 4 holds a nonlinear-tyre car's step at CAR_STEP / (sum |lambda_i|^3)^(1/3); on a
    speed ramp it is the modes' at the held speed (in 10 % bands), not the ramp start's for
    the whole ramp: ISO 4138's constant-steer ramp from 3 m/s on Magic Formula tyres took
    the 3 m/s step (2 ms) for 3 minutes, 95 000-125 000 steps on the study's cars, now
    22 000-25 000, and 2-8x nearer the ODE (0.0142 -> 0.0017 deg/s on the over car)."""
    scenario = exu_bicycle.load_scenario(SCENARIOS / f"{RAMP_CAR}.toml", RAMP)
    segments = schedule.step_schedule(scenario)

    def rule_4(u):
        return schedule.CAR_STEP / float(np.sum(np.abs(_linear_bicycle_modes(scenario, u)) ** 3)) ** (1 / 3)

    # every step within rule 4 at the speed held then (finer at the steer's step, 1-1.01 s,
    # and for a second after the ramp's corners, 3 and 30 s, where the controller's transient
    # takes its own steps); away from them the band's, the
    # modes at its slower end (u / 1.1 at worst), 10 % finer at most for a whole number of
    # steps in the segment
    for s in segments:
        if s.start < 1.0:  # straight running before the steer (rule 2)
            continue
        u = 3.0 + min(max(s.start - 3.0, 0.0), 27.0)
        assert s.step <= rule_4(u) * (1 + 1e-9), s
        if 4.0 <= s.start < 30.0 or s.start >= 31.0:
            assert s.step >= 0.9 * rule_4(u / 1.1), (s, rule_4(u / 1.1))
    assert segments[-1].step > 5 * rule_4(3.0)  # after the ramp, at 30 m/s


def test_fixed_mode_and_closed_loop_inputs_get_one_fixed_segment():
    fixed = exu_bicycle.Scenario().updated({"simulation.step_schedule": "fixed"})
    assert schedule.step_schedule(fixed) == schedule.fixed_schedule(fixed)
    assert len(schedule.fixed_schedule(fixed)) == 1 and schedule.fixed_schedule(fixed)[0].count == 700

    # a closed-loop input (a driver on a circle) is decided during the run: no breakpoints
    scenario = exu_bicycle.Scenario(name="driver").updated({"steer.shape": "path",
                                                             "steer.radius": 100.0})
    assert isinstance(scenario.steer, ClosedLoop)
    assert scenario.simulation.step_schedule == "manoeuvre"
    assert schedule.step_schedule(scenario) == schedule.fixed_schedule(scenario)
    result = exu_bicycle.simulate(scenario)
    assert result.info["sensor_rows"] == "every output step" and result.info["solver_steps"] == 700


def test_bad_step_schedule_is_refused():
    with pytest.raises(exu_bicycle.ScenarioError,
                       match=r'simulation\.step_schedule = .*"manoeuvre", "fixed"'):
        exu_bicycle.Scenario().updated({"simulation.step_schedule": "adaptive"})


# --- the output grid ------------------------------------------------------------------------

def test_hermite_output_error_on_a_known_motion():
    # A known motion sampled at the under car's scheduled solver times (its steps up to
    # 0.096 s): the heading turning at 0.55 rad/s plus the car's decaying yaw mode
    # (-3.67 +- 4.30j 1/s) from the steer at 2 s. kinematics_on_grid from the values and
    # derivatives at the steps against the exact values on the 0.01 s grid. Measured:
    # yaw rate 2.8e-6 deg/s (linear interpolation of the same steps: 0.0067 deg/s), position
    # 8.3e-7 m, forward speed 3.2e-7 m/s, acceleration 1.3e-5 m/s^2.
    from exu_bicycle.simulate import kinematics_on_grid
    scenario = exu_bicycle.load_scenario(SCENARIOS / "under.toml")
    t = schedule.solver_times(schedule.step_schedule(scenario))
    sigma, omega, r0, c, radius = 3.67, 4.30, 0.55, 0.05, 60.0

    def motion(time):
        tau = np.maximum(time - 2.0, 0.0)
        decay = c * np.exp(-sigma * tau) * (time > 2.0)
        psi = r0 * tau + decay * np.sin(omega * tau)
        r = r0 * (time > 2.0) + decay * (omega * np.cos(omega * tau) - sigma * np.sin(omega * tau))
        r_dot = decay * ((sigma ** 2 - omega ** 2) * np.sin(omega * tau)
                         - 2 * sigma * omega * np.cos(omega * tau))
        w = 0.5  # the CoG on a circle of 60 m at 0.5 rad/s
        position = np.column_stack([radius * np.sin(w * time), radius * (1 - np.cos(w * time)),
                                    0 * time])
        velocity = np.column_stack([radius * w * np.cos(w * time), radius * w * np.sin(w * time),
                                    0 * time])
        acceleration = np.column_stack([-radius * w * w * np.sin(w * time),
                                        radius * w * w * np.cos(w * time), 0 * time])
        zeros = np.zeros((time.size, 2))
        return {"time": time, "body_position": position, "body_velocity": velocity,
                "body_acceleration": acceleration, "body_rotation": psi[:, None],
                "body_angular_velocity": np.column_stack([zeros, r]),
                "body_angular_acceleration": np.column_stack([zeros, r_dot])}

    # the yaw mode's corner at 2 s is a knot of the schedule, as every breakpoint is
    assert np.abs(t - 2.0).min() < 1e-12
    gridded = kinematics_on_grid(scenario, motion(t))
    grid = np.arange(701) * 0.01
    exact = motion(grid)
    yaw = np.degrees(np.abs(gridded["body_angular_velocity"][:, 2]
                            - exact["body_angular_velocity"][:, 2])).max()
    linear = np.degrees(np.abs(np.interp(grid, t, motion(t)["body_angular_velocity"][:, 2])
                               - exact["body_angular_velocity"][:, 2])).max()
    assert yaw < 1e-5 and linear > 100 * yaw, (yaw, linear)
    assert np.abs(gridded["body_position"] - exact["body_position"]).max() < 5e-6
    heading = exact["body_rotation"][:, 0]
    u = np.cos(heading) * exact["body_velocity"][:, 0] + np.sin(heading) * exact["body_velocity"][:, 1]
    assert np.abs(gridded["body_velocity_local"][:, 0] - u).max() < 2e-6
    assert np.abs(gridded["body_acceleration"] - exact["body_acceleration"]).max() < 1e-4
    # a sample that is a solver step (to the clock's round-off) keeps the solver's value
    steps = np.flatnonzero(np.abs(t[:, None] - grid[None, :]).min(axis=1) < 1e-12)
    samples = np.rint(t[steps] / 0.01).astype(int)
    assert samples.size >= 3  # t = 0, the steer, the end
    np.testing.assert_array_equal(gridded["body_angular_velocity"][samples, 2],
                                  motion(t)["body_angular_velocity"][steps, 2])


def test_a_coarse_output_grid_gives_the_same_solve(runs):
    # the schedule does not depend on output_step: a 0.5 s grid samples the same solve
    fine = runs["baseline"][0]
    coarse = exu_bicycle.simulate(fine.scenario.updated({"simulation.output_step": 0.5}))
    assert len(coarse) == 15 and coarse.info["solver_steps"] == fine.info["solver_steps"]
    for column in ("yaw_rate_deg_s", "x_m", "sideslip_deg"):
        np.testing.assert_allclose(coarse[column], fine[column][::50], rtol=0, atol=1e-9)


def test_a_solver_failure_keeps_the_history_so_far(failing_solver):
    # two Newton iterations, no step halving: the scheduled solve stops early; the partial
    # Result holds every output sample up to its last completed step, on the grid
    scenario = exu_bicycle.load_scenario(SCENARIOS / "tyre_mf.toml")
    with pytest.raises(SolverFailure, match=r"stopped at t = [\d.]+ s of 7 s") as failure:
        exu_bicycle.simulate(scenario)
    partial = failure.value.result
    last = failure.value.histories["time"][-1]
    assert partial is not None and last < 7.0
    assert len(partial) == int(np.floor(last / 0.01 + 1e-9)) + 1 > 100
    np.testing.assert_allclose(partial.time, np.arange(len(partial)) * 0.01, atol=1e-12)
    assert partial.info["solver_failure"] == str(failure.value)
    assert all(np.isfinite(partial[c]).all() for c in COLUMNS)
    assert partial["forward_speed_m_s"][-1] == pytest.approx(math.sqrt(60000 / 53), abs=0.01)


# --- the fixed schedule, bit for bit --------------------------------------------------------

BEFORE = "804890b"
"""The last commit before the step schedule."""

_BEFORE_SCRIPT = """
import sys, numpy as np
sys.path.insert(0, sys.argv[1])
import exu_bicycle
out = {}
for stem in ("critical", "tyre_mf", "sine_with_dwell", "table"):
    result = exu_bicycle.simulate(exu_bicycle.load_scenario(sys.argv[2] + "/" + stem + ".toml"))
    for column in result.columns:
        out[stem + "/" + column] = result[column]
np.savez(sys.argv[3], **out)
"""


def test_the_fixed_schedule_is_bit_identical_to_the_code_before_it(tmp_path):
    source = tmp_path / "before"
    source.mkdir()
    try:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", BEFORE, "exu_bicycle", "scenarios"],
                                 capture_output=True, check=True, timeout=60).stdout
    except (OSError, subprocess.SubprocessError):
        pytest.skip(f"git or commit {BEFORE} not available")
    subprocess.run(["tar", "-x", "-C", str(source)], input=archive, check=True, timeout=60)
    saved = tmp_path / "before.npz"
    subprocess.run([sys.executable, "-c", _BEFORE_SCRIPT, str(source), str(source / "scenarios"),
                    str(saved)], check=True, timeout=300, cwd=tmp_path)
    before = np.load(saved)
    for stem in ("critical", "tyre_mf", "sine_with_dwell", "table"):
        for overrides in ({"simulation.step_schedule": "fixed", "simulation.max_solver_step": 0.01},
                          {"simulation.step_schedule": "fixed"}):  # 0.01 s output: the same step
            result = exu_bicycle.simulate(exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml", overrides))
            for column in result.columns:
                np.testing.assert_array_equal(result[column], before[f"{stem}/{column}"],
                                              err_msg=f"{stem} {column} {overrides}")
