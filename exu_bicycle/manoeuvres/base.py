"""The manoeuvre seam: a manoeuvre is the steer input of a scenario and nothing more.

A manoeuvre is the ``[steer]`` table of a scenario. Its class says

- which keys it has: its fields, each written once with :func:`exu_bicycle.schema.key_field`
  and collected into :attr:`Manoeuvre.KEYS` by :func:`exu_bicycle.schema.keys_from_fields`
  (validated like every scenario key; ``shape`` and ``start`` are common to all but the paths),
- its reference instant (:attr:`Manoeuvre.reference_time`, where the metrics' times start),
- one line about it (:meth:`Manoeuvre.describe`) and whether it fits the run
  (:meth:`Manoeuvre.check_timing`),

and, by which of the two protocols it is,

- :class:`OpenLoop`: the road-wheel steer angle δ(t) known before the run
  (:meth:`OpenLoop.steer_angle`), written once against a math namespace
  (:mod:`exu_bicycle.mathops`) so the same formula runs vectorised in numpy, as a plain-Python
  Exudyn user function and as an Exudyn symbolic (C++) function, and where it has corners
  (:meth:`OpenLoop.breakpoints`: δ or its slope jumps; the solver's step schedule is built
  from them);
- :class:`ClosedLoop`: a driver's target (:meth:`ClosedLoop.reference_path`), the steer decided
  from the state during the run.

The model is built for one or the other once, by type (``isinstance(steer, ClosedLoop)``).
What each manoeuvre means downstream is registered in the layer that knows it, keyed by its
class (:class:`exu_bicycle.manoeuvres.registry.ByManoeuvre` or
:func:`functools.singledispatch`): its linear theory in :mod:`exu_bicycle.theory.manoeuvres`,
its metrics in :mod:`exu_bicycle.analysis.manoeuvre_metrics`, its figures in
:mod:`exu_bicycle.plotting.manoeuvres`, its sweep-row columns in
:mod:`exu_bicycle.sweeps.columns`. :mod:`exu_bicycle.manoeuvres` keeps the registry of shapes.
Angles are road-wheel angles, positive turns left (ISO 8855); SI inside (rad, s).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, ClassVar

from ..errors import ScenarioError
from ..mathops import NUMPY
from ..schema import DEG, KeyTable, key_field, tidy


def start_field(meaning: str = "time the steer input begins") -> Any:
    """The ``start`` field every shape has (2 s, >= 0); a shape may word its meaning."""
    return key_field(2.0, "s", meaning, minimum=0.0)


def angle_field(meaning: str, default: float = 5.0) -> Any:
    """An ``angle`` field, key ``angle_deg`` (road-wheel degrees, ±45°; ``default`` in deg)."""
    return key_field(default, "deg", meaning, name="angle_deg", scale=DEG, minimum=-45.0,
                     maximum=45.0)


@dataclass(frozen=True)
class Manoeuvre(KeyTable):
    """Base of the steer inputs (one subclass per ``steer.shape``, through :class:`OpenLoop` or
    :class:`ClosedLoop`).

    Attributes
    ----------
    start : float
        Time the input begins [s].
    """

    start: float = start_field()

    TABLE: ClassVar[str] = "steer"
    SHAPE: ClassVar[str] = ""

    @property
    def shape(self) -> str:
        """The ``steer.shape`` word of this manoeuvre."""
        return self.SHAPE

    @property
    def final_angle(self) -> float:
        """δ held after the input ends [rad], known before the run; 0 where there is none (an
        input that returns to straight ahead, or a driver's)."""
        return 0.0

    @property
    def reference_time(self) -> float:
        """The instant the metrics' times are measured from [s] (``start`` unless the shape
        says otherwise)."""
        return self.start

    def describe(self) -> str:
        """One line for titles and printouts, e.g. ``5° step at 2 s (0.01 s ramp)``."""
        return f"{self.SHAPE} from {self.start:g} s"

    def check_timing(self, end_time: float) -> None:
        """Raise :class:`ScenarioError` if the input does not begin before ``end_time``."""
        if self.start >= end_time:
            raise ScenarioError(f"the steer input must begin before simulation.end_time = "
                                f"{end_time:g} s", key="steer.start", value=tidy(self.start))

    def check_speed(self, speed) -> None:
        """Raise :class:`ScenarioError` if the input needs another speed control (the
        scenario's ``[speed]`` table, a :class:`exu_bicycle.parameters.Speed`); most shapes
        take any."""

    def file_values(self) -> dict[str, Any]:
        """The table as file keys and file-unit values, ``shape`` first."""
        return {"shape": self.SHAPE, **super().file_values()}


@dataclass(frozen=True)
class OpenLoop(Manoeuvre):
    """An open-loop input: δ(t) known before the run, with its corners."""

    def steer_angle(self, t, ops=NUMPY):
        """Road-wheel steer angle δ(t) [rad], positive turns left.

        Parameters
        ----------
        t : float, numpy.ndarray or Exudyn symbolic
            Time [s].
        ops : namespace
            Math functions (:mod:`exu_bicycle.mathops`); the formula only uses these, never a
            Python ``if`` on ``t``.
        """
        raise NotImplementedError

    def breakpoints(self) -> tuple[float, ...]:
        """Times [s] where δ(t) or its slope jumps (sorted, ``start`` included).

        The solver's step schedule lands on each and takes its steps from them
        (:mod:`exu_bicycle.schedule`).
        """
        raise NotImplementedError

    @property
    def input_end(self) -> float:
        """Time [s] after which δ(t) no longer changes."""
        return max(self.breakpoints())

    @property
    def final_angle(self) -> float:
        """δ held after the input ends [rad]: δ(t) after its last breakpoint, 0 for inputs that
        return to straight ahead (a sine's sin(2πN) residue, ~1e-16 of the amplitude, is 0)."""
        held = float(self.steer_angle(self.input_end + 1.0))
        return 0.0 if abs(held) <= 1e-12 * self.amplitude else held

    @property
    def amplitude(self) -> float:
        """Size of the input [rad]: its largest |δ| (gains are per unit of it)."""
        return abs(self.angle)

    def scaled(self, factor: float) -> OpenLoop:
        """The same input with every angle multiplied by ``factor`` (validated)."""
        return replace(self, angle=self.angle * factor)


@dataclass(frozen=True)
class ClosedLoop(Manoeuvre):
    """A closed-loop input: a driver's target; the steer comes from the driver during the run
    (:mod:`exu_bicycle.physics.driver`), so there is no δ(t) before it and the solver takes the
    fixed step."""

    def reference_path(self, scenario=None):
        """The path the driver follows: ``locate(x, y, hint)``, ``curvature(s)``,
        ``lateral_error(x, y)`` and ``points()`` (:mod:`exu_bicycle.manoeuvres.path`)."""
        raise NotImplementedError


def degrees(value: float) -> str:
    """``5.0`` -> ``5°`` for descriptions."""
    return f"{math.degrees(value):.3g}°"
