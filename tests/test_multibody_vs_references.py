"""The Exudyn model against independent references: the scipy ODE of the same equations
and the closed-form linear theory (constant speed, small steer)."""
import math

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle.theory.bicycle import yaw_equation
from exu_bicycle.theory.step import yaw_rate_step_response
from tests.conftest import SCENARIOS
from tests.references.bicycle_ode import body_accelerations, solve_reference

# ODE tolerance: the generalized-alpha solver at h = 0.01 s is measured 0.009-0.014 deg/s from
# the converged ODE at 5 deg (0.002-0.003 deg/s at h = 0.001 s); 0.05 deg/s leaves margin for
# that discretisation error while a modelling slip (a 10 kg tyre block, a missing sin(delta)
# term, a wrong lever arm) moves the yaw rate by tenths of a degree per second or more. (A 1 kg
# block moves it only 0.04-0.09 deg/s: see test_tyre_block_mass_is_modelled.)
ODE_TOLERANCE_DEG_S = 0.05
# The speed work promises no accuracy lost on the study cars: 0.02 deg/s (measured 0.009-0.014).
STUDY_TOLERANCE_DEG_S = 0.02

OTHER_CARS = {
    "front-heavy, 25 m/s, constant speed": {
        "vehicle.cog_to_front_axle": 1.0, "speed.mode": "constant", "speed.initial": 25.0,
        "steer.angle_deg": 2.0},
    "heavier car, softer rear, drive": {
        "vehicle.mass": 1250.0, "vehicle.yaw_inertia": 2100.0, "vehicle.wheelbase": 2.7,
        "vehicle.cog_to_front_axle": 1.1, "tyres.cornering_stiffness_rear_N_per_deg": 1200.0,
        "steer.angle_deg": -3.0, "steer.start": 1.0, "steer.duration": 0.2},
}


def _compare_with_ode(scenario):
    result = exu_bicycle.simulate(scenario)
    reference = solve_reference(scenario)
    error = np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"])
    return result, reference, error


@pytest.mark.parametrize("user_functions", ["symbolic", "python"])
def test_study_scenarios_match_independent_ode(study_file, user_functions):
    scenario = exu_bicycle.load_scenario(study_file, {"simulation.user_functions": user_functions})
    result, reference, error = _compare_with_ode(scenario)
    assert len(result) == 701
    assert error.max() < STUDY_TOLERANCE_DEG_S, f"max yaw-rate error {error.max():.4f} deg/s"
    # the run really turns: steady yaw rate of tens of degrees per second
    assert abs(result["yaw_rate_deg_s"][-1]) > 10.0
    # and the path follows too (1 cm over ~200 m)
    assert np.max(np.hypot(result["x_m"] - reference["x_m"], result["y_m"] - reference["y_m"])) < 0.05


@pytest.mark.parametrize("label", sorted(OTHER_CARS))
def test_other_cars_match_independent_ode(label):
    scenario = exu_bicycle.Scenario(name="other").updated(OTHER_CARS[label])
    result, reference, error = _compare_with_ode(scenario)
    assert error.max() < ODE_TOLERANCE_DEG_S, f"{label}: max error {error.max():.4f} deg/s"
    assert np.abs(result["forward_speed_m_s"] - reference["forward_speed_m_s"]).max() < 1e-3


@pytest.mark.parametrize("mode", ["drive", "constant"])
def test_symbolic_and_python_user_functions_agree(study_file, mode):
    scenario = exu_bicycle.load_scenario(study_file, {"speed.mode": mode, "simulation.end_time": 4.0})
    symbolic = exu_bicycle.simulate(scenario)
    python = exu_bicycle.simulate(scenario.updated({"simulation.user_functions": "python"}))
    assert (symbolic.info["user_functions"], python.info["user_functions"]) == ("symbolic", "python")
    for column in ("yaw_rate_deg_s", "forward_speed_m_s", "lateral_force_front_N"):
        np.testing.assert_allclose(symbolic[column], python[column], rtol=1e-9, atol=1e-9)


def test_drive_mode_settles_at_drive_drag_balance():
    scenario = exu_bicycle.load_scenario(SCENARIOS / "critical.toml")
    result = exu_bicycle.simulate(scenario)
    before_steer = result["forward_speed_m_s"][result.time <= scenario.steer.start][-1]
    assert before_steer == pytest.approx(math.sqrt(60000.0 / 53.0), abs=0.01)


def _critically_damped_cog(speed):
    from scipy.optimize import brentq
    zeta = lambda a: yaw_equation(exu_bicycle.Scenario().updated(  # noqa: E731
        {"vehicle.cog_to_front_axle": a, "speed.initial": speed})).damping_ratio - 1.0
    return brentq(zeta, 1.0, 1.26, xtol=1e-12)


