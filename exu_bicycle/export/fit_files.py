"""The files of a fit: the fitted values with their intervals (CSV), the correlation matrix
(CSV), the log beside the fitted model (CSV) and the fitted scenario as a TOML file that
``exu-bicycle run`` takes."""
from __future__ import annotations

import math
import pathlib

import numpy as np

from .atomic import write_text
from .tables import write_table

#: channel -> (unit suffix of its columns, factor SI -> that unit)
CHANNEL_COLUMNS = {"yaw_rate": ("deg_s", 180.0 / math.pi),
                   "lateral_acceleration": ("m_s2", 1.0),
                   "sideslip": ("deg", 180.0 / math.pi)}


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(float(value)) if isinstance(value, float) else str(value)
    text = str(value).replace("\\", "\\\\").replace('"', '\\"')
    return f'"{text}"'


def scenario_toml(scenario, comments=()) -> str:
    """The scenario as TOML (every key, file units), ``#`` comment lines first."""
    data = scenario.to_mapping()
    lines = [f"# {c}" for c in comments]
    lines += [f"name = {_toml_value(data.pop('name'))}",
              f"description = {_toml_value(data.pop('description'))}"]
    for table, values in data.items():
        lines += ["", f"[{table}]"]
        lines += [f"{key} = {_toml_value(value)}" for key, value in values.items()]
    return "\n".join(lines) + "\n"


def write_fit(fit, out: pathlib.Path, name: str, log, comments=()) -> list[pathlib.Path]:
    """``<name>_fit.csv`` (key, start, value, the 95 % interval, unit),
    ``<name>_fit_correlation.csv``, ``<name>_fit_traces.csv`` (the log's channels, the model's,
    their differences) and ``<name>_fitted.toml``."""
    rows = [(p.key, p.start, value, value - half, value + half, p.unit)
            for p, value, half in zip(fit.parameters, fit.values, fit.half_widths)]
    notes = [*comments, f"model: {fit.model}; 95 % intervals from s^2 (J^T J)^-1 at the optimum, "
             f"s^2 = {fit.residual_variance:.4g}", *fit.warnings]
    paths = [write_table(out / f"{name}_fit.csv",
                         ["key", "start", "value", "lower_95", "upper_95", "unit"], rows, notes)]
    keys = [p.key for p in fit.parameters]
    paths.append(write_table(out / f"{name}_fit_correlation.csv", ["key", *keys],
                             [(k, *row) for k, row in zip(keys, fit.correlation)], notes[:1]))
    header, columns = ["time_s"], [log.time]
    for channel, measured in log.channels.items():
        unit, factor = CHANNEL_COLUMNS[channel]
        header += [f"{channel}_{part}_{unit}" for part in ("log", "model", "residual")]
        model = fit.prediction[channel]
        columns += [measured * factor, model * factor, (model - measured) * factor]
    paths.append(write_table(out / f"{name}_fit_traces.csv", header, np.array(columns).T,
                             notes[:1]))
    paths.append(write_text(out / f"{name}_fitted.toml", scenario_toml(
        fit.scenario.renamed(f"{name}_fitted"), [*comments, "fitted by exu-bicycle fit"])))
    return paths


__all__ = ["CHANNEL_COLUMNS", "scenario_toml", "write_fit"]
