"""Scenario parameters: frozen dataclasses in SI units, validated when built.

Every field is described once, on the field itself, by :func:`~exu_bicycle.schema.key_field`:
its name in the scenario file, its unit there, the factor to SI, its default (in file units;
the field's SI default is derived from it) and the values it accepts. Each class's ``KEYS``
table is collected from its fields (:func:`~exu_bicycle.schema.keys_from_fields`). The file
loader (:mod:`exu_bicycle.scenario`), the validation below and the README's schema table all
read these descriptions, so a key cannot be documented one way and checked another.

Values in the dataclasses are SI (kg, m, s, rad, N/rad); degrees and N/° appear only in
the scenario file keys whose names say so (``angle_deg``,
``cornering_stiffness_front_N_per_deg``).
"""
from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

from ..errors import ScenarioError
from ..manoeuvres import Manoeuvre, Steer, Step
from ..schema import DEG, Key, KeyTable, key_field, keys_from_fields, tidy
from .speed import Speed
from .tyres import Tyres
from .vehicle import Vehicle


@keys_from_fields
@dataclass(frozen=True)
class Driver(KeyTable):
    """The path-following driver of ``steer.shape = "path"`` (the law:
    :mod:`exu_bicycle.physics.driver`).

    Attributes
    ----------
    preview_time : float
        T_p [s]: preview distance L = max(u T_p, min_preview_distance).
    min_preview_distance : float
        L_min [m].
    gain : float
        g_k [-], multiplies pure pursuit's gain 2 l / L^2.
    integral_time : float
        T_i [s] of the integral of the lateral error; 0 turns it off.
    curvature_preview : float
        T_κ [s]: the feedforward l·κ takes the path's curvature u T_κ ahead of the CoG.
    steer_limit : float
        |δ| limit [rad].
    steer_rate_limit : float
        |dδ/dt| limit [rad/s].
    """

    preview_time: float = key_field(1.0, "s", "T_p: preview distance L = max(u T_p, "
                                    "min_preview_distance)", minimum=0.05, maximum=10.0)
    min_preview_distance: float = key_field(5.0, "m", "L_min, the preview distance at low speed",
                                            minimum=0.5, maximum=200.0)
    gain: float = key_field(3.0, "-", "g_k, multiplies pure pursuit's gain 2 l / L^2",
                            minimum=0.0, open_minimum=True, maximum=10.0)
    integral_time: float = key_field(2.0, "s", "T_i of the lateral error's integral (0: none; "
                                     "stable above T_p / (2 gain) for a kinematic car)",
                                     minimum=0.0, maximum=1000.0)
    curvature_preview: float = key_field(0.2, "s", "T_kappa: the feedforward l*kappa uses the "
                                         "path's curvature u T_kappa ahead", minimum=0.0,
                                         maximum=5.0)
    steer_limit: float = key_field(30.0, "deg", "road-wheel steer angle limit |delta| of the "
                                   "driver", name="steer_limit_deg", scale=DEG, minimum=0.0,
                                   open_minimum=True, maximum=45.0)
    steer_rate_limit: float = key_field(40.0, "deg/s", "road-wheel steer rate limit of the "
                                        "driver", name="steer_rate_limit_deg_s", scale=DEG,
                                        minimum=0.0, open_minimum=True, maximum=1000.0)

    TABLE: ClassVar[str] = "driver"

    def _check_together(self) -> None:
        bound = self.preview_time / (2.0 * self.gain)
        if 0.0 < self.integral_time <= bound:
            raise ScenarioError(f"the integral makes the loop unstable unless integral_time > "
                                f"preview_time / (2 gain) = {bound:g} s (or 0: none)",
                                key="driver.integral_time", value=tidy(self.integral_time))


