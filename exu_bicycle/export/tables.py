"""Result files: CSV and the ADAMS PostProcessor "Export > Spreadsheet" text layout.

Both are written to a temporary file beside the target and renamed into place, so a
failed write never leaves half a file; :func:`write_texts` does it for several files
together (a run's CSV and ``.tab``: both or neither). A file that cannot be written raises
:class:`OutputError`, one line naming it.

CSV layout::

    # exu_bicycle result          <- lines starting with '#': metadata, "# key: JSON value"
    # scenario: {...}
    time_s,steer_deg,...          <- header: column names with units in the name
    0.0,0.0,...                   <- one row per sample, shortest exact float text

ADAMS-style layout (``.tab``)::

    "Model:      .BICYCLE_CRITICAL"                   <- quoted header lines
    "Analysis:   Last_Run"
    "Created:    2026-12-14 05:00:00 UTC"
    ...
    "Result set: .BICYCLE_CRITICAL.Last_Run"          <- result-set block: one quoted line
    "  .BICYCLE_CRITICAL.Last_Run.yaw_rate.Q  [deg/s]  yaw rate r ..."   per column
    ""
    .BICYCLE_CRITICAL.Last_Run.time.Q<TAB>.BICYCLE_CRITICAL.Last_Run.steer_angle.Q<TAB>...
    0.000000e+00<TAB>0.000000e+00<TAB>...             <- data: every line starting with a number

Column names are ``.MODEL.ANALYSIS.RESULT.COMPONENT``, the way Adams names request
components; the model is ``BICYCLE_<SCENARIO NAME>`` as in the study's files.
"""
from __future__ import annotations

import csv
import datetime
import errno
import io
import json
import os
import pathlib
import re
import shutil
from typing import Any

import numpy as np

from .._version import __version__
from ..errors import OutputError
from ..result import COLUMNS, Result

ANALYSIS = "Last_Run"

#: project column -> (Adams result name, component)
ADAMS_NAMES: dict[str, tuple[str, str]] = {
    "time_s": ("time", "Q"),
    "steer_deg": ("steer_angle", "Q"),
    "yaw_rate_deg_s": ("yaw_rate", "Q"),
    "speed_m_s": ("cm_speed", "Q"),
    "forward_speed_m_s": ("cm_velocity_body", "X"),
    "lateral_speed_m_s": ("cm_velocity_body", "Y"),
    "lateral_acceleration_m_s2": ("cm_acceleration_body", "Y"),
    "sideslip_deg": ("sideslip_angle", "Q"),
    "x_m": ("cm_position", "X"),
    "y_m": ("cm_position", "Y"),
    "heading_deg": ("yaw_angle", "Q"),
    "slip_angle_front_deg": ("slip_angle", "FRONT"),
    "slip_angle_rear_deg": ("slip_angle", "REAR"),
    "lateral_force_front_N": ("LAT_F_LEAD_TYRE", "Q"),
    "lateral_force_rear_N": ("LAT_F_REAR_TYRE", "Q"),
    "steering_wheel_deg": ("steering_wheel_angle", "Q"),
}
_UNIT_SUFFIX = re.compile(r"_(s|deg|deg_s|m_s|m_s2|m|N|percent|1_s)$")


def adams_model_name(scenario_name: str) -> str:
    """``critical`` -> ``BICYCLE_CRITICAL`` (the study's file names)."""
    return "BICYCLE_" + re.sub(r"[^A-Za-z0-9]", "_", scenario_name).upper()


def _adams_result(column: str) -> tuple[str, str]:
    return ADAMS_NAMES.get(column, (_UNIT_SUFFIX.sub("", column), "Q"))


def check_target(path: pathlib.Path) -> pathlib.Path:
    """Raise :class:`OutputError` if something other than a regular file (a directory, a
    device) is in the place of an output file; return the path."""
    path = pathlib.Path(path)
    if path.exists() and not path.is_file():
        if path.is_dir():
            raise OutputError(path, "Is a directory", errno.EISDIR)
        raise OutputError(path, "not a regular file", errno.EEXIST)
    return path


def write_text(path: pathlib.Path, text: str) -> pathlib.Path:
    """Write one text file atomically (see :func:`write_texts`)."""
    return write_texts({path: text})[0]


def write_texts(texts: dict[pathlib.Path, str]) -> list[pathlib.Path]:
    """Write several text files (UTF-8) so that all of them are replaced or none is.

    Each is written to a temporary file beside its target; only when every temporary is
    complete are they renamed into place, each old file kept aside (a hard link, else a copy)
    until all renames succeeded. If anything fails, the new files are removed, the old ones
    put back and the temporaries deleted.

    Raises
    ------
    OutputError
        A target cannot be written (checked first: an existing target that is not a regular
        file, e.g. a directory), naming it.
    """
    paths = [pathlib.Path(p) for p in texts]
    for path in paths:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise OutputError.from_os_error(error, path.parent) from None
        check_target(path)
    temporaries = {path: path.with_name(f".{path.name}.{os.getpid()}.tmp") for path in paths}
    kept: dict[pathlib.Path, pathlib.Path] = {}
    placed: list[pathlib.Path] = []
    current = paths[0] if paths else None
    try:
        for (path, temporary), text in zip(temporaries.items(), texts.values()):
            current = path
            temporary.write_text(text, encoding="utf-8", newline="")
        for path, temporary in temporaries.items():
            current = path
            if path.exists():
                kept[path] = _keep_aside(path)
            os.replace(temporary, path)
            placed.append(path)
    except BaseException as error:
        for path in placed:  # back to the old state: each new file out, its old one back in
            if path in kept:
                _quietly(os.replace, kept.pop(path), path)
            else:
                _quietly(path.unlink, missing_ok=True)
        for old in kept.values():  # not replaced: the old file is still in place
            _quietly(old.unlink, missing_ok=True)
        for temporary in temporaries.values():
            _quietly(temporary.unlink, missing_ok=True)
        if isinstance(error, OSError):
            raise OutputError.from_os_error(error, current) from None
        raise
    for old in kept.values():
        _quietly(old.unlink, missing_ok=True)
    return paths


