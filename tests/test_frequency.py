"""Frequency response: the theory's transfer functions against the closed-form yaw equation,
the multibody estimates (stepped sine, chirp, pulse) against the theory, the characteristic
values against second-order systems solved by hand, the Bode figure's Axes, the command's
files and errors, the sweep columns and the report section."""
import csv
import math
import pathlib

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle.analysis.frequency import CHARACTERISTIC_VALUES, characteristic_values
from exu_bicycle.cli import main
from exu_bicycle.study.frequency import chirp_scenario, run_frequency
from exu_bicycle.theory.bicycle import steady_yaw_gain, yaw_equation
from exu_bicycle.theory.frequency import QUANTITIES, frequency_response, steady_gains

ROOT = pathlib.Path(__file__).resolve().parents[1]
CARS = ("critical", "under", "over")


def _car(name, **overrides):
    return exu_bicycle.load_scenario(ROOT / "scenarios" / f"{name}.toml",
                                     {"speed.mode": "constant", **overrides})


# --- theory -------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", CARS)
def test_theory_yaw_rate_response_is_the_yaw_equation(name):
    """H_r from scipy's state space against H_r(s) = (C1 s + C2)/(I s² + c s + k) of the closed-
    form yaw equation (written out here), and the 0-Hz gain against Milliken's
    (V/l)/(1 + K V²/(g l)). Tolerance 1e-9 relative: two exact evaluations in floating point."""
    scenario = _car(name)
    f = np.array([0.0, 0.05, 0.3, 1.0, 2.5, 7.0])
    s = 2j * np.pi * f
    eq = yaw_equation(scenario)
    expected = (eq.C1 * s + eq.C2) / (eq.inertia * s ** 2 + eq.damping * s + eq.stiffness)
    got = frequency_response(scenario, f)["yaw_rate"]
    np.testing.assert_allclose(got, expected, rtol=1e-9)
    assert steady_gains(scenario)["yaw_rate"] == pytest.approx(steady_yaw_gain(scenario), rel=1e-9)


def test_theory_is_scipys_state_space_response():
    """The module's transfer functions (numpy's poly and polyval) equal ``scipy.signal.freqresp``
    of each output's ``StateSpace`` (scipy's own route through zeros and poles; 1e-12 relative:
    rounding in two exact evaluations, measured ~1e-15), and equal ``ss2tf`` + ``freqs`` (what
    they stand in for, to keep scipy.signal's import out of every sweep point) to the last bit."""
    import warnings

    from scipy.signal import BadCoefficients, freqresp, freqs, ss2tf

    from exu_bicycle.theory.bicycle import state_space
    from exu_bicycle.theory.frequency import OUTPUT_ROW, systems
    for name in ("over", "under"):
        scenario = _car(name)
        f = np.concatenate([[0.0], np.geomspace(0.01, 10.0, 25)])
        got = frequency_response(scenario, f)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", BadCoefficients)  # the numerators' leading zeros
            for q, system in systems(scenario).items():
                np.testing.assert_allclose(got[q], freqresp(system, 2 * np.pi * f)[1], rtol=1e-12)
        numerators, denominator = ss2tf(*state_space(scenario, scenario.speed.initial))
        for q, row in OUTPUT_ROW.items():
            np.testing.assert_array_equal(got[q], freqs(numerators[row], denominator,
                                                        worN=2 * np.pi * f)[1])


def test_theory_lateral_acceleration_is_v_times_sideslip_rate_plus_yaw_rate():
    """a_y = V (β̇ + r) in the frequency domain: H_ay = V (jω H_β + H_r) (kinematics, independent
    of the output matrix that produced H_ay)."""
    scenario = _car("under")
    f = np.geomspace(0.01, 10.0, 30)
    h = frequency_response(scenario, f)
    v = scenario.speed.initial
    np.testing.assert_allclose(h["lateral_acceleration"],
                               v * (2j * np.pi * f * h["sideslip"] + h["yaw_rate"]), rtol=1e-9)


# --- characteristic values on systems with known answers -------------------------------------

def _second_order(f, zeta, wn):
    s = 2j * np.pi * np.asarray(f)
    return wn ** 2 / (s ** 2 + 2 * zeta * wn * s + wn ** 2)


