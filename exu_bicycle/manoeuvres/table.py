"""Steer table: a measured or designed steer record from a CSV file.

The file has the columns ``time_s`` and ``steer_deg`` (road-wheel degrees, + left), one row
per sample; ``#`` lines are comments. Times are from ``start`` (a record starting at 0 s and
``start = 0`` plays it as recorded). δ(t) interpolates linearly between rows, is 0 before the
first row and holds the last row's value after the last:

.. math:: δ(t) = \\begin{cases} 0 & t - t_s < t_1 \\\\
          \\operatorname{interp}(t - t_s;\\ t_i, δ_i) & \\text{otherwise} \\end{cases}

The file is validated like any input: readable, at most :data:`MAX_ROWS` rows, both columns,
finite numbers, strictly increasing times from 0, angles within ±45°. A relative path is
relative to the scenario file. Its metrics (peaks) are registered in
:mod:`exu_bicycle.analysis.input_metrics`.
"""
from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass, replace
from typing import ClassVar

from ..errors import ScenarioError
from ..mathops import NUMPY
from ..schema import PathKey, key_field, keys_from_fields, not_a_key
from .base import OpenLoop
from .pairs_file import PairsFile, read_pairs, time_order

MAX_ROWS = 100_000
MAX_BYTES = 8 * 1024 * 1024


class SteerTableKey(PathKey):
    """The steer table's ``file`` key: a CSV path, never empty."""

    ALLOWED = "a path to a CSV file with columns time_s, steer_deg"
    OPTIONAL = False


def _table_row(t: float, d: float, times: list, angles: list) -> str | None:
    """A steer table's own checks of a row (``time_s`` [s], ``steer_deg`` [deg])."""
    if abs(d) > 45.0:
        return f"steer_deg = {d:g} outside -45 ... 45 deg"
    return time_order(t, times, "steer.start")


STEER_TABLE = PairsFile("the steer table", ("time_s", "steer_deg"), MAX_BYTES, MAX_ROWS, _table_row)


def read_steer_table(path: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(times [s], angles [rad]) of a steer table; ScenarioError naming the file and line
    (:func:`exu_bicycle.manoeuvres.pairs_file.read_pairs`: read once per file version)."""
    times, degrees = read_pairs(path, STEER_TABLE)
    return times, tuple(math.radians(d) for d in degrees)


@keys_from_fields
@dataclass(frozen=True)
class Table(OpenLoop):
    """Steer from a table of (time, angle) rows.

    Attributes
    ----------
    file : str
        The CSV file (absolute, or relative to the working directory when built directly;
        the scenario loader makes it relative to the scenario file).
    times, angles : tuple of float
        The rows, read from the file [s, rad] (times from ``start``).
    """

    file: str = key_field("steer.csv", "", "CSV of time_s, steer_deg (relative to the scenario "
                          "file; times from start)", choices=(), kind=SteerTableKey)
    times: tuple = not_a_key((), compare=False, repr=False)
    angles: tuple = not_a_key((), compare=False, repr=False)

    SHAPE: ClassVar[str] = "table"
    def _check_together(self) -> None:
        if not self.times:
            times, angles = read_steer_table(self.file)
            object.__setattr__(self, "times", times)
            object.__setattr__(self, "angles", angles)

    def steer_angle(self, t, ops=NUMPY):
        tau = t - self.start
        return ops.where(tau < self.times[0], 0.0 * tau, ops.interp(tau, self.times, self.angles))

    def breakpoints(self) -> tuple[float, ...]:
        """Every row (a corner of δ(t)); the schedule takes the fixed step for a table of more
        rows than :data:`exu_bicycle.schedule.MAX_KNOTS`."""
        return tuple(self.start + t for t in self.times)

    @property
    def input_end(self) -> float:
        """The last row [s]."""
        return self.start + self.times[-1]

    @property
    def amplitude(self) -> float:
        return max(abs(a) for a in self.angles)

    @property
    def reference_time(self) -> float:
        """The first row [s]."""
        return self.start + self.times[0]

    def scaled(self, factor: float) -> Table:
        angles = tuple(a * factor for a in self.angles)
        if max(abs(a) for a in angles) > math.radians(45.0):
            raise ScenarioError("scaled beyond 45 deg", key="steer.file", value=self.file)
        return replace(self, angles=angles)

    def describe(self) -> str:
        return (f"steer table {pathlib.Path(self.file).name} ({len(self.times)} rows, "
                f"{self.times[-1] - self.times[0]:g} s) from {self.start:g} s")
