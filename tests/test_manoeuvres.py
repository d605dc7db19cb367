"""The manoeuvre suite against independent references.

- every shape's multibody yaw rate against the independent ODE (tests/references/bicycle_ode.py) driven
  by the same delta(t);
- at 0.05 deg and constant speed, multibody against the linear theory for every shape;
- the theory's forced response against scipy.signal.lsim of a state space written here;
- the ramp's understeer gradient against the theory's K;
- the sine with dwell's metrics on a constructed history whose values are known.
"""
import math

import numpy as np
import pytest
from scipy.signal import StateSpace, lsim

import exu_bicycle
from exu_bicycle.analysis.manoeuvre_metrics import measure
from exu_bicycle.manoeuvres import SHAPES, ClosedLoop, OpenLoop, Path, SineWithDwell, SweptSine
from exu_bicycle.mathops import MATH, NUMPY
from exu_bicycle.result import Result
from exu_bicycle.theory.bicycle import understeer_gradient
from exu_bicycle.theory.forced import forced_response
from exu_bicycle.theory.manoeuvres import linear_theory
from exu_bicycle.theory.step import simulate_linear
from tests.conftest import SCENARIOS, STUDY, assert_bad_manoeuvre_file
from tests.references.bicycle_ode import solve_reference

SHIPPED = ["ramp", "sine", "pulse", "swept_sine", "sine_with_dwell", "table"]

# Inputs of our own (not the shipped ones): other cars, speeds, signs, frequencies.
OWN = {
    "step, negative, slow ramp": {"vehicle.cog_to_front_axle": 0.95, "steer.angle_deg": -3.0,
                                  "steer.duration": 0.3, "steer.start": 1.0},
    "ramp, right, drive mode": {"steer.shape": "ramp", "steer.rate_deg_s": 3.0,
                                "steer.angle_deg": -4.0, "steer.start": 1.0},
    "sine, 1.3 Hz, 2.5 periods": {"steer.shape": "sine", "steer.frequency_hz": 1.3,
                                  "steer.cycles": 2.5, "steer.angle_deg": 2.0, "steer.start": 1.0,
                                  "vehicle.cog_to_front_axle": 1.27, "speed.mode": "constant",
                                  "speed.initial": 28.0},
    "pulse, 0.25 s, right": {"steer.shape": "pulse", "steer.duration": 0.25,
                             "steer.angle_deg": -2.5, "steer.start": 1.5},
    "swept sine, linear, down": {"steer.shape": "swept_sine", "steer.angle_deg": 1.0,
                                 "steer.frequency_start_hz": 1.5, "steer.frequency_end_hz": 0.3,
                                 "steer.duration": 4.0, "steer.spacing": "linear",
                                 "steer.start": 1.0},
    "sine with dwell, 0.5 Hz, right": {"steer.shape": "sine_with_dwell",
                                       "steer.angle_deg": -2.0, "steer.frequency_hz": 0.5,
                                       "steer.dwell": 0.3, "steer.start": 1.0,
                                       "vehicle.cog_to_front_axle": 0.89},
}

# The ODE bar of the foundation: the generalized-alpha solver at h = 0.01 s is 0.001-0.014
# deg/s from the converged ODE on these inputs (measured); 0.05 deg/s leaves margin for that
# discretisation error while a wrong input (a misplaced corner, a wrong phase) moves the yaw
# rate by tenths of a degree per second.
ODE_TOLERANCE_DEG_S = 0.05
# Multibody vs theory at 0.05 deg: measured at most 0.02 % of the peak (the step's ramp and
# the solver step); the bar is 0.3 %.
THEORY_TOLERANCE = 0.003


def _shipped(shape, **overrides):
    return exu_bicycle.load_scenario(SCENARIOS / f"{shape}.toml", overrides or None)


@pytest.mark.parametrize("shape", SHIPPED)
def test_shipped_scenarios_match_the_ode(shape):
    scenario = _shipped(shape)
    assert scenario.steer.shape == shape
    result = exu_bicycle.simulate(scenario)
    reference = solve_reference(scenario)
    error = np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"]).max()
    assert error < ODE_TOLERANCE_DEG_S, f"{shape}: {error:.4f} deg/s"
    assert np.abs(result["yaw_rate_deg_s"]).max() > 1.0  # the input really turns the car
    # steer_deg is the applied angle
    np.testing.assert_allclose(result["steer_deg"], np.degrees(scenario.steer.steer_angle(result.time)))


