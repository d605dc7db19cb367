"""Frequency response of a scenario's car: the multibody model's, estimated from runs by one
of three methods, beside the linear theory's transfer functions, and the ISO 7401 frequency
characteristic values of both.

Methods (``exu-bicycle frequency SCENARIO --method ...``):

- ``chirp``: one run of the scenario's ``swept_sine``, the H1 estimate and coherence over the
  sweep's band (:data:`exu_bicycle.analysis.frequency.CHIRP`). Quick: one run.
- ``pulse``: one run of the scenario's ``pulse``, the H1 estimate up to 1/T of the pulse's
  base T (its triangle's spectrum is 0.41 of its 0-Hz value there and 0 at 2/T)
  (:data:`exu_bicycle.analysis.frequency.PULSE`). One short run.
- ``stepped``: one ``sine`` run per frequency through the sweep engine (in parallel,
  resumable: ``<name>_frequency_sweep.csv``), each 2 max(:data:`STEPPED_SETTLE_S`, 1/f_min)
  long from 1 s (f_min: the lowest frequency; every run as long, one sweep), the gain and
  phase fitted over the whole periods of the settled second half
  (:data:`exu_bicycle.sweeps.columns.SINE_FIT_COLUMNS`). Exact: no leakage, no window.
  Amplitude: the scenario's steer amplitude; frequencies: ``--frequencies`` or
  :data:`STEPPED_POINTS` logarithmically spaced over the swept sine's band.

The multibody characteristic values take as the steady (0-Hz) yaw gain that of one more run,
a step of the same amplitude held :data:`STEADY_RUN_S` (:func:`multibody_steady_gain`); the
theory its exact 0-Hz gain. (Sweep rows of swept-sine points, which have no such run, use the
gain at the lowest estimated frequency; choose one where the gain has flattened: at 0.1 Hz the
linear theory's yaw gain is 1.4 % below, 1.0 % above and 25 %
below its 0-Hz value for the study's critical, under- and overdamped cars (0.01 Hz: 0.01 %,
0.01 %, 0.4 %; the overdamped car has a real pole at 0.11 Hz).)
"""
from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass, field

import numpy as np

from ..analysis.frequency import (
    BANDWIDTH_BRACKET_RATIO,
    CHARACTERISTIC_VALUES,
    CHIRP,
    CHIRP_TOP,
    PULSE,
    bandwidth_bracket,
    coarse_bracket,
    h1_estimate,
    phase_deg,
    principal_branch,
    run_histories,
)
from ..analysis.frequency import characteristic_values as values
from ..analysis.manoeuvre_metrics import format_metric
from ..errors import OptionError, ScenarioError
from ..export.tables import write_columns, write_table
from ..manoeuvres import Pulse, SweptSine
from ..parameters import Scenario
from ..result import SolverFailure
from ..simulate import simulate
from ..sweeps.columns import SINE_FIT_COLUMNS
from ..theory import frequency as theory
from ..theory.frequency import QUANTITIES

METHODS = ("chirp", "stepped", "pulse")
STEPPED_SETTLE_S = 20.0
"""The first half of each stepped-sine run, at least this long [s], lets the response settle
(the slowest study car's slowest pole, -0.70 1/s, decays to 1e-6 in it); the second half, as
long, is fitted."""
STEPPED_START_S = 1.0
STEADY_RUN_S = 30.0
"""Length of the steady-gain step run after its 1-s start [s] (the slowest study car's slowest
pole, -0.70 1/s, decays to 1e-9 in it)."""
STEPPED_POINTS = 12
"""Frequencies of a stepped sine taken from a swept sine's band."""


