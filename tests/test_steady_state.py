"""ISO 4138 steady-state circular driving: the speed ramp, the three methods' understeer gradient
against the closed form, the limit with Magic Formula tyres, the files, the handling diagram's
Axes, bad input, the sweep rows and the method scenario files."""
import math

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle.analysis.steady_state import FIT_M_S2, METHODS
from exu_bicycle.cli import main
from exu_bicycle.study.steady_state import MethodOptions, method_scenario, run_method
from tests.conftest import SCENARIOS
from tests.conftest import csv_rows as _rows

G = 9.81
#: CoG positions a [m] of this test on both sides of neutral steer (a_n = l C_r/(C_f + C_r) =
#: 1.1546 m for the study's car): an understeering and an oversteering car
CARS = {"under": 0.95, "over": 1.35}

#: shortened ranges at the methods' default rates: just past the fit range's 3 m/s^2 (the rates,
#: which set the quasi-static error, are the defaults)
SHORT = {"constant-radius": MethodOptions(speed_to=20.0),   # 4 m/s^2 on the 100 m circle
         "constant-steer": MethodOptions(speed_to=20.0),    # 2 deg: 3 m/s^2 at 17 / 13 m/s
         "constant-speed": MethodOptions(steer_deg=2.0)}    # 22.22 m/s: 3 m/s^2 at 1.3 / 0.5 deg


def closed_form_k_deg_g(a: float) -> float:
    """K = W_f/C_αf - W_r/C_αr [deg/g] of the study's car (m = 906 kg, l = 2.54 m, C_αf = 1068,
    C_αr = 890 N/deg) with its CoG at a: W_f = m g b/l, W_r = m g a/l (written out here, not the
    package's)."""
    m, l, cf, cr = 906.0, 2.54, 1068.0, 890.0  # cf, cr in N/deg: W/C is then deg per g
    b = l - a
    return m * G * b / l / cf - m * G * a / l / cr


def _car(a, **keys):
    return exu_bicycle.load_scenario(SCENARIOS / "baseline.toml",
                                     {"vehicle.cog_to_front_axle": a, **keys})


@pytest.fixture(scope="module")
def linear_runs():
    """(car, method) -> (SteadyState, Result) for linear tyres (6 runs, ~380 s simulated)."""
    return {(car, method): run_method(_car(a), method, SHORT[method])
            for car, a in CARS.items() for method in METHODS}


@pytest.fixture(scope="module")
def limit_runs():
    """car -> (SteadyState, Result): the constant-speed method with Magic Formula tyres up to
    past the limit, at 0.25 deg/s (faster than the default, still quasi-static there)."""
    return {car: run_method(exu_bicycle.load_scenario(SCENARIOS / f"{car}.toml",
                                                      {"tyres.model": "magic_formula"}),
                            "constant-speed", MethodOptions(steer_rate=0.25, steer_deg=steer))
            for car, steer in (("under", 12.0), ("over", 4.0))}


# --- the speed ramp -------------------------------------------------------------------------------

def test_the_speed_ramp_follows_its_reference(linear_runs):
    # the constant-steer run: 3 m/s, ramp at 0.2 m/s^2 from 3 s to 20 m/s, then held. The
    # reference is written out here. Measured: 2.7e-6 m/s away from the ramp's two corners (5e-12
    # running straight), at the corners 0.0009 m/s (one step of the feed-forward's jump);
    # feedback alone would trail the ramp by rate/k_u = 0.2/20 = 0.01 m/s all along it
    _, result = linear_runs[("under", "constant-steer")]
    t = result.time
    reference = 3.0 + np.clip(0.2 * (t - 3.0), 0.0, 17.0)
    error = np.abs(result["forward_speed_m_s"] - reference)
    corners = (np.abs(t - 3.0) < 0.3) | (np.abs(t - 88.0) < 0.3)
    assert error[~corners].max() < 1e-5, error[~corners].max()
    assert error.max() < 0.005, error.max()
    assert result.info["speed_force_limited"] is False


