"""``exu-bicycle fit``: identifiability on logs of an independent simulation, validation on a
held-out run, a log of a richer car, and bad logs.

The logs are made by the independent ODE of the car (tests/references/bicycle_ode.py, written
from the equations) sampled like a logger: 97 Hz with +-30 % jitter on each interval, noise
0.2 deg/s on the yaw rate and 0.05 m/s^2 on a_y (tests/references/synthetic_log.py). The
identifiability tests fit the linear theory (milliseconds an evaluation, so 20 seeds are
affordable); the ODE is the nonlinear planar car at constant speed, so the theory is a close but
not an identical model of it at 2 deg. The multibody fit is checked on one seed.
"""
import math
import pathlib

import numpy as np
import pytest

from exu_bicycle import load_scenario
from exu_bicycle.export.log_file import read_log
from exu_bicycle.fit.estimate import fit_log, predict_log
from exu_bicycle.fit.models import hold_response
from exu_bicycle.fit.noise import noise_level
from exu_bicycle.fit.parameters import DEFAULT_KEYS
from tests.references.synthetic_log import (
    LATERAL_NOISE,
    YAW_NOISE_DEG_S,
    clean_log,
    logger_times,
    noisy,
    write_log,
)

#: one pytest-xdist worker computes the module's 20-seed fits once for every test that reads them
pytestmark = pytest.mark.xdist_group("fit_seeds")

ROOT = pathlib.Path(__file__).resolve().parents[1]
TRUE = {DEFAULT_KEYS[0]: 1068.0, DEFAULT_KEYS[1]: 890.0, DEFAULT_KEYS[2]: 1556.0}
GUESS = {DEFAULT_KEYS[0]: 1300.0, DEFAULT_KEYS[1]: 700.0, DEFAULT_KEYS[2]: 2000.0}
STABLE_GUESS = {DEFAULT_KEYS[0]: 1150.0, DEFAULT_KEYS[1]: 950.0, DEFAULT_KEYS[2]: 2000.0}
"""GUESS makes the critical car at 33.3 m/s oversteer past its critical speed: a steady circle
says nothing that would bring it back, so that test starts from a stable car."""


def sine_car(seconds=10.0, cycles=3):
    """The study's default car (C_f 1068, C_r 890 N/deg, I_z 1556 kg m^2), 2 deg sine steer."""
    return load_scenario(ROOT / "scenarios" / "sine.toml").updated(
        {"steer.cycles": cycles, "simulation.end_time": seconds, "steer.angle_deg": 2.0})


def make_log(tmp_path, scenario, seconds, seed, name="log"):
    columns = noisy(clean_log(scenario, logger_times(seconds, seed=seed)), seed)
    return read_log(write_log(tmp_path / f"{name}{seed}.csv", columns))


@pytest.fixture(scope="module")
def sine_fits(tmp_path_factory):
    folder = tmp_path_factory.mktemp("seeds")
    car = sine_car()
    base = car.updated(GUESS)
    return [fit_log(base, make_log(folder, car, 10.0, seed)) for seed in range(20)]


def test_true_values_inside_the_95_percent_intervals_in_19_of_20_seeds(sine_fits):
    for key, true in TRUE.items():
        inside = sum(fit.contains(key, true) for fit in sine_fits)
        assert inside >= 19, (key, inside)


def test_weights_are_the_noise_the_log_was_made_with(sine_fits):
    for fit in sine_fits:  # within 15 %: the median estimator of ~1000 samples has a 5 % spread
        assert math.degrees(fit.noise["yaw_rate"]) == pytest.approx(YAW_NOISE_DEG_S, rel=0.15)
        assert fit.noise["lateral_acceleration"] == pytest.approx(LATERAL_NOISE, rel=0.15)
        assert 0.8 < fit.residual_variance < 1.25


def test_intervals_shrink_as_the_log_lengthens(tmp_path):
    widths = []
    for seconds, cycles in ((5.0, 1), (10.0, 3), (20.0, 8)):
        car = sine_car(seconds, cycles)
        fit = fit_log(car.updated(GUESS), make_log(tmp_path, car, seconds, 3))
        widths.append(fit.half_widths)
    widths = np.array(widths)
    assert (np.diff(widths, axis=0) < 0.0).all(), widths
    assert (widths[2] < 0.6 * widths[0]).all(), widths  # four times the log: about half


