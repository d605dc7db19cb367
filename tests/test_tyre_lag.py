"""The linear theory with tyre lag (relaxation length, issue 21): the bicycle with one
first-order slip state per lagged axle, σ/V dα'/dt + α' = α, against an independent ODE written
here from the physics (scipy's solve_ivp, rtol 1e-10 or tighter), its limit σ -> 0 (the two-state
bicycle) and the 1 Hz phase lag that grows with σ."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import exu_bicycle
from exu_bicycle import load_scenario
from exu_bicycle.linearisation import theory_modes
from exu_bicycle.physics.tyres import relaxation_lengths, slope_at_zero
from exu_bicycle.theory.bicycle import lag_state_space, state_matrices, state_space
from exu_bicycle.theory.frequency import frequency_response
from tests.conftest import SCENARIOS


def _car(stem, front, rear, **overrides):
    return load_scenario(SCENARIOS / f"{stem}.toml").updated(
        {"tyres.relaxation_length_front": front, "tyres.relaxation_length_rear": rear,
         **overrides})


def _equations(scenario):
    """The right-hand side f(x, δ) of the bicycle with lagged slip angles, x = (β, r, α'_f,
    α'_r), written from the physics: m V (β' + r) = F_f + F_r, I_z r' = a F_f - b F_r,
    F_i = -C_αi α'_i (the force opposes the lagged slip), σ_i/V α'_i' + α'_i = α_i with
    α_f = β + a r / V - δ, α_r = β - b r / V; and a_y = (F_f + F_r) / m."""
    car, v = scenario.vehicle, scenario.speed.initial
    m, iz, a, b = car.mass, car.yaw_inertia, car.cog_to_front_axle, car.cog_to_rear_axle
    cf, cr = (slope_at_zero(scenario.tyres, axle, car) for axle in ("front", "rear"))
    sf, sr = relaxation_lengths(scenario.tyres, car)

    def rhs(x, delta):
        beta, r, lag_f, lag_r = x
        ff, fr = -cf * lag_f, -cr * lag_r
        return np.array([(ff + fr) / (m * v) - r, (a * ff - b * fr) / iz,
                         v / sf * (beta + a * r / v - delta - lag_f),
                         v / sr * (beta - b * r / v - lag_r)])

    def lateral(x):
        return (-cf * x[2] - cr * x[3]) / m
    return rhs, lateral


@pytest.mark.parametrize("stem, front, rear", [("tir_sedan", "file", "file"),
                                               ("baseline", 0.35, 0.45)])
def test_step_response_is_the_independent_ode(stem, front, rear):
    """The ideal step at t0: yaw rate, sideslip, a_y and the front axle force, against
    solve_ivp (DOP853 at rtol 1e-13, atol 1e-14) to 1e-7 of each history's peak (the ODE's own
    global error: at rtol 1e-10 it is ~3e-6 of the peak on the fast-yawing baseline car, at
    1e-12 1.5e-8, measured against rtol 1e-13)."""
    scenario = _car(stem, front, rear)
    rhs, lateral = _equations(scenario)
    delta, t0 = scenario.steer.angle, scenario.steer.reference_time
    theory = exu_bicycle.linear_theory(scenario)
    assert "tyre lag" in theory.info["model"] and theory.info["stable"]
    time = theory["time_s"]
    after = time >= t0
    solution = solve_ivp(lambda t, x: rhs(x, delta), (t0, time[-1]), np.zeros(4),
                         method="DOP853", rtol=1e-13, atol=1e-14, t_eval=time[after])
    x = np.zeros((4, len(time)))
    x[:, after] = solution.y
    cf = slope_at_zero(scenario.tyres, "front", scenario.vehicle)
    expected = {"yaw_rate_deg_s": np.degrees(x[1]), "sideslip_deg": np.degrees(x[0]),
                "lateral_acceleration_m_s2": lateral(x), "lateral_force_front_N": -cf * x[2]}
    for column, values in expected.items():
        peak = np.max(np.abs(values))
        np.testing.assert_allclose(theory[column], values, rtol=0, atol=1e-7 * peak,
                                   err_msg=column)


def test_forced_response_to_a_1hz_sine_is_the_independent_ode():
    """Any input (scipy.signal.lsim with a first-order hold on 2.5 ms): the 1 Hz sine against
    solve_ivp on the exact sine, to 1e-4 of the peak (the hold's error, A (2π f h)² / 8)."""
    scenario = _car("sine", 0.4, 0.5, **{"steer.frequency_hz": 1.0})
    rhs, _ = _equations(scenario)
    theory = exu_bicycle.linear_theory(scenario)
    time = theory["time_s"]
    steer = scenario.steer.steer_angle
    solution = solve_ivp(lambda t, x: rhs(x, float(steer(t))), (0.0, time[-1]), np.zeros(4),
                         method="DOP853", rtol=1e-10, atol=1e-14, dense_output=True,
                         max_step=0.01)
    yaw = np.degrees(solution.sol(time)[1])
    np.testing.assert_allclose(theory["yaw_rate_deg_s"], yaw, rtol=0,
                               atol=1e-4 * np.max(np.abs(yaw)))


def _ode_matrices(scenario):
    """A and B of the test's own equations (they are linear: f(x, δ) = A x + B δ)."""
    rhs, _ = _equations(scenario)
    A = np.column_stack([rhs(e, 0.0) for e in np.eye(4)])
    return A, rhs(np.zeros(4), 1.0)


def test_frequency_response_and_modes_are_the_independent_equations():
    scenario = _car("baseline", 0.35, 0.45)
    A, B = _ode_matrices(scenario)
    s = 2j * math.pi * np.array([0.1, 1.0, 3.0])
    expected = [np.linalg.solve(z * np.eye(4) - A, B)[1] for z in s]
    got = frequency_response(scenario, [0.1, 1.0, 3.0])["yaw_rate"]
    np.testing.assert_allclose(got, expected, rtol=1e-10)
    eigenvalues = np.linalg.eigvals(A)
    assert sorted(np.linalg.eigvals(state_space(scenario, 33.3)[0]), key=lambda z: (z.real, z.imag)) \
        == pytest.approx(sorted(eigenvalues, key=lambda z: (z.real, z.imag)), rel=1e-10)
    modes = theory_modes(scenario)
    slow = sorted(eigenvalues, key=abs)[:2]  # the body pair; the tyres' poles are near -V/σ
    assert sorted(modes.lateral, key=lambda z: z.imag) == \
        pytest.approx(sorted(slow, key=lambda z: z.imag), rel=1e-10)
    assert modes.stable


def test_no_lag_is_the_two_state_bicycle():
    """σ = 0 keeps the two-state matrices (bit for bit: the same code); the lagged system's
    construction at σ = 0 and its limit σ -> 0 give the same bicycle."""
    plain = load_scenario(SCENARIOS / "baseline.toml")
    A2, b2 = state_matrices(plain, 33.3)
    A, B, C, D = state_space(plain, 33.3)
    assert A.shape == (2, 2) and (A == A2).all() and (B[:, 0] == b2).all()
    A0, B0, C0, D0 = lag_state_space(plain, 33.3, (0.0, 0.0))
    np.testing.assert_allclose(A0, A, rtol=1e-14)
    np.testing.assert_allclose(B0, B, rtol=1e-14)
    np.testing.assert_allclose(C0[:3], C, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(D0[:3], D, rtol=1e-14, atol=1e-14)
    tiny = _car("baseline", 1e-7, 1e-7)
    frequencies = [0.2, 1.0, 2.0]
    for q, h in frequency_response(tiny, frequencies).items():
        np.testing.assert_allclose(h, frequency_response(plain, frequencies)[q], rtol=1e-6)
    step_plain, step_tiny = exu_bicycle.linear_theory(plain), exu_bicycle.linear_theory(tiny)
    peak = np.max(np.abs(step_plain["yaw_rate_deg_s"]))
    np.testing.assert_allclose(step_tiny["yaw_rate_deg_s"], step_plain["yaw_rate_deg_s"],
                               rtol=0, atol=1e-5 * peak)
    assert theory_modes(tiny).lateral == pytest.approx(theory_modes(plain).lateral, rel=1e-6)


def test_the_1hz_phase_lag_grows_with_sigma():
    """The yaw rate's phase at 1 Hz falls (more lag) as σ grows, on both axles together, and
    each value is the test's own equations'."""
    phases = []
    for sigma in (0.0, 0.1, 0.2, 0.4, 0.6):
        scenario = _car("baseline", sigma, sigma)
        phase = math.degrees(np.angle(frequency_response(scenario, [1.0])["yaw_rate"][0]))
        if sigma > 0.0:
            A, B = _ode_matrices(scenario)
            own = np.linalg.solve(2j * math.pi * np.eye(4) - A, B)[1]
            assert phase == pytest.approx(math.degrees(np.angle(own)), abs=1e-9)
        phases.append(phase)
    assert all(later < earlier for earlier, later in zip(phases, phases[1:])), phases
    assert phases[0] - phases[3] > 1.0  # σ = 0.4 m adds more than a degree of lag at 1 Hz


def test_linear_command_with_lag_and_the_path_theory(tmp_path, cli):
    p = cli("linear", SCENARIOS / "tir_sedan.toml", "--out", tmp_path,
            "--set", 'tyres.relaxation_length_front="file"',
            "--set", "tyres.relaxation_length_rear=0.4")
    assert p.returncode == 0, p.stderr
    assert "with tyre lag" in p.stdout and "relaxation length 0.4916 m (file)" in p.stdout
    assert (tmp_path / "tir_sedan_linear.csv").exists()
    p = cli("linear", SCENARIOS / "double_lane_change.toml", "--out", tmp_path,
            "--set", "tyres.relaxation_length_front=0.4")
    assert p.returncode == 2 and "tyres.relaxation_length_front" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