def test_a_speed_ramp_must_rise(capsys, tmp_path):
    code = main(["run", str(SCENARIOS / "critical.toml"), "--set", "speed.mode=ramp",
                 "--set", "speed.initial=20", "--set", "speed.ramp_end_speed=10", "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "speed.ramp_end_speed = 10.0" in err, err
    assert list(tmp_path.iterdir()) == []


# --- the three methods against the closed form -------------------------------------------------------

@pytest.mark.parametrize("car", sorted(CARS))
@pytest.mark.parametrize("method", METHODS)
def test_each_method_gives_the_theorys_understeer_gradient(linear_runs, car, method):
    # linear tyres: the bar, 5 % or 0.05 deg/g. Measured (K_theory +1.474 / -1.409
    # deg/g): constant radius +0.22 % / -0.03 %, constant steer -0.12 % / -0.81 %, constant speed
    # +0.07 % / -0.54 % - the lag of the response behind the ramp, growing with its rate, and the
    # large-angle kinematics the linear theory drops (docs/steady_state.md)
    state, _ = linear_runs[(car, method)]
    expected = closed_form_k_deg_g(CARS[car])
    assert (expected > 0) == (car == "under")
    tolerance = max(0.05 * abs(expected), 0.05)
    assert state.understeer_gradient_deg_g == pytest.approx(expected, abs=tolerance), \
        f"{state.understeer_gradient_deg_g:.4f} vs {expected:.4f} deg/g"
    assert state.theory_gradient_deg_g == pytest.approx(expected, rel=1e-9)


def test_the_samples_are_iso_4138s_quantities(linear_runs):
    # the columns from the run's own columns, written out: l/R = l r/u, U = delta - l/R, R = u/r
    state, result = linear_runs[("over", "constant-radius")]
    s = state.samples
    rows = np.searchsorted(result.time, s["time_s"])
    r = np.radians(result["yaw_rate_deg_s"][rows])
    u = result["forward_speed_m_s"][rows]
    np.testing.assert_allclose(s["ackermann_steer_deg"], np.degrees(2.54 * r / u), rtol=1e-12)
    np.testing.assert_allclose(s["understeer_deg"], s["steer_deg"] - s["ackermann_steer_deg"],
                               atol=1e-12)
    np.testing.assert_allclose(s["radius_m"], u / r, rtol=1e-12)
    # the driver holds the 100 m circle: R = u/r within 1 % from the fit range on (measured 0.2 %)
    fit = np.abs(s["lateral_acceleration_m_s2"]) >= FIT_M_S2[0]
    assert np.abs(s["radius_m"][fit] / 100.0 - 1.0).max() < 0.01
    # thinned: |a_y| steps of at most 0.05 m/s^2 plus one sample's change, far below ISO 4138's 0.5
    assert np.abs(np.diff(s["lateral_acceleration_m_s2"])).max() < 0.1


# --- the limit, Magic Formula tyres --------------------------------------------------------------------

def test_the_understeering_car_ends_in_limit_understeer_at_mu_g(limit_runs):
    # front-limited: a_y,max = mu g cos(delta) at the limit (the front force's lateral part, the
    # rear below its peak), and the front slips more (its Magic Formula peak is at a larger slip:
    # B = C_alpha / (C D) is smaller for the heavier-loaded front axle)
    state, _ = limit_runs["under"]
    limit = state.limit
    assert limit.kind == "limit understeer"
    assert limit.slip_angle_front_deg > limit.slip_angle_rear_deg
    at = np.argmin(np.abs(state.samples["time_s"] - limit.time))
    delta = math.radians(state.samples["steer_deg"][at])
    assert limit.lateral_acceleration <= G  # mu = 1: no axle exceeds its peak
    assert limit.lateral_acceleration == pytest.approx(G * math.cos(delta), rel=0.01)  # measured 0.15 %
    # (against mu g alone it is 1.1 % low: the cos delta is the front-limited car's)
    assert limit.gradient_deg_g > state.understeer_gradient_deg_g > 0


def test_the_oversteering_car_ends_in_limit_oversteer_without_a_spin(limit_runs):
    # rear-limited: a_y,max = mu g (the rear force is along the body's y axis); the rear slips more.
    # Past the peak this Magic Formula (C = 1.3, E = -1) keeps 89 % of its force, so the sideslip
    # settles at ~13 deg instead of running past the 30 deg spin threshold
    state, result = limit_runs["over"]
    limit = state.limit
    assert limit.kind == "limit oversteer" and not result.info["spun_out"]
    assert limit.slip_angle_rear_deg > limit.slip_angle_front_deg
    assert limit.lateral_acceleration == pytest.approx(G, rel=0.01)  # measured 0.16 %
    assert limit.gradient_deg_g < 0
    assert 5.0 < limit.sideslip_after_deg < 30.0


def test_a_run_that_ends_before_the_limit_says_so(linear_runs):
    # linear tyres have no limit: every linear run ends "not reached"
    assert {state.limit.kind for state, _ in linear_runs.values()} == {"not reached"}


# --- the handling diagram ---------------------------------------------------------------------------

def test_the_handling_diagram_draws_the_data_the_theory_and_the_limit(limit_runs):
    from exu_bicycle.plotting.steady_state import handling_diagram_figure
    state, result = limit_runs["under"]
    figure = handling_diagram_figure(state, result.scenario)
    (ax,) = figure.axes
    assert ax.get_xlabel() == "lateral acceleration |a_y| [m/s²]"
    assert ax.get_ylabel() == "understeer δ − l/R [deg]"
    lines = {line.get_label(): line for line in ax.get_lines()}
    expected = closed_form_k_deg_g(0.89)
    theory = next(line for label, line in lines.items() if label.startswith("linear theory"))
    x, y = (np.asarray(v, dtype=float) for v in theory.get_data())
    assert (y[-1] - y[0]) / (x[-1] - x[0]) == pytest.approx(expected / G, rel=1e-9)
    assert y[0] == 0.0
    measured = next(line for label, line in lines.items() if label.startswith("multibody"))
    mx, my = (np.asarray(v, dtype=float) for v in measured.get_data())
    assert mx.max() == pytest.approx(state.limit.lateral_acceleration)  # solid up to the limit
    np.testing.assert_allclose(my, state.samples["understeer_deg"][:len(my)])
    marker = lines[f"limit understeer at {state.limit.lateral_acceleration:.2f} m/s²"]
    assert marker.get_xdata()[0] == pytest.approx(state.limit.lateral_acceleration)
    assert marker.get_marker() == "s"
    (span,) = [p for p in ax.patches if p.get_label() == "K fit range"]
    assert (span.get_x(), span.get_x() + span.get_width()) == pytest.approx(FIT_M_S2)
    assert ax.get_ylim()[1] > state.samples["understeer_deg"][np.argmin(
        np.abs(state.samples["time_s"] - state.limit.time))]


def test_the_report_figure_has_one_panel_per_car(limit_runs):
    from exu_bicycle.plotting.steady_state import handling_diagrams_figure
    figure = handling_diagrams_figure({car: {"constant-speed": s} for car, (s, _) in limit_runs.items()})
    titles = [ax.get_title() for ax in figure.axes]
    assert titles == ["under: limit understeer", "over: limit oversteer"]


# --- the command ----------------------------------------------------------------------------------

def test_the_command_writes_samples_metrics_and_figure(tmp_path, capsys):
    # the over car, constant speed, 1 deg at the default 0.1 deg/s (12 s simulated)
    code = main(["steady-state", str(SCENARIOS / "over.toml"), "--method", "constant-speed",
                 "--steer-deg", "1.0", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0
    assert "over: ISO 4138 constant-speed" in out and "K = -0.83" in out
    samples = _rows(tmp_path / "over_steady_state.csv")
    assert list(samples[0])[:8] == ["time_s", "lateral_acceleration_m_s2", "steer_deg",
                                    "ackermann_steer_deg", "understeer_deg", "sideslip_deg",
                                    "speed_m_s", "radius_m"]
    metrics = {row["metric"]: row for row in _rows(tmp_path / "over_steady_state_metrics.csv")}
    k = float(metrics["understeer_gradient_deg_g"]["multibody"])
    assert k == pytest.approx(closed_form_k_deg_g(1.27), abs=0.05)
    assert float(metrics["understeer_gradient_deg_g"]["theory"]) == pytest.approx(closed_form_k_deg_g(1.27))
    assert metrics["limit"]["multibody"] == "not reached"
    assert (tmp_path / "over_handling_diagram.png").stat().st_size > 10_000


@pytest.mark.parametrize("args, named", [
    (["--method", "constant-spin"], "--method = 'constant-spin'"),
    (["--method", "constant-steer", "--radius", "50"], "--radius = 50.0"),
    (["--method", "constant-radius", "--speed-rate", "-1"], "--speed-rate = -1.0"),
    (["--method", "constant-radius", "--radius", "nan"], "--radius = nan"),
    (["--method", "constant-steer", "--speed-from", "30", "--speed-to", "20"], "--speed-to = 20.0"),
    (["--method", "constant-speed", "--speed", "200"], "speed.initial = 200"),
    (["--method", "constant-speed", "--set", "speed.ramp_rate=0"], "speed.ramp_rate = 0"),
    (["--method", "constant-radius", "--set", "steer.shape=step"], "--set = 'steer.shape=step'"),
    (["--method", "constant-steer", "--set", "vehicle.mas=1"], "vehicle.mas"),
    (["--method", "constant-speed", "--out", "/proc/no/such"], "--out"),
])
def test_bad_options_exit_2_with_one_line_and_write_nothing(tmp_path, capsys, args, named):
    out = tmp_path / "out"
    argv = ["steady-state", str(SCENARIOS / "critical.toml"), *args]
    code = main(argv if "--out" in args else [*argv, "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1 and named in err and "Traceback" not in err, err
    assert not out.exists() or list(out.iterdir()) == []


# --- scenario files, sweep rows ------------------------------------------------------------------------

@pytest.mark.parametrize("method", METHODS)
def test_the_method_scenario_files_are_what_the_command_runs(method):
    built = method_scenario(exu_bicycle.load_scenario(SCENARIOS / "baseline.toml"), method)
    stem = f"iso4138_{method.replace('-', '_')}"
    on_file = exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml")
    for part in ("vehicle", "tyres", "speed", "steer", "simulation"):
        assert getattr(on_file, part) == getattr(built, part), part


def test_sweep_rows_carry_the_steady_state_gradient():
    from exu_bicycle.sweeps.point import evaluate
    base = method_scenario(_car(CARS["under"]), "constant-speed", SHORT["constant-speed"]).to_mapping()
    row = evaluate(base, {"vehicle.cog_to_front_axle": CARS["over"]})
    assert row["status"] == "ok"
    assert row["steady_state_understeer_gradient_deg_g"] == pytest.approx(
        closed_form_k_deg_g(CARS["over"]), abs=0.05)
    assert row["steady_state_limit_lateral_acceleration_m_s2"] is None  # linear: no limit
    assert row["steady_state_limit_understeer"] is None
    step = evaluate(exu_bicycle.load_scenario(SCENARIOS / "critical.toml").to_mapping(), {})
    assert step["steady_state_understeer_gradient_deg_g"] is None


def test_the_report_section_needs_the_study_cars(tmp_path):
    from exu_bicycle.study.report_steady_state import steady_state_section
    assert steady_state_section([exu_bicycle.load_scenario(SCENARIOS / "critical.toml")],
                                tmp_path) == ([], [])
    assert list(tmp_path.iterdir()) == []