def test_a_steady_circle_cannot_identify_the_yaw_inertia(tmp_path):
    car = load_scenario(ROOT / "scenarios" / "critical.toml").updated(
        {"speed.mode": "constant", "steer.angle_deg": 1.0, "steer.start": 0.1,
         "simulation.end_time": 20.0})
    columns = clean_log(car, logger_times(20.0, seed=1))
    steady = {k: v[columns["time_s"] >= 10.0] for k, v in columns.items()}  # the transient gone
    log = read_log(write_log(tmp_path / "circle.csv", noisy(steady, 1)))
    fit = fit_log(car.updated(STABLE_GUESS), log)
    assert math.isinf(fit.half_widths[2])
    assert any(w.startswith("vehicle.yaw_inertia is not identifiable") for w in fit.warnings)
    # r and a_y = u r of one steady turn fix the understeer gradient alone: C_f with C_r
    assert any(w.startswith("only a combination of tyres.cornering_stiffness_front_N_per_deg "
                            "and tyres.cornering_stiffness_rear_N_per_deg") for w in fit.warnings)


def test_a_car_fitted_on_a_sine_predicts_a_held_out_step_within_its_noise(tmp_path):
    car = sine_car()
    fit = fit_log(car.updated(GUESS), make_log(tmp_path, car, 10.0, 5))
    step = car.updated({"steer.shape": "step", "steer.start": 1.0, "steer.duration": 0.2,
                        "steer.angle_deg": 1.5, "simulation.end_time": 6.0})
    held_out = make_log(tmp_path, step, 6.0, 6, "step")
    predicted = predict_log(fit.scenario, held_out)
    for name, sigma in (("yaw_rate", math.radians(YAW_NOISE_DEG_S)),
                        ("lateral_acceleration", LATERAL_NOISE)):
        rms = np.sqrt(np.mean((predicted[name] - held_out.channels[name]) ** 2))
        assert rms < 1.1 * sigma, (name, rms / sigma)  # the noise alone gives 1.0


def test_the_multibody_fit_finds_the_true_values_too(tmp_path):
    car = sine_car().updated({"simulation.formulation": "one_body"})
    fit = fit_log(car.updated(GUESS), make_log(tmp_path, car, 10.0, 0), model="multibody",
                  folder=tmp_path)
    for key, true in TRUE.items():
        assert fit.contains(key, true), (key, fit.values, fit.half_widths)



def _sedan_fit(path, keys: dict, largest_ay: float):
    """(the tir sedan with ``keys``, the fit of its log): its multibody run under a 0.5°, 0.7 Hz
    sine at 100 km/h, read at the logger's times with noise (seed 2), its lateral acceleration
    below ``largest_ay`` [m/s²], fitted with a linear-tyre base from 2000 N/deg."""
    from exu_bicycle import simulate
    sedan = load_scenario(ROOT / "scenarios" / "tir_sedan.toml").updated(
        {**keys, "steer.shape": "sine", "steer.start": 1.0, "steer.frequency_hz": 0.7,
         "steer.angle_deg": 0.5, "steer.cycles": 4, "simulation.end_time": 8.0})
    run = simulate(sedan)
    times = logger_times(8.0, seed=2)
    columns = {"time_s": times}
    for name in ("steer_deg", "forward_speed_m_s", "yaw_rate_deg_s", "lateral_acceleration_m_s2"):
        columns[name] = np.interp(times, run.time, run[name])
    assert np.abs(columns["lateral_acceleration_m_s2"]).max() < largest_ay
    log = read_log(write_log(path, noisy(columns, 2)))
    linear = sedan.updated({"tyres.model": "linear", "tyres.front_file": "", "tyres.rear_file": "",
                            "tyres.cornering_stiffness_front_N_per_deg": 2000.0,
                            "tyres.cornering_stiffness_rear_N_per_deg": 2000.0})
    return sedan, fit_log(linear, log)

def test_a_tir_car_at_small_lateral_acceleration_gives_its_axle_stiffness(tmp_path):
    """The richer log: the multibody sedan on its PAC2002 .tir tyres (nonlinear, load-dependent
    K_y; no load transfer: the CoG height at 0), 0.5 deg sine at 100 km/h
    (|a_y| < 1.6 m/s^2, 0.16 g), fitted with the linear theory. The fitted axle stiffnesses are the
    file's slope at the static axle load, within 2 % (the secant at |alpha| < 0.3 deg)."""
    from exu_bicycle.physics.tyres import slope_at_zero
    sedan, fit = _sedan_fit(tmp_path / "sedan.csv", {}, largest_ay=1.6)
    for k, axle in enumerate(("front", "rear")):
        expected = math.radians(slope_at_zero(sedan.tyres, axle, sedan.vehicle))  # N/deg
        assert fit.values[k] == pytest.approx(expected, rel=0.02), (axle, fit.values[k], expected)


def test_noise_level_of_white_noise_on_a_smooth_signal():
    rng = np.random.default_rng(4)
    t = logger_times(20.0, seed=4)
    signal = 5.0 * np.sin(2.0 * t) + np.where(t > 3.0, 2.0, 0.0)  # a step too
    assert noise_level(t, signal + rng.normal(0.0, 0.3, t.size)) == pytest.approx(0.3, rel=0.08)