@pytest.mark.parametrize("label", sorted(OWN))
@pytest.mark.parametrize("user_functions", ["symbolic", "python"])
def test_own_inputs_match_the_ode(label, user_functions):
    scenario = exu_bicycle.Scenario(name="own").updated(
        {**OWN[label], "simulation.user_functions": user_functions})
    result = exu_bicycle.simulate(scenario)
    error = np.abs(result["yaw_rate_deg_s"] - solve_reference(scenario)["yaw_rate_deg_s"]).max()
    assert error < ODE_TOLERANCE_DEG_S, f"{label}: {error:.4f} deg/s"


def _small(shape):
    scenario = _shipped(shape, **{"speed.mode": "constant"})
    factor = math.radians(0.05) / scenario.steer.amplitude
    return exu_bicycle.Scenario(name=scenario.name, vehicle=scenario.vehicle, tyres=scenario.tyres,
                                speed=scenario.speed, steer=scenario.steer.scaled(factor),
                                simulation=scenario.simulation)


@pytest.mark.parametrize("shape", ["step", *SHIPPED])
def test_multibody_matches_theory_at_small_amplitude(shape):
    scenario = _small(shape) if shape != "step" else exu_bicycle.load_scenario(
        SCENARIOS / "critical.toml", {"speed.mode": "constant", "steer.angle_deg": 0.05})
    assert math.degrees(scenario.steer.amplitude) == pytest.approx(0.05)
    multibody = exu_bicycle.simulate(scenario)
    theory = linear_theory(scenario)
    peak = np.abs(theory["yaw_rate_deg_s"]).max()
    difference = np.abs(multibody["yaw_rate_deg_s"] - theory["yaw_rate_deg_s"]).max()
    assert difference < THEORY_TOLERANCE * peak, f"{shape}: {100 * difference / peak:.3f} % of peak"


@pytest.mark.parametrize("stem", sorted(STUDY))
def test_forced_response_of_a_step_is_the_closed_form(stem):
    """lsim of the sampled step (its 0.01 s ramp linearly interpolated) against the ideal step
    at the ramp's midpoint: a symmetric ramp of length T shifts the response by O(T^2) — at
    T = 0.01 s under 1e-4 of the steady value (measured 2e-5)."""
    scenario = exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml", {"speed.mode": "constant"})
    closed = simulate_linear(scenario)["yaw_rate_deg_s"]
    forced = forced_response(scenario)["yaw_rate_deg_s"]
    assert np.abs(forced - closed).max() < 1e-4 * np.abs(closed).max()


@pytest.mark.parametrize("shape", SHIPPED)
def test_forced_response_against_an_independent_state_space(shape):
    """The theory's response against scipy.signal.lsim of the state space written here from
    the textbook (Milliken & Milliken ch. 5, C = -C_alpha), driven on the same fine grid."""
    scenario = _shipped(shape)
    m, iz, v = scenario.vehicle.mass, scenario.vehicle.yaw_inertia, scenario.speed.initial
    a, b = scenario.vehicle.cog_to_front_axle, scenario.vehicle.cog_to_rear_axle
    cf, cr = -scenario.tyres.cornering_stiffness_front, -scenario.tyres.cornering_stiffness_rear
    # linear and Magic Formula tyres both have the keys' C_alpha as their slope at zero
    assert scenario.tyres.model in ("linear", "magic_formula")
    A = [[(cf + cr) / (m * v), (a * cf - b * cr) / (m * v * v) - 1.0],
         [(a * cf - b * cr) / iz, (a * a * cf + b * b * cr) / (iz * v)]]
    B = [[-cf / (m * v)], [-a * cf / iz]]
    C = [[1.0, 0.0], [0.0, 1.0], [(cf + cr) / m, (a * cf - b * cr) / (m * v)]]
    D = [[0.0], [0.0], [-cf / m]]
    fine = np.arange(0.0, scenario.simulation.end_time + 1e-9, 0.0025)
    _, y, _ = lsim(StateSpace(A, B, C, D), scenario.steer.steer_angle(fine), fine)
    theory = forced_response(scenario)
    stride = 4
    for column, index, scale in (("sideslip_deg", 0, 180 / math.pi), ("yaw_rate_deg_s", 1, 180 / math.pi),
                                 ("lateral_acceleration_m_s2", 2, 1.0)):
        expected = y[::stride, index] * scale
        np.testing.assert_allclose(theory[column], expected, rtol=0,
                                   atol=1e-9 * np.abs(expected).max())


