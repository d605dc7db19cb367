"""The ADAMS PostProcessor "Export > Spreadsheet" text layout (``.tab``), written and read.

Layout::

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

import datetime
import pathlib
import re

import numpy as np

from .._version import __version__
from ..result import ALL_COLUMNS, Result
from .atomic import write_text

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
    "wheel_load_front_left_N": ("wheel_load", "FRONT_LEFT"),
    "wheel_load_front_right_N": ("wheel_load", "FRONT_RIGHT"),
    "wheel_load_rear_left_N": ("wheel_load", "REAR_LEFT"),
    "wheel_load_rear_right_N": ("wheel_load", "REAR_RIGHT"),
    "longitudinal_force_front_N": ("LONG_F_LEAD_TYRE", "Q"),
    "longitudinal_force_rear_N": ("LONG_F_REAR_TYRE", "Q"),
}
_UNIT_SUFFIX = re.compile(r"_(s|deg|deg_s|m_s|m_s2|m|N|percent|1_s)$")


def adams_model_name(scenario_name: str) -> str:
    """``critical`` -> ``BICYCLE_CRITICAL`` (the study's file names)."""
    return "BICYCLE_" + re.sub(r"[^A-Za-z0-9]", "_", scenario_name).upper()


def _adams_result(column: str) -> tuple[str, str]:
    return ADAMS_NAMES.get(column, (_UNIT_SUFFIX.sub("", column), "Q"))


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
        unit, meaning = ALL_COLUMNS.get(name, ("", ""))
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
