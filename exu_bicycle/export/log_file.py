"""A logged run read from a CSV file: time, steer, speed, yaw rate, lateral acceleration and
(optionally) sideslip, converted to SI.

A log is any comma-separated text file with one header row and one row per sample; ``#``
lines are comments. Each channel is found by a column name and read in a unit. The defaults
are the columns of exu_bicycle's own result CSV (:data:`DEFAULT_COLUMNS`); a logger's own
names and units are given by a mapping ``channel=column:unit`` (:func:`parse_column`, the
command line's ``--column yaw_rate=gyro_z:deg/s``), so the file needs no editing.

What a real log has and how it is handled:

- uneven sampling and gaps: kept as they are (the fit evaluates the model at the log's own
  times); a gap longer than :data:`GAP_FACTOR` median steps is reported in ``notes``;
- a trailing partial row (a logger stopped mid-line): dropped, with a note;
- NaN or empty cells: in the steer or speed (inputs), interpolated from the neighbouring
  samples; in a measured channel, that sample is left out of the fit (a note counts them);
- refused with one line (:class:`~exu_bicycle.errors.LogError`, exit code 2): no time column,
  times not strictly increasing, a cell of text in a used column, a unit not in
  :data:`UNITS`, fewer than :data:`MIN_SAMPLES` samples or less than :data:`MIN_DURATION`.

The steer is the road-wheel angle; a steering-wheel channel (``steering_wheel``) is divided by
``vehicle.steering_ratio`` (the caller passes it).
"""
from __future__ import annotations

import csv
import math
import pathlib
from dataclasses import dataclass, field

import numpy as np

from ..errors import LogError

#: unit -> factor to SI, per quantity
UNITS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "ms": 1e-3},
    "angle": {"deg": math.pi / 180.0, "rad": 1.0},
    "rate": {"deg/s": math.pi / 180.0, "rad/s": 1.0},
    "acceleration": {"m/s2": 1.0, "m/s^2": 1.0, "g": 9.81},
    "speed": {"m/s": 1.0, "km/h": 1.0 / 3.6, "mph": 0.44704},
}

#: channel -> (quantity, default column, default unit)
DEFAULT_COLUMNS: dict[str, tuple[str, str, str]] = {
    "time": ("time", "time_s", "s"),
    "steer": ("angle", "steer_deg", "deg"),
    "steering_wheel": ("angle", "steering_wheel_deg", "deg"),
    "speed": ("speed", "forward_speed_m_s", "m/s"),
    "yaw_rate": ("rate", "yaw_rate_deg_s", "deg/s"),
    "lateral_acceleration": ("acceleration", "lateral_acceleration_m_s2", "m/s2"),
    "sideslip": ("angle", "sideslip_deg", "deg"),
}

MEASURED = ("yaw_rate", "lateral_acceleration", "sideslip")
"""The channels a model is compared with (the steer and speed are its inputs)."""

MIN_SAMPLES = 20
MIN_DURATION = 1.0
"""[s] the shortest log that can be fitted."""
GAP_FACTOR = 5.0


@dataclass(frozen=True)
class Log:
    """A logged run in SI units.

    Attributes
    ----------
    time : numpy.ndarray
        [s] from 0 (the first sample), strictly increasing.
    steer : numpy.ndarray
        Road-wheel steer angle [rad], + left.
    speed : numpy.ndarray or None
        Forward speed [m/s]; None if the log has no speed column.
    channels : dict of str -> numpy.ndarray
        Measured channels of :data:`MEASURED` that the log has [rad/s, m/s^2, rad]; NaN where
        the sample is missing.
    source : str
        The file.
    notes : list of str
        What was done to read it (dropped row, interpolated samples, gaps).
    """

    time: np.ndarray
    steer: np.ndarray
    speed: np.ndarray | None
    channels: dict
    source: str = ""
    notes: list = field(default_factory=list)

    @property
    def duration(self) -> float:
        return float(self.time[-1] - self.time[0])

    def window(self, start: float, end: float) -> Log:
        """The samples with start <= t <= end, times kept."""
        keep = (self.time >= start) & (self.time <= end)
        return Log(self.time[keep], self.steer[keep],
                   None if self.speed is None else self.speed[keep],
                   {k: v[keep] for k, v in self.channels.items()}, self.source, list(self.notes))


def parse_column(text: str) -> tuple[str, str, str | None]:
    """``"yaw_rate=gyro_z:deg/s"`` -> ("yaw_rate", "gyro_z", "deg/s"); the unit may be left out
    (``yaw_rate=gyro_z``: the channel's default unit). LogError naming ``--column`` otherwise.

    >>> parse_column("yaw_rate=gyro_z:deg/s")
    ('yaw_rate', 'gyro_z', 'deg/s')
    """
    channel, sep, rest = str(text).partition("=")
    column, _, unit = rest.rpartition(":") if ":" in rest else (rest, "", "")
    channel = channel.strip()
    if not sep or not column.strip() or channel not in DEFAULT_COLUMNS:
        raise LogError(f"expected CHANNEL=COLUMN[:UNIT] with CHANNEL one of "
                       f"{', '.join(DEFAULT_COLUMNS)}", key="--column", value=text)
    quantity = DEFAULT_COLUMNS[channel][0]
    if unit and unit.strip() not in UNITS[quantity]:
        raise LogError(f"unknown unit for {channel}; known: {', '.join(UNITS[quantity])}",
                       key="--column", value=text)
    return channel, column.strip(), unit.strip() or None


def column_map(options=()) -> dict[str, tuple[str, str]]:
    """channel -> (column, unit): the defaults with ``options`` (``--column`` texts) applied."""
    mapping = {name: (column, unit) for name, (_, column, unit) in DEFAULT_COLUMNS.items()}
    for text in options:
        channel, column, unit = parse_column(text)
        mapping[channel] = (column, unit or DEFAULT_COLUMNS[channel][2])
    return mapping


