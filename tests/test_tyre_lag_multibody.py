"""The tyre relaxation lag in the multibody model (model/lag.py: a massless lag rotor per lagged
axle) against an independent ODE carrying the same lag states (tests/references/bicycle_ode.py,
written from the equations), its σ → 0 limit, the ISO 7401 phase lag at 1 Hz against the theory
with lag, the three tyre families and both user-function paths."""
import pathlib

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle.simulate import simulate
from exu_bicycle.study.frequency import run_frequency
from exu_bicycle.theory.frequency import frequency_response
from tests.references.bicycle_ode import solve_reference

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _car(sigma=(0.0, 0.0), name="critical", **overrides):
    keys = {"tyres.relaxation_length_front": sigma[0], "tyres.relaxation_length_rear": sigma[1]}
    return exu_bicycle.load_scenario(ROOT / "scenarios" / f"{name}.toml", {**keys, **overrides})


def _sine(sigma, **overrides):
    """A 1 Hz sine of 1° at 120 km/h on the critical car (four periods from 0.5 s)."""
    return _car(sigma, **{"steer.shape": "sine", "steer.frequency_hz": 1.0,
                                      "steer.angle_deg": 1.0, "steer.start": 0.5,
                                      "steer.cycles": 4, "simulation.end_time": 6.0, **overrides})


@pytest.mark.parametrize("make", [_car, _sine], ids=["step", "sine_1hz"])
@pytest.mark.parametrize("sigma", [(0.4, 0.4), (0.3, 0.5), (0.5, 0.0)])
def test_lagged_multibody_is_the_ode_with_lag_states(make, sigma):
    """Yaw rate within 0.05 °/s of the ODE with the same lag states (DOP853, 1e-10) on the
    default step schedule (the lag poles −u/σ in its modes), and the applied lateral forces
    (the columns, from the lag rotors) within 1 % of the largest force."""
    scenario = make(sigma)
    result = simulate(scenario)
    reference = solve_reference(scenario, lags=sigma)
    error = np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"]).max()
    assert error < 0.05, error
    for axle, length in zip(("front", "rear"), sigma):
        if length > 0.0:
            stiffness = getattr(scenario.tyres, f"cornering_stiffness_{axle}")
            expected = -stiffness * np.radians(reference[f"lagged_slip_{axle}_deg"])
            force = result[f"lateral_force_{axle}_N"]
            assert np.abs(force - expected).max() < 0.01 * np.abs(expected).max()


@pytest.mark.parametrize("make", [_car, _sine], ids=["step", "sine_1hz"])
def test_lagged_multibody_at_held_speed_is_the_ode(make):
    """Constant speed: the drive holds the pull of the lagged front force F(α'_f) sin δ within
    the traction limit (forces.lagged_drive, an ObjectGenericODE2 on the body and the front
    rotor); the 5° step is traction-limited (the speed falls to 31.4 m/s). Yaw rate and speed
    within 0.05 °/s and 0.01 m/s of the ODE."""
    scenario = make((0.4, 0.4), **{"speed.mode": "constant"})
    result = simulate(scenario)
    reference = solve_reference(scenario, lags=(0.4, 0.4))
    assert np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"]).max() < 0.05
    assert np.abs(result["forward_speed_m_s"] - reference["forward_speed_m_s"]).max() < 0.01


def test_a_vanishing_relaxation_length_is_the_run_without_lag():
    """σ = 1e-4 m (pole −3e5 1/s) against σ = 0 at the fixed 0.01 s step: ≤ 0.01 °/s."""
    fixed = {"simulation.step_schedule": "fixed"}
    lagged = simulate(_car(sigma=(1e-4, 1e-4), **fixed))
    plain = simulate(_car(**fixed))
    assert np.abs(lagged["yaw_rate_deg_s"] - plain["yaw_rate_deg_s"]).max() < 0.01


