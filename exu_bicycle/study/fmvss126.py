"""The FMVSS 126 sine-with-dwell procedure as one run of the tool (49 CFR 571.126).

1. **Slowly increasing steer** (S7.6): the steering wheel turns at 13.5 °/s
   (:data:`SIS_RATE_SW_DEG_S`; road wheels: divided by ``vehicle.steering_ratio``) at
   80 km/h; A is the steering-wheel angle at 0.3 g from a linear regression
   (:mod:`exu_bicycle.manoeuvres.ramp`, ``steer_at_0_3g_deg`` times the steering ratio).
   The standard averages six runs, three each way; a simulated car is symmetric and
   noise-free, so one run to the left gives A.
2. **Sine with dwell series** (S7.9): 0.7 Hz, 0.5 s dwell, steering-wheel amplitudes from
   1.5A in 0.5A steps up to 6.5A; the last run is the greater of 6.5A and 270°, and no
   amplitude exceeds 300° (the series stops at 300° if a step passes it). Each amplitude is
   run counter-clockwise (left first) and clockwise (right first).
3. **Limits** (S5.2): yaw rate 1.00 s after the completion of steer at most 35 % and 1.75 s
   after at most 20 % of the first yaw-rate peak after the steer reverses; lateral displacement
   of the CoG 1.07 s after the beginning of steer at least 1.83 m (vehicles up to 3500 kg
   GVWR), required at amplitudes of 5A and more.

Departures from the test track, stated: the speed is held constant at 80 km/h
(``speed.mode = "constant"``) where the standard releases the throttle for the manoeuvre
(the bicycle model has no engine braking or rolling resistance to coast against); inputs are
exact (beginning and completion of steer are known, no filtering, no 5° threshold); the model
has no ESC, so it shows what the passive car does. The runs go through the sweep engine
(parallel and resumable: ``<name>_sine_with_dwell_sweep.csv``).
"""
from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass

from ..analysis.dwell_metrics import DISPLACEMENT_LIMIT_M, RATIO_LIMITS
from ..analysis.manoeuvre_metrics import measure
from ..errors import OptionError, ScenarioError
from ..export.tables import write_table
from ..parameters import Scenario
from ..schema import GRAVITY
from ..simulate import simulate
from ..theory.bicycle import understeer_gradient

SIS_RATE_SW_DEG_S = 13.5
"""Steering-wheel rate of the slowly increasing steer [deg/s] (S7.6)."""
SPEED_KMH = 80.0
"""Test speed [km/h] (S7.6, S7.9)."""
FIRST_MULTIPLE, STEP_MULTIPLE, LAST_MULTIPLE = 1.5, 0.5, 6.5
MIN_LAST_SW_DEG, MAX_SW_DEG = 270.0, 300.0
"""The series' amplitudes in multiples of A and the steering-wheel bounds [deg] (S7.9.4)."""
MAX_RUNS = 2 * (round((LAST_MULTIPLE - FIRST_MULTIPLE) / STEP_MULTIPLE) + 2)
"""The most runs a series can have (each amplitude both ways; the 270 deg run may follow 6.5A),
the bound of its pool."""
DISPLACEMENT_FROM_MULTIPLE = 5.0
"""The displacement limit applies from 5A (S5.2.3)."""
START_S = 1.0
SETTLE_AFTER_COMPLETION_S = 2.0
"""Each run lasts until 2 s after the completion of steer (the last metric needs 1.75 s)."""


def amplitude_series(reference_sw_deg: float) -> list[float]:
    """Steering-wheel amplitudes [deg] of a series for A = ``reference_sw_deg`` (S7.9.4).

    >>> amplitude_series(40.0)[:3], amplitude_series(40.0)[-2:]
    ([60.0, 80.0, 100.0], [260.0, 270.0])
    >>> amplitude_series(70.0)[-3:]
    [245.0, 280.0, 300.0]
    """
    if not reference_sw_deg > 0.0:
        raise ValueError(f"A must be positive, not {reference_sw_deg!r}")
    amplitudes = []
    multiple = FIRST_MULTIPLE
    while multiple <= LAST_MULTIPLE + 1e-9:
        amplitude = multiple * reference_sw_deg
        if amplitude > MAX_SW_DEG:
            if not amplitudes or amplitudes[-1] < MAX_SW_DEG:
                amplitudes.append(MAX_SW_DEG)
            return amplitudes
        amplitudes.append(amplitude)
        multiple += STEP_MULTIPLE
    if amplitudes[-1] < MIN_LAST_SW_DEG:
        amplitudes.append(MIN_LAST_SW_DEG)
    return amplitudes


