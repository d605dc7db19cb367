"""The manoeuvre seam: everything about one steer input lives in one class.

A manoeuvre is the ``[steer]`` table of a scenario. Its class says

- which keys it has: its fields, each written once with :func:`exu_bicycle.schema.key_field`
  and collected into :attr:`Manoeuvre.KEYS` by :func:`exu_bicycle.schema.keys_from_fields`
  (validated like every scenario key; ``shape`` and ``start`` are common to all but the paths),
- the road-wheel steer angle δ(t) (:meth:`Manoeuvre.steer_angle`), written once against a
  math namespace (:mod:`exu_bicycle.mathops`) so the same formula runs vectorised in numpy,
  as a plain-Python Exudyn user function and as an Exudyn symbolic (C++) function,
- where the input has corners (:meth:`Manoeuvre.breakpoints`: δ or its slope jumps; the
  solver's step schedule is built from them, ``None`` for a closed-loop input),
- its reference instant (:attr:`Manoeuvre.reference_time`, where the metrics' times start),
- its metrics (:meth:`Manoeuvre.metrics`, with units in :attr:`Manoeuvre.METRICS`),
- its linear theory (:meth:`Manoeuvre.theory`; by default the exact response of the linear
  bicycle to the sampled input, :func:`exu_bicycle.theory.forced.forced_response`).

Every command (``run``, ``compare``, ``report``, ``sweep``) asks the scenario's manoeuvre
and never which one it is; :mod:`exu_bicycle.manoeuvres` keeps the registry of shapes.
Angles are road-wheel angles, positive turns left (ISO 8855); SI inside (rad, s).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, ClassVar

from ..mathops import NUMPY
from ..errors import ScenarioError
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
    """Base of the steer inputs (one subclass per ``steer.shape``).

    Attributes
    ----------
    start : float
        Time the input begins [s].
    """

    start: float = start_field()

    TABLE: ClassVar[str] = "steer"
    SHAPE: ClassVar[str] = ""
    CLOSED_LOOP: ClassVar[bool] = False
    """True where the steer is decided from the state during the run (a driver): then there is
    no δ(t) before the run and :meth:`breakpoints` is None."""
    METRICS: ClassVar[dict[str, str]] = {}
    """The manoeuvre's metrics and their units, in the order of the metrics CSV."""
    SWEEP_FLAGS: ClassVar[tuple[str, ...]] = ()
    """Flags of :meth:`metrics` that sweep rows carry besides :attr:`METRICS` (multibody only)."""
    SWEEP_PANELS: ClassVar[tuple[str, ...]] = ()
    """Up to three metrics drawn against a swept key (theory as lines, multibody as points)."""
    HEADLINE: ClassVar[str] = ""
    """The metric the sweep's ``difference_percent`` column compares (multibody vs theory)."""
    FIGURES: ClassVar[dict[str, str]] = {}
    """The manoeuvre's own figures: name -> the function of :mod:`exu_bicycle.plotting.manoeuvres`
    that draws it from (multibody, theory); ``compare`` and ``report`` write
    ``<scenario>_<name>.png``."""
    RECONCILE: ClassVar[bool] = False
    """Whether the report's reconciliation of steady states applies (a held input)."""

    # --- the input -----------------------------------------------------------------------------

    @property
    def shape(self) -> str:
        """The ``steer.shape`` word of this manoeuvre."""
        return self.SHAPE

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

    def breakpoints(self) -> tuple[float, ...] | None:
        """Times [s] where δ(t) or its slope jumps (sorted, ``start`` included).

        The solver's step schedule lands on each and takes its steps from them
        (:mod:`exu_bicycle.schedule`). ``None`` says the input is not known before the run (a
        closed-loop input, decided from the state during it): such a manoeuvre is solved at the
        fixed step.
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

    @property
    def reference_time(self) -> float:
        """The instant the metrics' times are measured from [s] (``start`` unless the shape
        says otherwise)."""
        return self.start

    def scaled(self, factor: float) -> Manoeuvre:
        """The same input with every angle multiplied by ``factor`` (validated)."""
        return replace(self, angle=self.angle * factor)

    def describe(self) -> str:
        """One line for titles and printouts, e.g. ``5° step at 2 s (0.01 s ramp)``."""
        return f"{self.SHAPE} from {self.start:g} s"

    def check_timing(self, end_time: float) -> None:
        """Raise :class:`ScenarioError` if the input does not begin before ``end_time``."""
        if self.start >= end_time:
            raise ScenarioError(f"the steer input must begin before simulation.end_time = "
                                f"{end_time:g} s", key="steer.start", value=tidy(self.start))

    # --- what it measures ----------------------------------------------------------------------

    def metrics(self, result) -> dict[str, Any]:
        """The manoeuvre's metrics of a Result (multibody or theory), keyed as :attr:`METRICS`.

        NaN means "does not exist in this run" (no peak, a spin before the instant a metric
        needs); the CSV writes it empty.
        """
        raise NotImplementedError

    def reference_text(self) -> str:
        """Where the metrics' times start, for file comments and the report."""
        return f"times from the start of the input ({self.start:g} s)"

    def summary_text(self, metrics: dict[str, Any]) -> str:
        """The run's headline numbers in words (the ``run`` line): the first two metrics."""
        names = list(self.METRICS)[:2]
        return ", ".join(f"{name} {format_metric(metrics.get(name))}"
                         + ("" if self.METRICS[name] == "-" else f" {self.METRICS[name]}")
                         for name in names)

    def notes(self, metrics: dict[str, Any], kind: str) -> list[str]:
        """Lines explaining empty metrics of a ``kind`` ("multibody"/"theory") run."""
        empty = [name for name in self.METRICS if _missing(metrics.get(name))]
        if not empty:
            return []
        return [f"{kind}: {', '.join(empty)} empty: the run does not have them (window past a "
                "spin or the end of the run, or no such peak)"]

    def figure(self, name: str, multibody, theory):
        """The manoeuvre's figure ``name`` (one of :attr:`FIGURES`) of a comparison."""
        from ..plotting import manoeuvres as figures
        return getattr(figures, self.FIGURES[name])(multibody, theory)

    def theory(self, scenario):
        """The linear theory's Result for this input (default: the exact response of the
        linear bicycle to the sampled, linearly interpolated δ(t))."""
        from ..theory.forced import forced_response
        return forced_response(scenario)

    # --- file values ---------------------------------------------------------------------------

    def file_values(self) -> dict[str, Any]:
        """The table as file keys and file-unit values, ``shape`` first."""
        return {"shape": self.SHAPE, **super().file_values()}


def _missing(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def format_metric(value, digits: int = 4) -> str:
    """A metric for a reader: ``-`` where it does not exist, yes/no for a flag."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if _missing(value):
        return "-"
    return f"{value:.{digits}g}"


def degrees(value: float) -> str:
    """``5.0`` -> ``5°`` for descriptions."""
    return f"{math.degrees(value):.3g}°"