@dataclass(frozen=True)
class FrequencyStudy:
    """Multibody estimate and theory of one scenario on one frequency grid.

    Attributes
    ----------
    scenario : Scenario
    method : str
        One of :data:`METHODS`.
    frequency : numpy.ndarray
        f [Hz] of the estimate.
    multibody, theory : dict
        quantity -> complex H on ``frequency`` (per radian of road-wheel steer).
    coherence : dict
        quantity -> γ² (chirp, pulse) or the fit's R² (stepped).
    multibody_values, theory_values : dict
        The characteristic values (:data:`exu_bicycle.analysis.frequency.CHARACTERISTIC_VALUES`).
    settings : str
        How the estimate was made, for file comments.
    """

    scenario: Scenario
    method: str
    frequency: np.ndarray
    multibody: dict
    theory: dict
    coherence: dict
    multibody_values: dict
    theory_values: dict
    settings: str
    curve: dict = field(default_factory=dict)
    spin: str = ""
    """How the multibody car spun out (empty: it did not). A spun car's response is not a
    linear response to the steer: its characteristic values are left empty (NaN)."""
    bracket: tuple | None = None
    """The grid frequencies [Hz] around the multibody bandwidth
    (:func:`exu_bicycle.analysis.frequency.bandwidth_bracket`; None: not on the grid)."""

    def phases_deg(self) -> tuple[dict, dict]:
        """(multibody, theory) phases [deg] per quantity, each unwrapped along the grid, the
        theory's lowest point in (-180, 180], the multibody's on the same branch as the
        theory's (a choice of ±360°, not of value)."""
        multibody, theory = {}, {}
        for q in self.multibody:
            th = principal_branch(phase_deg(self.theory[q]))
            mb = phase_deg(self.multibody[q])
            if mb.size:
                mb = mb - 360.0 * np.round((mb[0] - th[0]) / 360.0)
            multibody[q], theory[q] = mb, th
        return multibody, theory


CHIRP_SETTINGS = {"speed.mode": "constant", "steer.shape": "swept_sine", "steer.start": 1.0,
                  "steer.angle_deg": 0.05, "steer.frequency_start_hz": 0.05,
                  "steer.frequency_end_hz": 5.0, "steer.duration": 80.0,
                  "steer.spacing": "logarithmic", "simulation.end_time": 85.0}
"""A chirp that reaches coherence >= 0.95 and 3 % / 3° from 0.14 to 3 Hz on the study's cars
(the report's; ``--set`` these on any scenario): 0.05° (linear), constant speed, logarithmic
0.05-5 Hz over 80 s, 4 s after the sweep for the response to die out."""


def chirp_scenario(scenario: Scenario) -> Scenario:
    """The scenario's car at its ``speed.initial`` with :data:`CHIRP_SETTINGS` as its input."""
    return scenario.updated(CHIRP_SETTINGS)


def parse_frequencies(text: str | None) -> list[float] | None:
    """``--frequencies F1,F2,...`` [Hz] -> sorted distinct positive floats (None if not given)."""
    if text is None:
        return None
    try:
        values = [float(item) for item in text.split(",")]
    except ValueError:
        raise OptionError("expected comma-separated frequencies in Hz, e.g. 0.1,0.5,1,2",
                          key="--frequencies", value=text) from None
    if not values or any(not (math.isfinite(v) and 0.0 < v <= 50.0) for v in values):
        raise OptionError("expected frequencies > 0 and <= 50 Hz", key="--frequencies", value=text)
    if len(set(values)) < len(values):
        raise OptionError("a frequency is given twice", key="--frequencies", value=text)
    return sorted(values)


def check_method(scenario: Scenario, method: str, frequencies: list[float] | None) -> None:
    """Refuse a method the scenario cannot give (ScenarioError/OptionError, exit 2)."""
    steer, shape = scenario.steer, scenario.steer.SHAPE
    if method == "chirp" and not isinstance(steer, SweptSine):
        raise ScenarioError('--method chirp needs a swept sine (steer.shape = "swept_sine")',
                            key="steer.shape", value=shape)
    if method == "pulse" and not isinstance(steer, Pulse):
        raise ScenarioError('--method pulse needs a pulse (steer.shape = "pulse")',
                            key="steer.shape", value=shape)
    if method == "stepped" and frequencies is None and not isinstance(steer, SweptSine):
        raise OptionError(f"--method stepped takes its frequencies from a swept sine; "
                          f"steer.shape is {shape!r}: give --frequencies F1,F2,...",
                          key="--frequencies", value=None)
    if frequencies is not None and method != "stepped":
        raise OptionError("only for --method stepped", key="--frequencies",
                          value=",".join(f"{f:g}" for f in frequencies))
    if not getattr(scenario.steer, "angle", 0.0):
        raise ScenarioError("the frequency response needs a non-zero steer amplitude",
                            key="steer.angle_deg", value=0)


