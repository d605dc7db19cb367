"""Two-column CSV files of the manoeuvres (a steer table's ``time_s, steer_deg``, a path's
``x_m, y_m``): read once per file version, validated line by line.

Both are inputs like any key: a file that cannot be read, is too large, is not UTF-8, lacks a
column or holds a value that is not a finite number is a :class:`~exu_bicycle.errors.ScenarioError`
naming ``steer.file``, the file, and the line. ``#`` lines and blank lines are skipped.
"""
from __future__ import annotations

import csv
import functools
import math
import os
from collections.abc import Callable
from dataclasses import dataclass

from ..errors import ScenarioError
from ..files import NotRegularFile, read_regular


@dataclass(frozen=True)
class PairsFile:
    """What a two-column file holds and its own checks.

    Attributes
    ----------
    what : str
        How the messages name the file ("the steer table").
    columns : tuple of str
        The two header names it needs.
    max_bytes, max_rows : int
        Size limits.
    check : callable
        ``check(first, second, earlier_first, earlier_second) -> str | None``: the reason to
        refuse a row (the values as in the file), or None.
    """

    what: str
    columns: tuple[str, str]
    max_bytes: int
    max_rows: int
    check: Callable[[float, float, list, list], str | None]


def time_order(t: float, times: list, origin: str) -> str | None:
    """The check of a table's ``time_s`` column [s]: rising, and not before ``origin`` (the
    words for t = 0); the reason to refuse the row, or None."""
    if times and t <= times[-1]:
        return f"time_s = {t:g} does not increase (previous {times[-1]:g})"
    if t < 0.0:
        return f"time_s = {t:g} < 0 (times are from {origin})"
    return None


def read_pairs(path: str, kind: PairsFile) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The two columns of a file, as in the file (at least two rows).

    Every scenario built from the same file (each ``updated`` copy, each sweep point) reads it
    once: the rows are kept by path, modification time and size, so an edited file is read
    again.
    """
    try:
        stat = os.stat(path)
    except OSError as error:
        raise ScenarioError(f"cannot read {kind.what} ({error.strerror or error})",
                            key="steer.file", value=str(path)) from None
    return _read_pairs(str(path), stat.st_mtime_ns, stat.st_size, kind)


@functools.lru_cache(maxsize=32)
def _read_pairs(path: str, mtime_ns: int, size: int, kind: PairsFile):
    def refuse(reason: str):
        raise ScenarioError(reason, key="steer.file", value=str(path))
    try:  # a regular file only: a FIFO or a device must not block the command
        raw = read_regular(path, kind.max_bytes)
    except NotRegularFile as error:
        refuse(f"{kind.what} {error.strerror}")
    except OSError as error:
        refuse(f"cannot read {kind.what} ({error.strerror or error})")
    if len(raw) > kind.max_bytes:
        refuse(f"{kind.what} is larger than {kind.max_bytes // (1024 * 1024)} MiB")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        refuse(f"{kind.what} is not UTF-8 text")
    lines = [(n, line) for n, line in enumerate(text.splitlines(), start=1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        refuse(f"{kind.what} is empty")
    a, b = kind.columns
    header = [name.strip() for name in next(csv.reader([lines[0][1]]))]
    if a not in header or b not in header:
        refuse(f"line {lines[0][0]}: expected a header with {a} and {b}, got {header}")
    ia, ib = header.index(a), header.index(b)
    firsts, seconds = [], []
    for number, line in lines[1:]:
        cells = next(csv.reader([line]))
        try:
            x, y = float(cells[ia]), float(cells[ib])
        except (ValueError, IndexError):
            refuse(f"line {number}: expected two numbers {a}, {b}, got {line.strip()!r}")
        if not (math.isfinite(x) and math.isfinite(y)):
            refuse(f"line {number}: not a finite number ({line.strip()!r})")
        reason = kind.check(x, y, firsts, seconds)
        if reason:
            refuse(f"line {number}: {reason}")
        firsts.append(x)
        seconds.append(y)
        if len(firsts) > kind.max_rows:
            refuse(f"more than {kind.max_rows} rows")
    if len(firsts) < 2:
        refuse("expected at least two rows")
    return tuple(firsts), tuple(seconds)


__all__ = ["PairsFile", "read_pairs"]
