"""What each manoeuvre measures: its metrics, their units, and the words about them.

The manoeuvres (:mod:`exu_bicycle.manoeuvres`) are inputs only; each one's metrics are
registered here by class (:func:`register`) in :mod:`.input_metrics`,
:mod:`.dwell_metrics` and :mod:`.path_metrics`, and every command asks this module:
:func:`measure` (the metrics of a Result, multibody or theory), :func:`metric_units` (names
and units in the order of the metrics CSV), :func:`reference_text`, :func:`summary_text` and
:func:`notes`. A lookup walks the class's MRO (:class:`exu_bicycle.manoeuvres.registry.ByManoeuvre`).

NaN means "does not exist in this run" (no peak, a spin before the instant a metric needs);
the CSV writes it empty.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ..manoeuvres.registry import ByManoeuvre


def default_reference(steer) -> str:
    """Where the metrics' times start: the start of the input."""
    return f"times from the start of the input ({steer.start:g} s)"


def default_summary(steer, metrics: Mapping[str, Any]) -> str:
    """The run's headline numbers in words: the first two metrics with their units."""
    units = metric_units(steer)
    return ", ".join(f"{name} {format_metric(metrics.get(name))}"
                     + ("" if units[name] == "-" else f" {units[name]}")
                     for name in list(units)[:2])


def default_notes(steer, metrics: Mapping[str, Any], kind: str) -> list[str]:
    """The empty metrics of a ``kind`` ("multibody"/"theory") run, in one line."""
    empty = [name for name in metric_units(steer) if missing(metrics.get(name))]
    if not empty:
        return []
    return [f"{kind}: {', '.join(empty)} empty: the run does not have them (window past a "
            "spin or the end of the run, or no such peak)"]


@dataclass(frozen=True)
class MetricSet:
    """A manoeuvre's metrics.

    Attributes
    ----------
    measure : callable
        ``measure(steer, result) -> dict``: the metrics (keyed as ``units``, and any flags).
    units : dict
        Metric name -> unit, in the order of the metrics CSV.
    reference : callable
        ``reference(steer) -> str``: where the metrics' times start (file comments, report).
    summary : callable
        ``summary(steer, metrics) -> str``: the headline numbers in words (the ``run`` line).
    notes : callable
        ``notes(steer, metrics, kind) -> list[str]``: lines explaining empty metrics.
    """

    measure: Callable[[Any, Any], dict]
    units: Mapping[str, str] = field(default_factory=dict)
    reference: Callable[[Any], str] = default_reference
    summary: Callable[[Any, Mapping[str, Any]], str] = default_summary
    notes: Callable[[Any, Mapping[str, Any], str], list] = default_notes


METRIC_SETS: ByManoeuvre[MetricSet] = ByManoeuvre("metrics")
"""Manoeuvre class -> its :class:`MetricSet`."""


def register(cls: type, units: Mapping[str, str], **words: Callable) -> Callable:
    """Decorator: register the function ``measure(steer, result)`` as the metrics of ``cls``,
    with their ``units`` and optional ``reference``, ``summary``, ``notes`` functions."""
    def decorate(measure: Callable) -> Callable:
        METRIC_SETS.register(cls, MetricSet(measure, dict(units), **words))
        return measure
    return decorate


def measure(steer, result) -> dict[str, Any]:
    """The metrics of ``steer`` measured on a Result (multibody or theory)."""
    return METRIC_SETS[steer].measure(steer, result)


def metric_units(steer) -> dict[str, str]:
    """Metric name -> unit of a manoeuvre (class or instance), in the CSV's order."""
    return dict(METRIC_SETS[steer].units)


def reference_text(steer) -> str:
    """Where the metrics' times start, for file comments and the report."""
    return METRIC_SETS[steer].reference(steer)


def summary_text(steer, metrics: Mapping[str, Any]) -> str:
    """The run's headline numbers in words (the ``run`` line)."""
    return METRIC_SETS[steer].summary(steer, metrics)


def notes(steer, metrics: Mapping[str, Any], kind: str) -> list[str]:
    """Lines explaining empty metrics of a ``kind`` ("multibody"/"theory") run."""
    return METRIC_SETS[steer].notes(steer, metrics, kind)


def missing(value) -> bool:
    """None or NaN: a metric the run does not have."""
    return value is None or (isinstance(value, float) and math.isnan(value))


def format_metric(value, digits: int = 4) -> str:
    """A metric for a reader: ``-`` where it does not exist, yes/no for a flag."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if missing(value):
        return "-"
    return f"{value:.{digits}g}"