def stepped_frequencies(scenario: Scenario, frequencies: list[float] | None) -> list[float]:
    """The stepped sine's frequencies [Hz]: given, or :data:`STEPPED_POINTS` logarithmically
    spaced over the swept sine's band (rounded to 4 significant digits)."""
    if frequencies is not None:
        return list(frequencies)
    steer = scenario.steer
    return [float(f"{f:.4g}") for f in np.geomspace(steer.frequency_start, steer.frequency_end,
                                                    STEPPED_POINTS)]


def stepped_length(frequencies) -> float:
    """Length of every stepped-sine run after its start [s] (module docstring)."""
    return 2.0 * max(STEPPED_SETTLE_S, math.ceil(1.0 / min(frequencies)))


def stepped_base(scenario: Scenario, frequency: float, length: float) -> Scenario:
    """The sine run of a stepped-sine point: the scenario's car, speed and solver, a sine of
    the scenario's amplitude from :data:`STEPPED_START_S` for the whole run of ``length`` s."""
    return scenario.updated({
        "steer.shape": "sine", "steer.start": STEPPED_START_S, "steer.frequency_hz": frequency,
        "steer.angle_deg": math.degrees(scenario.steer.angle), "steer.cycles": 10000.0,
        "simulation.end_time": STEPPED_START_S + length})


def multibody_steady_gain(scenario: Scenario) -> float:
    """The multibody car's steady yaw gain r/δ [1/s]: a step of the scenario's amplitude (0.01-s
    ramp at 1 s) held :data:`STEADY_RUN_S`, the yaw rate at the end over the steer; NaN if the
    car spun out in it (no steady turn)."""
    return _steady_run(scenario)[0]


def _steady_run(scenario: Scenario) -> tuple[float, str]:
    """(:func:`multibody_steady_gain`, how the step run spun out: empty if it did not)."""
    step = scenario.updated({"steer.shape": "step", "steer.start": STEPPED_START_S,
                             "steer.duration": 0.01,
                             "steer.angle_deg": math.degrees(scenario.steer.angle),
                             "simulation.end_time": STEPPED_START_S + STEADY_RUN_S})
    result = simulate(step)
    if result.info.get("spun_out"):
        return math.nan, (f"{spin_words(result.info['spin_time_s'], result.info['spin_sideslip_deg'])}"
                          " in the steady-gain step run")
    return abs(math.radians(float(result["yaw_rate_deg_s"][-1])) / step.steer.angle), ""


def run_frequency(scenario: Scenario, method: str, frequencies: list[float] | None = None,
                  executor=None, workers: int = 1, out: pathlib.Path | None = None,
                  progress: bool = False) -> FrequencyStudy:
    """Estimate the multibody frequency response by ``method`` and put the theory beside it."""
    check_method(scenario, method, frequencies)
    steer = scenario.steer
    spin = ""
    if method in ("chirp", "pulse"):
        result = simulate(scenario)
        if result.info.get("spun_out"):
            spin = spin_words(result.info["spin_time_s"], result.info["spin_sideslip_deg"])
        time, delta, outputs = run_histories(result)
        if method == "chirp":
            settings = CHIRP
            band = (steer.frequency_start, CHIRP_TOP * steer.frequency_end)
        else:
            settings, band = PULSE, (0.0, 1.0 / steer.duration)
        estimate = h1_estimate(time, delta, outputs, settings, band)
        grid, multibody, coherence = estimate.frequency, estimate.response, estimate.coherence
        nperseg = settings.nperseg(len(time))
        text = (f"H1 (scipy.signal.csd/welch): {settings.window} segments of {nperseg} samples "
                f"({nperseg * (time[1] - time[0]):.4g} s), {settings.overlap:g} overlap, from "
                f"{settings.lowest_periods:g} periods per segment; {steer.describe()}")
    else:
        grid, multibody, coherence, spin = _stepped(
            scenario, stepped_frequencies(scenario, frequencies), executor, workers, out, progress)
        length = stepped_length(grid)
        text = (f"stepped sine: {len(grid)} sine runs of {length:g} s at "
                f"{math.degrees(steer.angle):.3g} deg, least-squares fit of the whole periods "
                f"of the second half of each run")
    predicted = theory.frequency_response(scenario, grid)
    bracket = None
    if grid.size and not spin:
        steady, spin = _steady_run(scenario)
    if grid.size and not spin:
        yaw = multibody["yaw_rate"]
        mb_values = values(grid, yaw, multibody["lateral_acceleration"], steady)
        bracket = bandwidth_bracket(grid, yaw, steady)
    else:  # nothing estimated, or a spun car: no characteristic values
        mb_values = values(grid[:0], np.array([]), np.array([]), math.nan)
    if spin:
        text += f"; the multibody car {spin}: no characteristic values"
    low = min(grid[0] if grid.size else 0.1, 0.1)
    dense = np.geomspace(low / 2.0, max(grid[-1] if grid.size else 3.0, 3.0) * 1.2, 400)
    return FrequencyStudy(scenario, method, grid, multibody, predicted, coherence, mb_values,
                          theory.characteristic_values(scenario), text,
                          {"frequency": dense, **theory.frequency_response(scenario, dense)}, spin,
                          bracket)