def test_no_lag_adds_no_item():
    """σ = 0 builds the model as before: no rotor, no extra sensor."""
    from exu_bicycle.model import build_model
    plain, lagged = build_model(_car()), build_model(_car(sigma=(0.4, 0.0)))
    assert lagged.mbs.systemData.NumberOfObjects() == plain.mbs.systemData.NumberOfObjects() + 2
    assert set(lagged.sensors) - set(plain.sensors) == {"lag_front_rotation",
                                                         "lag_front_angular_velocity"}
    assert not any(name.startswith("lag_") for name in plain.parts)


def test_phase_lag_at_1hz_grows_with_sigma_as_the_theory():
    """Stepped sine at 1 Hz, 0.05°: the yaw-rate phase lag against the theory with lag
    (theory.frequency) within 2 % for σ = 0.3 and 0.5 m, and it grows with σ."""
    lags = []
    for sigma in (0.0, 0.3, 0.5):
        scenario = _car(sigma=(sigma, sigma), **{"speed.mode": "constant", "steer.angle_deg": 0.05})
        study = run_frequency(scenario, "stepped", [1.0])
        measured = -float(study.phases_deg()[0]["yaw_rate"][0])
        theory = -float(np.degrees(np.angle(frequency_response(scenario, np.array([1.0]))["yaw_rate"][0])))
        assert measured == pytest.approx(theory, rel=0.02)
        lags.append(measured)
    assert lags[0] < lags[1] < lags[2]


@pytest.mark.parametrize("name", ["critical", "tyre_mf", "tir_sedan"])
def test_every_tyre_family_runs_lagged_and_both_paths_agree(name):
    """Linear, Magic Formula and a tyre file with σ = 0.4 m: the run is stable (yaw rate settles)
    and the python user functions give the symbolic ones' yaw rate within 1e-9 °/s."""
    scenario = _car((0.4, 0.4), name)
    symbolic = simulate(scenario)
    python = simulate(_car((0.4, 0.4), name, **{"simulation.user_functions": "python"}))
    r = symbolic["yaw_rate_deg_s"]
    assert np.all(np.isfinite(r)) and abs(r[-1] - r[-11]) < 0.01 * max(abs(r).max(), 1e-3)
    np.testing.assert_allclose(python["yaw_rate_deg_s"], r, rtol=0, atol=1e-9)


@pytest.mark.parametrize("sigma", [(0.3, 0.5), (0.4, 0.0)])
def test_lagged_modes_are_the_theory_with_lag(sigma):
    """Exudyn's linearisation with the lag rotors (model/linear.py, analysis/modes.py's
    lagged_body_frame_jacobian): every eigenvalue but the speed controller's -20 1/s is one
    of the theory's lag_state_space (β, r, α'...), the pair and the lag poles, within 1e-9
    relative; the pair is reported as the theory's."""
    from exu_bicycle.linearisation import straight_running, theory_modes
    from exu_bicycle.theory.bicycle import state_space
    scenario = _car(sigma, **{"speed.mode": "constant"})
    linearised = straight_running(scenario)
    theory = np.linalg.eigvals(state_space(scenario, scenario.speed.initial)[0])
    measured = [e for e in linearised.ground_eigenvalues if abs(e + 20.0) > 1e-3]
    assert len(measured) == len(theory) == 2 + sum(s > 0 for s in sigma)
    for value in theory:
        assert min(abs(m - value) for m in measured) < 1e-9 * abs(value)
    np.testing.assert_allclose(linearised.modes.lateral, theory_modes(scenario).lateral, rtol=1e-9)


def test_the_one_body_formulation_refuses_the_lag_in_one_line(tmp_path, cli):
    """formulation = one_body (explicit RK4) cannot hold the massless rotor: exit 2, one line
    naming the key and its value, nothing written."""
    p = cli("run", ROOT / "scenarios" / "critical.toml", "--out", tmp_path / "out", "--set",
            "simulation.formulation=one_body", "--set", "tyres.relaxation_length_rear=0.4")
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "tyres.relaxation_length_rear = 0.4" in lines[0], p.stderr
    assert "one-body" in lines[0] and not (tmp_path / "out").exists()