@pytest.mark.parametrize("zeta, wn", [(0.3, 2 * np.pi * 1.2), (0.5, 2 * np.pi * 0.8)])
def test_characteristic_values_of_a_second_order_system(zeta, wn):
    """H = ω_n²/(s² + 2ζω_n s + ω_n²): resonance ω_n √(1 - 2ζ²), peak ratio 1/(2ζ√(1 - ζ²)),
    -3 dB bandwidth ω_n √(1 - 2ζ² + √((1 - 2ζ²)² + 1)) at 10^(-3/20), phase at 1 Hz
    atan2(2ζω_nω, ω_n² - ω²) (Ogata, *Modern Control Engineering*, §7-2; the bandwidth with
    the -3 dB level 10^(-3/20) as ``control.bandwidth`` uses). Grid of 4000 log points: the
    interpolation errors are ~1e-6 relative; tolerance 1e-4."""
    f = np.geomspace(0.01, 20.0, 4000)
    values = characteristic_values(f, _second_order(f, zeta, wn), _second_order(f, zeta, wn), 1.0)
    level = 10 ** (-3 / 20)
    a = 1 - 2 * zeta ** 2   # |H|² = level² <=> x⁴ - 2 a x² + 1 - 1/level² = 0, x = ω/ω_n
    bandwidth = wn * math.sqrt(a + math.sqrt(a * a - 1 + 1 / level ** 2)) / (2 * math.pi)
    w = 2 * math.pi
    lag = math.degrees(math.atan2(2 * zeta * wn * w, wn ** 2 - w ** 2))
    assert values["yaw_rate_resonance_frequency_hz"] == pytest.approx(
        wn * math.sqrt(1 - 2 * zeta ** 2) / (2 * math.pi), rel=1e-4)
    assert values["yaw_rate_resonance_gain_ratio"] == pytest.approx(
        1 / (2 * zeta * math.sqrt(1 - zeta ** 2)), rel=1e-4)
    assert values["yaw_rate_bandwidth_hz"] == pytest.approx(bandwidth, rel=1e-4)
    assert values["yaw_rate_phase_lag_1hz_deg"] == pytest.approx(lag, abs=1e-3)
    assert values["yaw_rate_time_lag_1hz_s"] == pytest.approx(lag / 360.0, abs=1e-5)
    assert values["lateral_acceleration_phase_lag_1hz_deg"] == pytest.approx(lag, abs=1e-3)


def test_characteristic_values_of_a_gain_that_only_falls():
    """1/(s + 1) (rad/s): no resonance (empty), bandwidth √(10^0.3 - 1) = 0.99763 rad/s (the
    value python-control's ``bandwidth`` documents for it), lag atan(2π) at 1 Hz; an
    overdamped second order (ζ = 2) has no resonance either."""
    f = np.geomspace(0.001, 10.0, 4000)
    first = 1.0 / (2j * np.pi * f + 1.0)
    values = characteristic_values(f, first, first, 1.0)
    assert math.isnan(values["yaw_rate_resonance_frequency_hz"])
    assert math.isnan(values["yaw_rate_resonance_gain_ratio"])
    assert values["yaw_rate_bandwidth_hz"] * 2 * math.pi == pytest.approx(0.9976283451102316, rel=1e-4)
    assert values["yaw_rate_phase_lag_1hz_deg"] == pytest.approx(
        math.degrees(math.atan(2 * math.pi)), abs=1e-3)
    over = _second_order(f, 2.0, 3.0)
    assert math.isnan(characteristic_values(f, over, over, 1.0)["yaw_rate_resonance_frequency_hz"])
    # 1 Hz outside the grid: no lag; the gain never reaching -3 dB: no bandwidth
    short = np.geomspace(0.001, 0.01, 50)
    values = characteristic_values(short, 1.0 / (2j * np.pi * short + 1.0), first[:50], 1.0)
    assert math.isnan(values["yaw_rate_phase_lag_1hz_deg"]) and math.isnan(values["yaw_rate_bandwidth_hz"])


# --- multibody against theory ----------------------------------------------------------------

#: the tests of the module's stepped-sine and chirp studies run on one pytest-xdist worker, which
#: computes each study once (make test: --dist loadgroup; spread over both, each computed both)
STUDIES = pytest.mark.xdist_group("frequency_studies")


@pytest.fixture(scope="module")
def stepped():
    """Stepped sine at 0.05°, constant speed, 0.1-3 Hz, the three cars (15 runs of 41 s)."""
    return {name: run_frequency(_car(name, **{"steer.angle_deg": 0.05}), "stepped",
                                [0.1, 0.3, 1.0, 2.0, 3.0]) for name in CARS}


