"""Parameter studies: a grid of scenario overrides, run on any ``concurrent.futures.Executor``.

Each point of the grid is one scenario (the base with the point's overrides, validated
before anything runs). For each point the multibody model and the linear theory run and
one row of numbers comes back (:func:`columns`: the point's manoeuvre's metrics, multibody and
theory). Rows are appended to a CSV as chunks of
points finish, so an interrupted sweep keeps every finished point, and a rerun with the
same inputs skips them: a point is identified by a hash of its complete scenario, a sweep
(:func:`identity`) by its base scenario, varied keys and grid values. While a run appends
to a file it holds an operating-system lock on it (:meth:`SweepFile.locked`), which the
OS releases when that process ends, however it ends.

The seam is a ``concurrent.futures.Executor``: ``None`` runs in this process, a
``ProcessPoolExecutor`` on the cores of one machine, ``mpi4py.futures.MPIPoolExecutor``
over MPI ranks and ``distributed.Client.get_executor()`` on a Dask cluster
(:mod:`exu_bicycle.sweeps.executors` builds them). The task, :func:`evaluate_chunk`, is a
top-level function that takes only plain data and builds its own models, so it pickles
and runs anywhere the package is installed.
"""
from __future__ import annotations

import concurrent.futures
import concurrent.futures.process
import contextlib
import csv
import hashlib
import io
import itertools
import json
import math
import os
import pathlib
import re
import tempfile
import warnings
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from ..export.tables import cell_text
from ..errors import ScenarioError, SweepDefinitionError, SweepFileError, cause_of
from ..parameters import Scenario
from ..scenario import merge_overrides, parse_override, scenario_from_mapping

MAX_POINTS = 1_000_000
"""Largest grid a sweep accepts (a typo in COUNT should not fill the memory)."""

CAR_COLUMNS = ["zeta", "omega_n", "understeer_gradient_deg_g", "characteristic_speed_m_s",
               "critical_speed_m_s", "stable", "steady_yaw_gain_1_s", "r_inf_deg_s"]
"""The linear theory's numbers of the car at the point (the derivation table): ζ, ω_n
[rad/s], K [deg/g], characteristic or critical speed [m/s], stable, the steady yaw gain r/δ
[1/s] and r∞ at the manoeuvre's held angle [deg/s] (empty for inputs that return to 0); all
but K and the speeds empty past the critical speed (``stable`` false)."""
RUN_COLUMNS = ["final_speed_m_s", "spun_out", "spin_time_s", "speed_force_limited"]
TAIL_COLUMNS = ["difference_percent", "status", "error", "input_hash"]


def columns(shapes: Iterable[type]) -> list[str]:
    """Row columns after ``point`` and the varied keys, for the manoeuvre classes of a sweep.

    :data:`CAR_COLUMNS`; each manoeuvre metric (``METRICS``, then its ``SWEEP_FLAGS``) of the
    multibody run under its own name, then the theory's as ``theory_<name>`` (empty past the
    critical speed); :data:`RUN_COLUMNS`; ``difference_percent`` = 100 (multibody - theory) /
    theory of the manoeuvre's ``HEADLINE`` metric (step: the steady yaw rate), ``status``,
    ``error``, ``input_hash``. Units are in the names."""
    measured, theory = [], []
    for cls in shapes:
        for name in [*cls.METRICS, *cls.SWEEP_FLAGS]:
            if name not in measured:
                measured.append(name)
        for name in cls.METRICS:
            if f"theory_{name}" not in theory:
                theory.append(f"theory_{name}")
    return [*CAR_COLUMNS, *measured, *theory, *RUN_COLUMNS, *TAIL_COLUMNS]


# --- the grid -----------------------------------------------------------------------------------