def _ramp(stem, rate):
    return exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml", {
        "speed.mode": "constant", "speed.initial": 22.22, "steer.shape": "ramp",
        "steer.start": 1.0, "steer.rate_deg_s": rate, "steer.angle_deg": 6.0,
        "simulation.end_time": round(1.0 + 5.4 / rate)})


@pytest.mark.parametrize("stem", sorted(STUDY))
def test_ramp_understeer_gradient_is_the_theory_K(stem):
    """Slowly increasing steer at constant speed, linear tyres: the fitted slope of
    delta - l r/u against a_y over 0.5-3 m/s^2 is the theory's K = W_f/C_f - W_r/C_r.

    Not exactly: once the start transient has died out, a linear car answers a ramp with the
    steady response to delta(t - lag), which shifts the line and leaves its slope K; but the
    fit window begins 0.2-0.4 s into the ramp, before the transient has decayed (the over car's
    slow pole: 1/f = 1.4 s). The theory's own response to the same ramp shows the same
    deviation, so it is the method's, not the model's: measured at 0.25 deg/s, K - fit =
    0.0003 / 0.0017 / 0.017 deg/g (critical / under / over), at 0.5 deg/s 0.010 / 0.0003 / 0.084.
    Bars: multibody vs the theory's ramp 0.005 deg/g (measured <= 0.0016); vs K 0.03 deg/g at
    0.25 deg/s, and the deviation must shrink as the ramp slows.
    """
    K = math.degrees(understeer_gradient(_ramp(stem, 0.25)))
    deviations = []
    for rate in (0.5, 0.25):
        scenario = _ramp(stem, rate)
        measured = measure(scenario.steer, exu_bicycle.simulate(scenario))["understeer_gradient_deg_g"]
        theory = measure(scenario.steer, forced_response(scenario))["understeer_gradient_deg_g"]
        assert measured == pytest.approx(theory, abs=0.005)
        deviations.append(abs(measured - K))
    assert deviations[1] < 0.03, f"K = {K:.4f} deg/g, fit {deviations[1]:.4f} off"
    assert deviations[1] <= deviations[0] + 0.002


def _constructed_dwell_history():
    """A Result whose sine-with-dwell metrics are known by construction.

    Yaw rate: 0 before BOS = 1 s, a positive lobe, then a negative lobe with its first peak
    -20 deg/s at t = 2.2 s (after the steer reversal at 1 + 1/(2 f)), then -20 cos(pi/2 x) with
    x = (t - 2.2)/(COS + 2 - 2.2), so r(COS + 1.00)/r_peak = cos(pi/2 x(COS + 1.00)). Path: along +x
    at 20 m/s with y = 0.8 (t - 1)^2 after BOS, a_y = 1.6 m/s^2 (heading 0): displacement at
    BOS + 1.07 s = 0.8 * 1.07^2 = 0.91592 m by both routes.
    """
    manoeuvre = SineWithDwell(angle=math.radians(3.0), frequency=0.7, dwell=0.5, start=1.0)
    cos_time = manoeuvre.completion_time
    time = np.round(np.arange(0.0, 6.0 + 1e-9, 0.001), 12)
    yaw = np.zeros_like(time)
    lobe = (time > 1.0) & (time <= 1.6)
    yaw[lobe] = 10.0 * np.sin(np.pi * (time[lobe] - 1.0) / 0.6)
    rise = (time > 1.6) & (time <= 2.2)
    yaw[rise] = -20.0 * np.sin(0.5 * np.pi * (time[rise] - 1.6) / 0.6)
    end = cos_time + 2.0
    fall = (time > 2.2) & (time <= end)
    yaw[fall] = -20.0 * np.cos(0.5 * np.pi * (time[fall] - 2.2) / (end - 2.2))
    after = np.clip(time - 1.0, 0.0, None)
    columns = {name: np.zeros_like(time) for name in exu_bicycle.COLUMNS}
    columns.update(time_s=time, yaw_rate_deg_s=yaw, x_m=20.0 * time, y_m=0.8 * after ** 2,
                   lateral_acceleration_m_s2=np.where(time >= 1.0, 1.6, 0.0),
                   steer_deg=np.degrees(manoeuvre.steer_angle(time)))
    scenario = exu_bicycle.Scenario(name="constructed", steer=manoeuvre)
    expected = {
        "peak_yaw_rate_after_reversal_deg_s": -20.0,
        "yaw_rate_ratio_1_00_s": math.cos(0.5 * math.pi * (cos_time + 1.00 - 2.2) / (end - 2.2)),
        "yaw_rate_ratio_1_75_s": math.cos(0.5 * math.pi * (cos_time + 1.75 - 2.2) / (end - 2.2)),
        "lateral_displacement_1_07_s_m": 0.8 * 1.07 ** 2,
        "lateral_displacement_1_07_s_integrated_m": 0.8 * 1.07 ** 2,
    }
    return Result(columns=columns, scenario=scenario, info={}), expected


