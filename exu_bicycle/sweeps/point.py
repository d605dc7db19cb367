"""One point of a sweep: its scenario through the multibody model and the linear theory, one
row of numbers back (:func:`columns`). :func:`evaluate_chunk` is the executors' task: a
top-level function of plain data that builds its own models, so it pickles and runs anywhere
the package is installed.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from ..analysis.manoeuvre_metrics import measure, metric_units
from ..analysis.steady_state import method_of, steady_state
from ..errors import cause_of, noted_interrupt
from ..linearisation import straight_running, straight_running_of
from ..parameters import Scenario, merge_overrides, scenario_from_mapping
from ..result import SolverFailure
from ..simulate import simulate
from ..theory.bicycle import characteristic_speed, yaw_equation
from ..theory.derivation import derivation_values
from ..theory.frequency import characteristic_values
from ..theory.manoeuvres import linear_response
from .columns import FREQUENCY_VALUES, extra_columns, extra_row, flags, headline
from .grid import input_hash

CAR_COLUMNS = ["zeta", "omega_n", "theory_understeer_gradient_deg_g", "characteristic_speed_m_s",
               "critical_speed_m_s", "stable", "steady_yaw_gain_1_s", "r_inf_deg_s"]
"""The linear theory's numbers of the car at the point (the derivation table): ζ, ω_n
[rad/s], K [deg/g], characteristic or critical speed [m/s], stable, the steady yaw gain r/δ
[1/s] and r∞ at the manoeuvre's held angle [deg/s] (empty for inputs that return to 0); all
but K and the speeds empty past the critical speed (``stable`` false)."""
MODE_COLUMNS = ["linearised_damping_ratio", "linearised_natural_frequency_rad_s"]
"""ζ and ω_n [rad/s] of the multibody car's lateral pair from Exudyn's linearisation at
straight running at the point's speed: one linearisation of the point's own model before its
run (:func:`exu_bicycle.linearisation.straight_running_of`; a model of its own only where the
steer is not 0 at t = 0, :func:`exu_bicycle.linearisation.straight_running`); empty past the
critical speed (no ω_n, ζ for a saddle)."""
RUN_COLUMNS = ["final_speed_m_s", "spun_out", "spin_time_s", "speed_force_limited"]
STEADY_STATE_COLUMNS = ["steady_state_understeer_gradient_deg_g",
                        "steady_state_limit_lateral_acceleration_m_s2", "steady_state_limit_understeer"]
"""A point that runs an ISO 4138 method (:func:`exu_bicycle.analysis.steady_state.method_of`: a
speed ramp, or the ramp steer at constant speed; :func:`exu_bicycle.analysis.steady_state.steady_state`):
the multibody understeer gradient K fitted over 0.5-3 m/s^2 [deg/g], the |a_y| at the end of the
handling diagram [m/s^2] (empty if the run ends before a limit) and whether it ends in limit
understeer (True) or in limit oversteer or a spin (False; ``spun_out`` tells which); all empty
for other points."""
TAIL_COLUMNS = ["difference_percent", "status", "error", "input_hash"]


def columns(shapes: Iterable[type]) -> list[str]:
    """Row columns after ``point`` and the varied keys, for the manoeuvre classes of a sweep.

    :data:`CAR_COLUMNS`; :data:`MODE_COLUMNS`; each manoeuvre metric
    (:func:`exu_bicycle.analysis.manoeuvre_metrics.metric_units`, then its flags,
    :func:`.columns.flags`) of the multibody run under its own name, then the theory's as
    ``theory_<name>`` (empty past the critical speed); the theory's frequency values, then the
    manoeuvres' own columns (:func:`.columns.extra_columns`); :data:`RUN_COLUMNS`;
    :data:`STEADY_STATE_COLUMNS`; ``difference_percent`` = 100 (multibody - theory) / theory of
    the manoeuvre's headline metric (:func:`.columns.headline`; step: the steady yaw rate),
    ``status``, ``error``, ``input_hash``. Units are in the names."""
    shapes = list(shapes)
    measured, theory = [], []
    for cls in shapes:
        for name in [*metric_units(cls), *flags(cls)]:
            if name not in measured:
                measured.append(name)
        for name in metric_units(cls):
            if f"theory_{name}" not in theory and f"theory_{name}" not in CAR_COLUMNS:
                theory.append(f"theory_{name}")
    frequency = [f"theory_{name}" for name in FREQUENCY_VALUES] + extra_columns(shapes)
    return [*CAR_COLUMNS, *MODE_COLUMNS, *measured, *theory, *frequency, *RUN_COLUMNS,
            *STEADY_STATE_COLUMNS, *TAIL_COLUMNS]


def car_row(scenario: Scenario) -> dict[str, Any]:
    """The :data:`CAR_COLUMNS` of a scenario, from the linear theory's derivation table."""
    table = derivation_values(scenario)
    kind, limit = characteristic_speed(scenario)
    stable = yaw_equation(scenario).stable
    row = {name: None for name in CAR_COLUMNS}
    row.update(zeta=table["zeta"], omega_n=table["omega_n"], stable=stable,
               theory_understeer_gradient_deg_g=table["understeer_gradient_deg_g"])
    row[f"{kind}_m_s" if kind != "neutral_steer" else "characteristic_speed_m_s"] = (
        limit if math.isfinite(limit) else None)
    if stable:
        held = scenario.steer.final_angle
        row.update(steady_yaw_gain_1_s=table["yaw_gain"],
                   r_inf_deg_s=math.degrees(table["yaw_gain"] * held) if held else None)
    return row