def parse_vary(text: str) -> tuple[str, list]:
    """``table.key=START:STOP:COUNT`` (evenly spaced, ends included) or ``table.key=v1,v2,...``.

    Values are read like ``--set`` values (TOML, a bare word is a string).

    >>> parse_vary("vehicle.cog_to_front_axle=1.0:1.2:3")
    ('vehicle.cog_to_front_axle', [1.0, 1.1, 1.2])
    >>> parse_vary("speed.mode=drive,constant")
    ('speed.mode', ['drive', 'constant'])
    """
    key, sep, spec = text.partition("=")
    key = key.strip()
    if not sep or not key or not spec.strip():
        raise SweepDefinitionError("expected --vary table.key=START:STOP:COUNT or table.key=v1,v2,...",
                            key="--vary", value=text)
    if ":" in spec:
        parts = spec.split(":")
        try:
            start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
            if len(parts) != 3 or count < 1 or not (math.isfinite(start) and math.isfinite(stop)):
                raise ValueError
        except (ValueError, IndexError):
            raise SweepDefinitionError("expected START:STOP:COUNT with finite numbers and COUNT >= 1",
                                key="--vary", value=text) from None
        if count == 1 and start != stop:
            raise SweepDefinitionError("COUNT = 1 with START != STOP; give one value or COUNT >= 2",
                                key="--vary", value=text)
        if count > MAX_POINTS:
            raise SweepDefinitionError(f"COUNT above {MAX_POINTS}", key="--vary", value=text)
        return key, [float(f"{v:.12g}") for v in np.linspace(start, stop, count)]
    values = [parse_override(f"{key}={item}")[1] for item in spec.split(",")]
    if len({json.dumps(v) for v in values}) < len(values):
        raise SweepDefinitionError("a value is given twice", key="--vary", value=text)
    return key, values


def _plain(value):
    """numpy scalars as Python numbers (they pickle, hash and print as plain values)."""
    return value.item() if isinstance(value, np.generic) else value


def grid(variations: Mapping[str, Sequence]) -> list[dict[str, Any]]:
    """The full grid of the varied keys, the last key varying fastest."""
    keys = list(variations)
    size = math.prod(len(v) for v in variations.values())
    if size > MAX_POINTS:
        raise SweepDefinitionError(f"the grid has {size} points, more than {MAX_POINTS}", key="--vary",
                            value=" x ".join(str(len(v)) for v in variations.values()))
    return [dict(zip(keys, map(_plain, values))) for values in itertools.product(*variations.values())]


def input_hash(mapping: Mapping[str, Any]) -> str:
    """Identity of a point: a hash of its complete scenario (file keys and units)."""
    return hashlib.sha256(json.dumps(mapping, sort_keys=True).encode()).hexdigest()[:16]


def prepare(base: Scenario, variations: Mapping[str, Sequence]) -> list[dict[str, Any]]:
    """Every point validated before any run: a list of {"point", "overrides", "hash",
    "shape"} (``shape``: the point's manoeuvre class).

    Raises
    ------
    ScenarioError
        For the first point whose overrides are not a valid scenario, naming the point.
    """
    if not variations:
        raise SweepDefinitionError("nothing to vary; give at least one --vary table.key=...")
    points = []
    base_mapping = base.to_mapping()
    for index, overrides in enumerate(grid(variations)):
        try:
            scenario = scenario_from_mapping(merge_overrides(base_mapping, overrides))
        except ScenarioError as error:
            raise ScenarioError(f"{error.reason} (sweep point {index})", key=error.key,
                                value=error.value) from None
        points.append({"point": index, "overrides": overrides,
                       "hash": input_hash(scenario.to_mapping()), "shape": type(scenario.steer)})
    return points


def shapes_of(points: Sequence[Mapping[str, Any]]) -> list[type]:
    """The manoeuvre classes of a grid's points, in first-seen order."""
    return list(dict.fromkeys(point["shape"] for point in points))


def load_sweep(path: str | pathlib.Path) -> tuple[Scenario, dict[str, list], dict[str, float]]:
    """A sweep definition file -> (base scenario, variations, marks).

    TOML with ``scenario`` (a scenario file, relative to this one), ``[vary]`` (each key a
    list of values or ``{start, stop, count}``), optional ``[set]`` (overrides of the base)
    and ``[marks]`` (labelled values of the first varied key, drawn on the curves).
    """
    from ..scenario import load_scenario, tomllib
    path = pathlib.Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SweepDefinitionError("no such sweep file", source=str(path)) from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as error:
        raise SweepDefinitionError(f"cannot read the sweep file ({error})", source=str(path)) from None
    unknown = set(data) - {"scenario", "vary", "set", "marks"}
    if unknown or "scenario" not in data or not isinstance(data.get("vary"), dict):
        raise SweepDefinitionError("expected scenario = FILE, [vary] and optional [set], [marks]",
                            key=", ".join(sorted(unknown)) or "vary", value=None, source=str(path))
    base = load_scenario(path.parent / data["scenario"], data.get("set", {}))
    variations = {}
    for key, spec in data["vary"].items():
        if isinstance(spec, dict):
            spec = f"{spec.get('start')}:{spec.get('stop')}:{spec.get('count')}"
        elif isinstance(spec, list):
            spec = ",".join(json.dumps(v) for v in spec)
        try:
            variations.update([parse_vary(f"{key}={spec}")])
        except SweepDefinitionError as error:
            raise error.with_source(str(path)) from None
    marks = data.get("marks", {})
    for name, value in marks.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SweepDefinitionError("expected a number (a value of the varied key)", key=f"marks.{name}",
                                value=value, source=str(path))
    return base, variations, {str(k): float(v) for k, v in marks.items()}