def test_hold_response_is_lsim():
    from scipy.signal import StateSpace, lsim

    from exu_bicycle.theory.bicycle import state_space
    car = sine_car().updated({"tyres.relaxation_length_front": 0.4})
    A, B, C, D = state_space(car, 22.0)
    t = np.arange(2001) * 0.0025
    u = 0.02 + 0.03 * np.sin(3.0 * t)
    _, expected, _ = lsim(StateSpace(A, B, C, D), u, t, X0=-np.linalg.solve(A, B[:, 0] * u[0]))
    np.testing.assert_allclose(hold_response(A, B, C, D, u, 0.0025), expected,
                               atol=1e-8 * np.abs(expected).max())


def test_the_multibody_fit_follows_a_logged_speed_that_varies(tmp_path):
    """The car speeds up from 20 to 24 m/s during the sine (speed.mode = table in the ODE and,
    from the logged speed, in the fitted model); the theory has one speed and refuses the log."""
    from exu_bicycle.errors import LogError
    (tmp_path / "speed.csv").write_text("time_s,speed_m_s\n0,20\n2,20\n8,24\n10,24\n")
    car = sine_car().updated({"speed.mode": "table", "speed.file": str(tmp_path / "speed.csv"),
                              "speed.initial": 20.0, "simulation.formulation": "one_body"})
    log = make_log(tmp_path, car, 10.0, 11)
    assert np.ptp(log.speed) > 3.9
    with pytest.raises(LogError, match="the theory has one speed"):
        fit_log(car.updated(GUESS), log)
    base = car.updated({**GUESS, "speed.mode": "constant"})
    fit = fit_log(base, log, model="multibody", folder=tmp_path)
    for key, true in TRUE.items():
        assert fit.contains(key, true), (key, fit.values, fit.half_widths)


def _effective_axle_stiffness(scenario, front):
    """dF_y/dα [N/deg] of an axle at α = 0 with its wheel loads following the lateral
    acceleration quasi-statically: F(α) = F_axle(α; F_zL(a_y), F_zR(a_y)), a_y = F / (m l_o / l)
    (the axle's share of the mass in a turn), solved by fixed-point iteration and
    differentiated by a central difference (h = 1e-5 rad). Written with the test's own PAC2002
    reader and wheel loads (tests/references/bicycle_ode.py: Milliken ch. 18 transfer, the
    file's coefficients), not the package's load_transfer / loaded_axles / pacejka."""
    from tests.references.bicycle_ode import loaded_axle_force, wheel_loads
    veh = scenario.vehicle
    share = (veh.wheelbase - veh.cog_to_front_axle if front else veh.cog_to_front_axle) / veh.wheelbase

    def force(alpha):
        ay = 0.0
        for _ in range(40):  # contraction: dF/dF_z * transfer per unit force << 1
            loads = wheel_loads(veh, 0.0, ay)
            fy = loaded_axle_force(scenario, front, alpha, *(loads[:2] if front else loads[2:]))
            ay = fy / (veh.mass * share)
        return fy
    h = 1e-5
    return -(force(h) - force(-h)) / (2.0 * h) * math.pi / 180.0  # the ODE's F = -C α


def test_a_loaded_tir_car_at_small_lateral_acceleration_gives_its_effective_axle_stiffness(
        tmp_path):
    """Issue 23's richer log: the multibody sedan on its PAC2002 tyres with load transfer
    (vehicle.cog_height = 0.55 m, rear-driven: model/loaded.py), a 0.5° sine at 100 km/h
    (|a_y| < 1.6 m/s², mean ≈ 0), noise as the synthetic logs, fitted with the linear theory.
    The fitted C_f, C_r lie within their 95 % intervals of the axle's effective stiffness at
    the log's loads: the slope at α = 0 with the wheel loads following a_y
    (:func:`_effective_axle_stiffness`). Measured: fit 2449.0 +- 33.4 and 2126.9 +- 28.8 N/deg;
    effective 2459.2 and 2135.9 N/deg. At this a_y the load transfer moves the slope by < 0.5 %
    (the same calculation at h = 0: 2455.7, 2127.2; it enters at α = 0 through the load
    dependence of the file's offsets), less than the interval (+-1.4 %): this log cannot tell
    the two apart; it shows the fit is right on the richer car."""
    sedan, fit = _sedan_fit(tmp_path / "loaded_sedan.csv",
                            {"vehicle.cog_height": 0.55, "vehicle.driven_axle": "rear",
                             "simulation.user_functions": "python"},  # the fast path, same run
                            largest_ay=2.0)
    for k, front in enumerate((True, False)):
        expected = _effective_axle_stiffness(sedan, front)
        assert fit.contains(DEFAULT_KEYS[k], expected), (k, fit.values, fit.half_widths, expected)
        assert fit.half_widths[k] < 0.02 * expected  # an interval that says something