def procedure_scenarios(scenario: Scenario, speed_kmh: float = SPEED_KMH) -> tuple[Scenario, Scenario]:
    """(slowly increasing steer, sine-with-dwell base) for a car: its vehicle and tyres, the
    standard's inputs, constant speed."""
    speed = speed_kmh / 3.6
    vehicle = scenario.vehicle
    # road-wheel angle for 0.6 g in the linear theory, l/R + K a_y, to size the ramp
    per_g = vehicle.wheelbase * GRAVITY / speed ** 2 + understeer_gradient(scenario)
    if per_g <= 0.0:
        raise OptionError(f"the car is past its critical speed at {speed_kmh:g} km/h: no "
                            "slowly increasing steer reaches 0.3 g", key="--speed-kmh",
                            value=speed_kmh)
    rate = SIS_RATE_SW_DEG_S / vehicle.steering_ratio
    angle = min(45.0, math.degrees(per_g * 0.6))
    common = {"speed.mode": "constant", "speed.initial": speed}
    ramp = scenario.updated({**common, "steer.shape": "ramp", "steer.start": START_S,
                             "steer.rate_deg_s": rate, "steer.angle_deg": angle,
                             "simulation.end_time": math.ceil(START_S + angle / rate + 1.0)})
    dwell = scenario.updated({**common, "steer.shape": "sine_with_dwell", "steer.start": START_S,
                              "steer.angle_deg": 1.0, "steer.frequency_hz": 0.7,
                              "steer.dwell": 0.5})
    end = math.ceil(dwell.steer.completion_time + SETTLE_AFTER_COMPLETION_S)
    return ramp, dwell.updated({"simulation.end_time": end})


@dataclass(frozen=True)
class Procedure:
    """The outcome: A, the runs (one dict per run) and whether the car passes."""

    scenario: Scenario
    reference_road_deg: float
    runs: list[dict]

    @property
    def reference_sw_deg(self) -> float:
        """A at the steering wheel [deg]: the road-wheel A times ``vehicle.steering_ratio``."""
        return self.reference_road_deg * self.scenario.vehicle.steering_ratio

    @property
    def passes(self) -> bool:
        """True if every run meets every limit that applies to it."""
        return all(run["passes"] for run in self.runs)


COLUMNS = ["amplitude_steering_wheel_deg", "amplitude_road_wheel_deg", "multiple_of_A", "direction",
           "peak_yaw_rate_after_reversal_deg_s", "yaw_rate_ratio_1_00_s", "yaw_rate_ratio_1_75_s",
           "lateral_displacement_1_07_s_m", "lateral_displacement_1_07_s_integrated_m",
           "passes_yaw_rate_ratio_1_00_s", "passes_yaw_rate_ratio_1_75_s",
           "passes_lateral_displacement", "passes", "spun_out", "status"]
"""The rows of ``<name>_sine_with_dwell.csv``; ``passes_lateral_displacement`` is empty below
5A, where the standard does not ask for it."""


def reference_angle(ramp: Scenario) -> float:
    """The road-wheel angle [deg] at which the slowly increasing steer ``ramp`` (of
    :func:`procedure_scenarios`) reaches 0.3 g (S7.6: the A of the sine with dwell and of the
    fishhook, at the road wheels); ScenarioError when the run never gets there."""
    reference = measure(ramp.steer, simulate(ramp))["steer_at_0_3g_deg"]
    if not math.isfinite(reference) or reference <= 0.0:
        raise ScenarioError("the slowly increasing steer did not reach 0.375 g before the end of "
                            "its ramp (or the car spun): no reference angle A", key="scenario",
                            value=ramp.name)
    return reference


def run_procedure(scenario: Scenario, out: pathlib.Path, executor=None, workers: int = 1,
                  speed_kmh: float = SPEED_KMH, progress: bool = False) -> Procedure:
    """Run the slowly increasing steer, then the series, through the sweep engine."""
    from ..sweeps.run import run_sweep
    ramp, dwell = procedure_scenarios(scenario, speed_kmh)
    reference = reference_angle(ramp)
    ratio = scenario.vehicle.steering_ratio
    reference_sw = reference * ratio
    series = amplitude_series(reference_sw)
    if max(series) / ratio > 45.0:
        raise ScenarioError(f"the series reaches {max(series):g} deg at the steering wheel, "
                            f"{max(series) / ratio:.1f} deg at the road wheels, beyond the "
                            "model's 45 deg; raise vehicle.steering_ratio",
                            key="vehicle.steering_ratio", value=ratio)
    road = [sign * a / ratio for a in series for sign in (1.0, -1.0)]
    # the procedure owns its sweep file: resumed while the series is the same, replaced when
    # the car (and so A and the series) changed; a user's own sweep file there is refused
    rows = run_sweep(dwell, {"steer.angle_deg": road}, executor=executor, workers=workers,
                     path=out / f"{scenario.name}_sine_with_dwell_sweep.csv", progress=progress,
                     report="fmvss126")
    runs = [_run_row(row, reference_sw, ratio) for row in rows]
    return Procedure(scenario, reference, runs)


