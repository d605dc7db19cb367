"""The results file of a sweep, ``<name>_sweep.csv``: one row per point, appended as chunks
finish, so an interrupted sweep keeps every finished point and a rerun with the same inputs
skips them. A point is identified by a hash of its complete scenario
(:func:`exu_bicycle.sweeps.grid.input_hash`), a sweep (:func:`identity`) by its base scenario,
varied keys and grid values. While a run appends to a file it holds an operating-system lock
on it (:meth:`SweepFile.locked`), which the OS releases when that process ends, however it
ends.
"""
from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import os
import pathlib
import re
import tempfile
import warnings
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from ..errors import SweepFileError, stopping
from ..export.tables import cell_text
from ..manoeuvres import Step
from ..parameters import Scenario
from .grid import input_hash
from .point import columns as row_columns


def header(keys: Iterable[str], shapes: Iterable[type] | None = None) -> list[str]:
    """CSV header of a sweep over ``keys`` of points with the manoeuvre classes ``shapes``
    (default: the step)."""
    if shapes is None:
        shapes = [Step]
    return ["point", *keys, *row_columns(shapes)]


def identity(base: Scenario, keys: Sequence[str], points: Sequence[Mapping[str, Any]],
             report: str | None = None) -> dict[str, Any]:
    """What makes two runs the same sweep, as the file's first line records it.

    ``base``: hash of the base scenario; ``keys``: the varied keys, in order; ``points``:
    the grid's size; ``grid``: a hash of the points' hashes (:func:`exu_bicycle.sweeps.grid.prepare`) in grid
    order, so it covers every value of every varied key (``0.7:1.5:200`` and ``0.7:1.5:50``
    are two sweeps). ``report``: present only for the sweep of a report
    (:func:`exu_bicycle.study.report_sweep.run_sweep_section`), naming its definition; the report owns
    that file and replaces it when its sweep changes (:class:`SweepFile`).
    """
    grid_hash = hashlib.sha256("".join(p["hash"] for p in points).encode()).hexdigest()[:16]
    sweep = {"base": input_hash(base.to_mapping()), "keys": list(keys), "points": len(points),
             "grid": grid_hash}
    if report is not None:
        sweep["report"] = report
    return sweep


class SweepWarning(UserWarning):
    """A row of a sweep file that does not parse: it is dropped (the message names the file
    and the line), and a point it held is run again on resume."""


_MARKER = "# sweep: "
_REQUIRED_COLUMNS = ("point", "status", "input_hash")
_HASH = re.compile(r"[0-9a-f]{16}")
_WHOLE = re.compile(r"[0-9]+")


def _cell(name: str, text: str):
    """One CSV field as :func:`read_sweep` returns it; ValueError if it cannot be that column's."""
    if name == "point":
        if not _WHOLE.fullmatch(text):
            raise ValueError(f"point = {text!r} is not a whole number")
        return int(text)
    if name == "status":
        if text not in ("ok", "failed"):
            raise ValueError(f"status = {text!r} is neither ok nor failed")
        return text
    if name == "input_hash":
        if not _HASH.fullmatch(text):
            raise ValueError(f"input_hash = {text!r} is not 16 hex digits")
        return text
    if text == "":
        return None
    if name == "error":
        return text
    if text in ("True", "False"):  # the flags (stable, settled, spun_out, passes_...)
        return text == "True"
    try:
        return float(text)
    except ValueError:
        if "." not in name:  # every column but a varied table.key holds a number or a flag
            raise ValueError(f"{name} = {text!r} is not a number") from None
        return text  # a varied key with text values, e.g. speed.mode


def _field(value) -> str:
    """:func:`exu_bicycle.export.tables.cell_text` of a row's value; a Python float (most of a
    row) is formatted here, as it does (NaN empty, else ``repr``: the same text), without its
    numpy checks."""
    if type(value) is float:
        return "" if value != value else repr(value)
    return cell_text(value)


def _head(lines: list[str]) -> tuple[Any, list[str] | None, int]:
    """(the ``# sweep:`` identity or None, the header or None, index of the first data line)."""
    sweep = None
    if lines and lines[0].startswith(_MARKER):
        try:
            sweep = json.loads(lines[0][len(_MARKER):])
        except ValueError:
            pass
    for index, line in enumerate(lines):
        if not line.startswith("#"):
            return sweep, next(csv.reader([line]), []), index + 1
    return sweep, None, len(lines)


def _data_rows(path, lines: list[str], start: int, columns: list[str],
               unfinished: bool) -> list[dict[str, Any]]:
    """The rows of ``lines[start:]`` that parse; each one that does not is dropped with a
    :class:`SweepWarning` naming the file and its line (1-based, as an editor counts)."""
    rows = []

    def drop(number, why):
        warnings.warn(f"{path} line {number}: dropped a row that does not parse ({why}); "
                      "a point it held runs again on resume", SweepWarning, stacklevel=4)
    for number, line in enumerate(lines[start:], start=start + 1):
        if line.startswith("#"):
            continue
        try:
            fields = next(csv.reader([line]), [])
            if len(fields) != len(columns):
                raise ValueError(f"{len(fields)} fields, the header has {len(columns)}")
            rows.append({name: _cell(name, text) for name, text in zip(columns, fields)})
        except (ValueError, csv.Error) as error:
            drop(number, error)
    if unfinished:
        drop(len(lines) + 1, "the last row has no end of line: its run stopped while writing it")
    return rows