@keys_from_fields
@dataclass(frozen=True)
class Simulation(KeyTable):
    """Time span and output sampling.

    Attributes
    ----------
    end_time : float
        Simulated time [s].
    output_step : float
        Output sample interval [s]: the sensors write every ``output_step``;
        ``end_time`` must be a whole number of output steps.
    max_solver_step : float
        Largest solver step [s], of either schedule. The fixed schedule takes
        ``solver_substeps`` equal steps per output step,
        ``solver_step = output_step / ceil(output_step / max_solver_step)``; the manoeuvre
        schedule's steps do not depend on the output grid at all.
    user_functions : str
        How the loads and the steer run inside Exudyn: ``"symbolic"`` (recorded once,
        evaluated in C++) or ``"python"`` (plain-Python callbacks, the slow fallback).
    spin_sideslip : float
        Spin-out threshold on the body sideslip angle |beta| [rad]
        (:mod:`exu_bicycle.physics.spin`).
    step_schedule : str
        ``"manoeuvre"``: solver steps from the steer input's breakpoints and the car's time
        scales (:mod:`exu_bicycle.schedule`), each at most ``max_solver_step``, the output
        interpolated onto the grid; ``"fixed"``: ``solver_step`` throughout.
    formulation : str
        ``"three_block"``: the body and two massless tyre blocks on joints, implicit solver;
        ``"one_body"``: the same equations as one planar rigid body, explicit RK4
        (:mod:`exu_bicycle.model.one_body`).
    """

    end_time: float = key_field(7.0, "s", "simulated time", minimum=0.0, open_minimum=True,
                                maximum=3600.0)
    output_step: float = key_field(0.01, "s", "output sample interval (the sensors write every "
                                   "output_step)", minimum=0.0, open_minimum=True, maximum=1.0)
    max_solver_step: float = key_field(0.1, "s", "largest solver step (both schedules); the "
                                       "fixed step is output_step / ceil(output_step / "
                                       "max_solver_step)", minimum=0.0, open_minimum=True,
                                       maximum=1.0)
    user_functions: str = key_field("symbolic", "", "loads and steer as Exudyn symbolic (C++) or "
                                    "plain-Python user functions", choices=("symbolic", "python"))
    spin_sideslip: float = key_field(30.0, "deg", "spin-out when the body sideslip |beta| first "
                                     "exceeds this", name="spin_sideslip_deg", scale=DEG,
                                     minimum=0.0, open_minimum=True, maximum=90.0)
    step_schedule: str = key_field("manoeuvre", "", "solver steps from the manoeuvre's "
                                   "breakpoints and the car's time scales (output interpolated "
                                   "onto the grid) or fixed at the solver step",
                                   choices=("manoeuvre", "fixed"))
    formulation: str = key_field("three_block", "", "the three-block model (implicit) or its exact "
                                 "reduction for massless tyre blocks, one rigid body (explicit "
                                 "RK4)", choices=("three_block", "one_body"))

    TABLE: ClassVar[str] = "simulation"

    def _check_together(self) -> None:
        steps = self.end_time / self.output_step
        if abs(steps - round(steps)) > 1e-9 * max(1.0, steps):
            raise ScenarioError(
                f"end_time = {self.end_time:g} s must be a whole number of output steps",
                key="simulation.output_step", value=tidy(self.output_step))
        if round(steps) > 10_000_000:
            raise ScenarioError("more than 1e7 output samples; use a larger output_step",
                                key="simulation.output_step", value=tidy(self.output_step))
        if round(steps) * self.solver_substeps > 10_000_000:
            raise ScenarioError(f"more than 1e7 solver steps in end_time = {self.end_time:g} s; "
                                "use a larger max_solver_step",
                                key="simulation.max_solver_step", value=tidy(self.max_solver_step))

    @property
    def sample_count(self) -> int:
        """Number of output samples, t = 0 and t = end_time included."""
        return int(round(self.end_time / self.output_step)) + 1

    @property
    def solver_substeps(self) -> int:
        """Solver steps per output step, ceil(output_step / max_solver_step) (a ratio within
        1e-9 of a whole number counts as that number: 0.07 / 0.01 = 7.000000000000001)."""
        ratio = self.output_step / self.max_solver_step
        return max(1, math.ceil(ratio * (1.0 - 1e-9)))

    @property
    def solver_step(self) -> float:
        """The solver's step [s]: output_step / solver_substeps, <= max_solver_step."""
        return self.output_step / self.solver_substeps


_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")
"""A scenario name (matched whole): it names the output files, so ASCII letters, digits and
``_ . -`` only (no path separator, space or newline), not starting with ``.`` or ``-`` (a
hidden file, a command-line option), at most 64 characters."""


