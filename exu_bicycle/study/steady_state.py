"""ISO 4138 steady-state circular driving as one run of the tool: the method's manoeuvre set up
on any car, run, reduced to the handling diagram and written.

:func:`method_scenario` turns a vehicle scenario (its car, tyres and simulation settings) into
the method's run:

- **constant radius**: the path-following driver holds a left circle of ``radius`` [m]
  (``steer.shape = "path"``, starting at the origin tangent to +x) while the speed ramps
  (``speed.mode = "ramp"``) from ``speed_from`` to ``speed_to`` at ``speed_rate``, from
  :data:`SETTLE_S` on;
- **constant steer**: the road wheels are steered to ``steer_deg`` at :data:`STEER_AT_S` (a step,
  held) and the speed ramps as above from :data:`SETTLE_S` on;
- **constant speed**: the slowly increasing steer (``steer.shape = "ramp"``) at ``steer_rate``
  from :data:`STEER_AT_S` up to ``steer_deg`` at the constant speed ``speed``.

Each run lasts until 1 s after its ramp ends. The defaults (:data:`DEFAULTS`) are chosen to be
quasi-static for the study's cars (the K they give is within 1.2 % of the theory's for linear
tyres; docs/steady_state.md has the measured error against the ramp rate) and cheap (one run
of 100-200 s simulated time, under a second).
"""
from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass, fields, replace
from typing import Any

from ..analysis.steady_state import (
    COLUMNS,
    FIT_M_S2,
    METHODS,
    METRICS,
    SteadyState,
    describe,
    method_of,
    steady_state,
)
from ..errors import OptionError, ScenarioError
from ..export.atomic import check_target
from ..export.tables import write_columns, write_table
from ..parameters import Scenario
from ..result import SolverFailure
from ..schema import GRAVITY
from ..simulate import simulate

SETTLE_S = 3.0
"""The speed ramp begins 3 s into the run (constant radius and steer): the driver has settled
on the circle, the held steer's transient has died out."""
STEER_AT_S = 1.0
"""The held steer (constant steer) and the steer ramp (constant speed) begin at 1 s."""
AFTER_S = 1.0
"""Each run ends 1 s after its ramp."""


@dataclass(frozen=True)
class MethodOptions:
    """The method's manoeuvre (``exu-bicycle steady-state`` options; None: the default).

    Attributes
    ----------
    radius : float
        Circle radius [m] (constant radius).
    speed_from, speed_to : float
        Speed range of the ramp [m/s] (constant radius, constant steer).
    speed_rate : float
        du/dt of the ramp [m/s^2] (constant radius, constant steer).
    steer_deg : float
        Held road-wheel angle (constant steer) or the angle the steer ramp stops at (constant
        speed) [deg].
    steer_rate : float
        Road-wheel steer rate [deg/s] (constant speed).
    speed : float
        Constant speed [m/s] (constant speed).
    """

    radius: float | None = None
    speed_from: float | None = None
    speed_to: float | None = None
    speed_rate: float | None = None
    steer_deg: float | None = None
    steer_rate: float | None = None
    speed: float | None = None


DEFAULTS: dict[str, dict[str, Any]] = {
    "constant-radius": {"radius": 100.0, "speed_from": 5.0, "speed_to": None, "speed_rate": 0.2},
    "constant-steer": {"steer_deg": 2.0, "speed_from": 3.0, "speed_to": 40.0, "speed_rate": 0.2},
    "constant-speed": {"speed": 22.22, "steer_deg": 15.0, "steer_rate": 0.1},
}
"""Each method's defaults. Constant radius: ``speed_to`` None is the speed at which the circle
would need 1.2 μ g, sqrt(1.2 μ g R) (past any tyre limit: 34.3 m/s on the 100 m circle at
μ = 1)."""

OPTION_NAMES = {"radius": "--radius", "speed_from": "--speed-from", "speed_to": "--speed-to",
                "speed_rate": "--speed-rate", "steer_deg": "--steer-deg",
                "steer_rate": "--steer-rate", "speed": "--speed"}
"""The command-line option of each :class:`MethodOptions` field."""


