"""An external run read for ``compare --against FILE``: exu_bicycle's own result CSV, the
ADAMS-style ``.tab`` it writes (:func:`~exu_bicycle.export.adams.read_adams`, so an ADAMS
user's spreadsheet export fits), or any CSV with a column mapping
(:func:`~exu_bicycle.export.log_file.column_map`). Returned as project columns
(:data:`exu_bicycle.result.COLUMNS` names and units) on the file's own times."""
from __future__ import annotations

import math
import pathlib

import numpy as np

from ..errors import LogError
from .adams import read_adams
from .log_file import column_map, read_log

#: project column -> (log channel, factor SI -> the column's unit)
FROM_LOG = {"steer_deg": ("steer", 180.0 / math.pi),
            "forward_speed_m_s": ("speed", 1.0),
            "yaw_rate_deg_s": ("yaw_rate", 180.0 / math.pi),
            "lateral_acceleration_m_s2": ("lateral_acceleration", 1.0),
            "sideslip_deg": ("sideslip", 180.0 / math.pi)}

COMPARED = ("yaw_rate_deg_s", "lateral_acceleration_m_s2", "sideslip_deg")
"""The columns laid over each other (when the external run has them)."""


def _adams_columns(path: pathlib.Path) -> dict:
    try:
        columns, _ = read_adams(path)
    except (OSError, ValueError, UnicodeDecodeError) as error:
        raise LogError(f"not an ADAMS-style spreadsheet ({error})", key="--against",
                       value=str(path)) from None
    if "time_s" not in columns or columns["time_s"].size < 2:
        raise LogError("no time column (.time.Q) or fewer than 2 rows", key="--against",
                       value=str(path))
    if (np.diff(columns["time_s"]) <= 0.0).any():
        raise LogError("time does not increase", key="--against", value=str(path))
    return columns


def read_external(path, options=(), steering_ratio: float = 1.0) -> dict[str, np.ndarray]:
    """The external run's project columns (``time_s`` and what it has of :data:`FROM_LOG`).

    ``.tab``: read as an ADAMS-style spreadsheet; anything else: a CSV read as a log
    (``options``: ``--column`` mappings), the steer optional. LogError (exit 2) otherwise.
    """
    path = pathlib.Path(path)
    if path.suffix.lower() == ".tab":
        columns = _adams_columns(path)
    else:
        log = read_log(path, column_map(options), steering_ratio, need_steer=False)
        columns = {"time_s": log.time}
        for column, (channel, factor) in FROM_LOG.items():
            values = log.channels.get(channel, getattr(log, channel, None))
            if values is not None:
                columns[column] = np.asarray(values) * factor
    if not any(name in columns for name in COMPARED):
        raise LogError(f"none of the columns {', '.join(COMPARED)} (map them with --column)",
                       key="--against", value=str(path))
    return columns


__all__ = ["COMPARED", "FROM_LOG", "read_external"]