def _errors(study, mask=None):
    mb, th = study.phases_deg()
    out = {}
    for q in QUANTITIES:
        keep = np.ones(study.frequency.size, bool) if mask is None else mask(study, q)
        gain = np.abs(study.multibody[q][keep]) / np.abs(study.theory[q][keep]) - 1
        out[q] = (np.max(np.abs(gain)), np.max(np.abs(mb[q][keep] - th[q][keep])))
    return out


@STUDIES
@pytest.mark.parametrize("name", CARS)
def test_stepped_sine_is_the_theory_within_1_percent_and_1_degree(stepped, name):
    """Measured: gain within 0.44 %, phase within 0.22° (β, a_y at 3 Hz; the solver's 0.01 s step:
    0.04 % and 0.03° at 0.002 s, docs/frequency.md); the issue's 1 % and 1°."""
    study = stepped[name]
    np.testing.assert_allclose(study.frequency, [0.1, 0.3, 1.0, 2.0, 3.0])
    for q, (gain, phase) in _errors(study).items():
        assert gain < 0.01, (q, gain)
        assert phase < 1.0, (q, phase)
        assert np.all(study.coherence[q] > 0.999)   # the fit's R²: the response is the sinusoid


@pytest.fixture(scope="module")
def chirps():
    return {name: run_frequency(chirp_scenario(_car(name)), "chirp") for name in CARS}


@STUDIES
@pytest.mark.parametrize("name", CARS)
def test_chirp_is_the_theory_within_3_percent_where_coherent(chirps, name):
    """The documented chirp (CHIRP_SETTINGS: 0.05°, log 0.05-5 Hz over 80 s; CHIRP: Hann thirds,
    7/8 overlap, from 4 periods per segment) reaches γ² >= 0.95 over 0.14-3 Hz; there the H1
    estimate is within 3 % and 3° (measured 2.1 % and 0.95°)."""
    study = chirps[name]
    band = (study.frequency >= 0.1) & (study.frequency <= 3.0)
    assert study.frequency[band][0] < 0.15 and study.frequency[band][-1] > 2.9
    for q, (gain, phase) in _errors(study, lambda s, q: band & (s.coherence[q] >= 0.95)).items():
        assert np.mean(study.coherence[q][band] >= 0.95) == 1.0, q
        assert gain < 0.03, (q, gain)
        assert phase < 3.0, (q, phase)


@pytest.mark.parametrize("name", CARS)
def test_pulse_is_the_theory_within_3_percent_where_coherent(name):
    """0.05° pulse of 0.2 s base, 40 s run (PULSE: two rectangular halves): γ² >= 0.95 from 0.1
    to 3 Hz; within 3 % and 3° there (measured 0.44 % and 0.22°)."""
    scenario = _car("pulse", **{"vehicle.cog_to_front_axle": _car(name).vehicle.cog_to_front_axle,
                                "speed.initial": 33.3, "steer.angle_deg": 0.05,
                                "steer.duration": 0.2, "simulation.end_time": 40.0})
    study = run_frequency(scenario, "pulse")
    band = (study.frequency >= 0.1) & (study.frequency <= 3.0)
    assert study.frequency[band][0] < 0.11 and study.frequency[-1] >= 3.0
    for q, (gain, phase) in _errors(study, lambda s, q: band & (s.coherence[q] >= 0.95)).items():
        assert np.all(study.coherence[q][band] >= 0.95), q
        assert gain < 0.03, (q, gain)
        assert phase < 3.0, (q, phase)


