"""ISO 7401 step metrics: textbook responses with known answers, peaks against the closed form,
spun runs."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import exu_bicycle
from exu_bicycle.analysis.metrics import (
    PEAK_FALLBACK_TOLERANCE,
    crossing_time,
    has_settled,
    peak_value,
    response_metrics,
    step_metrics,
)
from exu_bicycle.theory.step import simulate_linear
from tests.conftest import SCENARIOS

DT = 0.01  # the model's output step


def second_order(zeta, wn, t):
    """Unit step of 1/(s^2/wn^2 + 2 zeta s/wn + 1), y(0) = y'(0) = 0 (textbook)."""
    wd = wn * math.sqrt(1 - zeta ** 2)
    return 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * t))


@pytest.mark.parametrize("zeta, wn", [(0.3, 5.0), (0.65, 5.65), (0.9, 3.0)])
def test_underdamped_textbook_response(zeta, wn):
    t0, gain_deg = 2.005, 26.4
    time = np.arange(0, 12.0 + DT / 2, DT)
    tau = np.clip(time - t0, 0, None)
    y = gain_deg * second_order(zeta, wn, tau)
    m = response_metrics(time, y, 0.5 * y, t0, math.radians(1.0))
    wd = wn * math.sqrt(1 - zeta ** 2)
    overshoot = 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2))  # textbook
    peak_time = math.pi / wd
    rise90 = brentq(lambda s: second_order(zeta, wn, s) - 0.9, 1e-6, peak_time)
    assert m.settled
    assert m.steady_yaw_rate_deg_s == pytest.approx(gain_deg, rel=1e-6)
    # peak refined by a parabola through three samples: O(dt^3) -> well under 1 ms here
    assert m.peak_response_time_s == pytest.approx(peak_time, abs=1e-3)
    assert m.overshoot_percent == pytest.approx(overshoot, abs=0.01)
    # linear interpolation of the 90 % crossing: error O(dt^2 * curvature)
    assert m.response_time_s == pytest.approx(rise90, abs=2e-4)
    assert m.lateral_acceleration_response_time_s == pytest.approx(rise90, abs=2e-4)
    assert m.yaw_gain_1_s == pytest.approx(gain_deg, rel=1e-6)  # 1 deg of steer


def test_first_order_lag_has_no_peak_and_known_rise():
    t0, tc = 1.0, 0.4
    time = np.arange(0, 8.0 + DT / 2, DT)
    y = 10 * (1 - np.exp(-np.clip(time - t0, 0, None) / tc))
    m = response_metrics(time, y, y, t0, math.radians(2.0))
    assert m.overshoot_percent == 0.0 and math.isnan(m.peak_response_time_s)
    assert m.response_time_s == pytest.approx(tc * math.log(10), abs=2e-4)


def test_unsettled_run_is_flagged():
    time = np.arange(0, 5.0 + DT / 2, DT)
    y = 10 * (1 - np.exp(-time / 3.0))  # still rising ~1.7 %/0.5 s at the end
    assert not has_settled(time, y)
    m = response_metrics(time, y, y, 0.0, 0.1)
    assert not m.settled


def test_negative_steer_metrics_are_signed():
    t0 = 2.0
    time = np.arange(0, 10 + DT / 2, DT)
    y = -20 * second_order(0.5, 4.0, np.clip(time - t0, 0, None))
    m = response_metrics(time, y, y, t0, math.radians(-2.0))
    assert m.steady_yaw_rate_deg_s < 0 and m.peak_yaw_rate_deg_s < m.steady_yaw_rate_deg_s
    assert m.overshoot_percent == pytest.approx(100 * math.exp(-math.pi * 0.5 / math.sqrt(0.75)), abs=0.01)
    assert m.yaw_gain_1_s > 0