# CoG positions from front-heavy (zeta 0.6-0.8) through critical damping to the study's
# overdamped 50/50 car (zeta 1.15-1.69), at the study's speed and at 20 m/s.
GRID = [(speed, a) for speed in (20.0, 33.3) for a in (0.8, 1.0, 1.15, "zeta=1", 1.2, 1.27)]


@pytest.mark.parametrize("speed, a", GRID)
def test_small_steer_constant_speed_matches_closed_form(speed, a):
    # 0.05 deg keeps the car linear (0.5 deg on the oversteering car already pulls 1 g and
    # leaves linear theory by 1.5 %); 0.2 % of steady is the bar, the solver and the
    # 10 ms steer ramp (theory steps at its midpoint) account for ~0.03 % here.
    a = _critically_damped_cog(speed) if a == "zeta=1" else a
    scenario = exu_bicycle.Scenario(name="small").updated(
        {"vehicle.cog_to_front_axle": a, "speed.mode": "constant", "speed.initial": speed,
         "steer.angle_deg": 0.05})
    result = exu_bicycle.simulate(scenario)
    theory = np.degrees(yaw_rate_step_response(scenario, result.time))
    eq = yaw_equation(scenario)
    steady = math.degrees(eq.C2 * scenario.steer.angle / eq.stiffness)
    after = result.time >= scenario.steer.start
    error = np.abs(result["yaw_rate_deg_s"] - theory)[after].max() / abs(steady)
    assert error < 2e-3, f"zeta {eq.damping_ratio:.3f}: {100 * error:.3f} % of steady"
    # and constant speed really is constant
    assert np.abs(result["forward_speed_m_s"] - scenario.speed.initial).max() < 1e-6


def test_constant_speed_is_held_at_large_steer():
    # the under car: holding u through the critical car's 4 g turn takes 1.32 mu m g, more
    # than the tyres can transmit, and the bounded controller lets it slow (test_speed_bound)
    scenario = exu_bicycle.load_scenario(SCENARIOS / "under.toml", {"speed.mode": "constant"})
    result = exu_bicycle.simulate(scenario)
    assert np.abs(result["forward_speed_m_s"] - 33.3).max() < 1e-3


def test_tyre_block_mass_does_not_change_the_answer():
    # the bar for a "negligible" block. The shift of 1e-4 kg is ~4e-6 deg/s (1e-4 x the
    # 1 kg shift below, measured 4e-6), so this only says 1e-4 kg is negligible; that the mass
    # is modelled at all is test_tyre_block_mass_is_modelled
    base = exu_bicycle.load_scenario(SCENARIOS / "under.toml")
    massless = exu_bicycle.simulate(base)["yaw_rate_deg_s"]
    tiny = exu_bicycle.simulate(base.updated({"vehicle.tyre_block_mass": 1e-4}))["yaw_rate_deg_s"]
    assert np.abs(massless - tiny).max() < 0.01


def _lagrange_accelerations(m, iz, a, b, m_t, psi, u, v, r, fx, fy, n):
    """du/dt, dv/dt, dr/dt by a second route: Lagrange's equations in ground coordinates
    q = (X_O, Y_O, psi), the body (m, I_z) at O and point masses m_t at x = +a, -b; mass
    matrix sum of m J^T J, velocity terms m J^T (dJ/dt) dq/dt, forces rotated to ground."""
    s, c = math.sin(psi), math.cos(psi)
    mass, quadratic = np.diag([m, m, iz]), np.zeros(3)
    for x in (a, -b):
        jac = np.array([[1.0, 0.0, -x * s], [0.0, 1.0, x * c]])
        mass = mass + m_t * jac.T @ jac
        quadratic += m_t * jac.T @ np.array([-x * c * r * r, -x * s * r * r])
    rot = np.array([[c, -s], [s, c]])
    qdd = np.linalg.solve(mass, np.r_[rot @ [fx, fy], n] - quadratic)
    a_body = rot.T @ qdd[:2]
    return a_body[0] + r * v, a_body[1] - r * u, qdd[2]


def test_reference_tyre_block_masses_agree_with_lagrange_equations():
    # the ODE's body-frame equations with tyre-block masses against Lagrange's equations in
    # ground coordinates, at random states, loads and layouts: the same physics by a different
    # derivation, so to round-off (measured 5e-16 relative; a flipped sign of c r^2, c dr/dt or
    # of the coupling term, or I_O without the blocks, is 4-25 % off)
    rng = np.random.default_rng(7)
    for _ in range(100):
        a, b, m_t = rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0), rng.uniform(0.0, 50.0)
        psi, u, v, r = rng.normal(size=4) * [1.0, 30.0, 3.0, 1.0]
        fx, fy, n = rng.normal(size=3) * 5000.0
        got = body_accelerations(906.0, 1556.0, a, b, m_t, u, v, r, fx, fy, n)
        want = _lagrange_accelerations(906.0, 1556.0, a, b, m_t, psi, u, v, r, fx, fy, n)
        np.testing.assert_allclose(got, want, rtol=0.0, atol=1e-12 * np.abs(want).max())
    # and with no blocks it is plain F = m a, N = I_z dr/dt
    assert body_accelerations(906.0, 1556.0, 1.0, 1.5, 0.0, 30.0, 1.0, 0.5, 900.0, 1812.0, 3112.0) \
        == (900.0 / 906.0 + 0.5 * 1.0, 1812.0 / 906.0 - 0.5 * 30.0, 2.0)


