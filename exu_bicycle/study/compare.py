"""Multibody against linear theory for one scenario: both Results, their metrics, files.

The theory runs at the scenario's ``speed.initial`` (the study's 33.3 m/s); in drive mode
the multibody car settles at sqrt(F/c_d) before the steer and slows in the turn — the
reconciliation in :mod:`exu_bicycle.study.reconciliation` quantifies what that and the other
differences do.
"""
from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass

from ..analysis.manoeuvre_metrics import format_metric, measure, metric_units, reference_text
from ..analysis.manoeuvre_metrics import notes as metric_notes
from ..export.tables import write_table
from ..parameters import Scenario
from ..result import Result
from ..simulate import simulate
from ..theory.bicycle import characteristic_speed, yaw_equation
from ..theory.derivation import damping_class, derivation
from ..theory.manoeuvres import linear_theory


@dataclass(frozen=True)
class Comparison:
    """Multibody and theory runs of one scenario and their manoeuvre's metrics (dicts keyed
    as the manoeuvre's metric units,
    :func:`exu_bicycle.analysis.manoeuvre_metrics.metric_units`)."""

    scenario: Scenario
    multibody: Result
    theory: Result
    multibody_metrics: dict
    theory_metrics: dict

    @property
    def damping_ratio(self) -> float | None:
        """ζ of the linear theory (None if the car is unstable)."""
        eq = yaw_equation(self.scenario)
        return eq.damping_ratio if eq.stiffness > 0.0 else None

    def metric_rows(self, external: dict | None = None) -> list[tuple]:
        """(metric, multibody, theory, unit) rows of the metrics table; with ``external``
        (an external run's metrics, ``compare --against``) (metric, multibody, theory,
        external, unit)."""
        mb, th = self.multibody_metrics, self.theory_metrics
        if external is not None:
            return [(name, mb.get(name), th.get(name), external.get(name), unit)
                    for name, unit in metric_units(self.scenario.steer).items()]
        return [(name, mb.get(name), th.get(name), unit)
                for name, unit in metric_units(self.scenario.steer).items()]

    def notes(self) -> list[str]:
        """The manoeuvre's explanations of empty metrics, multibody then theory."""
        steer = self.scenario.steer
        return (metric_notes(steer, self.multibody_metrics, "multibody")
                + metric_notes(steer, self.theory_metrics, "theory"))


def compare(scenario: Scenario) -> Comparison:
    """Run the multibody model and the linear theory of a scenario's manoeuvre."""
    multibody = simulate(scenario)
    theory = linear_theory(scenario)
    steer = scenario.steer
    return Comparison(scenario, multibody, theory, measure(steer, multibody), measure(steer, theory))


def write_derivation(scenario: Scenario, out: pathlib.Path) -> pathlib.Path:
    """``<name>_derivation.csv``: quantity, symbol, value (SI), unit."""
    rows = [(row.quantity + (f" ({row.note})" if row.note else ""), row.symbol, row.value, row.unit)
            for row in derivation(scenario)]
    return write_table(out / f"{scenario.name}_derivation.csv", ["quantity", "symbol", "value", "unit"],
                       rows, comments=[f"linear bicycle derivation table of {scenario.name}, "
                                       f"V = {scenario.speed.initial:g} m/s, delta = the held "
                                       f"steer {math.degrees(scenario.steer.final_angle):g} deg "
                                       f"({scenario.steer.describe()})"])


def spin_note(result: Result) -> str | None:
    """"multibody car spun out at 5.02 s (|sideslip| > 30 deg): ..." for a run that spun, else None."""
    if not result.info.get("spun_out"):
        return None
    threshold = result.info.get("spin_sideslip_deg")
    limit = f" (|sideslip| > {threshold:g} deg)" if threshold is not None else ""
    return (f"multibody car spun out at {result.info['spin_time_s']:g} s{limit}: no steady state "
            "after it, so metrics that need one (or a later peak) are empty")


def write_comparison(comparison: Comparison, out: pathlib.Path, against=None) -> list[pathlib.Path]:
    """``<name>_compare.csv`` (time, both yaw rates, difference) and ``<name>_metrics.csv``.

    The metrics file has one row per metric of the manoeuvre (its metric units), then ``spun_out``
    (True/False, as in the sweep CSV; empty for the theory, which has no spin criterion) and
    ``spin_time_s`` (empty if none); an empty metric does not exist (no peak; no steady state
    after a spin or past the critical speed), and the comment lines say which. With ``against``
    (:class:`exu_bicycle.study.against.Against`) the metrics file has an ``external`` column."""
    name = comparison.scenario.name
    mb, th = comparison.multibody["yaw_rate_deg_s"], comparison.theory["yaw_rate_deg_s"]
    rows = zip(comparison.multibody.time, mb, th, mb - th)
    scenario = comparison.scenario
    comments = [f"{name}: {scenario.steer.describe()}; multibody ({scenario.speed.mode} speed) vs "
                f"linear theory (V = {scenario.speed.initial:g} m/s; "
                f"{comparison.theory.info.get('model', '')})"]
    compare_csv = write_table(out / f"{name}_compare.csv",
                              ["time_s", "yaw_rate_multibody_deg_s", "yaw_rate_theory_deg_s",
                               "yaw_rate_difference_deg_s"], rows, comments)
    info = comparison.multibody.info
    notes = [note for note in (spin_note(comparison.multibody),) if note]
    if not comparison.theory.info.get("stable", True):
        notes.append("the linear theory is past its critical speed (unstable): no steady state, "
                     "its metrics are empty")
    spin_rows = [("spun_out", bool(info.get("spun_out")), None, "-"),
                 ("spin_time_s", info.get("spin_time_s"), None, "s")]
    header = ["metric", "multibody", "theory", "unit"]
    rows = comparison.metric_rows()
    if against is not None:
        header.insert(3, "external")
        spin_rows = [(*row[:3], None, row[3]) for row in spin_rows]
        rows = comparison.metric_rows(against.metrics)
        comments = comments + [f"external: {against.source}"] + ([against.note] if against.note else [])
    metrics_csv = write_table(out / f"{name}_metrics.csv", header, rows + spin_rows,
                              comments + [reference_text(scenario.steer)] + notes
                              + comparison.notes())
    return [compare_csv, metrics_csv]