def test_helpers():
    time = np.array([0.0, 1.0, 2.0, 3.0])
    assert crossing_time(time, np.array([0.0, 1.0, 2.0, 3.0]), 1.5) == 1.5
    assert math.isnan(crossing_time(time, np.zeros(4), 1.0))
    t, v = peak_value(np.arange(5.0), -(np.arange(5.0) - 2.3) ** 2 + 4)
    assert t == pytest.approx(2.3) and v == pytest.approx(4.0)


# --- peaks: a peak is a maximum the response falls back from by more than its own noise --------


def _small_step(path, **overrides):
    """The scenario at constant speed and 0.05 deg: the linear regime."""
    return exu_bicycle.load_scenario(path, {"speed.mode": "constant", "steer.angle_deg": 0.05,
                                            **overrides})


def _exact_peak(scenario, step=1e-3):
    """(peak time from t0 [s], overshoot [%]) of the exact 2x2 step response (matrix
    exponential, tests/references/state_space.py): the root of dr/dt near the largest sample of a grid of
    ``step`` [s]; None if r never rises above r_inf on the run."""
    from scipy.optimize import brentq

    from tests.references.state_space import exact_state, state_matrices
    A, b = state_matrices(scenario)
    span = scenario.simulation.end_time - scenario.steer.reference_time
    taus = np.linspace(0.0, span, int(round(span / step)) + 1)
    r = exact_state(scenario, taus)[:, 1]
    r_inf = -np.linalg.solve(A, b)[1]
    i = int(np.argmax(r))
    if i in (0, len(r) - 1) or r[i] <= r_inf:
        return None
    peak_time = brentq(lambda t: (A @ exact_state(scenario, t) + b)[1], taus[i - 1], taus[i + 1])
    return peak_time, 100.0 * (exact_state(scenario, peak_time)[1] - r_inf) / r_inf


def _no_peak(m):
    return (math.isnan(m.peak_yaw_rate_deg_s) and math.isnan(m.peak_response_time_s)
            and m.overshoot_percent == 0.0)


def test_overdamped_car_has_no_peak_from_solver_noise():
    # the car: zeta = 1.06, r rises monotonically to r_inf (exact: no overshoot); the
    # solver's own jitter made it fall back by 4.9e-6 of its largest value (measured)
    scenario = exu_bicycle.load_scenario(SCENARIOS / "baseline.toml", {
        "vehicle.cog_to_front_axle": 1.2, "speed.initial": 22.0, "speed.mode": "constant",
        "steer.angle_deg": 0.05})
    assert _exact_peak(scenario) is None
    m = step_metrics(exu_bicycle.simulate(scenario))
    assert _no_peak(m), m
    assert m.settled and m.steady_yaw_rate_deg_s > 0


#: overdamped cars of the study's baseline at constant speed (a [m], V [m/s], steer [deg]) whose
#: exact response has no maximum: what their solved yaw rate "falls back" is the solver's noise
QUIET_CARS = [(1.2, 22.0, 0.05), (1.2, 15.0, 1.0), (1.22, 15.0, 1.0), (1.22, 22.0, 0.05),
              (1.25, 15.0, 1.0), (1.25, 22.0, 1.0), (1.27, 15.0, 1.0), (1.27, 22.0, 1.0),
              (1.27, 33.3, 1.0), (1.3, 15.0, 0.05), (1.3, 15.0, 1.0), (1.3, 33.3, 1.0),
              (1.35, 15.0, 0.05), (1.35, 15.0, 1.0), (1.35, 22.0, 1.0)]