def mode_row(scenario: Scenario, model=None) -> dict[str, Any]:
    """The :data:`MODE_COLUMNS` of a scenario: its linearised lateral pair's ζ and ω_n, from
    ``model`` (the scenario's built model, not yet solved) where its steer is 0 at t = 0."""
    linearised = straight_running_of(model) if model is not None else None
    modes = (linearised or straight_running(scenario)).modes
    return {"linearised_damping_ratio": modes.damping_ratio,
            "linearised_natural_frequency_rad_s": modes.natural_frequency}


def evaluate(base_mapping: Mapping[str, Any], overrides: Mapping[str, Any],
             known_hash: str | None = None) -> dict[str, Any]:
    """Multibody and theory of one point -> one row (without ``point``; see :func:`columns`).

    ``known_hash``: the point's :func:`.grid.input_hash`, where the grid's preparation computed
    it (:func:`.grid.prepare`; the same hash of the same scenario); else computed here.

    The point's manoeuvre gives the metrics, of the multibody run and of its theory. Never
    raises for a failing point: the row then has ``status = "failed"`` and the error.
    """
    from ..model import build_model
    scenario = scenario_from_mapping(merge_overrides(base_mapping, overrides))
    steer = scenario.steer
    row: dict[str, Any] = dict(overrides)
    row.update({name: None for name in columns([type(steer)])})
    row["input_hash"] = known_hash or input_hash(scenario.to_mapping())
    try:
        row.update(car_row(scenario))
        model = build_model(scenario)  # linearised at the start, then solved
        row.update(mode_row(scenario, model))
        theory = measure(steer, linear_response(steer, scenario)) if row["stable"] else {}
        row.update({f"theory_{name}": theory.get(name) for name in metric_units(steer)
                    if f"theory_{name}" not in CAR_COLUMNS})  # the car's K: the closed form
        row.update(theory_frequency_row(scenario))
        try:
            result = simulate(scenario, model)
        except SolverFailure as failure:
            row.update(status="failed", error=str(failure))
            if failure.result is None:
                return row
            result = failure.result
        measured = measure(steer, result)
        row.update({name: measured.get(name) for name in [*metric_units(steer), *flags(steer)]})
        row.update(frequency_row(steer, result))
        row.update(final_speed_m_s=float(result["speed_m_s"][-1]),
                   spun_out=bool(result.info["spun_out"]), spin_time_s=result.info["spin_time_s"],
                   speed_force_limited=bool(result.info.get("speed_force_limited", False)))
        row.update(_steady_state_row(result))
        mine, theirs = measured.get(headline(steer)), theory.get(headline(steer))
        if _number(mine) and _number(theirs):
            row["difference_percent"] = 100.0 * (mine - theirs) / theirs
        row["status"] = row["status"] or "ok"
    except Exception as error:  # a failing point is recorded, the sweep goes on
        interrupt = cause_of(error, KeyboardInterrupt)
        # the same kind (Ctrl-C, or the command's SIGTERM); a signal inside Exudyn's C++ code
        # can come back as an error that does not chain it, but the handler noted it
        kind = type(interrupt) if interrupt is not None else noted_interrupt()
        if kind is not None:
            raise kind() from error
        row.update(status="failed", error=f"{type(error).__name__}: {error}".replace("\n", " "))
    return row


def theory_frequency_row(scenario: Scenario) -> dict[str, Any]:
    """``theory_<name>`` of :data:`FREQUENCY_VALUES` for a scenario (NaN past the critical
    speed or where a value does not exist)."""
    values = characteristic_values(scenario)
    return {f"theory_{name}": values[name] for name in FREQUENCY_VALUES}


def frequency_row(steer, result) -> dict[str, Any]:
    """The multibody frequency columns of a run: the manoeuvre's own
    (:func:`.columns.extra_row`: the swept sine's :data:`FREQUENCY_VALUES`, the sine's
    :data:`SINE_FIT_COLUMNS`); {} for the other shapes."""
    return extra_row(steer, result)


def _steady_state_row(result) -> dict[str, Any]:
    """The :data:`STEADY_STATE_COLUMNS` of a run (empty unless it runs an ISO 4138 method)."""
    method = method_of(result.scenario)
    if method is None:
        return {}
    state = steady_state(result, method)
    reached = state.limit.kind != "not reached"
    return {"steady_state_understeer_gradient_deg_g": state.understeer_gradient_deg_g,
            "steady_state_limit_lateral_acceleration_m_s2":
                state.limit.lateral_acceleration if reached else None,
            "steady_state_limit_understeer": state.limit.kind == "limit understeer" if reached else None}


def _number(value) -> bool:
    """A finite, non-zero number (not a flag): fit to divide by."""
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value) and value != 0.0)


def _missing_as_none(row: dict) -> dict:
    """NaN (a metric that does not exist, e.g. no peak) as None, as the CSV reads it back."""
    return {k: None if isinstance(v, float) and math.isnan(v) else v for k, v in row.items()}


def evaluate_chunk(base_mapping: Mapping[str, Any], points: Sequence[Mapping]) -> list[dict]:
    """The executor task: evaluate several points, return their rows (with ``point``)."""
    return [_missing_as_none({"point": p["point"], **evaluate(base_mapping, p["overrides"],
                                                              p.get("hash"))})
            for p in points]


def warm_up() -> None:
    """Worker initializer: import Exudyn and build one model, so the first task is not slow."""
    from ..model import build_model
    build_model(Scenario())


def failed_row(point: Mapping[str, Any], message: str) -> dict[str, Any]:
    """The row of a point that did not come back (its worker died): status failed, ``message``."""
    row = {"point": point["point"], **point["overrides"],
           **{name: None for name in columns([point["shape"]])}}
    row.update(status="failed", error=message, input_hash=point["hash"])
    return row
