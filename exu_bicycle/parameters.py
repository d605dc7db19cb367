"""Scenario parameters: frozen dataclasses in SI units, validated when built.

Every field is described once by a :class:`Key`: its name in the scenario file, its unit
there, the factor to SI, its default and the values it accepts. The file loader
(:mod:`exu_bicycle.scenario`), the validation below and the README's schema table all read
these descriptions, so a key cannot be documented one way and checked another.

Values in the dataclasses are SI (kg, m, s, rad, N/rad); degrees and N/° appear only in
the scenario file keys whose names say so (``angle_deg``,
``cornering_stiffness_front_N_per_deg``).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar, Mapping

DEG = math.pi / 180.0
"""One degree in radians."""

GRAVITY = 9.81
"""Gravitational acceleration g [m/s^2] (standard gravity 9.80665, rounded as in vehicle-dynamics
texts). Axle loads (:func:`exu_bicycle.tyres.axle_load`) and every "in g" figure use it."""


class ScenarioError(ValueError):
    """A scenario value, key or file that cannot be used.

    The message is one line that names the file (when known), the key and the value,
    and says what is allowed.
    """

    def __init__(self, message: str, *, key: str | None = None, value: Any = None,
                 source: str | None = None):
        self.key, self.value, self.source, self.reason = key, value, source, message
        super().__init__(self._text())

    def _text(self) -> str:
        where = f"{self.source}: " if self.source else ""
        if self.key is None:
            return where + self.reason
        return f"{where}{self.key} = {self.value!r}: {self.reason}"

    def with_source(self, source: str) -> ScenarioError:
        """The same error, naming the file it came from."""
        return ScenarioError(self.reason, key=self.key, value=self.value, source=source)


@dataclass(frozen=True)
class Key:
    """One scenario-file key and how it maps onto a dataclass field.

    Parameters
    ----------
    name : str
        Key in the scenario file (units in the name where they are not SI).
    attribute : str
        Field of the dataclass, in SI.
    default : float or str
        Default, in file units.
    unit : str
        Unit of the file value (for messages and docs).
    doc : str
        One-line meaning.
    scale : float
        SI value = file value * scale.
    minimum, maximum : float, optional
        Allowed range in file units.
    open_minimum, open_maximum : bool
        If True the minimum (maximum) itself is not allowed.
    choices : tuple of str, optional
        Allowed words for a string key.
    """

    name: str
    attribute: str
    default: float | str
    unit: str
    doc: str
    scale: float = 1.0
    minimum: float | None = None
    maximum: float | None = None
    open_minimum: bool = False
    open_maximum: bool = False
    choices: tuple[str, ...] | None = None

    def allowed(self) -> str:
        """Human-readable description of the allowed values."""
        if self.choices:
            return "one of " + ", ".join(f'"{c}"' for c in self.choices)
        parts = []
        if self.minimum is not None:
            parts.append(f"{'>' if self.open_minimum else '>='} {self.minimum:g}")
        if self.maximum is not None:
            parts.append(f"{'<' if self.open_maximum else '<='} {self.maximum:g}")
        text = "a finite number" + (" " + " and ".join(parts) if parts else "")
        return text + (f" [{self.unit}]" if self.unit else "")

    def check(self, table: str, si_value: Any) -> None:
        """Raise :class:`ScenarioError` unless ``si_value`` is allowed for this key."""
        dotted = f"{table}.{self.name}" if table else self.name
        if self.choices is not None:
            if not isinstance(si_value, str) or si_value not in self.choices:
                raise ScenarioError(f"expected {self.allowed()}", key=dotted, value=si_value)
            return
        if isinstance(si_value, bool) or not isinstance(si_value, (int, float)):
            raise ScenarioError(f"expected {self.allowed()}", key=dotted, value=si_value)
        value = si_value / self.scale
        too_low = self.minimum is not None and (
            value <= self.minimum if self.open_minimum else value < self.minimum)
        too_high = self.maximum is not None and (
            value >= self.maximum if self.open_maximum else value > self.maximum)
        if not math.isfinite(value) or too_low or too_high:
            raise ScenarioError(f"expected {self.allowed()}", key=dotted, value=tidy(value))


def tidy(value: float) -> float:
    """A value without the last-digit noise of unit conversion or i * h (5.0200000000000005
    -> 5.02): 12 significant digits."""
    return float(f"{value:.12g}") if math.isfinite(value) else value


class _Table:
    """Mixin: validation and file-unit conversion driven by ``KEYS``."""

    TABLE: ClassVar[str]
    KEYS: ClassVar[tuple[Key, ...]]

    def __post_init__(self) -> None:
        for key in self.KEYS:
            key.check(self.TABLE, getattr(self, key.attribute))
        for key in self.KEYS:  # store plain floats, so int input and numpy scalars compare alike
            value = getattr(self, key.attribute)
            if key.choices is None:
                object.__setattr__(self, key.attribute, float(value))
        self._check_together()

    def _check_together(self) -> None:
        """Checks that involve more than one key (override where needed)."""

    @classmethod
    def from_file_values(cls, values: Mapping[str, Any]):
        """Build from a mapping of file keys (file units); missing keys take defaults."""
        kwargs = {}
        for key in cls.KEYS:
            value = values.get(key.name, key.default)
            if key.choices is None and isinstance(value, (int, float)) and not isinstance(value, bool):
                value = value * key.scale
            kwargs[key.attribute] = value
        return cls(**kwargs)

    def file_values(self) -> dict[str, Any]:
        """The table as file keys and file-unit values."""
        out = {}
        for key in self.KEYS:
            value = getattr(self, key.attribute)
            out[key.name] = value if key.choices is not None else tidy(value / key.scale)
        return out


@dataclass(frozen=True)
class Vehicle(_Table):
    """Body and geometry of the bicycle model.

    Attributes
    ----------
    mass : float
        Body mass m [kg].
    yaw_inertia : float
        Yaw moment of inertia about the CoG, I_z [kg m^2].
    wheelbase : float
        l [m].
    cog_to_front_axle : float
        a, distance CoG -> front axle [m]; b = l - a.
    tyre_block_mass : float
        Mass of each tyre block [kg]; 0 reproduces the study's massless blocks.
    """

    mass: float = 906.0
    yaw_inertia: float = 1556.0
    wheelbase: float = 2.54
    cog_to_front_axle: float = 1.22
    tyre_block_mass: float = 0.0

    TABLE: ClassVar[str] = "vehicle"
    KEYS: ClassVar[tuple[Key, ...]] = (
        Key("mass", "mass", 906.0, "kg", "body mass m", minimum=0.0, open_minimum=True),
        Key("yaw_inertia", "yaw_inertia", 1556.0, "kg m^2", "yaw inertia I_z about the CoG",
            minimum=0.0, open_minimum=True),
        Key("wheelbase", "wheelbase", 2.54, "m", "wheelbase l", minimum=0.0, open_minimum=True),
        Key("cog_to_front_axle", "cog_to_front_axle", 1.22, "m",
            "a, CoG to front axle (b = l - a); 0 < a < l", minimum=0.0, open_minimum=True),
        Key("tyre_block_mass", "tyre_block_mass", 0.0, "kg",
            "mass of each tyre block (the study: 0)", minimum=0.0),
    )

    def _check_together(self) -> None:
        if self.cog_to_front_axle >= self.wheelbase:
            raise ScenarioError(
                f"the CoG must lie between the axles: 0 < a < wheelbase = {self.wheelbase:g} m",
                key="vehicle.cog_to_front_axle", value=tidy(self.cog_to_front_axle))

    @property
    def cog_to_rear_axle(self) -> float:
        """b = l - a [m]."""
        return self.wheelbase - self.cog_to_front_axle


@dataclass(frozen=True)
class Tyres(_Table):
    """Tyre lateral-force model (formulas in :mod:`exu_bicycle.tyres`).

    Attributes
    ----------
    model : str
        ``"linear"``: F_y = -C_alpha * alpha; ``"report"``: the study's function as printed,
        from the static axle mass; ``"magic_formula"``: Pacejka's Magic Formula with peak
        mu * F_z and slope C_alpha at zero slip.
    cornering_stiffness_front, cornering_stiffness_rear : float
        Axle cornering stiffness magnitudes C_alpha [N/rad] (positive; the study's SAE
        values are the negatives of these). Used by ``linear`` and ``magic_formula``; the
        study's function has its own slope (150 N/rad per kg of axle mass).
    friction_coefficient : float
        mu, peak lateral force / axle load (``magic_formula``) [-].
    shape_factor : float
        Magic Formula C [-]; 1 < C <= 2 gives a peak D at a finite slip and a force that
        never turns against the slip.
    curvature_factor : float
        Magic Formula E [-], E <= 1 (Pacejka 2005, sec. 4.3.2): E < 0 brings the peak to a
        smaller slip and sharpens it, E -> 1 moves it out and flattens it.
    """

    model: str = "linear"
    cornering_stiffness_front: float = 1068.0 / DEG
    cornering_stiffness_rear: float = 890.0 / DEG
    friction_coefficient: float = 1.0
    shape_factor: float = 1.3
    curvature_factor: float = -1.0

    MODELS: ClassVar[tuple[str, ...]] = ("linear", "report", "magic_formula")
    TABLE: ClassVar[str] = "tyres"
    KEYS: ClassVar[tuple[Key, ...]] = (
        Key("model", "model", "linear", "", "lateral-force model", choices=MODELS),
        Key("cornering_stiffness_front_N_per_deg", "cornering_stiffness_front", 1068.0, "N/deg",
            "front axle cornering stiffness, magnitude (study: -1068 N/deg, SAE sign)",
            scale=1.0 / DEG, minimum=0.0, open_minimum=True),
        Key("cornering_stiffness_rear_N_per_deg", "cornering_stiffness_rear", 890.0, "N/deg",
            "rear axle cornering stiffness, magnitude (study: -890 N/deg, SAE sign)",
            scale=1.0 / DEG, minimum=0.0, open_minimum=True),
        Key("friction_coefficient", "friction_coefficient", 1.0, "-",
            "mu: Magic Formula peak D = mu * axle load", minimum=0.0, open_minimum=True,
            maximum=3.0),
        Key("shape_factor", "shape_factor", 1.3, "-", "Magic Formula shape factor C",
            minimum=1.0, open_minimum=True, maximum=2.0),
        Key("curvature_factor", "curvature_factor", -1.0, "-", "Magic Formula curvature factor E",
            maximum=1.0, open_maximum=True),
    )


@dataclass(frozen=True)
class Speed(_Table):
    """Longitudinal speed control.

    Attributes
    ----------
    mode : str
        ``"drive"``: body-fixed force drive_force - drag_coefficient*u*|u| (the study's
        ACCELERATION_F and RETARDING_F); ``"constant"``: a controller holds u at ``initial``.
    initial : float
        Forward speed at t = 0 [m/s].
    drive_force : float
        Constant drive force [N].
    drag_coefficient : float
        Drag force per speed squared [N s^2/m^2].
    """

    mode: str = "drive"
    initial: float = 33.3
    drive_force: float = 60000.0
    drag_coefficient: float = 53.0

    TABLE: ClassVar[str] = "speed"
    KEYS: ClassVar[tuple[Key, ...]] = (
        Key("mode", "mode", "drive", "", "speed control", choices=("drive", "constant")),
        Key("initial", "initial", 33.3, "m/s", "forward speed at t = 0 (slip angles and the "
            "linear theory divide by it)", minimum=1.0, maximum=150.0),
        Key("drive_force", "drive_force", 60000.0, "N", "drive force (mode drive)", minimum=0.0),
        Key("drag_coefficient", "drag_coefficient", 53.0, "N s^2/m^2",
            "drag = coefficient * u * abs(u) (mode drive)", minimum=0.0),
    )


@dataclass(frozen=True)
class Steer(_Table):
    """Road-wheel steer input.

    Attributes
    ----------
    shape : str
        ``"step"``: the ADAMS STEP function, a cubic ramp from 0 to ``angle``.
    start : float
        Time the ramp starts [s].
    duration : float
        Ramp duration [s] (the study: 0.01 s).
    angle : float
        Final road-wheel steer angle [rad]; positive turns left (ISO 8855).
    """

    shape: str = "step"
    start: float = 2.0
    duration: float = 0.01
    angle: float = 5.0 * DEG

    TABLE: ClassVar[str] = "steer"
    KEYS: ClassVar[tuple[Key, ...]] = (
        Key("shape", "shape", "step", "", "steer input shape", choices=("step",)),
        Key("start", "start", 2.0, "s", "time the steer ramp starts", minimum=0.0),
        Key("duration", "duration", 0.01, "s", "duration of the steer ramp",
            minimum=0.0, open_minimum=True),
        Key("angle_deg", "angle", 5.0, "deg", "final road-wheel steer angle, + turns left",
            scale=DEG, minimum=-45.0, maximum=45.0),
    )

    @property
    def reference_time(self) -> float:
        """t0 of ISO 7401: the instant the steer reaches 50 % of its final value [s]."""
        return self.start + 0.5 * self.duration


@dataclass(frozen=True)
class Simulation(_Table):
    """Time span and output sampling.

    Attributes
    ----------
    end_time : float
        Simulated time [s].
    output_step : float
        Output sample interval [s]: the sensors write every ``output_step``;
        ``end_time`` must be a whole number of output steps.
    max_solver_step : float
        Largest solver step [s]. The solver takes ``solver_substeps`` equal steps per
        output step, ``solver_step = output_step / ceil(output_step / max_solver_step)``,
        so a coarse output grid does not coarsen the integration.
    user_functions : str
        How the loads and the steer run inside Exudyn: ``"symbolic"`` (recorded once,
        evaluated in C++) or ``"python"`` (plain-Python callbacks, the slow fallback).
    spin_sideslip : float
        Spin-out threshold on the body sideslip angle |beta| [rad]
        (:mod:`exu_bicycle.spin`).
    """

    end_time: float = 7.0
    output_step: float = 0.01
    max_solver_step: float = 0.01
    user_functions: str = "symbolic"
    spin_sideslip: float = 30.0 * DEG

    TABLE: ClassVar[str] = "simulation"
    KEYS: ClassVar[tuple[Key, ...]] = (
        Key("end_time", "end_time", 7.0, "s", "simulated time", minimum=0.0, open_minimum=True,
            maximum=3600.0),
        Key("output_step", "output_step", 0.01, "s", "output sample interval (the sensors write "
            "every output_step)", minimum=0.0, open_minimum=True, maximum=1.0),
        Key("max_solver_step", "max_solver_step", 0.01, "s", "largest solver step: the step is "
            "output_step / ceil(output_step / max_solver_step)", minimum=0.0, open_minimum=True,
            maximum=1.0),
        Key("user_functions", "user_functions", "symbolic", "",
            "loads and steer as Exudyn symbolic (C++) or plain-Python user functions",
            choices=("symbolic", "python")),
        Key("spin_sideslip_deg", "spin_sideslip", 30.0, "deg",
            "spin-out when the body sideslip |beta| first exceeds this", scale=DEG,
            minimum=0.0, open_minimum=True, maximum=90.0),
    )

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
    steer: Steer = field(default_factory=Steer)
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
        if self.steer.start + self.steer.duration >= self.simulation.end_time:
            raise ScenarioError(
                f"the steer ramp (start + duration = {self.steer.start + self.steer.duration:g} s) "
                f"must end before simulation.end_time = {self.simulation.end_time:g} s",
                key="steer.start", value=tidy(self.steer.start))

    @staticmethod
    def tables() -> dict[str, type]:
        """The scenario tables, by name, in file order."""
        return {cls.TABLE: cls for cls in (Vehicle, Tyres, Speed, Steer, Simulation)}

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
        from .scenario import scenario_from_mapping, merge_overrides  # one way in for all input
        return scenario_from_mapping(merge_overrides(self.to_mapping(), overrides))

    def renamed(self, name: str) -> Scenario:
        """The same scenario under another name."""
        return replace(self, name=name)


def keys_table() -> list[tuple[str, Key]]:
    """All scenario keys as (table, Key), in file order (for documentation)."""
    return [(table, key) for table, cls in Scenario.tables().items() for key in cls.KEYS]


__all__ = ["DEG", "GRAVITY", "Key", "Scenario", "ScenarioError", "Simulation", "Speed", "Steer", "Tyres",
           "Vehicle", "keys_table"]