def test_sine_with_dwell_metrics_on_a_constructed_history():
    result, expected = _constructed_dwell_history()
    metrics = measure(result.scenario.steer, result)
    for name, value in expected.items():
        assert metrics[name] == pytest.approx(value, abs=2e-4), name
    assert expected["yaw_rate_ratio_1_00_s"] > 0.35 and metrics["passes_yaw_rate_ratio_1_00_s"] is False
    assert expected["yaw_rate_ratio_1_75_s"] < 0.20 and metrics["passes_yaw_rate_ratio_1_75_s"] is True
    assert metrics["passes_lateral_displacement"] is False  # 0.92 m < 1.83 m


def test_sine_with_dwell_timing_is_the_standards():
    """0.7 Hz, 0.5 s dwell: the second peak at 3/(4f) = 1.0714 s, completion 1/f + dwell =
    1.929 s after the start; held at -A in between; 0 after."""
    m = SineWithDwell(angle=math.radians(2.0), frequency=0.7, dwell=0.5, start=1.0)
    assert m.completion_time - m.start == pytest.approx(1 / 0.7 + 0.5)
    hold = np.linspace(1.0 + 0.75 / 0.7, 1.0 + 0.75 / 0.7 + 0.5, 11)
    np.testing.assert_allclose(m.steer_angle(hold), -math.radians(2.0), rtol=1e-12)
    assert abs(float(m.steer_angle(m.completion_time + 0.3))) < 1e-15
    assert float(m.steer_angle(1.0 + 0.25 / 0.7)) == pytest.approx(math.radians(2.0))


@pytest.mark.parametrize("spacing", ["linear", "logarithmic"])
def test_swept_sine_phase_and_continuous_end(spacing):
    """The instantaneous frequency runs from f0 to f1 (the derivative of the phase), and the
    sweep stops at a zero of the sine at most half a period before the duration."""
    m = SweptSine(angle=0.01, frequency_start=0.2, frequency_end=2.0, duration=10.0, spacing=spacing)
    tau = np.array([0.0, 10.0])
    h = 1e-6
    frequency = (m.phase(tau + h) - m.phase(tau - h)) / (2 * h) / (2 * np.pi)
    np.testing.assert_allclose(frequency, [0.2, 2.0], rtol=1e-6)
    assert 10.0 - 0.5 / 2.0 <= m.sweep_end <= 10.0
    assert abs(float(m.steer_angle(m.start + m.sweep_end))) < 1e-12
    assert float(m.steer_angle(m.start + m.sweep_end + 1.0)) == 0.0


def test_every_shape_is_one_of_the_two_protocols():
    """An input is open loop (delta(t), breakpoints) or closed loop (a driver's target), never
    both; a closed-loop one has no delta(t), amplitude or scaling to break (it is not an open-loop
    input at all)."""
    for shape, cls in SHAPES.items():
        assert issubclass(cls, OpenLoop) != issubclass(cls, ClosedLoop), shape
    circle = Path(radius=50.0)
    for name in ("steer_angle", "amplitude", "scaled", "input_end", "breakpoints"):
        assert not hasattr(circle, name), name
    assert circle.final_angle == 0.0 and circle.reference_path().radius == 50.0