def _lines(data: bytes) -> tuple[list[str], bool]:
    """A file's lines (split at "\\n" only) and whether an unfinished last line was cut off."""
    pieces = data.decode("utf-8", errors="replace").split("\n")
    return pieces[:-1], pieces[-1] != ""


def lock_path(path: str | pathlib.Path) -> pathlib.Path:
    """Where the OS lock of a sweep file is taken: a file in the temporary directory named
    by a hash of the sweep file's real absolute path, so nothing is written beside the
    results and every spelling of one path (relative, through a symbolic link) is one lock."""
    real = os.path.normcase(os.path.realpath(path))
    digest = hashlib.sha256(real.encode("utf-8", errors="surrogateescape")).hexdigest()[:20]
    return pathlib.Path(tempfile.gettempdir()) / f"exu_bicycle-sweep-{digest}.lock"


def _earlier_format(sweep: Any) -> bool:
    """A ``# sweep:`` line of the format before grids were recorded ({"base", "keys"} only)."""
    return isinstance(sweep, dict) and set(sweep) == {"base", "keys"}


class SweepFile:
    """The ``<name>_sweep.csv`` of a sweep: read for resuming, then appended to.

    The first line, ``# sweep: {...}``, is the sweep's :func:`identity` (base scenario,
    varied keys, grid values). A file of another sweep is refused with a
    :class:`~exu_bicycle.errors.SweepFileError` (nothing is overwritten or mixed; the message
    says how to keep both) — except with ``replace``, the report's own file
    (:func:`exu_bicycle.study.report_sweep.run_sweep_section`):
    a file written by a report's sweep, or in the format before grids were recorded (when a
    report's file and a sweep's could not be told apart), is then replaced. A file of
    ``exu-bicycle sweep`` is never replaced. Points with ``status = ok`` are done; a failed
    point is run again on resume and its newest row counts (:func:`read_sweep`). A row that
    does not parse is dropped with a :class:`SweepWarning` naming the file and line.

    Creating the object only reads the file; :meth:`locked` takes the lock and then
    repairs (a half-written last row cut off) or replaces it.

    Parameters
    ----------
    path : pathlib.Path
    columns : list of str
        The header.
    sweep : dict
        :func:`identity` of the sweep.
    replace : bool
        Replace a report's file of another sweep instead of refusing it.
    """

    def __init__(self, path: pathlib.Path, columns: list[str], sweep: dict[str, Any],
                 replace: bool = False):
        self.path, self.columns, self.sweep, self.replace = pathlib.Path(path), columns, sweep, replace
        self.done: set[str] = set()
        self._load(repair=False)

    def _refuse(self, why: str):
        raise SweepFileError(why, key="sweep file", value=str(self.path))

    def _differences(self, found: dict, columns: list[str] | None) -> list[str]:
        """How the file's sweep differs from this one (empty: the same sweep)."""
        ours, differences = self.sweep, []
        if found.get("base") != ours["base"]:
            differences.append("another base scenario")
        if found.get("keys") != ours["keys"]:
            differences.append(f"varied keys {', '.join(map(str, found.get('keys') or []))}")
        elif _earlier_format(found):
            differences.append("written before sweep files recorded their grid values")
        elif (found.get("grid"), found.get("points")) != (ours["grid"], ours["points"]):
            differences.append(f"other values of {', '.join(ours['keys'])}: the file's grid has "
                               f"{found.get('points')} points, this one {ours['points']}")
        if ("report" in found) != ("report" in ours):
            differences.append("written by a report's sweep" if "report" in found
                               else "written by exu-bicycle sweep, which a report never replaces")
        elif found.get("report") != ours.get("report"):
            differences.append(f"the report sweep {found.get('report')}")
        if not differences and columns is not None and columns != self.columns:
            differences.append("other columns")
        return differences

    def _load(self, repair: bool) -> None:
        """Read the file: refuse or (``replace``) replace another sweep's; collect the done
        points. ``repair`` (only under the lock): cut a half-written last row, replace."""
        self.done = set()
        try:
            data = self.path.read_bytes()
        except FileNotFoundError:
            return
        if not data:
            return
        lines, unfinished = _lines(data)
        if not lines and f"{_MARKER}{json.dumps(self.sweep)}\n".encode().startswith(data):
            if repair:  # stopped while writing this sweep's first line: as new
                os.truncate(self.path, 0)
            return
        found, columns, start = _head(lines)
        if not isinstance(found, dict):
            self._refuse("is not a sweep file (its first line is not '# sweep: {...}'); use "
                         "another --out or --name")
        differences = self._differences(found, columns)
        if differences:
            if not (self.replace and ("report" in found or _earlier_format(found))):
                self._refuse(f"belongs to another sweep ({'; '.join(differences)}); "
                             "use another --out or --name to keep both")
            if repair:
                os.truncate(self.path, 0)  # the report's own file, of an older report sweep
            return
        if columns is None:  # stopped while writing the header: as new
            if repair:
                os.truncate(self.path, 0)
            return
        if repair and unfinished:  # interrupted mid-row: the next append must start a line
            os.truncate(self.path, data.rfind(b"\n") + 1)
        rows = _data_rows(self.path, lines, start, columns, unfinished)
        self.done = {row["input_hash"] for row in rows if row["status"] == "ok"}

    def append(self, rows: Iterable[Mapping[str, Any]]) -> None:
        """Append rows (one write, flushed), writing the header first if the file is new."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        new = not self.path.exists() or self.path.stat().st_size == 0
        if new:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            buffer.write(f"{_MARKER}{json.dumps(self.sweep)}\n")
            writer.writerow(self.columns)
        for row in rows:
            writer.writerow([_field(row.get(name)) for name in self.columns])
            if row.get("status") == "ok":
                self.done.add(row["input_hash"])
        # a new file appears whole (header and first rows): a reader never sees it empty
        target = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp") if new else self.path
        try:
            with open(target, "w" if new else "a", encoding="utf-8", newline="") as stream:
                stream.write(buffer.getvalue())
                stream.flush()
                os.fsync(stream.fileno())
            if new:
                os.replace(target, self.path)
        except BaseException:  # a signal or an error mid-way leaves no temporary behind
            if new:
                with stopping():  # a second signal is noted, not raised into the clean-up
                    target.unlink(missing_ok=True)
            raise

    @contextlib.contextmanager
    def locked(self):
        """Hold the sweep's lock while appending: two runs never append to one file.

        An exclusive operating-system lock (``filelock``: ``flock`` on POSIX, ``msvcrt``
        locking on Windows) on :func:`lock_path`, taken without waiting: a file another
        run holds is refused. The OS releases the lock when its holder ends, however it
        ends (Ctrl-C, SIGTERM, SIGKILL, a crash), so a lock never outlives the run: forked
        worker processes do not keep it (filelock 4 drops it in a forked child, and the
        workers exit when their parent is gone, :mod:`exu_bicycle.sweeps.executors`). The lock
        guards runs on one machine (the temporary directory is per machine). Under the lock the
        file is read again (another run may have appended meanwhile), a half-written last
        row is cut off and a report's outdated file replaced.
        """
        import filelock
        # mode 0o666: in a temporary directory shared by users, whoever may write the
        # results may also take their lock
        lock = filelock.FileLock(lock_path(self.path), timeout=0, mode=0o666)
        try:
            lock.acquire()
        except filelock.Timeout:
            self._refuse("is being written by another run, which holds its lock; wait for "
                         "it to end, or use another --out or --name")
        try:
            self._load(repair=True)
            yield self
        finally:
            lock.release()


def read_sweep(path: str | pathlib.Path) -> list[dict[str, Any]]:
    """Rows of a sweep CSV in grid order, the newest row of each point: numbers as floats
    (``point`` as int), ``stable``/``settled``/``spun_out`` as bool, empty fields as None,
    ``status``/``error``/``input_hash`` and non-numeric varied values as text.

    A row that does not parse (another number of fields, a value its column cannot hold, a
    last line without its end of line) is dropped with a :class:`SweepWarning` naming the
    file and the line.

    Raises
    ------
    ScenarioError
        The file has no header with ``point``, ``status`` and ``input_hash``.
    """
    lines, unfinished = _lines(pathlib.Path(path).read_bytes())
    _, columns, start = _head(lines)
    if columns is None or not set(_REQUIRED_COLUMNS) <= set(columns):
        raise SweepFileError(f"not a sweep file: no header with {', '.join(_REQUIRED_COLUMNS)}",
                            key="sweep file", value=str(path))
    newest = {}
    for row in _data_rows(path, lines, start, columns, unfinished):
        newest[row["input_hash"]] = row
    return sorted(newest.values(), key=lambda row: row["point"])


def finished_points(path: str | pathlib.Path, points: Sequence[Mapping[str, Any]]) -> int:
    """How many of a grid's ``points`` (:func:`exu_bicycle.sweeps.grid.prepare`) have an ``ok``
    row in the sweep file at ``path``; 0 if it has none yet (no file, or no header: a run
    stopped before writing it). Rows that do not parse warn as in :func:`read_sweep`."""
    hashes = {point["hash"] for point in points}
    try:
        return sum(row["status"] == "ok" and row["input_hash"] in hashes for row in read_sweep(path))
    except (OSError, SweepFileError):
        return 0