def spin_words(spin_time_s: float, threshold_deg: float) -> str:
    """``SPUN OUT at T s (|sideslip| > X deg)``, as ``run`` says it."""
    return f"SPUN OUT at {spin_time_s:.2f} s (|sideslip| > {threshold_deg:g} deg)"


def _stepped(scenario, frequencies, executor, workers, out, progress):
    from ..sweeps.run import run_sweep
    base = stepped_base(scenario, frequencies[0], stepped_length(frequencies))
    path = None if out is None else out / f"{scenario.name}_frequency_sweep.csv"
    rows = run_sweep(base, {"steer.frequency_hz": frequencies}, executor=executor,
                     workers=workers, path=path, progress=progress, report="frequency")
    grid = np.array([row["steer.frequency_hz"] for row in rows], dtype=float)
    multibody, coherence = {}, {}
    for q in QUANTITIES:
        gain, phase, r2 = [c for c in SINE_FIT_COLUMNS if c.startswith(q)]
        values = [(row.get(gain), row.get(phase), row.get(r2)) for row in rows]
        multibody[q] = np.array([math.nan if g is None else g * np.exp(1j * math.radians(p))
                                 for g, p, _ in values], dtype=complex)
        coherence[q] = np.array([math.nan if c is None else c for _, _, c in values], dtype=float)
    failed = [row for row in rows if row.get("status") != "ok"]
    if failed:
        raise SolverFailure(f"{len(failed)} of {len(rows)} stepped-sine runs failed "
                            f"(first: {failed[0].get('error')}); see {path}")
    spun = [row for row in rows if row.get("spun_out")]
    spin = ""
    if spun:
        first = spun[0]
        spin = (f"{spin_words(first['spin_time_s'], math.degrees(base.simulation.spin_sideslip))} in "
                f"{len(spun)} of {len(rows)} stepped-sine runs (first at "
                f"{first['steer.frequency_hz']:g} Hz)")
    return grid, multibody, coherence, spin


# --- files ----------------------------------------------------------------------------------------

def response_columns(study: FrequencyStudy) -> dict:
    """The columns of ``<name>_frequency_response.csv``: ``frequency_hz``, then per quantity
    gain and phase of theory and multibody and the coherence."""
    mb_phase, th_phase = study.phases_deg()
    columns = {"frequency_hz": study.frequency}
    for q in QUANTITIES:
        columns[f"{q}_gain_theory"] = np.abs(study.theory[q])
        columns[f"{q}_phase_theory_deg"] = th_phase[q]
        columns[f"{q}_gain_multibody"] = np.abs(study.multibody[q])
        columns[f"{q}_phase_multibody_deg"] = mb_phase[q]
        columns[f"{q}_coherence"] = study.coherence[q]
    return columns


def frequency_files(name: str, out: pathlib.Path) -> list[pathlib.Path]:
    """The files :func:`write_frequency` writes for scenario ``name``: the response CSV, the
    metrics CSV and the Bode figure (the command checks them before the work)."""
    return [out / f"{name}_{suffix}" for suffix in
            ("frequency_response.csv", "frequency_metrics.csv", "bode.png")]