def _run_row(row: dict, reference_sw: float, ratio: float) -> dict:
    road = row["steer.angle_deg"]
    multiple = abs(road) * ratio / reference_sw
    out = {"amplitude_steering_wheel_deg": abs(road) * ratio, "amplitude_road_wheel_deg": abs(road),
           "multiple_of_A": multiple,
           "direction": "counter-clockwise" if road > 0 else "clockwise",
           **{name: row.get(name) for name in COLUMNS[4:12]},
           "spun_out": row.get("spun_out"), "status": row.get("status")}
    if multiple < DISPLACEMENT_FROM_MULTIPLE - 1e-9:
        out["passes_lateral_displacement"] = None
    checks = [out["passes_yaw_rate_ratio_1_00_s"], out["passes_yaw_rate_ratio_1_75_s"],
              out["passes_lateral_displacement"]]
    out["passes"] = row.get("status") == "ok" and all(c is not False for c in checks) \
        and None not in checks[:2]
    return out


def procedure_files(name: str, out: pathlib.Path) -> list[pathlib.Path]:
    """The files :func:`write_procedure` writes for ``name``: the table and the figure."""
    return [out / f"{name}_sine_with_dwell.{suffix}" for suffix in ("csv", "png")]


def write_procedure(procedure: Procedure, out: pathlib.Path) -> list[pathlib.Path]:
    """``<name>_sine_with_dwell.csv`` (one row per run) and ``<name>_sine_with_dwell.png``."""
    from ..plotting import save
    from ..plotting.fmvss126 import sine_with_dwell_figure
    name = procedure.scenario.name
    comments = [f"FMVSS 126 sine with dwell of {name}: A = {procedure.reference_sw_deg:.1f} deg "
                f"steering wheel ({procedure.reference_road_deg:.3f} deg road wheel, steering ratio "
                f"{procedure.scenario.vehicle.steering_ratio:g}); limits: yaw-rate ratio <= "
                f"{RATIO_LIMITS['yaw_rate_ratio_1_00_s'][1]:g} at 1.00 s and <= "
                f"{RATIO_LIMITS['yaw_rate_ratio_1_75_s'][1]:g} at 1.75 s after completion of steer, "
                f"lateral displacement >= {DISPLACEMENT_LIMIT_M:g} m at 1.07 s from 5A; "
                f"overall: {'pass' if procedure.passes else 'FAIL'}"]
    table_file, figure_file = procedure_files(name, out)
    table = write_table(table_file, COLUMNS, [[run[c] for c in COLUMNS] for run in procedure.runs],
                        comments)
    figure = save(sine_with_dwell_figure(procedure), figure_file)
    return [table, figure]


def summary_text(procedure: Procedure, speed_kmh: float = SPEED_KMH) -> str:
    """The procedure in one line: A, the runs, the largest yaw-rate ratios, the smallest lateral
    displacement where it is required, and whether the passive car passes."""
    runs = procedure.runs
    worst = {name: max((r[name] for r in runs if r[name] is not None), default=float("nan"))
             for name in ("yaw_rate_ratio_1_00_s", "yaw_rate_ratio_1_75_s")}
    required = [r["lateral_displacement_1_07_s_m"] for r in runs
                if r["passes_lateral_displacement"] is not None]
    displacement = (f"smallest lateral displacement from 5A {min(required):.2f} m" if required
                    else "no run at 5A or more")
    return (f"{procedure.scenario.name}: FMVSS 126 sine with dwell at {speed_kmh:g} km/h, A = "
            f"{procedure.reference_sw_deg:.1f} deg steering wheel ({procedure.reference_road_deg:.3f} "
            f"deg road wheel); {len(runs)} runs up to "
            f"{max(r['amplitude_steering_wheel_deg'] for r in runs):.0f} deg; "
            f"largest yaw-rate ratios {worst['yaw_rate_ratio_1_00_s']:.3f} (1.00 s) and "
            f"{worst['yaw_rate_ratio_1_75_s']:.3f} (1.75 s), {displacement}; the passive car "
            f"{'PASSES' if procedure.passes else 'FAILS'}")