# --- one point ----------------------------------------------------------------------------------

def car_row(scenario: Scenario) -> dict[str, Any]:
    """The :data:`CAR_COLUMNS` of a scenario, from the linear theory's derivation table."""
    from ..theory.bicycle import characteristic_speed, yaw_equation
    from ..theory.derivation import derivation_values
    table = derivation_values(scenario)
    kind, limit = characteristic_speed(scenario)
    stable = yaw_equation(scenario).stable
    row = {name: None for name in CAR_COLUMNS}
    row.update(zeta=table["zeta"], omega_n=table["omega_n"], stable=stable,
               understeer_gradient_deg_g=table["understeer_gradient_deg_g"])
    row[f"{kind}_m_s" if kind != "neutral_steer" else "characteristic_speed_m_s"] = (
        limit if math.isfinite(limit) else None)
    if stable:
        held = scenario.steer.final_angle
        row.update(steady_yaw_gain_1_s=table["yaw_gain"],
                   r_inf_deg_s=math.degrees(table["yaw_gain"] * held) if held else None)
    return row


def evaluate(base_mapping: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Multibody and theory of one point -> one row (without ``point``; see :func:`columns`).

    The point's manoeuvre gives the metrics, of the multibody run and of its theory. Never
    raises for a failing point: the row then has ``status = "failed"`` and the error.
    """
    from ..result import SolverFailure
    from ..simulate import simulate
    scenario = scenario_from_mapping(merge_overrides(base_mapping, overrides))
    steer = scenario.steer
    row: dict[str, Any] = dict(overrides)
    row.update({name: None for name in columns([type(steer)])})
    row["input_hash"] = input_hash(scenario.to_mapping())
    try:
        row.update(car_row(scenario))
        theory = steer.metrics(steer.theory(scenario)) if row["stable"] else {}
        row.update({f"theory_{name}": theory.get(name) for name in steer.METRICS})
        try:
            result = simulate(scenario)
        except SolverFailure as failure:
            row.update(status="failed", error=str(failure))
            if failure.result is None:
                return row
            result = failure.result
        measured = steer.metrics(result)
        row.update({name: measured.get(name) for name in [*steer.METRICS, *steer.SWEEP_FLAGS]})
        row.update(final_speed_m_s=float(result["speed_m_s"][-1]),
                   spun_out=bool(result.info["spun_out"]), spin_time_s=result.info["spin_time_s"],
                   speed_force_limited=bool(result.info.get("speed_force_limited", False)))
        mine, theirs = measured.get(steer.HEADLINE), theory.get(steer.HEADLINE)
        if _number(mine) and _number(theirs):
            row["difference_percent"] = 100.0 * (mine - theirs) / theirs
        row["status"] = row["status"] or "ok"
    except Exception as error:  # a failing point is recorded, the sweep goes on
        interrupt = cause_of(error, KeyboardInterrupt)
        if interrupt is not None:  # the same kind (Ctrl-C, or the command's SIGTERM)
            raise type(interrupt)() from error
        row.update(status="failed", error=f"{type(error).__name__}: {error}".replace("\n", " "))
    return row


def _number(value) -> bool:
    """A finite, non-zero number (not a flag): fit to divide by."""
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value) and value != 0.0)


def _missing_as_none(row: dict) -> dict:
    """NaN (a metric that does not exist, e.g. no peak) as None, as the CSV reads it back."""
    return {k: None if isinstance(v, float) and math.isnan(v) else v for k, v in row.items()}


def evaluate_chunk(base_mapping: Mapping[str, Any], points: Sequence[Mapping]) -> list[dict]:
    """The executor task: evaluate several points, return their rows (with ``point``)."""
    return [_missing_as_none({"point": p["point"], **evaluate(base_mapping, p["overrides"])})
            for p in points]


def _warm() -> None:
    """Worker initializer: import Exudyn and build one model, so the first task is not slow."""
    from ..model import build_model
    build_model(Scenario())


# --- the results file ---------------------------------------------------------------------------

def header(keys: Iterable[str], shapes: Iterable[type] | None = None) -> list[str]:
    """CSV header of a sweep over ``keys`` of points with the manoeuvre classes ``shapes``
    (default: the step)."""
    if shapes is None:
        from ..manoeuvres import Step
        shapes = [Step]
    return ["point", *keys, *columns(shapes)]


def identity(base: Scenario, keys: Sequence[str], points: Sequence[Mapping[str, Any]],
             report: str | None = None) -> dict[str, Any]:
    """What makes two runs the same sweep, as the file's first line records it.

    ``base``: hash of the base scenario; ``keys``: the varied keys, in order; ``points``:
    the grid's size; ``grid``: a hash of the points' hashes (:func:`prepare`) in grid
    order, so it covers every value of every varied key (``0.7:1.5:200`` and ``0.7:1.5:50``
    are two sweeps). ``report``: present only for the sweep of a report
    (:func:`exu_bicycle.study.report.run_sweep_section`), naming its definition; the report owns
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
    :class:`~exu_bicycle.errors.SweepFileError` (nothing is overwritten or mixed; the message says how to keep
    both) — except with ``replace``, the report's own file (:func:`exu_bicycle.study.report.run_sweep_section`):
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
        if not self.path.exists() or self.path.stat().st_size == 0:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            buffer.write(f"{_MARKER}{json.dumps(self.sweep)}\n")
            writer.writerow(self.columns)
        for row in rows:
            writer.writerow([cell_text(row.get(name)) for name in self.columns])
            if row.get("status") == "ok":
                self.done.add(row["input_hash"])
        with open(self.path, "a", encoding="utf-8", newline="") as stream:
            stream.write(buffer.getvalue())
            stream.flush()
            os.fsync(stream.fileno())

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


# --- running ------------------------------------------------------------------------------------

def _chunks(items: list, size: int) -> list[list]:
    return [items[i:i + size] for i in range(0, len(items), size)]


def as_scenario(scenario: Scenario | str | os.PathLike) -> Scenario:
    """A Scenario as it is, a path (str or path-like) read with :func:`exu_bicycle.load_scenario`."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, os.PathLike)):
        from ..scenario import load_scenario
        return load_scenario(scenario)
    raise TypeError(f"expected a Scenario or a scenario file path, not {type(scenario).__name__}")


def run_sweep(base: Scenario | str | os.PathLike, variations: Mapping[str, Sequence], executor=None,
              path: str | pathlib.Path | None = None, progress: bool = False,
              chunk_size: int | None = None, workers: int = 1,
              timeout: float | None = None, report: str | None = None) -> list[dict[str, Any]]:
    """Run a sweep and return every row of the grid, in grid order.

    Parameters
    ----------
    base : Scenario, or a scenario file path (as for :func:`exu_bicycle.load_scenario`)
    variations : mapping of dotted key -> sequence of values
        File keys and units, as for ``--set``.
    executor : concurrent.futures.Executor, optional
        Where the points run; None: in this process, one after another.
    path : path, optional
        Sweep CSV (:class:`SweepFile`): rows are appended as chunks finish; points already
        done in it are not run again and their rows are read back from it.
    progress : bool
        Show a tqdm bar (points done, rate, ETA).
    chunk_size : int, optional
        Points per task; default about eight tasks per worker, at most 32 points each.
    workers : int
        Worker count, for the default chunk size.
    timeout : float, optional
        Give up (TimeoutError) when no task has finished for this many seconds: guards
        against a cluster whose workers cannot run the task or have stopped.
    report : str, optional
        The name of the report sweep that owns ``path``: a file of an earlier report sweep
        there is replaced rather than refused (:class:`SweepFile`, ``replace``).

    Raises
    ------
    ScenarioError
        A point is not a valid scenario; ``path`` holds another sweep or another run is
        writing it (nothing is run or written).

    A worker process that dies (``BrokenProcessPool``) fails the points it still had; they
    are recorded as failed and run again on resume. An interrupt (KeyboardInterrupt)
    cancels the tasks not started and propagates; finished chunks are in the file.
    """
    base = as_scenario(base)
    points = prepare(base, variations)
    keys = list(variations)
    store = (SweepFile(pathlib.Path(path), header(keys, shapes_of(points)),
                       identity(base, keys, points, report),
                       replace=report is not None)
             if path is not None else None)
    with store.locked() if store is not None else contextlib.nullcontext():
        rows = _run(points, base.to_mapping(), store, executor, progress, chunk_size, workers,
                    timeout)
        if store is not None and len(rows) < len(points):
            fresh = {row["input_hash"] for row in rows}
            with warnings.catch_warnings():  # the rows that do not parse were named on reading
                warnings.simplefilter("ignore", SweepWarning)
                rows += [row for row in read_sweep(store.path)
                         if row["input_hash"] not in fresh and row["input_hash"] in store.done]
    index = {p["hash"]: p["point"] for p in points}
    rows = [{**row, "point": index[row["input_hash"]]} for row in rows if row["input_hash"] in index]
    return sorted(rows, key=lambda row: row["point"])


def _run(points, base_mapping, store, executor, progress, chunk_size, workers, timeout) -> list:
    """Evaluate the points not yet done; append each finished chunk; return the new rows."""
    from tqdm import tqdm
    todo = [p for p in points if store is None or p["hash"] not in store.done]
    size = chunk_size or max(1, min(32, math.ceil(len(todo) / (8 * max(1, workers)))))
    rows: list[dict[str, Any]] = []
    with tqdm(total=len(points), initial=len(points) - len(todo), unit="run",
              disable=not progress, dynamic_ncols=True) as bar:
        def finished(chunk_rows):
            rows.extend(chunk_rows)
            if store is not None:
                store.append(chunk_rows)
            bar.update(len(chunk_rows))
        if executor is None:
            for chunk in _chunks(todo, size):
                finished(evaluate_chunk(base_mapping, chunk))
            return rows
        pending = {executor.submit(evaluate_chunk, base_mapping, chunk): chunk
                   for chunk in _chunks(todo, size)}
        try:
            while pending:
                done, _ = concurrent.futures.wait(pending, timeout=timeout,
                                                  return_when=concurrent.futures.FIRST_COMPLETED)
                if not done:
                    outstanding = sum(len(chunk) for chunk in pending.values())
                    raise TimeoutError(f"no task finished within --timeout {timeout:g} s; "
                                       f"{outstanding} points outstanding (rerun to resume)")
                for future in done:
                    chunk = pending.pop(future)
                    try:
                        finished(future.result())
                    except concurrent.futures.process.BrokenProcessPool as error:
                        finished([_failed_row(p, f"worker process died ({error})")
                                  for p in chunk])
        except BaseException:
            for future in pending:
                future.cancel()
            raise
    return rows


def _failed_row(point, message: str) -> dict[str, Any]:
    row = {"point": point["point"], **point["overrides"],
           **{name: None for name in columns([point["shape"]])}}
    row.update(status="failed", error=message, input_hash=point["hash"])
    return row


def sweep(scenario: Scenario | str | os.PathLike, variations: Mapping[str, Sequence],
          executor=None, **options) -> list[dict[str, Any]]:
    """Run a parameter study: ``exu_bicycle.sweep(scenario, {key: values}, executor=None)``.

    ``scenario`` is a Scenario or a scenario file path (anything
    :func:`exu_bicycle.load_scenario` reads). Returns the table as a list of dicts, one per
    grid point in grid order (keys: ``point``, the varied keys, :func:`columns`). Options
    as :func:`run_sweep`.

    >>> import exu_bicycle                                              # doctest: +SKIP
    >>> rows = exu_bicycle.sweep("scenarios/baseline.toml",
    ...                          {"vehicle.cog_to_front_axle": [0.9, 1.15, 1.27]})
    """
    return run_sweep(scenario, variations, executor=executor, **options)
