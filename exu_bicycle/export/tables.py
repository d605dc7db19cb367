"""CSV files: a Result's columns with its metadata (:func:`write_csv`, :func:`read_csv`), any
equal-length numeric columns (:func:`write_columns`) and small tables of text and numbers
(:func:`write_table`), and a path the driver follows (:func:`write_path_csv`), each written
atomically (:mod:`.atomic`).

Layout::

    # exu_bicycle result          <- lines starting with '#': metadata, "# key: JSON value"
    # scenario: {...}
    time_s,steer_deg,...          <- header: column names with units in the name
    0.0,0.0,...                   <- one row per sample, shortest exact float text
"""
from __future__ import annotations

import csv
import datetime
import io
import json
import pathlib
from typing import Any

import numpy as np

from .._version import __version__
from ..parameters import scenario_from_mapping
from ..result import ALL_COLUMNS, Result
from .atomic import write_text


def _metadata(result: Result) -> dict[str, Any]:
    meta = {"scenario_name": result.scenario.name,
            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "exu_bicycle_version": __version__}
    meta.update(result.info)
    meta["units"] = {name: ALL_COLUMNS[name][0] for name in result.columns
                     if name in ALL_COLUMNS}
    meta["scenario"] = result.scenario.to_mapping()
    return meta


def write_csv(result: Result, path: str | pathlib.Path) -> pathlib.Path:
    """Write a Result as CSV: ``# key: value`` metadata lines, header, one row per sample."""
    return write_text(path, csv_text(result))


def csv_text(result: Result) -> str:
    """The text of :func:`write_csv`."""
    return columns_text(result.columns, "exu_bicycle result", _metadata(result))


def write_columns(path: str | pathlib.Path, columns: dict[str, Any], title: str,
                  metadata: dict[str, Any]) -> pathlib.Path:
    """Write equal-length numeric columns as CSV: ``# title``, ``# key: JSON`` metadata lines,
    a header of column names (units in the names), one row per sample in shortest exact form.
    """
    return write_text(path, columns_text(columns, title, metadata))


def columns_text(columns: dict[str, Any], title: str, metadata: dict[str, Any]) -> str:
    """The text of :func:`write_columns`."""
    buffer = io.StringIO()
    buffer.write(f"# {title}\n")
    for key, value in metadata.items():
        buffer.write(f"# {key}: {json.dumps(value, default=str)}\n")
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(list(columns))
    table = np.column_stack([np.asarray(v, dtype=float) for v in columns.values()])
    writer.writerows([[repr(float(x)) for x in row] for row in table])
    return buffer.getvalue()


def read_csv(path: str | pathlib.Path) -> Result:
    """Read a CSV written by :func:`write_csv` back into a Result."""
    meta: dict[str, Any] = {}
    rows = []
    with open(path, encoding="utf-8", newline="") as stream:
        for line in stream:
            if line.startswith("#"):
                key, sep, value = line[1:].strip().partition(": ")
                if sep:
                    meta[key] = json.loads(value)
            else:
                rows.append(line)
    reader = csv.reader(rows)
    names = next(reader)
    data = np.array([[float(x) for x in row] for row in reader], dtype=float).reshape(-1, len(names))
    columns = {name: data[:, i] for i, name in enumerate(names)}
    scenario = scenario_from_mapping(meta.pop("scenario"))
    info = {k: v for k, v in meta.items() if k not in ("units", "scenario_name", "created")}
    return Result(columns=columns, scenario=scenario, info=info)


def cell_text(value) -> str:
    """A CSV field: floats in shortest exact form, None and NaN empty, anything else str()."""
    if value is None or (isinstance(value, (float, np.floating)) and np.isnan(value)):
        return ""
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)


def write_table(path: str | pathlib.Path, header: list[str], rows, comments=()) -> pathlib.Path:
    """Write a small CSV table: optional ``# comment`` lines, a header, rows (:func:`cell_text`)."""
    buffer = io.StringIO()
    for comment in comments:
        buffer.write(f"# {comment}\n")
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows([[cell_text(v) for v in row] for row in rows])
    return write_text(path, buffer.getvalue())


def write_path_csv(target, points: np.ndarray, comment: str = "") -> pathlib.Path:
    """Write (n, 2) points as a path CSV (``x_m, y_m``) that ``steer.file`` reads back
    (:func:`exu_bicycle.manoeuvres.path.read_path_file`)."""
    lines = ([f"# {comment}"] if comment else []) + ["x_m,y_m"]
    lines += [f"{x:.6f},{y:.6f}" for x, y in np.asarray(points, dtype=float)]
    return write_text(pathlib.Path(target), "\n".join(lines) + "\n")