def resolved_options(scenario: Scenario, method: str, options: MethodOptions) -> MethodOptions:
    """The method's options with the defaults filled in, checked; an option the method does not
    use is an error (OptionError naming it)."""
    if method not in METHODS:
        raise OptionError("expected one of " + ", ".join(METHODS), key="--method", value=method)
    defaults = DEFAULTS[method]
    values = {}
    for item in fields(MethodOptions):
        given = getattr(options, item.name)
        if item.name not in defaults:
            if given is not None:
                raise OptionError(f"not an option of --method {method}; its options: "
                                  + ", ".join(OPTION_NAMES[n] for n in defaults),
                                  key=OPTION_NAMES[item.name], value=given)
            continue
        if given is not None and not (isinstance(given, (int, float)) and math.isfinite(given)
                                      and given > 0.0):
            raise OptionError("expected a positive number", key=OPTION_NAMES[item.name], value=given)
        values[item.name] = defaults[item.name] if given is None else float(given)
    if method == "constant-radius" and values["speed_to"] is None:
        values["speed_to"] = round(math.sqrt(1.2 * scenario.tyres.friction_coefficient * GRAVITY
                                             * values["radius"]), 1)
    if "speed_to" in values and values["speed_to"] <= values["speed_from"]:
        raise OptionError(f"the speed must rise: --speed-to > --speed-from = "
                          f"{values['speed_from']:g} m/s", key="--speed-to", value=values["speed_to"])
    return replace(MethodOptions(), **values)


def method_scenario(scenario: Scenario, method: str, options: MethodOptions = MethodOptions(),
                    overrides: dict | None = None) -> Scenario:
    """The run of ``method`` on the car of ``scenario`` (module docstring), named
    ``<name>_<method>``; ``overrides`` (dotted file keys, as ``--set``) are applied last.

    Raises
    ------
    OptionError
        An option the method does not have, or a bad value.
    ScenarioError
        A value the scenario refuses (e.g. a speed past 150 m/s), or overrides that change the
        method's manoeuvre into another.
    """
    o = resolved_options(scenario, method, options)
    if method == "constant-speed":
        end = STEER_AT_S + o.steer_deg / o.steer_rate + AFTER_S
        keys = {"speed.mode": "constant", "speed.initial": o.speed, "steer.shape": "ramp",
                "steer.start": STEER_AT_S, "steer.rate_deg_s": o.steer_rate,
                "steer.angle_deg": o.steer_deg}
    else:
        end = SETTLE_S + (o.speed_to - o.speed_from) / o.speed_rate + AFTER_S
        keys = {"speed.mode": "ramp", "speed.initial": o.speed_from, "speed.ramp_rate": o.speed_rate,
                "speed.ramp_start": SETTLE_S, "speed.ramp_end_speed": o.speed_to}
        if method == "constant-radius":
            keys.update({"steer.shape": "path", "steer.radius": o.radius})
        else:
            keys.update({"steer.shape": "step", "steer.start": STEER_AT_S,
                         "steer.angle_deg": o.steer_deg})
    keys.update({"simulation.end_time": math.ceil(end),
                 "name": f"{scenario.name}_{method.replace('-', '_')}"})
    run = scenario.updated(keys)
    if overrides:
        run = run.updated(overrides)
        if method_of(run) != method:
            raise ScenarioError(f"the overrides turn the {method} run into another manoeuvre "
                                f"(speed.mode = {run.speed.mode!r}, steer.shape = {run.steer.SHAPE!r})",
                                key="--set", value=", ".join(f"{k}={v}" for k, v in overrides.items()))
    return run


def run_method(scenario: Scenario, method: str, options: MethodOptions = MethodOptions(),
               overrides: dict | None = None) -> tuple[SteadyState, Any]:
    """Run the method on the car and reduce it: (its :class:`SteadyState`, the Result).

    A solver failure keeps the history so far (the samples end there, ``info["solver_failure"]``
    says why); a failure before any sample raises it."""
    run = method_scenario(scenario, method, options, overrides)
    try:
        result = simulate(run)
    except SolverFailure as failure:
        if failure.result is None:
            raise
        result = failure.result
    return steady_state(result, method), result


