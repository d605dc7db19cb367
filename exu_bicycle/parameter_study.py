"""Parameter studies: a grid of scenario overrides, run on any ``concurrent.futures.Executor``.

Each point of the grid is one scenario (the base with the point's overrides, validated
before anything runs). For each point the multibody model and the linear theory run and
one row of numbers comes back (:data:`COLUMNS`). Rows are appended to a CSV as chunks of
points finish, so an interrupted sweep keeps every finished point, and a rerun with the
same inputs skips them: a point is identified by a hash of its complete scenario.

The seam is a ``concurrent.futures.Executor``: ``None`` runs in this process, a
``ProcessPoolExecutor`` on the cores of one machine, ``mpi4py.futures.MPIPoolExecutor``
over MPI ranks and ``distributed.Client.get_executor()`` on a Dask cluster
(:mod:`exu_bicycle.executors` builds them). The task, :func:`evaluate_chunk`, is a
top-level function that takes only plain data and builds its own models, so it pickles
and runs anywhere the package is installed.
"""
from __future__ import annotations

import concurrent.futures
import csv
import hashlib
import io
import itertools
import json
import math
import os
import pathlib
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from .parameters import Scenario, ScenarioError
from .scenario import merge_overrides, parse_override, scenario_from_mapping

THEORY_COLUMNS = ["zeta", "omega_n", "r_inf_deg_s", "understeer_gradient_deg_g",
                  "characteristic_speed_m_s", "critical_speed_m_s", "stable",
                  "theory_yaw_gain_1_s", "theory_overshoot_percent", "theory_response_time_s"]
MULTIBODY_COLUMNS = ["steady_yaw_rate_deg_s", "peak_yaw_rate_deg_s", "overshoot_percent",
                     "response_time_s", "yaw_gain_1_s", "final_speed_m_s", "settled", "spun_out",
                     "spin_time_s"]
COLUMNS = [*THEORY_COLUMNS, *MULTIBODY_COLUMNS, "steady_difference_percent", "status", "error",
           "input_hash"]
"""Row columns after ``point`` and the varied keys. Units are in the names (ω_n in rad/s,
ζ and booleans unitless). Theory: the derivation table's values, ``theory_yaw_gain_1_s`` the
analytic steady gain r∞/δ, overshoot and response time from the closed-form run; all empty
past the critical speed (``stable`` false). Multibody: the step metrics of
:mod:`exu_bicycle.metrics` (steady = mean of the last 0.5 s, ``settled`` says if it had).
``steady_difference_percent`` = 100 (multibody - theory) / theory of the steady yaw rates,
both taken the same way from their runs."""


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
        raise ScenarioError("expected --vary table.key=START:STOP:COUNT or table.key=v1,v2,...",
                            key="--vary", value=text)
    if ":" in spec:
        parts = spec.split(":")
        try:
            start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
            if len(parts) != 3 or count < 1 or not (math.isfinite(start) and math.isfinite(stop)):
                raise ValueError
        except (ValueError, IndexError):
            raise ScenarioError("expected START:STOP:COUNT with finite numbers and COUNT >= 1",
                                key="--vary", value=text) from None
        return key, [float(f"{v:.12g}") for v in np.linspace(start, stop, count)]
    return key, [parse_override(f"{key}={item}")[1] for item in spec.split(",")]


def grid(variations: Mapping[str, Sequence]) -> list[dict[str, Any]]:
    """The full grid of the varied keys, the last key varying fastest."""
    keys = list(variations)
    return [dict(zip(keys, values)) for values in itertools.product(*variations.values())]


def input_hash(mapping: Mapping[str, Any]) -> str:
    """Identity of a point: a hash of its complete scenario (file keys and units)."""
    return hashlib.sha256(json.dumps(mapping, sort_keys=True).encode()).hexdigest()[:16]


