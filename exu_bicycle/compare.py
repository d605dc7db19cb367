"""Multibody against linear theory for one scenario: both Results, their metrics, files.

The theory runs at the scenario's ``speed.initial`` (the study's 33.3 m/s); in drive mode
the multibody car settles at sqrt(F/c_d) before the steer and slows in the turn — the
reconciliation in :mod:`exu_bicycle.report` quantifies what that and the other
differences do.
"""
from __future__ import annotations

import pathlib
from dataclasses import dataclass

from .export import write_table
from .linear import derivation, simulate_linear, yaw_equation
from .metrics import StepMetrics, step_metrics
from .parameters import Scenario
from .result import Result
from .simulate import simulate


@dataclass(frozen=True)
class Comparison:
    """Multibody and theory runs of one scenario and their step metrics."""

    scenario: Scenario
    multibody: Result
    theory: Result
    multibody_metrics: StepMetrics
    theory_metrics: StepMetrics

    @property
    def damping_ratio(self) -> float | None:
        """ζ of the linear theory (None if the car is unstable)."""
        eq = yaw_equation(self.scenario)
        return eq.damping_ratio if eq.stiffness > 0.0 else None

    def metric_rows(self) -> list[tuple[str, float, float, str]]:
        """(metric, multibody, theory, unit) rows of the metrics table."""
        mb, th = self.multibody_metrics.table(), self.theory_metrics.table()
        return [(name, mb[name], th[name], unit) for name, unit in StepMetrics.UNITS.items()]


def compare(scenario: Scenario) -> Comparison:
    """Run the multibody model and the linear theory of a scenario."""
    multibody = simulate(scenario)
    theory = simulate_linear(scenario)
    return Comparison(scenario, multibody, theory, step_metrics(multibody), step_metrics(theory))


def write_derivation(scenario: Scenario, out: pathlib.Path) -> pathlib.Path:
    """``<name>_derivation.csv``: quantity, symbol, value (SI), unit."""
    rows = [(row.quantity + (f" ({row.note})" if row.note else ""), row.symbol, row.value, row.unit)
            for row in derivation(scenario)]
    return write_table(out / f"{scenario.name}_derivation.csv", ["quantity", "symbol", "value", "unit"],
                       rows, comments=[f"linear bicycle derivation table of {scenario.name}, "
                                       f"V = {scenario.speed.initial:g} m/s, "
                                       f"steer {scenario.to_mapping()['steer']['angle_deg']:g} deg"])


def yes_no(flag: bool) -> str:
    """A flag in text meant for a reader: "yes" or "no"."""
    return "yes" if flag else "no"


def spin_note(metrics: StepMetrics, result: Result) -> str | None:
    """"multibody car spun out at 5.02 s (|sideslip| > 30 deg): ..." for a run that spun, else None."""
    if not metrics.spun_out:
        return None
    threshold = result.info.get("spin_sideslip_deg")
    limit = f" (|sideslip| > {threshold:g} deg)" if threshold is not None else ""
    return (f"multibody car spun out at {metrics.spin_time_s:g} s{limit}: no steady state, so its steady "
            "yaw rate, gain, response times, overshoot and peak are empty")


def write_comparison(comparison: Comparison, out: pathlib.Path) -> list[pathlib.Path]:
    """``<name>_compare.csv`` (time, both yaw rates, difference) and ``<name>_metrics.csv``.

    The metrics file has one row per :attr:`StepMetrics.UNITS` entry, then ``spun_out``
    (True/False, as in the sweep CSV; empty for the theory, which has no spin criterion) and
    ``spin_time_s`` (empty if none); an empty metric does not exist (no peak; no steady state
    after a spin or past the critical speed), and the comment lines say which."""
    name = comparison.scenario.name
    mb, th = comparison.multibody["yaw_rate_deg_s"], comparison.theory["yaw_rate_deg_s"]
    rows = zip(comparison.multibody.time, mb, th, mb - th)
    comments = [f"{name}: multibody ({comparison.scenario.speed.mode} speed) vs linear theory "
                f"(V = {comparison.scenario.speed.initial:g} m/s, ideal step at "
                f"{comparison.scenario.steer.reference_time:g} s)"]
    compare_csv = write_table(out / f"{name}_compare.csv",
                              ["time_s", "yaw_rate_multibody_deg_s", "yaw_rate_theory_deg_s",
                               "yaw_rate_difference_deg_s"], rows, comments)
    mb_metrics = comparison.multibody_metrics
    settled = (f"settled: multibody {yes_no(mb_metrics.settled)}, "
               f"theory {yes_no(comparison.theory_metrics.settled)}")
    notes = [note for note in (spin_note(mb_metrics, comparison.multibody),) if note]
    if not comparison.theory.info.get("stable", True):
        notes.append("the linear theory is past its critical speed (unstable): no steady state, "
                     "its metrics are empty")
    spin_rows = [("spun_out", mb_metrics.spun_out, None, "-"),
                 ("spin_time_s", mb_metrics.spin_time_s, None, "s")]
    metrics_csv = write_table(out / f"{name}_metrics.csv", ["metric", "multibody", "theory", "unit"],
                              comparison.metric_rows() + spin_rows,
                              comments + ["times from t0 = steer at 50 % (ISO 7401); " + settled]
                              + notes)
    return [compare_csv, metrics_csv]


def write_figures(comparisons: list[Comparison], out: pathlib.Path) -> dict[str, pathlib.Path]:
    """The study's figures as PNG: Fig. 2 speed, Fig. 3 multibody and Fig. 4 theory yaw rates
    of all runs, and one overlay per scenario (Figs. 5-7). Keyed by figure name."""
    from . import plotting
    from .linear import damping_class
    zetas = {c.scenario.name: c.damping_ratio for c in comparisons}
    multibody = [c.multibody for c in comparisons]
    figures = {
        "fig2_speed": plotting.speed_figure(multibody, zetas),
        "fig3_yaw_rate_multibody": plotting.yaw_rate_figure(
            multibody, "Yaw rate, multibody model (Exudyn)", zetas),
        "fig4_yaw_rate_theory": plotting.yaw_rate_figure(
            [c.theory for c in comparisons], "Yaw rate, linear theory (closed form)", zetas),
    }
    for c in comparisons:
        zeta = c.damping_ratio
        figures[f"{c.scenario.name}_overlay"] = plotting.overlay_figure(
            c.multibody, c.theory, zeta, damping_class(zeta))
    return {name: plotting.save(figure, out / f"{name}.png") for name, figure in figures.items()}