@STUDIES
def test_multibody_characteristic_values_near_the_theory(stepped, chirps):
    """Phase lags at 1 Hz (a grid point of the stepped sine): within 0.3° of the theory
    (measured 0.02°). From the chirps, with the multibody steady gain from its step run: the
    underdamped car's resonance within 2 % (measured 0.05 %; Welch bins 0.035 Hz apart around
    0.70 Hz) and its gain ratio within 2 % (0.2 %); the critical and underdamped bandwidths
    within 2 % (0.1 %); the overdamped car has no resonance (its yaw gain only falls) and a
    bandwidth (0.115 Hz) below the chirp's lowest frequency: empty."""
    for study in stepped.values():
        for metric in ("yaw_rate_phase_lag_1hz_deg", "lateral_acceleration_phase_lag_1hz_deg"):
            assert study.multibody_values[metric] == pytest.approx(study.theory_values[metric], abs=0.3)
    under = chirps["under"]
    for metric in ("yaw_rate_resonance_frequency_hz", "yaw_rate_resonance_gain_ratio"):
        assert under.multibody_values[metric] == pytest.approx(under.theory_values[metric], rel=0.02)
    for name in ("critical", "under"):
        assert chirps[name].multibody_values["yaw_rate_bandwidth_hz"] == pytest.approx(
            chirps[name].theory_values["yaw_rate_bandwidth_hz"], rel=0.02)
    assert chirps["over"].theory_values["yaw_rate_bandwidth_hz"] < chirps["over"].frequency[0]
    assert math.isnan(chirps["over"].multibody_values["yaw_rate_bandwidth_hz"])
    assert math.isnan(chirps["over"].theory_values["yaw_rate_resonance_frequency_hz"])
    assert math.isnan(chirps["over"].multibody_values["yaw_rate_resonance_frequency_hz"])


# --- the Bode figure -------------------------------------------------------------------------

@STUDIES
def test_bode_figure_axes(chirps, tmp_path):
    from exu_bicycle.plotting import save
    from exu_bicycle.plotting.frequency import bode_figure
    figure = bode_figure(list(chirps.values()))
    axes = np.array(figure.axes).reshape(3, 2)
    assert [ax.get_title() for ax in axes[0]] == ["yaw rate r", "lateral acceleration a_y"]
    assert axes[0, 0].get_ylabel() == "r/δ [1/s]"
    assert axes[0, 1].get_ylabel() == "a_y/δ [(m/s²)/rad]"
    assert [ax.get_ylabel() for ax in axes[1]] == ["phase [deg]"] * 2
    assert axes[2, 0].get_ylabel() == "coherence γ² [-]"
    assert all(ax.get_xlabel() == "frequency [Hz]" for ax in axes[2])
    assert all(ax.get_xscale() == "log" for ax in axes.ravel())
    assert [ax.get_yscale() for ax in axes[:, 0]] == ["log", "linear", "linear"]
    assert [t.get_text() for t in figure.legends[0].get_texts()] == [
        f"{n} {kind}" for n in CARS for kind in ("theory", "multibody (chirp)")]
    for ax in axes[0]:  # per car: a theory line and the multibody markers
        labels = [line.get_label() for line in ax.get_lines()]
        assert labels == [f"{n} {kind}" for n in CARS for kind in ("theory", "multibody (chirp)")]
        markers = [line for line in ax.get_lines() if line.get_label().endswith("(chirp)")]
        assert all(line.get_linestyle() == "None" and line.get_marker() == "o" for line in markers)
    # the theory lines are the transfer function
    study = chirps["under"]
    line = axes[0, 0].get_lines()[2]
    np.testing.assert_allclose(line.get_ydata(), np.abs(study.curve["yaw_rate"]))
    assert len(axes[2, 0].get_lines()) == 3 + 1  # coherence per car and the 0.95 line
    assert save(figure, tmp_path / "bode.png").stat().st_size > 10_000


# --- the command -----------------------------------------------------------------------------

def _read(path):
    with open(path, newline="") as stream:
        return list(csv.DictReader(line for line in stream if not line.startswith("#")))


def test_frequency_command_stepped_on_two_workers(tmp_path, capsys):
    args = ["frequency", str(ROOT / "scenarios" / "critical.toml"), "--method", "stepped",
            "--frequencies", "0.5,1", "--workers", "2", "--out", str(tmp_path), "--quiet",
            "--set", "speed.mode=constant", "--set", "steer.angle_deg=0.05"]
    assert main(args) == 0
    assert "critical: stepped, 0.5-1 Hz, 2 frequencies" in capsys.readouterr().out
    rows = _read(tmp_path / "critical_frequency_response.csv")
    expected = ["frequency_hz"] + [f"{q}_{c}" for q in QUANTITIES for c in (
        "gain_theory", "phase_theory_deg", "gain_multibody", "phase_multibody_deg", "coherence")]
    assert list(rows[0]) == expected
    assert [float(r["frequency_hz"]) for r in rows] == [0.5, 1.0]
    assert float(rows[1]["yaw_rate_gain_multibody"]) == pytest.approx(
        float(rows[1]["yaw_rate_gain_theory"]), rel=0.01)
    metrics = _read(tmp_path / "critical_frequency_metrics.csv")
    assert [(m["metric"], m["unit"]) for m in metrics] == list(CHARACTERISTIC_VALUES.items())
    assert metrics[0]["multibody"] == "" and metrics[0]["theory"] == ""  # critical: no resonance
    assert (tmp_path / "critical_bode.png").stat().st_size > 10_000
    sweep = _read(tmp_path / "critical_frequency_sweep.csv")   # through the sweep engine
    assert len(sweep) == 2 and {"yaw_rate_gain_fit_1_s", "theory_yaw_rate_bandwidth_hz"} <= set(sweep[0])