def _rows(path: pathlib.Path) -> tuple[list[str], list[list[str]], list[str]]:
    try:
        with open(path, encoding="utf-8", errors="replace", newline="") as stream:
            lines = [line for line in stream if line.strip() and not line.lstrip().startswith("#")]
    except OSError as error:
        raise LogError(f"cannot read the log ({error.strerror})", key="log", value=str(path)) from None
    if not lines:
        raise LogError("no header row and no samples", key="log", value=str(path))
    table = list(csv.reader(lines))
    header, rows, notes = [name.strip() for name in table[0]], table[1:], []
    if rows and len(rows[-1]) < len(header):
        rows = rows[:-1]
        notes.append("dropped the trailing partial row")
    for number, row in enumerate(rows, start=2):
        if len(row) != len(header):
            raise LogError(f"row {number} has {len(row)} fields, the header {len(header)}",
                           key="log", value=str(path))
    return header, rows, notes


def _numbers(rows, index: int, name: str, path) -> np.ndarray:
    values = np.empty(len(rows))
    for i, row in enumerate(rows):
        cell = row[index].strip()
        try:
            values[i] = float(cell) if cell else math.nan
        except ValueError:
            raise LogError(f"row {i + 2}: {cell!r} is not a number", key=f"column {name}",
                           value=str(path)) from None
    return values


def _filled(time, values, name: str, notes: list) -> np.ndarray:
    """An input channel with its NaN samples interpolated from the neighbours."""
    missing = ~np.isfinite(values)
    if missing.all():
        raise LogError("no finite sample", key=f"channel {name}", value="all NaN")
    if missing.any():
        values = values.copy()
        values[missing] = np.interp(time[missing], time[~missing], values[~missing])
        notes.append(f"{name}: {int(missing.sum())} missing samples interpolated")
    return values


def read_log(path, columns: dict[str, tuple[str, str]] | None = None,
             steering_ratio: float = 1.0, need_steer: bool = True) -> Log:
    """The log at ``path`` (module docstring), channels mapped by ``columns`` (:func:`column_map`).

    Parameters
    ----------
    path : str or pathlib.Path
    columns : dict, optional
        channel -> (column, unit); default :func:`column_map` ().
    steering_ratio : float
        Steering-wheel angle / road-wheel angle [-], for a ``steering_wheel`` channel.
    need_steer : bool
        Refuse a log without a steer channel (a fit is driven by it); if False, such a log
        has a steer of NaN (an external run laid over a model's, ``compare --against``).
    """
    path = pathlib.Path(path)
    columns = columns or column_map()
    header, rows, notes = _rows(path)
    where = {name: i for i, name in enumerate(header)}

    def channel(name):
        column, unit = columns[name]
        if column not in where:
            return None
        quantity = DEFAULT_COLUMNS[name][0]
        if unit not in UNITS[quantity]:
            raise LogError(f"unknown unit; known: {', '.join(UNITS[quantity])}",
                           key=f"{name} unit", value=unit)
        return _numbers(rows, where[column], column, path) * UNITS[quantity][unit]

    time = channel("time")
    if time is None:
        raise LogError(f"no time column {columns['time'][0]!r} (map one with --column "
                       f"time=NAME:s); columns: {', '.join(header)}", key="log", value=str(path))
    if not np.isfinite(time).all():
        raise LogError("a time cell is empty or NaN", key="log", value=str(path))
    steps = np.diff(time)
    if (steps <= 0.0).any():
        row = int(np.flatnonzero(steps <= 0.0)[0]) + 3
        raise LogError(f"time does not increase at row {row}", key="log", value=str(path))
    if time.size < MIN_SAMPLES or time[-1] - time[0] < MIN_DURATION:
        raise LogError(f"too short to fit: {time.size} samples over {time[-1] - time[0]:g} s "
                       f"(at least {MIN_SAMPLES} samples and {MIN_DURATION:g} s)", key="log",
                       value=str(path))
    time = time - time[0]
    steer = channel("steer")
    if steer is None:
        wheel = channel("steering_wheel")
        if wheel is None and not need_steer:
            wheel = np.full(time.size, math.nan)
        elif wheel is None:
            raise LogError(f"no steer column ({columns['steer'][0]!r} or "
                           f"{columns['steering_wheel'][0]!r})", key="log", value=str(path))
        steer = wheel / steering_ratio
    steer = _filled(time, steer, "steer", notes) if np.isfinite(steer).any() or need_steer else steer
    speed = channel("speed")
    speed = None if speed is None else _filled(time, speed, "speed", notes)
    measured = {name: values for name in MEASURED if (values := channel(name)) is not None}
    if not measured:
        raise LogError("no measured channel (yaw_rate, lateral_acceleration or sideslip)",
                       key="log", value=str(path))
    for name, values in measured.items():
        if np.isfinite(values).sum() < MIN_SAMPLES:
            raise LogError("too few finite samples", key=f"channel {name}", value=str(path))
        if not np.isfinite(values).all():
            notes.append(f"{name}: {int((~np.isfinite(values)).sum())} missing samples left out")
    median = float(np.median(steps))
    gaps = np.flatnonzero(steps > GAP_FACTOR * median)
    if gaps.size:
        notes.append(f"{gaps.size} gaps longer than {GAP_FACTOR:g} median steps, the longest "
                     f"{steps[gaps].max():.3g} s")
    return Log(time, steer, speed, measured, str(path), notes)


__all__ = ["DEFAULT_COLUMNS", "Log", "MEASURED", "UNITS", "column_map", "parse_column", "read_log"]
