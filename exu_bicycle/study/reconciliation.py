"""Why multibody and theory part: the runs that separate the effects, one at a time.

The study could not say why its ADAMS model and its spreadsheet disagreed. For one car
this module runs, all at the scenario's steer angle unless stated:

1. the linear regime: constant speed at 0.05° (and 0.5°), scaled linearly to the steer
   angle — model and theory should agree here;
2. the steer size: constant speed at the scenario's angle (slip and steer angles no
   longer small; a real tyre model saturates);
3. the speed: the scenario's drive mode (the study's: it settles at sqrt(F/c_d) before
   the steer and slows in the turn), with the theory at the speeds the car really has;
4. the steer ramp: the theory's ideal step against the real ramp (and a slower one), as
   the largest transient difference at 0.05° and constant speed.

Steady values are the mean of the last 0.5 s of a run long enough to settle
(:data:`SETTLE_END_TIME_S`); a run that spins or does not settle has none.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..analysis.metrics import has_settled, steady_value
from ..manoeuvres import Step
from ..parameters import Scenario
from ..schema import GRAVITY
from ..simulate import simulate
from ..theory.bicycle import characteristic_speed, steady_yaw_gain, yaw_equation
from ..theory.derivation import derivation_values
from ..theory.step import yaw_rate_step_response

RECONCILED: tuple[type, ...] = (Step,)
"""The manoeuvre classes the reconciliation applies to: a held input (steady states, steer
size, speed, ramp); a new held input adds its class here."""

SMALL_STEER_DEG = (0.05, 0.5)
RAMPS_S = (0.01, 0.2)
SETTLE_END_TIME_S = 20.0
"""Run length for steady values: the overdamped study car's slow mode (1/f = 1.4 s) has
decayed to 1e-5 by then."""


@dataclass(frozen=True)
class Reconciliation:
    """The effects that separate multibody and theory for one car.

    Yaw rates [deg/s] at the scenario's steer angle (small-steer runs scaled to it), speeds
    [m/s]. None where there is no steady value: the car spun or did not settle, or the
    theory is past its critical speed.
    """

    name: str
    tyre_model: str
    zeta: float | None
    steer_deg: float
    speed: float
    theory: float | None
    small_steer: dict[float, float | None]
    constant: float | None
    constant_spun: bool
    drive: float | None
    drive_spin_time_s: float | None
    speed_at_steer: float
    final_speed: float
    theory_at_steer_speed: float | None
    theory_at_final_speed: float | None
    ramp_difference_percent: dict[float, float | None]
    theory_lateral_acceleration_g: float | None
    speed_kind: str
    speed_limit: float


def _steady(result) -> float | None:
    """Steady yaw rate of a run, or None if the car spun or it has not settled."""
    if result.info["spun_out"] or not has_settled(result.time, result["yaw_rate_deg_s"]):
        return None
    return steady_value(result.time, result["yaw_rate_deg_s"])


def _theory(scenario: Scenario, speed: float) -> float | None:
    """Steady yaw rate of the linear theory at a speed [deg/s]; None past the critical speed."""
    if not yaw_equation(scenario, speed).stable:
        return None
    return math.degrees(steady_yaw_gain(scenario, speed) * scenario.steer.angle)


def reconciles(steer) -> bool:
    """Whether the report's reconciliation applies to a manoeuvre (:data:`RECONCILED`)."""
    return isinstance(steer, RECONCILED)


def reconcile(scenario: Scenario) -> Reconciliation:
    """Run the reconciliation set for one car (module docstring)."""
    steer_deg = math.degrees(scenario.steer.angle)
    long = scenario.updated({"simulation.end_time": max(SETTLE_END_TIME_S, scenario.simulation.end_time)})
    constant_speed = long.updated({"speed.mode": "constant"})
    small = {}
    for angle in SMALL_STEER_DEG:
        steady = _steady(simulate(constant_speed.updated({"steer.angle_deg": angle})))
        small[angle] = None if steady is None or steer_deg == 0 else steady * steer_deg / angle
    constant_run = simulate(constant_speed)
    drive_run = simulate(long.updated({"speed.mode": "drive"}))
    spun = drive_run.info["spun_out"]
    speed_at_steer = float(np.interp(scenario.steer.start, drive_run.time, drive_run["speed_m_s"]))
    final_speed = float(drive_run["speed_m_s"][-1])
    ramps = {}
    for ramp in RAMPS_S:
        linear = constant_speed.updated({"steer.angle_deg": 0.05, "steer.duration": ramp,
                                         "simulation.end_time": scenario.simulation.end_time})
        run = simulate(linear)
        steady = _theory(linear, linear.speed.initial)
        theory = np.degrees(yaw_rate_step_response(linear, run.time))
        ramps[ramp] = (None if not steady else
                       100.0 * float(np.abs(run["yaw_rate_deg_s"] - theory).max()) / abs(steady))
    table = derivation_values(scenario)
    kind, limit = characteristic_speed(scenario)
    theory = _theory(scenario, scenario.speed.initial)
    return Reconciliation(
        name=scenario.name, tyre_model=scenario.tyres.model, zeta=table["zeta"],
        steer_deg=steer_deg, speed=scenario.speed.initial, theory=theory, small_steer=small,
        constant=_steady(constant_run), constant_spun=bool(constant_run.info["spun_out"]),
        drive=_steady(drive_run), drive_spin_time_s=drive_run.info["spin_time_s"] if spun else None,
        speed_at_steer=speed_at_steer, final_speed=final_speed,
        theory_at_steer_speed=_theory(scenario, speed_at_steer),
        theory_at_final_speed=None if spun else _theory(scenario, final_speed),
        ramp_difference_percent=ramps,
        theory_lateral_acceleration_g=(None if theory is None else
                                       math.radians(theory) * scenario.speed.initial / GRAVITY),
        speed_kind=kind, speed_limit=limit)