@pytest.mark.parametrize("shape", sorted(s for s, cls in SHAPES.items()
                                         if issubclass(cls, OpenLoop)))
def test_one_formula_three_namespaces(shape, tmp_path):
    """numpy and plain-Python evaluation of every open-loop shape's delta(t) agree to rounding
    (closed-loop shapes have no delta(t): tests/test_driver.py)."""
    scenario = _shipped(shape) if shape != "step" else exu_bicycle.Scenario()
    t = np.linspace(0.0, scenario.simulation.end_time, 997)
    vectorised = scenario.steer.steer_angle(t, NUMPY)
    scalar = np.array([float(scenario.steer.steer_angle(x, MATH)) for x in t])
    np.testing.assert_allclose(vectorised, scalar, rtol=0, atol=1e-15)


@pytest.mark.parametrize("shape, name", [("ramp", "handling"), ("sine_with_dwell", "instants")])
def test_the_manoeuvres_own_figures(shape, name, tmp_path):
    """compare writes the manoeuvre's figure; every axis says its unit, the metrics it shows
    are the manoeuvre's."""
    from exu_bicycle.cli import main
    from exu_bicycle.plotting.manoeuvres import manoeuvre_figure
    assert main(["compare", str(SCENARIOS / f"{shape}.toml"), "--out", str(tmp_path)]) == 0
    assert (tmp_path / f"{shape}_{name}.png").exists()
    scenario = _shipped(shape)
    multibody = exu_bicycle.simulate(scenario)
    figure = manoeuvre_figure(name, multibody, linear_theory(scenario))
    for ax in figure.axes:
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            assert label == "" or ("[" in label and "]" in label), label
    texts = " ".join(t.get_text() for ax in figure.axes if ax.get_legend() is not None
                     for t in ax.get_legend().get_texts())
    metrics = measure(scenario.steer, multibody)
    if shape == "ramp":
        assert f"{metrics['understeer_gradient_deg_g']:.3g} °/g" in texts
    else:
        assert f"{metrics['lateral_displacement_1_07_s_m']:.2f} m" in texts


BAD_TABLES = {
    "times that do not increase": ("time_s,steer_deg\n0,0\n1,1\n1,2\n", "line 4"),
    "not a number": ("time_s,steer_deg\n0,0\n1,abc\n", "line 3"),
    "not finite": ("time_s,steer_deg\n0,0\n1,nan\n", "line 3"),
    "beyond 45 deg": ("time_s,steer_deg\n0,0\n1,50\n", "line 3"),
    "no steer column": ("time_s,angle\n0,0\n1,1\n", "line 1"),
    "one row": ("time_s,steer_deg\n0,0\n", "at least two rows"),
    "negative time": ("time_s,steer_deg\n-1,0\n1,1\n", "line 2"),
}


@pytest.mark.parametrize("case", sorted(BAD_TABLES))
def test_a_bad_steer_table_is_one_line_naming_the_file_and_line(case, tmp_path):
    assert_bad_manoeuvre_file(tmp_path, "table", "steer.csv", *BAD_TABLES[case])


def test_an_edited_steer_table_is_read_again(tmp_path):
    import os
    table = tmp_path / "steer.csv"
    table.write_text("time_s,steer_deg\n0,0\n1,1\n")
    scenario = tmp_path / "t.toml"
    scenario.write_text('[steer]\nshape = "table"\nfile = "steer.csv"\n')
    first = exu_bicycle.load_scenario(scenario).steer
    table.write_text("time_s,steer_deg\n0,0\n1,2\n2,2\n")
    os.utime(table, ns=(os.stat(table).st_atime_ns, os.stat(table).st_mtime_ns + 10**9))
    second = exu_bicycle.load_scenario(scenario).steer
    assert first.angles[-1] == pytest.approx(math.radians(1.0))
    assert second.angles[-1] == pytest.approx(math.radians(2.0)) and len(second.times) == 3
