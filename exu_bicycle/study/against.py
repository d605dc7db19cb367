"""An external run laid over a comparison (``compare --against FILE``): its metrics beside the
multibody model's and the theory's, and the difference traces.

The external run is read by :func:`exu_bicycle.export.external.read_external` and measured with
the scenario's own manoeuvre metrics (its steer timing is the scenario's: the external run is
taken to be the same manoeuvre, as an ADAMS run of the same car would be). The differences are
taken on the multibody run's output grid, the external run interpolated linearly onto it (NaN
outside the external run's span).
"""
from __future__ import annotations

import pathlib
from dataclasses import dataclass

import numpy as np

from ..analysis.manoeuvre_metrics import measure
from ..export.external import COMPARED, read_external
from ..export.tables import write_table
from ..result import Result


@dataclass(frozen=True)
class Against:
    """The external run (on its own times), its metrics and where it came from."""

    source: str
    columns: dict
    metrics: dict
    note: str | None = None


def against(comparison, path, options=()) -> Against:
    """Read and measure the external run at ``path`` for a comparison."""
    scenario = comparison.scenario
    columns = read_external(path, options, scenario.vehicle.steering_ratio)
    external = Result(columns=columns, scenario=scenario, info={"source": "external"})
    try:
        metrics, note = measure(scenario.steer, external), None
    except KeyError as missing:  # a metric needs a column the external run does not have
        metrics = {}
        note = f"the external run has no {missing.args[0]} column: its metrics are empty"
    return Against(str(path), columns, metrics, note)


def difference_traces(comparison, run: Against) -> tuple[np.ndarray, dict, dict]:
    """(time, traces, differences) on the multibody grid: for each compared column the external
    run has, {multibody, theory, external} and {multibody - external, theory - external}."""
    time = comparison.multibody.time
    inside = (time >= run.columns["time_s"][0]) & (time <= run.columns["time_s"][-1])
    traces, differences = {}, {}
    for column in COMPARED:
        if column not in run.columns:
            continue
        external = np.where(inside, np.interp(time, run.columns["time_s"], run.columns[column]),
                            np.nan)
        mb, th = comparison.multibody[column], comparison.theory[column]
        traces[column] = {"multibody": mb, "theory": th, "external": external}
        differences[column] = {"multibody - external": mb - external,
                               "theory - external": th - external}
    return time, traces, differences


def write_against(comparison, run: Against, out: pathlib.Path) -> list[pathlib.Path]:
    """``<name>_against.csv`` (the traces and differences) and ``<name>_against.png``."""
    from ..plotting import save
    from ..plotting.fit import against_figure
    name = comparison.scenario.name
    time, traces, differences = difference_traces(comparison, run)
    header, columns = ["time_s"], [time]
    for column in traces:
        stem, unit = _split(column)
        header += [f"{stem}_multibody_{unit}", f"{stem}_theory_{unit}", f"{stem}_external_{unit}",
                   f"{stem}_multibody_minus_external_{unit}",
                   f"{stem}_theory_minus_external_{unit}"]
        columns += [*traces[column].values(), *differences[column].values()]
    csv = write_table(out / f"{name}_against.csv", header, np.array(columns).T,
                      [f"{name}: multibody and theory against {run.source} (interpolated onto "
                       "the multibody grid; empty outside its span)"])
    figure = save(against_figure(time, traces, differences,
                                 f"{name}: against {pathlib.Path(run.source).name}"),
                  out / f"{name}_against.png")
    return [csv, figure]


def _split(column: str) -> tuple[str, str]:
    for unit in ("deg_s", "m_s2", "deg"):
        if column.endswith("_" + unit):
            return column[:-len(unit) - 1], unit
    return column, ""


__all__ = ["Against", "against", "difference_traces", "write_against"]
