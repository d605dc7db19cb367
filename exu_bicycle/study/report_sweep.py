"""The report's sweep section: a sweep definition run on the local cores, its curves and a
table at the marked values."""
from __future__ import annotations

import pathlib
from dataclasses import dataclass

from ..analysis.manoeuvre_metrics import format_metric, metric_units
from ..errors import ScenarioError, SweepDefinitionError
from ..parameters import Scenario
from ..sweeps.grid import load_sweep, prepare
from .markdown import number


@dataclass(frozen=True)
class SweepSection:
    """A parameter study shown in the report: its rows, varied key, marks and files."""

    rows: list
    key: str
    marks: dict[str, float]
    figure: pathlib.Path
    table: pathlib.Path
    base: Scenario


def load_report_sweep(definition: pathlib.Path) -> tuple[Scenario, dict, dict[str, float]]:
    """A sweep definition (:func:`exu_bicycle.sweeps.grid.load_sweep`) fit for the
    report: one varied key, marks inside its range (SweepDefinitionError), every point valid
    (ScenarioError)."""
    base, variations, marks = load_sweep(definition)
    if len(variations) != 1:
        raise SweepDefinitionError("a report sweep varies exactly one key", key="vary",
                                   value=", ".join(variations), source=str(definition))
    values = next(iter(variations.values()))
    for name, value in marks.items():
        if not min(values) <= value <= max(values):
            raise SweepDefinitionError(f"outside the swept range {min(values):g} ... {max(values):g}",
                                       key=f"marks.{name}", value=value, source=str(definition))
    try:
        prepare(base, variations)
    except ScenarioError as error:
        raise error.with_source(str(definition)) from None
    return base, variations, marks


def run_sweep_section(definition: pathlib.Path, out: pathlib.Path,
                      workers: int | None = None) -> SweepSection:
    """Run a report sweep definition (:func:`load_report_sweep`) on the local cores and draw
    its curves with the marks.

    The table, ``out/<definition stem>_sweep.csv``, is the report's own: a rerun of the same
    sweep resumes it, and after an edit of the definition or of its scenario (another sweep)
    the report replaces its earlier table instead of refusing it. A file of
    ``exu-bicycle sweep`` at that path is never replaced (SweepFileError: use another --out).
    """
    from ..plotting import save
    from ..plotting.sweeps import sweep_figure, sweep_metrics
    from ..sweeps.executors import open_engine
    from ..sweeps.run import run_sweep
    base, variations, marks = load_report_sweep(definition)
    key = next(iter(variations))
    stem = pathlib.Path(definition).stem  # cog.toml -> cog_sweep.csv
    table = out / f"{stem}_sweep.csv"
    with open_engine("local", workers) as engine:
        rows = run_sweep(base, variations, executor=engine.executor, path=table, workers=engine.workers,
                         report=stem)
    figure = save(sweep_figure(rows, key, marks, metrics=sweep_metrics(rows, base.steer)),
                  out / f"{stem}_sweep.png")
    return SweepSection(rows, key, marks, figure, table, base)


def sweep_lines(section: SweepSection) -> list[str]:
    """The section's Markdown lines."""
    from ..plotting.sweeps import panels  # matplotlib: only where the sweep's figure is
    rows = sorted(section.rows, key=lambda r: r[section.key])
    unstable = [r[section.key] for r in rows if r["stable"] is False]
    spun = [r[section.key] for r in rows if r["spun_out"]]
    critical = [(a[section.key], b[section.key]) for a, b in zip(rows, rows[1:])
                if a["zeta"] is not None and b["zeta"] is not None and (a["zeta"] - 1) * (b["zeta"] - 1) <= 0]
    base = section.base
    title = "The CoG curve" if section.key == "vehicle.cog_to_front_axle" else f"Sweep of {section.key}"
    lines = [f"## {title}", "", f"![sweep]({section.figure.name})", "",
             f"*{len(rows)} runs of `{section.key}` from {rows[0][section.key]:g} to "
             f"{rows[-1][section.key]:g} on the `{base.name}` car: steer "
             f"{base.steer.describe()}, {base.speed.mode} speed from "
             f"{base.speed.initial:g} m/s, {base.tyres.model} tyres (table: `{section.table.name}`); "
             f"marked: {', '.join(section.marks) or 'none'}. Theory as lines, multibody as points, "
             "crosses where the car spun.*", ""]
    if critical:
        lines.append(f"- ζ = 1 between {critical[0][0]:g} and {critical[0][1]:g}: below it the "
                     "response is underdamped, above it overdamped.")
    if unstable:
        lines.append(f"- From {min(unstable):g} the linear car is past its critical speed (unstable).")
    if spun:
        lines.append(f"- The multibody car spins from {min(spun):g}.")
    steer = base.steer
    units = metric_units(steer)
    shown = list(panels(steer)[:2])
    lines += ["", f"| mark | {section.key} | ζ | "
              + " | ".join(f"{name} theory / multibody [{units[name]}]" for name in shown)
              + " | spun out |", "|---|---|---|" + "---|" * len(shown) + "---|"]
    for name, value in section.marks.items():
        row = min(rows, key=lambda r: abs(r[section.key] - value))
        cells = " | ".join(f"{number(row.get('theory_' + metric), 4)} / {number(row.get(metric), 4)}"
                           for metric in shown)
        lines.append(f"| {name} | {row[section.key]:g} | {number(row['zeta'], 3)} | {cells} | "
                     f"{'—' if row['spun_out'] is None else format_metric(row['spun_out'])} |")
    return lines + [""]