@pytest.mark.parametrize("scenario, extra, message", [
    ("pulse.toml", ["--method", "chirp"], "steer.shape = 'pulse': --method chirp needs a swept sine"),
    ("swept_sine.toml", ["--method", "pulse"], "--method pulse needs a pulse"),
    ("critical.toml", ["--method", "stepped"], "give --frequencies"),
    ("swept_sine.toml", ["--frequencies", "1,2"], "--frequencies = '1,2': only for --method stepped"),
    ("swept_sine.toml", ["--method", "stepped", "--frequencies", "1,x"],
     "--frequencies = '1,x': expected comma-separated"),
    ("swept_sine.toml", ["--method", "stepped", "--frequencies", "0,1"], "expected frequencies > 0"),
])
def test_frequency_command_refuses_what_it_cannot_do(tmp_path, capsys, scenario, extra, message):
    out = tmp_path / "out"
    code = main(["frequency", str(ROOT / "scenarios" / scenario), "--out", str(out), *extra])
    err = capsys.readouterr().err
    assert code == 2
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not out.exists()   # nothing written, not even the directory


# --- sweep columns and the report ------------------------------------------------------------

def test_sweep_rows_carry_the_frequency_values():
    """Theory values in a step sweep's rows equal the theory module's; a swept-sine point has
    the multibody values too (the under car's resonance within 3 % of the theory's)."""
    from exu_bicycle.sweeps.point import FREQUENCY_VALUES
    from exu_bicycle.theory.frequency import characteristic_values as theory_values
    base = chirp_scenario(_car("under")).updated({"steer.duration": 40.0, "simulation.end_time": 45.0})
    rows = exu_bicycle.sweep(base, {"steer.angle_deg": [0.05]})
    expected = theory_values(base)
    for name in FREQUENCY_VALUES:
        assert rows[0][f"theory_{name}"] == pytest.approx(expected[name])
    assert rows[0]["yaw_rate_resonance_frequency_hz"] == pytest.approx(
        expected["yaw_rate_resonance_frequency_hz"], rel=0.03)
    from exu_bicycle.manoeuvres import Step
    from exu_bicycle.sweeps.point import columns
    names = columns([Step])
    assert "theory_yaw_rate_bandwidth_hz" in names and "yaw_rate_bandwidth_hz" not in names