def write_frequency(study: FrequencyStudy, out: pathlib.Path,
                    bode_also: pathlib.Path | None = None) -> list[pathlib.Path]:
    """``<name>_frequency_response.csv``, ``<name>_frequency_metrics.csv`` and
    ``<name>_bode.png``; ``bode_also``: another path for the same Bode figure (a one-car
    report's ``frequency_bode.png``: the same figure, rendered once), appended to the list."""
    from ..plotting import save
    from ..plotting.frequency import bode_figure
    name = study.scenario.name
    response_file, metrics_file, figure_file = frequency_files(name, out)
    meta = {"scenario_name": name, "method": study.method, "settings": study.settings,
            "units": {"yaw_rate_gain": "1/s (rad/s per rad of road-wheel steer)",
                      "sideslip_gain": "rad/rad", "lateral_acceleration_gain": "m/s^2 per rad",
                      "phase": "deg", "coherence": "-"},
            "scenario": study.scenario.to_mapping()}
    response = write_columns(response_file, response_columns(study),
                             "exu_bicycle frequency response", meta)
    rows = [[metric, study.multibody_values[metric], study.theory_values[metric], unit]
            for metric, unit in CHARACTERISTIC_VALUES.items()]
    comments = [f"ISO 7401 frequency characteristic values of {name}: multibody by "
                f"{study.method} ({study.settings}); the multibody steady yaw gain from a "
                f"step of the same amplitude held {STEADY_RUN_S:g} s, the theory's its exact "
                "0-Hz gain; empty: does not "
                "exist (no resonance when the gain only falls; a bandwidth beyond the grid)"] \
        if study.frequency.size else [f"no multibody estimate of {name}"]
    metrics = write_table(metrics_file, ["metric", "multibody", "theory", "unit"], rows, comments)
    also = () if bode_also is None else (bode_also,)
    figure = save(bode_figure(study), figure_file, *also)
    return [response, metrics, figure, *also]


def summary_text(study: FrequencyStudy) -> str:
    """One line: the method, the band and the headline values, multibody (theory)."""
    mb, th = study.multibody_values, study.theory_values
    band = (f"{study.frequency[0]:.3g}-{study.frequency[-1]:.3g} Hz, {study.frequency.size} "
            "frequencies" if study.frequency.size else "no frequencies")
    coherent = min((float(np.nanmin(c)) for c in study.coherence.values() if c.size), default=math.nan)
    head = f"{study.scenario.name}: {study.method}, {band}, lowest coherence {format_metric(coherent, 3)}"
    if study.spin:
        return (f"{head}; the multibody car {study.spin}: no characteristic values (theory: "
                f"bandwidth {format_metric(th['yaw_rate_bandwidth_hz'])} Hz, yaw-rate lag at 1 Hz "
                f"{format_metric(th['yaw_rate_phase_lag_1hz_deg'])} deg)")
    coarse = ""
    if coarse_bracket(study.bracket):
        low, high = study.bracket
        coarse = (f"; the multibody's interpolated between {low:g} and {high:g} Hz: the grid is "
                  f"too coarse to bracket it (more than x{BANDWIDTH_BRACKET_RATIO:g} apart; add "
                  "frequencies there)")
    return (f"{head}; yaw-rate resonance "
            f"{format_metric(mb['yaw_rate_resonance_frequency_hz'])} Hz "
            f"(theory {format_metric(th['yaw_rate_resonance_frequency_hz'])}), bandwidth "
            f"{format_metric(mb['yaw_rate_bandwidth_hz'])} Hz "
            f"({format_metric(th['yaw_rate_bandwidth_hz'])}{coarse}), yaw-rate lag at 1 Hz "
            f"{format_metric(mb['yaw_rate_phase_lag_1hz_deg'])} deg "
            f"({format_metric(th['yaw_rate_phase_lag_1hz_deg'])})")


__all__ = ["CHIRP_SETTINGS", "FrequencyStudy", "METHODS", "chirp_scenario", "check_method",
           "parse_frequencies", "response_columns", "multibody_steady_gain", "run_frequency",
           "stepped_base", "stepped_length", "stepped_frequencies", "summary_text",
           "write_frequency"]
