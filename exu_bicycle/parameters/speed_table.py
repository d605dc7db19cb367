"""Speed table: the forward speed the controller follows, from a CSV file (``speed.mode =
"table"``), e.g. the speed of a logged run.

The file has the columns ``time_s`` and ``speed_m_s`` [s, m/s], one row per sample, ``#``
lines are comments; times from 0 (the run's start), strictly increasing, speeds within the
limits of ``speed.initial``. The reference speed interpolates linearly between rows and holds
the first row's value before it and the last row's after it
(:func:`exu_bicycle.physics.speed_control.reference_speed`). A relative path is relative to
the scenario file.
"""
from __future__ import annotations

from ..errors import ScenarioError
from ..manoeuvres.pairs_file import PairsFile, read_pairs, time_order
from ..schema import PathKey

MAX_ROWS = 100_000
MAX_BYTES = 8 * 1024 * 1024


class FileKey(PathKey):
    """The speed table's ``file`` key: a CSV path (text; empty: no table)."""

    ALLOWED = "a path to a CSV file with columns time_s, speed_m_s (or empty)"


def _row(t: float, u: float, times: list, speeds: list) -> str | None:
    if not 1.0 <= u <= 150.0:
        return f"speed_m_s = {u:g} outside 1 ... 150 m/s"
    return time_order(t, times, "the run's start")


SPEED_TABLE = PairsFile("the speed table", ("time_s", "speed_m_s"), MAX_BYTES, MAX_ROWS, _row)


def read_speed_table(path: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(times [s], speeds [m/s]) of a speed table; ScenarioError naming ``speed.file``."""
    if not path.strip():
        raise ScenarioError("speed.mode = table needs a speed table file", key="speed.file",
                            value=path)
    try:
        return read_pairs(path, SPEED_TABLE)
    except ScenarioError as error:
        raise ScenarioError(error.reason, key="speed.file", value=error.value) from None


__all__ = ["FileKey", "SPEED_TABLE", "read_speed_table"]