def write_figures(comparisons: list[Comparison], out: pathlib.Path) -> dict[str, pathlib.Path]:
    """The study's figures as PNG: Fig. 2 speed, Fig. 3 multibody and Fig. 4 theory yaw rates
    of all runs, one overlay per scenario (Figs. 5-7), each multibody run's path
    (``<name>_path``: :func:`exu_bicycle.plotting.path.path_figure`) and, for a run of the
    loaded model, its wheel loads (``<name>_wheel_loads``:
    :func:`exu_bicycle.plotting.loads.wheel_load_figure`). Keyed by figure name."""
    from ..plotting import save
    from ..plotting.loads import has_loads, wheel_load_figure
    from ..plotting.manoeuvres import figure_names, manoeuvre_figure
    from ..plotting.path import path_figure
    from ..plotting.time import overlay_figure, speed_figure, yaw_rate_figure
    zetas = {c.scenario.name: c.damping_ratio for c in comparisons}
    multibody = [c.multibody for c in comparisons]
    figures = {
        "fig2_speed": speed_figure(multibody, zetas),
        "fig3_yaw_rate_multibody": yaw_rate_figure(
            multibody, "Yaw rate, multibody model (Exudyn)", zetas),
        "fig4_yaw_rate_theory": yaw_rate_figure(
            [c.theory for c in comparisons], "Yaw rate, linear theory", zetas),
    }
    for c in comparisons:
        zeta = c.damping_ratio
        figures[f"{c.scenario.name}_overlay"] = overlay_figure(
            c.multibody, c.theory, zeta, damping_class(zeta))
        for name in figure_names(c.scenario.steer):  # the manoeuvre's own
            figures[f"{c.scenario.name}_{name}"] = manoeuvre_figure(name, c.multibody, c.theory)
        figures[f"{c.scenario.name}_path"] = path_figure(c.multibody)
        if has_loads(c.multibody):
            figures[f"{c.scenario.name}_wheel_loads"] = wheel_load_figure(c.multibody)
    return {name: save(figure, out / f"{name}.png") for name, figure in figures.items()}


def _metric_cell(value) -> str:
    """A metric in the printed table: "-" where it does not exist (NaN; the notes say why),
    yes/no for a flag."""
    return f"{format_metric(value):>11s}"


def comparison_lines(comparison: Comparison, against=None) -> list[str]:
    """The metrics of one comparison side by side, as printed by ``exu-bicycle compare``; a "-"
    is a metric that does not exist, and a note under the table says why. With ``against`` a
    third column, the external run's."""
    lines = []
    zeta = comparison.damping_ratio
    scenario = comparison.scenario
    if zeta is None:
        kind, limit = characteristic_speed(scenario)
        past = (f" {limit:.1f} m/s" if kind == "critical_speed" else "")
        lines.append(f"{scenario.name}: {scenario.steer.describe()}; unstable (past the critical "
                     f"speed{past}): the linear car at {scenario.speed.initial:g} m/s has no "
                     "damping ratio")
    else:
        lines.append(f"{scenario.name}: {scenario.steer.describe()}; zeta = {round(zeta, 3)} "
                     f"({damping_class(zeta)})")
    if against is None:
        lines.append(f"  {'metric':38s} {'multibody':>11s} {'theory':>11s}  unit")
        for name, mb, th, unit in comparison.metric_rows():
            lines.append(f"  {name:38s} {_metric_cell(mb)} {_metric_cell(th)}  {unit}")
    else:
        lines.append(f"  {'metric':38s} {'multibody':>11s} {'theory':>11s} {'external':>11s}  unit")
        for name, mb, th, ext, unit in comparison.metric_rows(against.metrics):
            lines.append(f"  {name:38s} {_metric_cell(mb)} {_metric_cell(th)} "
                         f"{_metric_cell(ext)}  {unit}")
        if against.note:
            lines.append(f"  note: {against.note}")
    spin = spin_note(comparison.multibody)
    if spin:
        lines.append(f"  note: the {spin.replace('spun out', 'SPUN OUT', 1)} (-)")
    if not comparison.theory.info.get("stable", True):
        lines.append("  note: the theory is past its critical speed: its response grows without "
                     "bound, no steady state, no metrics (-)")
    for note in comparison.notes():
        lines.append(f"  note: {note}")
    return lines