@STUDIES
def test_report_frequency_section(chirps):
    from exu_bicycle.study.report_frequency import frequency_section
    lines = frequency_section(list(chirps.values()))
    text = "\n".join(lines)
    assert lines[0] == "## Frequency response" and "![bode](frequency_bode.png)" in text
    row = next(line for line in lines if line.startswith("| yaw_rate_phase_lag_1hz_deg |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert len(cells) == 2 + 2 * len(CARS)
    assert float(cells[3]) == pytest.approx(
        chirps["critical"].theory_values["yaw_rate_phase_lag_1hz_deg"], rel=1e-3)


# --- a spun car, a coarse grid, a sine's held angle (issue 19, items 6, 13, 7) ---------------

from exu_bicycle.study.frequency import summary_text  # noqa: E402

SPIN = ["--set", "steer.angle_deg=10", "--set", "tyres.model=magic_formula"]


def test_frequency_of_a_spun_car_says_so_and_has_no_values(tmp_path, capsys, figures_not_rendered):
    """The chirp of a 10° swept sine on Magic Formula tyres spins the car (|β| past 30°, as
    ``run`` reports it): the line says so, the multibody characteristic values are empty and
    the theory's stay."""
    args = ["frequency", str(ROOT / "scenarios" / "swept_sine.toml"), "--out", str(tmp_path),
            "--quiet", *SPIN]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "SPUN OUT at" in out and "no characteristic values" in out
    assert "lag at 1 Hz -" not in out and "yaw-rate resonance" not in out
    metrics = _read(tmp_path / "swept_sine_frequency_metrics.csv")
    assert all(m["multibody"] == "" for m in metrics)
    assert float(next(m for m in metrics if m["metric"] == "yaw_rate_bandwidth_hz")["theory"]) > 0


def test_stepped_sine_of_a_spun_car_has_no_values():
    """The stepped sine reads the spin from its sweep rows (``spun_out``): at 0.2 Hz the 10°
    sine spins the car (at 1 Hz it does not: its values stand)."""
    scenario = exu_bicycle.load_scenario(ROOT / "scenarios" / "swept_sine.toml",
                                         [SPIN[1], SPIN[3]])
    slow = run_frequency(scenario, "stepped", [0.2])
    assert "SPUN OUT at" in slow.spin and "1 of 1 stepped-sine runs" in slow.spin
    assert all(math.isnan(v) for v in slow.multibody_values.values())
    assert "no characteristic values" in summary_text(slow)


def test_no_steady_gain_from_a_spun_step():
    """tyre_mf's 5° step spins the car at 5.02 s (docs/model.md): its steady-gain run gives no
    gain, and says why."""
    from exu_bicycle.study.frequency import _steady_run, multibody_steady_gain
    scenario = exu_bicycle.load_scenario(ROOT / "scenarios" / "tyre_mf.toml")
    gain, spin = _steady_run(scenario)
    assert math.isnan(gain) and "SPUN OUT at" in spin and "steady-gain step run" in spin
    assert math.isnan(multibody_steady_gain(scenario))


def _theory_study(frequencies):
    """A FrequencyStudy whose 'multibody' is the critical car's linear theory on a grid."""
    from exu_bicycle.analysis.frequency import bandwidth_bracket
    from exu_bicycle.study.frequency import FrequencyStudy
    from exu_bicycle.theory.frequency import characteristic_values as theory_values
    scenario = _car("critical")
    grid = np.asarray(frequencies, dtype=float)
    response = frequency_response(scenario, grid)
    steady = abs(steady_gains(scenario)["yaw_rate"])
    values = characteristic_values(grid, response["yaw_rate"], response["lateral_acceleration"],
                                   steady)
    return FrequencyStudy(scenario, "stepped", grid, response, response,
                          {q: np.ones(grid.size) for q in response}, values,
                          theory_values(scenario), "", {}, "",
                          bandwidth_bracket(grid, response["yaw_rate"], steady)), values


def test_a_coarse_grid_says_it_cannot_bracket_the_bandwidth():
    """0.3 and 1 Hz bracket the critical car's -3 dB point too widely (the interpolated value
    is 9 % off the exact one): the line says so; a grid of ratio 1.2 around it does not, and
    its value is within the 0.56 % measured for ratios up to 1.25."""
    from exu_bicycle.theory.frequency import characteristic_values as theory_values
    exact = theory_values(_car("critical"))["yaw_rate_bandwidth_hz"]
    coarse, values = _theory_study([0.3, 1.0])
    assert abs(values["yaw_rate_bandwidth_hz"] / exact - 1) > 0.05
    assert "between 0.3 and 1 Hz: the grid is too coarse to bracket it" in summary_text(coarse)
    fine, values = _theory_study(exact * 1.2 ** np.arange(-3, 4) * 1.07)
    assert "too coarse" not in summary_text(fine)
    assert values["yaw_rate_bandwidth_hz"] == pytest.approx(exact, rel=0.0056)


def test_a_sine_that_returns_to_straight_has_no_r_inf():
    """The stepped sine's runs (10000 periods, ending at a zero) hold no steer: r_inf_deg_s is
    empty in their rows (it was sin(2π·10000)'s rounding residue, 1e-11 deg/s)."""
    from exu_bicycle.study.frequency import stepped_base
    from exu_bicycle.sweeps.point import car_row
    swept = exu_bicycle.load_scenario(ROOT / "scenarios" / "swept_sine.toml")
    base = stepped_base(swept, 0.304, 40.0)  # a default stepped frequency of swept_sine.toml
    assert base.steer.final_angle == 0.0
    assert car_row(base)["r_inf_deg_s"] is None
    step = car_row(_car("critical"))
    assert step["r_inf_deg_s"] == pytest.approx(
        math.degrees(step["steady_yaw_gain_1_s"] * _car("critical").steer.angle))