def prepare(base: Scenario, variations: Mapping[str, Sequence]) -> list[dict[str, Any]]:
    """Every point validated before any run: a list of {"point", "overrides", "hash"}.

    Raises
    ------
    ScenarioError
        For the first point whose overrides are not a valid scenario, naming the point.
    """
    if not variations:
        raise ScenarioError("nothing to vary; give at least one --vary table.key=...")
    points = []
    base_mapping = base.to_mapping()
    for index, overrides in enumerate(grid(variations)):
        try:
            scenario = scenario_from_mapping(merge_overrides(base_mapping, overrides))
        except ScenarioError as error:
            raise ScenarioError(f"{error.reason} (sweep point {index})", key=error.key,
                                value=error.value) from None
        points.append({"point": index, "overrides": overrides,
                       "hash": input_hash(scenario.to_mapping())})
    return points


def load_sweep(path: str | pathlib.Path) -> tuple[Scenario, dict[str, list], dict[str, float]]:
    """A sweep definition file -> (base scenario, variations, marks).

    TOML with ``scenario`` (a scenario file, relative to this one), ``[vary]`` (each key a
    list of values or ``{start, stop, count}``), optional ``[set]`` (overrides of the base)
    and ``[marks]`` (labelled values of the first varied key, drawn on the curves).
    """
    from .scenario import load_scenario, tomllib
    path = pathlib.Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ScenarioError("no such sweep file", source=str(path)) from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as error:
        raise ScenarioError(f"cannot read the sweep file ({error})", source=str(path)) from None
    unknown = set(data) - {"scenario", "vary", "set", "marks"}
    if unknown or "scenario" not in data or not isinstance(data.get("vary"), dict):
        raise ScenarioError("expected scenario = FILE, [vary] and optional [set], [marks]",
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
        except ScenarioError as error:
            raise error.with_source(str(path)) from None
    return base, variations, {str(k): float(v) for k, v in data.get("marks", {}).items()}


# --- one point ----------------------------------------------------------------------------------

def evaluate(base_mapping: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Multibody and theory of one point -> one row (without ``point``; see :data:`COLUMNS`).

    Never raises for a failing point: the row then has ``status = "failed"`` and the error.
    """
    from .linear import characteristic_speed, derivation, simulate_linear, yaw_equation
    from .metrics import step_metrics
    from .result import SolverFailure
    from .simulate import simulate
    scenario = scenario_from_mapping(merge_overrides(base_mapping, overrides))
    row: dict[str, Any] = dict(overrides)
    row.update({name: None for name in COLUMNS})
    row["input_hash"] = input_hash(scenario.to_mapping())
    try:
        table = {r.symbol: r.value for r in derivation(scenario)}
        kind, limit = characteristic_speed(scenario)
        stable = yaw_equation(scenario).stable
        row.update(zeta=table["zeta"], omega_n=table["omega_n"], stable=stable,
                   understeer_gradient_deg_g=table["understeer_gradient_deg_g"])
        row[f"{kind}_m_s" if kind != "neutral_steer" else "characteristic_speed_m_s"] = (
            limit if math.isfinite(limit) else None)
        theory = step_metrics(simulate_linear(scenario)) if stable else None
        if theory is not None:  # past the critical speed the theory has no steady state
            row.update(r_inf_deg_s=math.degrees(table["r_inf"]),
                       theory_yaw_gain_1_s=table["yaw_gain"],
                       theory_overshoot_percent=theory.overshoot_percent,
                       theory_response_time_s=theory.response_time_s)
        try:
            result = simulate(scenario)
        except SolverFailure as failure:
            row.update(status="failed", error=str(failure))
            if failure.result is None:
                return row
            result = failure.result
        m = step_metrics(result)
        row.update(steady_yaw_rate_deg_s=m.steady_yaw_rate_deg_s,
                   peak_yaw_rate_deg_s=m.peak_yaw_rate_deg_s, overshoot_percent=m.overshoot_percent,
                   response_time_s=m.response_time_s, yaw_gain_1_s=m.yaw_gain_1_s,
                   final_speed_m_s=float(result["speed_m_s"][-1]), settled=m.settled,
                   spun_out=bool(result.info["spun_out"]), spin_time_s=result.info["spin_time_s"])
        if theory is not None and theory.steady_yaw_rate_deg_s:
            theory_steady = theory.steady_yaw_rate_deg_s
            row["steady_difference_percent"] = 100.0 * (m.steady_yaw_rate_deg_s - theory_steady) / theory_steady
        row["status"] = row["status"] or "ok"
    except Exception as error:  # a failing point is recorded, the sweep goes on
        row.update(status="failed", error=f"{type(error).__name__}: {error}".replace("\n", " "))
    return row


def _missing_as_none(row: dict) -> dict:
    """NaN (a metric that does not exist, e.g. no peak) as None, as the CSV reads it back."""
    return {k: None if isinstance(v, float) and math.isnan(v) else v for k, v in row.items()}


def evaluate_chunk(base_mapping: Mapping[str, Any], points: Sequence[Mapping]) -> list[dict]:
    """The executor task: evaluate several points, return their rows (with ``point``)."""
    return [_missing_as_none({"point": p["point"], **evaluate(base_mapping, p["overrides"])})
            for p in points]


def _warm() -> None:
    """Worker initializer: import Exudyn and build one model, so the first task is not slow."""
    from .model import build_model
    build_model(Scenario())


# --- the results file ---------------------------------------------------------------------------

def header(keys: Iterable[str]) -> list[str]:
    """CSV header of a sweep over ``keys``."""
    return ["point", *keys, *COLUMNS]


def _text(value) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


class SweepFile:
    """The ``<name>_sweep.csv`` of a sweep: read once for resuming, then appended to.

    Parameters
    ----------
    path : pathlib.Path
    columns : list of str
        The expected header. An existing file with another header is an error (it belongs
        to another sweep; nothing is overwritten).
    """

    def __init__(self, path: pathlib.Path, columns: list[str]):
        self.path, self.columns = pathlib.Path(path), columns
        self.done: set[str] = set()
        if self.path.exists():
            self._read_existing()

    def _read_existing(self) -> None:
        text = self.path.read_text(encoding="utf-8")
        if text and not text.endswith("\n"):  # interrupted mid-row: drop the partial row
            text = text[: text.rfind("\n") + 1]
            self.path.write_text(text, encoding="utf-8")
        lines = [line for line in text.splitlines() if not line.startswith("#")]
        if not lines:
            return
        found = next(csv.reader([lines[0]]))
        if found != self.columns:
            raise ScenarioError("exists with other columns (another sweep); choose another --out "
                                "or remove it", key="sweep file", value=str(self.path))
        position = self.columns.index("input_hash")
        for row in csv.reader(lines[1:]):
            if len(row) == len(self.columns):
                self.done.add(row[position])

    def append(self, rows: Iterable[Mapping[str, Any]]) -> None:
        """Append rows (one write, flushed), writing the header first if the file is new."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        new = not self.path.exists() or self.path.stat().st_size == 0
        if new:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            writer.writerow(self.columns)
        for row in rows:
            writer.writerow([_text(row.get(name)) for name in self.columns])
            self.done.add(row["input_hash"])
        with open(self.path, "a", encoding="utf-8", newline="") as stream:
            stream.write(buffer.getvalue())
            stream.flush()
            os.fsync(stream.fileno())


def read_sweep(path: str | pathlib.Path) -> list[dict[str, Any]]:
    """Rows of a sweep CSV, numbers as floats, booleans as bool, empty fields as None,
    in grid order."""
    def value(text):
        if text == "":
            return None
        if text in ("True", "False"):
            return text == "True"
        try:
            return float(text)
        except ValueError:
            return text
    with open(path, encoding="utf-8", newline="") as stream:
        rows = [{k: value(v) for k, v in row.items()}
                for row in csv.DictReader(line for line in stream if not line.startswith("#"))]
    for row in rows:
        row["point"] = int(row["point"])
    return sorted(rows, key=lambda row: row["point"])


# --- running ------------------------------------------------------------------------------------

def _chunks(items: list, size: int) -> list[list]:
    return [items[i:i + size] for i in range(0, len(items), size)]


def run_sweep(base: Scenario, variations: Mapping[str, Sequence], executor=None,
              path: str | pathlib.Path | None = None, progress: bool = False,
              chunk_size: int | None = None, workers: int = 1,
              timeout: float | None = None) -> list[dict[str, Any]]:
    """Run a sweep and return every row of the grid, in grid order.

    Parameters
    ----------
    base : Scenario
    variations : mapping of dotted key -> sequence of values
        File keys and units, as for ``--set``.
    executor : concurrent.futures.Executor, optional
        Where the points run; None: in this process, one after another.
    path : path, optional
        Sweep CSV: rows are appended as chunks finish and points already in it (same
        complete scenario) are not run again; their rows are read back from it.
    progress : bool
        Show a tqdm bar (points done, rate, ETA).
    chunk_size : int, optional
        Points per task; default about eight tasks per worker, at most 32 points each.
    workers : int
        Worker count, for the default chunk size.
    timeout : float, optional
        Seconds to wait for any one task before giving up (TimeoutError); guards against
        a cluster whose workers cannot run the task.
    """
    points = prepare(base, variations)
    keys = list(variations)
    store = SweepFile(pathlib.Path(path), header(keys)) if path is not None else None
    todo = [p for p in points if store is None or p["hash"] not in store.done]
    size = chunk_size or max(1, min(32, math.ceil(len(todo) / (8 * max(1, workers)))))
    base_mapping = base.to_mapping()
    rows: list[dict[str, Any]] = []
    from tqdm import tqdm
    with tqdm(total=len(points), initial=len(points) - len(todo), unit="run", disable=not progress,
              dynamic_ncols=True) as bar:
        def finished(chunk_rows):
            rows.extend(chunk_rows)
            if store is not None:
                store.append(chunk_rows)
            bar.update(len(chunk_rows))
        if executor is None:
            for chunk in _chunks(todo, size):
                finished(evaluate_chunk(base_mapping, chunk))
        else:
            futures = [executor.submit(evaluate_chunk, base_mapping, chunk)
                       for chunk in _chunks(todo, size)]
            try:
                for future in concurrent.futures.as_completed(futures, timeout=None if timeout is None
                                                              else timeout * len(futures)):
                    finished(future.result(timeout=timeout))
            except BaseException:
                for future in futures:
                    future.cancel()
                raise
    if store is not None and len(rows) < len(points):
        done_rows = {row["input_hash"]: row for row in read_sweep(store.path)}
        fresh = {row["input_hash"] for row in rows}
        rows += [done_rows[p["hash"]] for p in points if p["hash"] not in fresh and p["hash"] in done_rows]
    order = {p["hash"]: p["point"] for p in points}
    return sorted(rows, key=lambda row: order.get(row["input_hash"], row["point"]))


def sweep(scenario: Scenario, variations: Mapping[str, Sequence], executor=None,
          **options) -> list[dict[str, Any]]:
    """Run a parameter study: ``exu_bicycle.sweep(scenario, {key: values}, executor=None)``.

    Returns the table as a list of dicts, one per grid point in grid order (keys:
    ``point``, the varied keys, :data:`COLUMNS`). Options as :func:`run_sweep`.

    >>> import exu_bicycle                                              # doctest: +SKIP
    >>> rows = exu_bicycle.sweep(exu_bicycle.Scenario(),
    ...                          {"vehicle.cog_to_front_axle": [0.9, 1.15, 1.27]})
    """
    return run_sweep(scenario, variations, executor=executor, **options)