def test_solver_noise_is_well_below_the_peak_threshold():
    # measured: these fall back by at most 1.0e-5 of their largest value (the Newton relative
    # tolerance), so the threshold 1e-4 has a margin of 10; fail if the margin drops below 4
    worst = 0.0
    for a, speed, steer in QUIET_CARS:
        scenario = exu_bicycle.load_scenario(SCENARIOS / "baseline.toml", {
            "vehicle.cog_to_front_axle": a, "speed.initial": speed, "speed.mode": "constant",
            "steer.angle_deg": steer})
        assert _exact_peak(scenario, step=1e-2) is None, (a, speed)  # monotonic: a coarse grid will do
        result = exu_bicycle.simulate(scenario)
        r = np.abs(result["yaw_rate_deg_s"][result.time >= scenario.steer.reference_time])
        fall_back = (r.max() - r[-1]) / r.max()
        worst = max(worst, fall_back)
        assert _no_peak(step_metrics(result)), (a, speed, steer, fall_back)
    print(f"largest fall-back from solver noise: {worst:.2e} of the peak")
    assert 0.0 < worst < PEAK_FALLBACK_TOLERANCE / 4


def test_underdamped_run_still_has_its_peak():
    # under.toml in the linear regime: the closed form peaks 19.35 % over r_inf 0.426 s after
    # t0; multibody measured 0.16 ms and 0.016 points from it (the finite 10 ms steer ramp
    # against the ideal step, and the time step); 1 ms and 0.1 points leave room for that
    scenario = _small_step(SCENARIOS / "under.toml")
    peak_time, overshoot = _exact_peak(scenario)
    m = step_metrics(exu_bicycle.simulate(scenario))
    assert m.peak_response_time_s == pytest.approx(peak_time, abs=1e-3)
    assert m.overshoot_percent == pytest.approx(overshoot, abs=0.1)
    assert m.peak_yaw_rate_deg_s == pytest.approx(m.steady_yaw_rate_deg_s * (1 + overshoot / 100), rel=1e-3)
    theory = step_metrics(simulate_linear(scenario))
    # the theory is exact data: parabolic refinement between 10 ms samples only (measured 1e-4 s)
    assert theory.peak_response_time_s == pytest.approx(peak_time, abs=1e-3)
    assert theory.overshoot_percent == pytest.approx(overshoot, abs=1e-3)


def test_theory_of_the_over_car_has_no_peak():
    # over.toml, zeta = 1.69: the exact r approaches r_inf from below; the largest sample of the
    # run (180.4 deg/s at 5 deg) is below r_inf (185.4) and is no peak
    theory = simulate_linear(exu_bicycle.load_scenario(SCENARIOS / "over.toml"))
    assert _exact_peak(theory.scenario) is None
    m = step_metrics(theory)
    assert _no_peak(m), m


def test_theory_peaks_where_the_exact_response_does_even_overdamped():
    # the yaw rate has a zero (the C1 * steer-rate term): a low yaw inertia gives an
    # overdamped car (zeta = 1.17) whose r overshoots r_inf by 6.9 % 0.135 s after t0
    scenario = exu_bicycle.load_scenario(SCENARIOS / "baseline.toml", {
        "vehicle.cog_to_front_axle": 1.0, "speed.initial": 20.0, "speed.mode": "constant",
        "vehicle.yaw_inertia": 300.0, "steer.angle_deg": 0.05})
    from exu_bicycle.theory.bicycle import yaw_equation
    assert yaw_equation(scenario).damping_ratio > 1.1
    peak_time, overshoot = _exact_peak(scenario)
    m = step_metrics(simulate_linear(scenario))
    # 10 ms samples around a sharp peak (0.135 s): parabolic refinement, measured 0.6 ms, 2e-4 points
    assert m.peak_response_time_s == pytest.approx(peak_time, abs=2e-3)
    assert m.overshoot_percent == pytest.approx(overshoot, abs=0.01)
    # and the critical car of the study (zeta = 0.988): a real overshoot of 1.3e-6, exact data, found
    critical = simulate_linear(_small_step(SCENARIOS / "critical.toml"))
    peak_time, overshoot = _exact_peak(critical.scenario)
    m = step_metrics(critical)
    assert m.peak_response_time_s == pytest.approx(peak_time, abs=2e-3)
    assert m.overshoot_percent == pytest.approx(overshoot, rel=1e-3)