@dataclass(frozen=True)
class Scenario:
    """A complete, validated scenario: the car, its tyres, speed control, steer input and
    simulation settings. Build one with :func:`exu_bicycle.load_scenario` or directly.
    """

    name: str = "scenario"
    description: str = ""
    vehicle: Vehicle = field(default_factory=Vehicle)
    tyres: Tyres = field(default_factory=Tyres)
    speed: Speed = field(default_factory=Speed)
    steer: Manoeuvre = field(default_factory=Step)
    driver: Driver = field(default_factory=Driver)
    simulation: Simulation = field(default_factory=Simulation)

    TOP_KEYS: ClassVar[tuple[str, ...]] = ("name", "description")

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ScenarioError("expected a string (in TOML and --set, quote a number: "
                                "name = \"2025\")", key="name", value=self.name)
        if not _NAME.fullmatch(self.name):
            raise ScenarioError("expected a name of at most 64 letters, digits, '_', '-', '.', "
                                "starting with a letter or digit (it names the output files)",
                                key="name", value=self.name)
        if not isinstance(self.description, str) or "\n" in self.description:
            raise ScenarioError("expected a one-line string", key="description",
                                value=self.description)
        if not isinstance(self.steer, Manoeuvre):
            raise ScenarioError("expected a manoeuvre (exu_bicycle.manoeuvres)", key="steer",
                                value=self.steer)
        self.steer.check_timing(self.simulation.end_time)
        if self.simulation.formulation == "one_body" and self.tyres.lagged:
            axle = "front" if self.tyres.relaxation_length_front != 0.0 else "rear"
            raise ScenarioError("the one-body formulation does not carry the tyre lag (its "
                                "explicit solver cannot hold the lag states); use "
                                "simulation.formulation = three_block or set 0",
                                key=f"tyres.relaxation_length_{axle}",
                                value=getattr(self.tyres, f"relaxation_length_{axle}"))
        self.steer.check_speed(self.speed)

    @staticmethod
    def tables() -> dict[str, type]:
        """The scenario tables, by name, in file order."""
        return {cls.TABLE: cls for cls in (Vehicle, Tyres, Speed, Steer, Driver, Simulation)}

    def to_mapping(self) -> dict[str, Any]:
        """The scenario as a nested mapping of file keys and file-unit values."""
        out: dict[str, Any] = {"name": self.name, "description": self.description}
        for table in self.tables():
            out[table] = getattr(self, table).file_values()
        return out

    def updated(self, overrides: Mapping[str, Any]) -> Scenario:
        """A new scenario with dotted file keys replaced, validated as a file would be.

        >>> Scenario().updated({"steer.angle_deg": 0.5}).steer.angle  # doctest: +ELLIPSIS
        0.0087...
        """
        return scenario_from_mapping(merge_overrides(self.to_mapping(), overrides))

    def renamed(self, name: str) -> Scenario:
        """The same scenario under another name."""
        return replace(self, name=name)


def keys_table() -> list[tuple[str, Key]]:
    """All scenario keys as (table, Key), in file order (for documentation); the steer keys of
    every shape as ("steer", Key) after ``steer.shape``."""
    rows: list[tuple[str, Key]] = []
    for table, cls in Scenario.tables().items():
        if table == "steer":
            seen = set()
            for _, key in Steer.keys():
                if key.name not in seen:
                    seen.add(key.name)
                    rows.append((table, key))
        else:
            rows += [(table, key) for key in cls.KEYS]
    return rows


def merge_overrides(data: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of the nested scenario mapping with dotted keys replaced (not yet validated).

    Each table is copied (the replaced keys never reach ``data``); the values themselves are
    shared, as nothing here or in :func:`scenario_from_mapping` changes one in place (a sweep
    merges once per point: a deep copy of the whole mapping was a third of the point's
    preparation)."""
    merged = {table: dict(section) if isinstance(section, Mapping) else section
              for table, section in data.items()}
    for dotted, value in overrides.items():
        table, dot, key = str(dotted).partition(".")
        if not dot:
            if table in Scenario.tables():
                raise ScenarioError("expected table.key=value, not a whole table",
                                    key=dotted, value=value)
            merged[table] = value
            continue
        if "." in key or table not in Scenario.tables():
            raise ScenarioError(f"unknown key; tables are {', '.join(Scenario.tables())}",
                                key=dotted, value=value)
        section = merged.setdefault(table, {})
        if not isinstance(section, dict):
            raise ScenarioError("expected a table", key=table, value=section)
        if table == "steer" and key == "shape" and section.get("shape", "step") != value:
            # another shape: the old shape's keys do not carry over (they would be refused)
            section.clear()
        section[key] = value
    return merged


def scenario_from_mapping(data: Mapping[str, Any]) -> Scenario:
    """Validate a nested mapping of file keys (as read from TOML) into a :class:`Scenario`."""
    tables = Scenario.tables()
    for key, value in data.items():
        if key in tables:
            if not isinstance(value, Mapping):
                raise ScenarioError("expected a table", key=key, value=value)
            tables[key].check_keys(value)
        elif key not in Scenario.TOP_KEYS:
            raise ScenarioError(
                "unknown key or table; allowed: "
                + ", ".join([*Scenario.TOP_KEYS, *(f"[{t}]" for t in tables)]),
                key=key, value=value)
    parts = {table: cls.from_file_values(data.get(table, {})) for table, cls in tables.items()}
    top = {key: data[key] for key in Scenario.TOP_KEYS if key in data}
    return Scenario(**top, **parts)


__all__ = ["Driver", "Scenario", "Simulation", "Speed", "Tyres", "Vehicle", "keys_table", "merge_overrides",
           "scenario_from_mapping"]
