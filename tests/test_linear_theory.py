"""The linear bicycle ("the spreadsheet"): derivation table, closed forms, steady state."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import exu_bicycle
from exu_bicycle.schema import GRAVITY
from exu_bicycle.theory.bicycle import (
    characteristic_speed,
    steady_yaw_gain,
    understeer_gradient,
    yaw_equation,
)
from exu_bicycle.theory.derivation import (
    branch_yaw_rate,
    derivation,
    derivation_values,
    printed_nr_stiffness,
)
from exu_bicycle.theory.step import simulate_linear, step_response
from tests.conftest import SCENARIOS
from tests.references.state_space import augmented_matrix, eigen_states, exact_state, expm_states

V = 33.3


def table(scenario):
    return derivation_values(scenario)


def car(a, speed=V, **more):
    return exu_bicycle.Scenario(name="car").updated(
        {"vehicle.cog_to_front_axle": a, "speed.initial": speed, **more})


def test_damping_ratios_of_the_study():
    for stem, zeta in {"critical": 0.99, "under": 0.65, "over": 1.69}.items():
        scenario = exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml")
        assert round(table(scenario)["zeta"], 2) == zeta


@pytest.mark.parametrize("a", [0.89, 1.15, 1.27])
def test_the_printed_sign_of_n_r_gives_the_printed_stiffness(a):
    """The report's N_r = -(a^2 Cf + b^2 Cr)/V typed into k = N_beta + (Y_beta N_r - N_beta Y_r)/(mV)
    by hand: the stiffness the report section quotes to show why the plus is right."""
    m, l = 906.0, 2.54
    b = l - a
    cf, cr = -1068.0 * 180 / math.pi, -890.0 * 180 / math.pi  # SAE signs, N/rad
    yb, yr = cf + cr, (a * cf - b * cr) / V
    nb, nr_printed = a * cf - b * cr, -(a * a * cf + b * b * cr) / V
    expected = nb + (yb * nr_printed - nb * yr) / (m * V)
    # the same sums in another order: equal to rounding (1e-12 of k, ~1e5 N m)
    assert printed_nr_stiffness(car(a)) == pytest.approx(expected, rel=1e-12)
    assert printed_nr_stiffness(car(a)) != pytest.approx(table(car(a))["k"], rel=1e-3)


@pytest.mark.parametrize("a", [0.89, 1.15, 1.27])
def test_every_symbol_matches_hand_written_formulas(a):
    """Each row typed in from Milliken & Milliken / the study (corrected signs), in SI."""
    m, iz, l, delta = 906.0, 1556.0, 2.54, math.radians(5.0)
    b = l - a
    cf, cr = -1068.0 * 180 / math.pi, -890.0 * 180 / math.pi  # SAE signs, N/rad
    yb, yr, yd = cf + cr, (a * cf - b * cr) / V, -cf
    nb, nr, nd = a * cf - b * cr, (a * a * cf + b * b * cr) / V, -a * cf
    c = -(nr + iz * yb / (m * V))
    k = nb + (yb * nr - nb * yr) / (m * V)
    c1, c2 = nd, (yd * nb - nd * yb) / (m * V)
    wn = math.sqrt(k / iz)
    zeta = c / (2 * iz * wn)
    r_inf, rdot0 = c2 * delta / k, nd * delta / iz
    wf, wr = m * GRAVITY * b / l, m * GRAVITY * a / l
    grad = wf / -cf - wr / -cr
    expected = {"Y_beta": yb, "Y_r": yr, "Y_delta": yd, "N_beta": nb, "N_r": nr, "N_delta": nd,
                "I": iz, "c": c, "k": k, "C1": c1, "C2": c2, "rdot_0": rdot0, "r_inf": r_inf,
                "omega_n": wn, "c_c": 2 * iz * wn, "zeta": zeta,
                "understeer_gradient": grad / GRAVITY, "understeer_gradient_deg_g": math.degrees(grad)}
    if zeta < 1:
        wd = wn * math.sqrt(1 - zeta ** 2)
        phi = math.atan2(r_inf * wd, zeta * wn * r_inf - rdot0)
        expected.update(omega_d=wd, Phi=phi, X=r_inf / math.sin(phi))
    else:
        f, g = (zeta - math.sqrt(zeta ** 2 - 1)) * wn, (zeta + math.sqrt(zeta ** 2 - 1)) * wn
        big_a = (f * r_inf - rdot0) / (g - f)
        expected.update(f=f, g=g, h=f / g, A=big_a, B=r_inf + big_a)
    speed_name = "characteristic_speed" if grad > 0 else "critical_speed"
    expected[speed_name] = math.sqrt(l * GRAVITY / abs(grad))
    got = table(car(a))
    for symbol, value in expected.items():
        assert got[symbol] == pytest.approx(value, rel=1e-12), symbol
    for symbol in set(got) - set(expected) - {"yaw_gain"}:
        assert got[symbol] is None, f"{symbol} should not apply here"


def test_steady_state_three_ways():
    """r_inf = C2 delta / k, the gain formula (V/l)/(1 + K V^2/(g l)) and x_inf of the state space."""
    for a in (0.89, 1.15, 1.27):
        scenario = car(a)
        eq = yaw_equation(scenario)
        gain = steady_yaw_gain(scenario)
        assert eq.C2 / eq.stiffness == pytest.approx(gain, rel=1e-12)
        late = step_response(scenario, [1e4])["yaw_rate"][0]
        assert late == pytest.approx(gain * scenario.steer.angle, rel=1e-9)


def test_understeer_gradient_and_speeds():
    under, over = car(0.89), car(1.27)
    assert understeer_gradient(under) > 0 > understeer_gradient(over)
    name, v_char = characteristic_speed(under)
    assert name == "characteristic_speed"
    # at the characteristic speed the gain is half the neutral-steer gain V/l
    assert steady_yaw_gain(under, v_char) == pytest.approx(0.5 * v_char / 2.54, rel=1e-12)
    name, v_crit = characteristic_speed(over)
    assert name == "critical_speed"
    assert yaw_equation(over, 0.999 * v_crit).stiffness > 0 > yaw_equation(over, 1.001 * v_crit).stiffness


def _cog_for_zeta(target):
    zeta = lambda a: yaw_equation(car(a)).damping_ratio - target  # noqa: E731
    return brentq(zeta, 1.0, 1.26, xtol=1e-15, rtol=1e-15)


@pytest.mark.parametrize("target", [0.65, 0.988, 1.69, 1 - 1e-6, 1.0, 1 + 1e-6])
def test_closed_form_matches_matrix_exponential(target):
    a = {0.65: 0.89, 0.988: 1.15, 1.69: 1.27}.get(target) or _cog_for_zeta(target)
    scenario = car(a)
    assert yaw_equation(scenario).damping_ratio == pytest.approx(target, abs=2e-3 if target in (
        0.65, 0.988, 1.69) else 1e-9)
    _assert_closed_form_is_exact(scenario)


@pytest.mark.parametrize("target", [0.65, 0.988, 1.69, 1 - 1e-6, 1 + 1e-6])
def test_eigen_decomposition_reference_is_scipys_expm(target):
    # the reference's fast route (one eigen-decomposition for all samples) against scipy's
    # expm sample by sample, at 7 points over 6 s; measured <= 1e-14 of the largest state,
    # bound ~ eps * cond(V) <= 7e-14 (cond(V) <= 310 for these cars), bar 1e-12
    a = {0.65: 0.89, 0.988: 1.15, 1.69: 1.27}.get(target) or _cog_for_zeta(target)
    M = augmented_matrix(car(a))
    taus = np.array([0.0, 0.01, 0.3, 0.77, 1.5, 3.0, 6.0])
    fast, slow = eigen_states(M, taus), expm_states(M, taus)
    assert fast is not None
    for column in (0, 1):  # beta, r
        np.testing.assert_allclose(fast[:, column], slow[:, column], rtol=0,
                                   atol=1e-12 * np.abs(slow[:, column]).max())


def test_reference_falls_back_to_expm_for_a_defective_system():
    # zeta = 1 to 1e-15: a double eigenvalue, parallel eigenvectors (cond(V) 2e7, where the
    # decomposition would be off by 6e-10): the reference takes expm, sample by sample
    M = augmented_matrix(car(_cog_for_zeta(1.0)))
    taus = np.array([0.0, 0.5, 2.0])
    assert eigen_states(M, taus) is None
    np.testing.assert_array_equal(exact_state(car(_cog_for_zeta(1.0)), taus), expm_states(M, taus))


@pytest.mark.parametrize("a", [0.89, 1.27])
def test_closed_form_matches_matrix_exponential_at_another_speed(a):
    # 20 m/s (zeta 0.82 and 1.15 instead of 0.65 and 1.69): the expm reference must take m V
    # from the scenario - with the module's 33.3 m/s it misses the closed form by far more
    # than the 1e-9 bar (checked: both cases fail)
    _assert_closed_form_is_exact(car(a, speed=20.0))


def _assert_closed_form_is_exact(scenario):
    tau = np.linspace(0.0, 6.0, 61)
    exact = exact_state(scenario, tau)
    closed = step_response(scenario, scenario.steer.reference_time + tau)
    scale_beta, scale_r = np.abs(exact[:, 0]).max(), np.abs(exact[:, 1]).max()
    np.testing.assert_allclose(closed["sideslip"], exact[:, 0], rtol=1e-9, atol=1e-9 * scale_beta)
    np.testing.assert_allclose(closed["yaw_rate"], exact[:, 1], rtol=1e-9, atol=1e-9 * scale_r)
    # and the study's branch formulas from the derivation table give the same curve
    np.testing.assert_allclose(branch_yaw_rate(derivation(scenario), tau), exact[:, 1],
                               rtol=1e-7, atol=1e-7 * scale_r)


def test_lateral_acceleration_is_v_times_beta_dot_plus_r():
    scenario = car(0.89)
    t = np.linspace(2.1, 6.0, 4001)
    s = step_response(scenario, t)
    beta_dot = np.gradient(s["sideslip"], t, edge_order=2)
    np.testing.assert_allclose(s["lateral_acceleration"], V * (beta_dot + s["yaw_rate"]),
                               atol=1e-4 * np.abs(s["lateral_acceleration"]).max())


def test_linear_result_has_the_multibody_columns_on_the_same_grid():
    scenario = exu_bicycle.load_scenario(SCENARIOS / "critical.toml")
    result = simulate_linear(scenario)
    assert list(result.columns) == list(exu_bicycle.COLUMNS)
    assert len(result) == 701 and result.info["source"] == "linear" and result.info["stable"]
    step = result["steer_deg"]
    assert step[result.time < 2.005].max() == 0.0 and step[result.time > 2.005].min() == 5.0
    assert not np.isnan(np.column_stack(list(result.columns.values()))).any()


def test_unstable_car_is_flagged_not_nan():
    over = car(1.27, speed=45.0)  # critical speed 41.4 m/s
    result = simulate_linear(over)
    assert result.info["stable"] is False and "critical speed" in result.info["warning"]
    rows = {row.symbol: row for row in derivation(over)}
    assert rows["zeta"].value is None and "unstable" in rows["zeta"].note
    assert not np.isnan(result["yaw_rate_deg_s"]).any()
    assert result["yaw_rate_deg_s"][-1] > 1e3  # diverges


def test_divergence_past_the_float_range_is_said_not_silent():
    over = car(1.27, speed=45.0, **{"simulation.end_time": 3600.0, "simulation.output_step": 0.1})
    result = simulate_linear(over)
    nan = np.isnan(result["yaw_rate_deg_s"])
    assert nan.any() and not nan[:100].any() and not np.isnan(result.time).any()
    assert "later samples are NaN" in result.info["warning"]