def metric_rows(state: SteadyState) -> list[tuple]:
    """(metric, multibody, theory, unit) rows of the metrics file."""
    values = state.metrics()
    rows = []
    for name, unit in METRICS.items():
        theory = state.theory_gradient_deg_g if name == "understeer_gradient_deg_g" else None
        rows.append((name, values[name], theory, unit))
    return rows + [("spun_out", state.info["spun_out"], None, "-"),
                   ("spin_time_s", state.info["spin_time_s"], None, "s")]


def summary_text(name: str, state: SteadyState, run: Scenario) -> str:
    """One line: K against the theory's, and the limit."""
    k, theory = state.understeer_gradient_deg_g, state.theory_gradient_deg_g
    limit = state.limit
    gradient = (f"K = {k:.4g} deg/g (linear theory {theory:.4g} deg/g)" if math.isfinite(k)
                else f"K not measured (the run does not reach {FIT_M_S2[1]:g} m/s^2; "
                     f"theory {theory:.4g} deg/g)")
    end = (f"{limit.kind} at {limit.lateral_acceleration:.3g} m/s^2 "
           f"({limit.lateral_acceleration / GRAVITY:.3g} g)"
           if limit.kind != "not reached"
           else f"no limit before the run ended (largest a_y {limit.lateral_acceleration:.3g} m/s^2)")
    solve = state.info.get("solve_time_s")
    timing = (f"; {state.info['end_time_s']:g} s simulated, solve {solve:.2f} s"
              if solve is not None else "")
    return f"{name}: ISO 4138 {state.method} ({describe(run, state.method)}): {gradient}; {end}{timing}"


def steady_state_files(name: str, out: pathlib.Path) -> list[pathlib.Path]:
    """The files :func:`write_steady_state` writes for ``name``: the samples CSV, the metrics CSV
    and the handling diagram (the command checks them before the work)."""
    return [out / f"{name}_{suffix}" for suffix in
            ("steady_state.csv", "steady_state_metrics.csv", "handling_diagram.png")]


def write_steady_state(state: SteadyState, run: Scenario, name: str,
                       out: pathlib.Path) -> list[pathlib.Path]:
    """``<name>_steady_state.csv`` (the quasi-steady samples, :data:`COLUMNS`),
    ``<name>_steady_state_metrics.csv`` (metric, multibody, theory, unit) and
    ``<name>_handling_diagram.png``; nothing is written if a target is in the way."""
    from ..plotting import save
    from ..plotting.steady_state import handling_diagram_figure
    targets = [check_target(path) for path in steady_state_files(name, out)]
    comments = [f"{name}: ISO 4138 {state.method}, {describe(run, state.method)}; K fitted over "
                f"{FIT_M_S2[0]:g} <= |a_y| <= {FIT_M_S2[1]:g} m/s^2; theory: the linear bicycle's "
                "K = W_f/C_af - W_r/C_ar"]
    if state.info.get("solver_failure"):
        comments.append(f"the solver stopped early: {state.info['solver_failure']}")
    meta = {"scenario_name": run.name, "method": state.method, "fit_range_m_s2": list(FIT_M_S2),
            "units": {name: unit for name, (unit, _) in COLUMNS.items()},
            "scenario": run.to_mapping()}
    samples = write_columns(targets[0], state.samples, f"exu_bicycle ISO 4138 {state.method} "
                            "quasi-steady samples", meta)
    metrics = write_table(targets[1], ["metric", "multibody", "theory", "unit"], metric_rows(state),
                          comments)
    figure = save(handling_diagram_figure(state, run), targets[2])
    return [samples, metrics, figure]


__all__ = ["DEFAULTS", "MethodOptions", "OPTION_NAMES", "method_scenario", "metric_rows",
           "resolved_options", "run_method", "steady_state_files", "summary_text", "write_steady_state"]


def magic_formula_diagrams(scenarios: list[Scenario]) -> dict[str, dict[str, SteadyState]]:
    """The three methods (at their defaults) on each car with Magic Formula tyres
    (``tyres.model = "magic_formula"``, the car's other tyre keys as they are): car name ->
    method -> SteadyState."""
    cars = {}
    for scenario in scenarios:
        car = scenario.updated({"tyres.model": "magic_formula"})
        cars[scenario.name] = {method: run_method(car, method)[0] for method in METHODS}
    return cars