def _keep_aside(path: pathlib.Path) -> pathlib.Path:
    """A second name for an existing file (hard link; a copy where links are not allowed)."""
    old = path.with_name(f".{path.name}.{os.getpid()}.old")
    old.unlink(missing_ok=True)
    try:
        os.link(path, old)
    except OSError:
        shutil.copy2(path, old)
    return old


def _quietly(action, *args, **kwargs) -> None:
    """Best-effort clean-up: an error here must not hide the one being reported."""
    try:
        action(*args, **kwargs)
    except OSError:
        pass


def _metadata(result: Result) -> dict[str, Any]:
    meta = {"scenario_name": result.scenario.name,
            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "exu_bicycle_version": __version__}
    meta.update(result.info)
    meta["units"] = {name: COLUMNS[name][0] for name in result.columns if name in COLUMNS}
    meta["scenario"] = result.scenario.to_mapping()
    return meta


def write_csv(result: Result, path: str | pathlib.Path) -> pathlib.Path:
    """Write a Result as CSV: ``# key: value`` metadata lines, header, one row per sample."""
    return write_text(pathlib.Path(path), csv_text(result))


def csv_text(result: Result) -> str:
    """The text of :func:`write_csv`."""
    return columns_text(result.columns, "exu_bicycle result", _metadata(result))


def write_result_files(result: Result, csv_path: str | pathlib.Path,
                       adams_path: str | pathlib.Path) -> tuple[pathlib.Path, pathlib.Path]:
    """A run's CSV and ADAMS-style file, written together: both or neither
    (:func:`write_texts`)."""
    csv_path, adams_path = pathlib.Path(csv_path), pathlib.Path(adams_path)
    write_texts({csv_path: csv_text(result), adams_path: adams_text(result)})
    return csv_path, adams_path


def write_columns(path: str | pathlib.Path, columns: dict[str, Any], title: str,
                  metadata: dict[str, Any]) -> pathlib.Path:
    """Write equal-length numeric columns as CSV: ``# title``, ``# key: JSON`` metadata lines,
    a header of column names (units in the names), one row per sample in shortest exact form.
    """
    return write_text(pathlib.Path(path), columns_text(columns, title, metadata))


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
    from ..scenario import scenario_from_mapping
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


def write_adams(result: Result, path: str | pathlib.Path) -> pathlib.Path:
    """Write a Result in the Adams PostProcessor spreadsheet layout (module docstring)."""
    return write_text(pathlib.Path(path), adams_text(result))


def adams_text(result: Result) -> str:
    """The text of :func:`write_adams`."""
    model = adams_model_name(result.scenario.name)
    prefix = f".{model}.{ANALYSIS}"
    names = list(result.columns)
    headers = [f"{prefix}.{'.'.join(_adams_result(n))}" for n in names]
    created = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")
    def quoted(text: str) -> str:  # a header line must stay one quoted line
        return '"' + " ".join(str(text).split()).replace('"', "'") + '"'
    lines = [f'"Model:      .{model}"',
             f'"Analysis:   {ANALYSIS}"',
             f'"Created:    {created}"',
             f'"Program:    exu_bicycle {__version__}, {result.info.get("source", "")}"',
             quoted(f"Scenario:   {result.scenario.name}: {result.scenario.description}"),
             f'"Result set: {prefix}"']
    for name, header in zip(names, headers):
        unit, meaning = COLUMNS.get(name, ("", ""))
        lines.append(f'"  {header}  [{unit}]  {meaning}"')
    lines += ['""', "\t".join(headers)]
    table = np.column_stack([np.asarray(result.columns[n], dtype=float) for n in names])
    table = table + 0.0  # no "-0.000000e+00"
    lines += ["\t".join(f"{x:.6e}" for x in row) for row in table]
    return "\n".join(lines) + "\n"


_NUMBER_START = re.compile(r"^\s*[-+]?(\d|\.\d|inf|nan)", re.IGNORECASE)


def read_adams(path: str | pathlib.Path) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """Read an ADAMS-style spreadsheet (as written by :func:`write_adams`).

    Returns
    -------
    columns : dict of str -> numpy.ndarray
        Keyed by project column name where the Adams name is known, else by the Adams name.
    header : dict of str -> str
        The quoted ``"Key: value"`` header lines.
    """
    header: dict[str, str] = {}
    names: list[str] = []
    rows: list[list[float]] = []
    inverse = {".".join(v): k for k, v in ADAMS_NAMES.items()}
    with open(path, encoding="utf-8") as stream:
        for line in stream:
            line = line.rstrip("\n")
            if _NUMBER_START.match(line):
                rows.append([float(x) for x in line.split("\t")])
            elif line.startswith('"'):
                key, sep, value = line.strip('"').partition(":")
                if sep and not key.startswith(" "):
                    header[key.strip()] = value.strip()
            elif line.startswith("."):
                for full in line.split("\t"):
                    result_component = ".".join(full.split(".")[-2:])
                    names.append(inverse.get(result_component, full))
    data = np.array(rows, dtype=float).reshape(-1, len(names))
    return {name: data[:, i] for i, name in enumerate(names)}, header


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
    return write_text(pathlib.Path(path), buffer.getvalue())
