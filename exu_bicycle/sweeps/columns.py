"""What each manoeuvre adds to a sweep row, registered by class (:data:`SWEEP_COLUMNS`): the
metric its ``difference_percent`` compares (multibody vs theory), the flags of its metrics the
row carries besides the metrics, and multibody columns of its own with the function that fills
them from the run.

- step: ``difference_percent`` of the steady yaw rate; the ``settled`` flag;
- lane change: ``passed`` and ``completed``;
- swept sine: the ISO 7401 frequency characteristic values (:data:`FREQUENCY_VALUES`) of the H1
  estimate of the run over the sweep's band, the gain at its lowest estimated frequency as the
  steady one (:func:`swept_sine_row`);
- sine: gain, phase and R² of the least-squares fit of the settled periods
  (:data:`SINE_FIT_COLUMNS`, :func:`sine_row`): one stepped-sine point;
- any other: ``difference_percent`` of its first metric, nothing else.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..analysis.frequency import (
    CHIRP,
    CHIRP_TOP,
    characteristic_values,
    h1_estimate,
    run_histories,
    settled_window,
    stepped_point,
)
from ..analysis.manoeuvre_metrics import metric_units
from ..manoeuvres import LaneChange, Path, Pulse, Ramp, Sine, SineWithDwell, Step, SweptSine, Table
from ..manoeuvres.registry import ByManoeuvre

FREQUENCY_VALUES = ["yaw_rate_resonance_frequency_hz", "yaw_rate_resonance_gain_ratio",
                    "yaw_rate_bandwidth_hz", "yaw_rate_phase_lag_1hz_deg",
                    "lateral_acceleration_phase_lag_1hz_deg"]
"""The ISO 7401 frequency characteristic values in sweep rows
(:func:`exu_bicycle.analysis.frequency.characteristic_values`): the theory's as
``theory_<name>`` in every row; the multibody's, from the H1 estimate of the run
(:data:`exu_bicycle.analysis.frequency.CHIRP`), under their own names at ``swept_sine``
points."""
SINE_FIT_COLUMNS = [f"{q}_{part}" for q, unit in (("yaw_rate", "_1_s"), ("sideslip", "_rad_rad"),
                                                  ("lateral_acceleration", "_m_s2_rad"))
                    for part in (f"gain_fit{unit}", "phase_fit_deg", "fit_r2")]
"""At ``sine`` points: gain (per radian of steer), phase [deg] and R² of the least-squares fit
of the settled periods of the multibody run (the second half of the input within the run,
:func:`exu_bicycle.analysis.frequency.settled_window`): one stepped-sine point."""


@dataclass(frozen=True)
class SweepColumns:
    """A manoeuvre's part of a sweep row.

    Attributes
    ----------
    headline : str or None
        The metric ``difference_percent`` compares (None: the first metric).
    flags : tuple of str
        Flags of its metrics the row carries after them (multibody only).
    extra : tuple of str
        Multibody columns of its own, after the theory's frequency values.
    row : callable or None
        ``row(steer, result) -> dict`` of the ``extra`` columns of a run ({} where they do
        not exist).
    """

    headline: str | None = None
    flags: tuple[str, ...] = ()
    extra: tuple[str, ...] = ()
    row: Callable[[Any, Any], dict] | None = None


SWEEP_COLUMNS: ByManoeuvre[SweepColumns] = ByManoeuvre("sweep columns", default=SweepColumns())
"""Manoeuvre class -> its :class:`SweepColumns`. The ``extra`` columns of a sweep's classes
come in registration order (the swept sine's before the sine's)."""


def headline(steer) -> str:
    """The metric the sweep's ``difference_percent`` compares."""
    name = SWEEP_COLUMNS[steer].headline
    return next(iter(metric_units(steer)), "") if name is None else name


def flags(steer) -> tuple[str, ...]:
    """The flags of a manoeuvre's metrics that sweep rows carry."""
    return SWEEP_COLUMNS[steer].flags


def extra_columns(shapes) -> list[str]:
    """The manoeuvre classes' own multibody columns, in registration order."""
    out: list[str] = []
    for registered in SWEEP_COLUMNS:
        if any(issubclass(cls, registered) for cls in shapes):
            out += [name for name in SWEEP_COLUMNS[registered].extra if name not in out]
    return out


def extra_row(steer, result) -> dict[str, Any]:
    """The manoeuvre's own multibody columns of a run ({} if it has none)."""
    row = SWEEP_COLUMNS[steer].row
    return {} if row is None else row(steer, result)


def swept_sine_row(steer: SweptSine, result) -> dict[str, Any]:
    """:data:`FREQUENCY_VALUES` of a swept-sine run: H1 over the sweep's band, the gain at its
    lowest estimated frequency as the steady one."""
    time, delta, outputs = run_histories(result)
    estimate = h1_estimate(time, delta, outputs, CHIRP,
                           (steer.frequency_start, CHIRP_TOP * steer.frequency_end))
    if estimate.frequency.size == 0:
        return {}
    yaw = estimate.response["yaw_rate"]
    values = characteristic_values(estimate.frequency, yaw,
                                   estimate.response["lateral_acceleration"], abs(yaw[0]))
    return {name: values[name] for name in FREQUENCY_VALUES}


def sine_row(steer: Sine, result) -> dict[str, Any]:
    """:data:`SINE_FIT_COLUMNS` of a sine run ({} if it holds less than two periods)."""
    time, delta, outputs = run_histories(result)
    end = min(float(result.time[-1]), steer.input_end)
    try:
        window = settled_window(steer.start, end, steer.frequency)
    except ValueError:  # the run holds less than two periods of the input
        return {}
    fitted = stepped_point(time, delta, outputs, steer.frequency, window)
    row = {}
    for q, (response, r2) in fitted.items():
        gain, phase = [c for c in SINE_FIT_COLUMNS if c.startswith(q)][:2]
        row.update({gain: abs(response), phase: math.degrees(math.atan2(response.imag, response.real)),
                    f"{q}_fit_r2": r2})
    return row


SWEEP_COLUMNS.register(Step, SweepColumns("steady_yaw_rate_deg_s", flags=("settled",)))
SWEEP_COLUMNS.register(Ramp, SweepColumns("understeer_gradient_deg_g"))
SWEEP_COLUMNS.register(SweptSine, SweepColumns("peak_yaw_rate_deg_s", extra=tuple(FREQUENCY_VALUES),
                                               row=swept_sine_row))
SWEEP_COLUMNS.register(Sine, SweepColumns("peak_yaw_rate_deg_s", extra=tuple(SINE_FIT_COLUMNS),
                                          row=sine_row))
SWEEP_COLUMNS.register(Pulse, SweepColumns("peak_yaw_rate_deg_s"))
SWEEP_COLUMNS.register(SineWithDwell, SweepColumns("yaw_rate_ratio_1_00_s"))
SWEEP_COLUMNS.register(Table, SweepColumns("peak_yaw_rate_deg_s"))
SWEEP_COLUMNS.register(Path, SweepColumns("settled_steer_deg"))
SWEEP_COLUMNS.register(LaneChange, SweepColumns("peak_lateral_acceleration_m_s2",
                                                flags=("passed", "completed")))