# (mass [kg], output step = solver step [s], yaw-rate tolerance [deg/s]). At the default step
# 1 kg is not resolvable: its shift (0.04 deg/s on under.toml, 0.076 on critical.toml) is
# below the foundation's 0.05 deg/s, so 1 kg is tested at h = 0.001 s (Exudyn measured 0.0022 /
# 0.0028 deg/s from the ODE with masses; bar 0.01) and 10 kg at the default h = 0.01 s
# (measured 0.009 / 0.012 deg/s; bar 0.05, shifts 0.39 / 0.76 deg/s).
BLOCK_MASS_CASES = [(1.0, 0.001, 0.01), (10.0, 0.01, ODE_TOLERANCE_DEG_S)]


@pytest.mark.parametrize("stem", ["under", "critical"])
@pytest.mark.parametrize("block_mass, step, tolerance", BLOCK_MASS_CASES)
def test_tyre_block_mass_is_modelled(stem, block_mass, step, tolerance):
    base = exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml", {"simulation.output_step": step,
                                                                   "simulation.max_solver_step": step})
    heavy = base.updated({"vehicle.tyre_block_mass": block_mass})
    result = exu_bicycle.simulate(heavy)
    with_masses = solve_reference(heavy)["yaw_rate_deg_s"]
    massless = solve_reference(base)["yaw_rate_deg_s"]
    error = np.abs(result["yaw_rate_deg_s"] - with_masses).max()
    assert error < tolerance, f"{stem}, {block_mass} kg: {error:.4f} deg/s from the ODE with masses"
    # the masses move the ODE's answer by more than 3x the bar, so a model that ignored them
    # (measured 0.002-0.003 deg/s from the massless ODE at h = 0.001 s, 0.009-0.013 at 0.01 s)
    # would be more than 2x the bar off here
    shift = np.abs(with_masses - massless).max()
    assert shift > 3.0 * tolerance, f"{stem}, {block_mass} kg: shift only {shift:.4f} deg/s"


def test_output_grid_and_columns(study_file):
    scenario = exu_bicycle.load_scenario(study_file, {"simulation.end_time": 3.0})
    result = exu_bicycle.simulate(scenario)
    assert list(result.columns) == list(exu_bicycle.COLUMNS)
    assert len(result) == 301
    np.testing.assert_array_equal(result.time, np.arange(301) * 0.01)
    # steer column is the ADAMS STEP: 0 before, 5 deg after, 2.5 at the middle of the ramp
    assert result["steer_deg"][result.time <= 2.0].max() == 0.0
    assert result["steer_deg"][-1] == pytest.approx(5.0)
    # lateral acceleration agrees with v' + r u from the sampled histories (central differences)
    u, v = result["forward_speed_m_s"], result["lateral_speed_m_s"]
    r = np.radians(result["yaw_rate_deg_s"])
    ay = np.gradient(v, result.time, edge_order=2) + r * u
    settled = result.time > 2.5
    assert np.abs(result["lateral_acceleration_m_s2"] - ay)[settled].max() < 0.01
    # rear slip angle follows from the body motion, alpha_r = atan2(v - b r, u), to the
    # velocity-constraint drift of the index-3 solver (~4e-7 rad)
    b = scenario.vehicle.cog_to_rear_axle
    np.testing.assert_allclose(np.radians(result["slip_angle_rear_deg"]),
                               np.arctan2(v - b * r, u), atol=1e-5)


def test_a_car_on_tyre_files_matches_the_independent_ode():
    """The shipped sedan on a PAC2002 file (tyres.model = "tir", two tyres per axle, the right
    one mirrored): the reference ODE computes its axle force from the published equations with
    its own reading of the file (tests/references/pacejka_reference.py). Measured 0.0019 deg/s
    (peak 9.05 deg/s); the bar is the model's step-size bar of the other cars."""
    scenario = exu_bicycle.load_scenario(SCENARIOS / "tir_sedan.toml")
    result, reference, error = _compare_with_ode(scenario)
    assert error.max() < ODE_TOLERANCE_DEG_S, f"max error {error.max():.4f} deg/s"
    assert result["yaw_rate_deg_s"].max() > 5.0  # it turns