def test_fall_back_threshold_on_sampled_data():
    # a sampled response counts a peak only above PEAK_FALLBACK_TOLERANCE x |peak|
    t0 = 1.0
    time = np.arange(0, 6.0 + DT / 2, DT)
    rise = 1 - np.exp(-np.clip(time - t0, 0, None) / 0.1)  # flat to 2e-9 by 3 s
    bump = np.exp(-((time - 3.0) / 0.3) ** 2)  # a smooth hump at 3 s
    for size, peaks in ((0.5 * PEAK_FALLBACK_TOLERANCE, False), (3.0 * PEAK_FALLBACK_TOLERANCE, True)):
        y = 10.0 * (rise + size * bump)
        m = response_metrics(time, y, y, t0, 0.1)
        assert (not math.isnan(m.peak_response_time_s)) is peaks, size
        assert (not math.isnan(m.peak_yaw_rate_deg_s)) is peaks and (m.overshoot_percent > 0) is peaks
        if peaks:
            assert m.peak_response_time_s == pytest.approx(2.0, abs=1e-3)


def test_threshold_is_tied_to_the_solver_tolerance():
    from exu_bicycle.model.settings import NEWTON_RELATIVE_TOLERANCE
    assert PEAK_FALLBACK_TOLERANCE == pytest.approx(10 * NEWTON_RELATIVE_TOLERANCE)


# --- a spun run has no steady state -------------------------------------------------------------

@pytest.mark.parametrize("path, overrides, spin_time", [
    (SCENARIOS / "tyre_mf.toml", {}, 5.02),
    # below its 41.4 m/s critical speed, so the theory is stable; the 5 deg step spins it
    (SCENARIOS / "over.toml", {"speed.mode": "constant", "speed.initial": 38.0}, None),
])
def test_spun_run_has_no_steady_metrics(path, overrides, spin_time):
    result = exu_bicycle.simulate(exu_bicycle.load_scenario(path, overrides))
    assert result.info["spun_out"]
    m = step_metrics(result)
    for name in ("steady_yaw_rate_deg_s", "yaw_gain_1_s", "response_time_s", "overshoot_percent",
                 "peak_yaw_rate_deg_s", "peak_response_time_s", "lateral_acceleration_response_time_s"):
        assert math.isnan(getattr(m, name)), name
    assert m.settled is False and m.spun_out is True
    assert m.spin_time_s == result.info["spin_time_s"]
    if spin_time is not None:
        assert m.spin_time_s == spin_time
    summary = result.summary()
    assert summary["spun_out"] is True and math.isnan(summary["steady_yaw_rate_deg_s"])


def test_theory_past_its_critical_speed_has_no_metrics():
    # over.toml at 60 m/s (critical speed 41.4 m/s): r grows without bound, no steady state
    theory = simulate_linear(_small_step(SCENARIOS / "over.toml", **{"speed.initial": 60.0}))
    assert theory.info["stable"] is False
    m = step_metrics(theory)
    assert all(math.isnan(value) for value in m.table().values()), m
    assert m.settled is False and m.spun_out is False


def test_unspun_run_says_so():
    result = exu_bicycle.simulate(exu_bicycle.load_scenario(SCENARIOS / "critical.toml"))
    m = step_metrics(result)
    assert m.spun_out is False and math.isnan(m.spin_time_s) and m.settled


def test_spun_point_of_a_sweep_has_empty_metrics():
    rows = exu_bicycle.sweep(exu_bicycle.load_scenario(SCENARIOS / "tyre_mf.toml"),
                             {"steer.angle_deg": [1.0, 5.0]})
    calm, spun = rows
    assert not calm["spun_out"] and calm["steady_yaw_rate_deg_s"] is not None
    assert spun["spun_out"] and spun["spin_time_s"] == 5.02 and spun["settled"] is False
    for name in ("steady_yaw_rate_deg_s", "peak_yaw_rate_deg_s", "overshoot_percent",
                 "response_time_s", "yaw_gain_1_s", "difference_percent"):
        assert spun[name] is None, name
