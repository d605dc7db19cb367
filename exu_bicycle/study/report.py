"""The whole study in one go: runs, theory, comparison, figures, reconciliation, report.md.

:func:`write_report` writes every per-car file (multibody CSV and ADAMS-style, theory CSV,
derivation table, comparison and metrics), the study's figures, each run's path figure and the
animations of the study's cars, the reconciliation
(:mod:`exu_bicycle.study.reconciliation`), an optional parameter sweep, and ``report.md`` that
puts them together. Every number and every comparative statement in the text is computed
from this run's results; only the study's own printed numbers (:data:`STUDY_PRINTED`) are
typed in, and they are labelled as the study's.
"""
from __future__ import annotations

import math
import pathlib
import sys

from .._version import __version__
from ..analysis.manoeuvre_metrics import reference_text
from ..export.atomic import write_text
from ..linearisation import straight_running, theory_modes
from ..parameters import Scenario
from ..theory.bicycle import characteristic_speed, understeer_gradient
from ..theory.derivation import damping_class, derivation_values, printed_nr_stiffness
from .compare import Comparison, compare, write_comparison, write_derivation, write_figures
from .markdown import angle, number
from .printed import STUDY_PRINTED, study_numbers
from .reconciliation import Reconciliation, reconcile, reconciles
from .report_frequency import frequency_section, write_frequency_outputs
from .report_motion import motion_lines, write_animations
from .report_reconciliation import reconciliation_section
from .report_steady_state import steady_state_section
from .report_sweep import run_sweep_section, sweep_lines


def write_outputs(scenarios: list[Scenario], out: pathlib.Path) -> tuple[list[Comparison], list]:
    """Every per-scenario file of the study and the figures. Returns comparisons and paths."""
    comparisons, paths = [], []
    for scenario in scenarios:
        comparison = compare(scenario)
        comparisons.append(comparison)
        paths += [comparison.multibody.to_csv(out / f"{scenario.name}.csv"),
                  comparison.multibody.to_adams(out / f"{scenario.name}.tab"),
                  comparison.theory.to_csv(out / f"{scenario.name}_linear.csv"),
                  write_derivation(scenario, out), *write_comparison(comparison, out)]
    paths += list(write_figures(comparisons, out).values())
    return comparisons, paths


# --- sections -----------------------------------------------------------------------------------

def _cars_section(comparisons: list[Comparison]) -> list[str]:
    angles = sorted({math.degrees(c.scenario.steer.final_angle) for c in comparisons
                     if c.scenario.steer.final_angle})
    lines = ["## The cars and the linear theory", "",
             "| car | a [m] | F/R | V [m/s] | ζ (study) | ζ | class | ω_n [rad/s] | r∞ [°/s] | "
             "K [°/g] | characteristic / critical speed [m/s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in comparisons:
        s = c.scenario
        table = derivation_values(s)
        label, speed = characteristic_speed(s)
        front = 100 * s.vehicle.cog_to_rear_axle / s.vehicle.wheelbase
        held = s.steer.final_angle  # 0: the input returns to straight, no steady turn
        r_inf = None if table["zeta"] is None or not held else math.degrees(table["r_inf"])
        lines.append(
            f"| {s.name} | {s.vehicle.cog_to_front_axle:.2f} | {front:.0f}/{100 - front:.0f} | "
            f"{s.speed.initial:g} | {number((study_numbers(s) or {}).get('zeta'))} | "
            f"{number(table['zeta'], 4)} | {damping_class(table['zeta'])} | "
            f"{number(table['omega_n'], 4)} | {number(r_inf, 4)} | "
            f"{number(math.degrees(understeer_gradient(s)), 3)} | "
            f"{label.replace('_', ' ')} {number(speed, 4)} |")
    unstable = [c.scenario.name for c in comparisons if printed_nr_stiffness(c.scenario) <= 0.0]
    printed = (f"with the printed minus, k ≤ 0 — an unstable car — for {', '.join(unstable)}"
               if unstable else "the printed minus gives other ζ values")
    returning = any(not c.scenario.steer.final_angle for c in comparisons)
    lines += ["", f"r∞ at the scenario's held steer angle ({', '.join(map(angle, angles)) or 'none'}); "
              "— where the car is past its critical speed"
              + (" or its input returns to straight ahead (no held steer, no steady turn)"
                 if returning else "") + ". The derivation tables are in "
              "`<car>_derivation.csv` (SI units). Corrections to the study's printed formulas: "
              f"N_r = +(a²Cf + b²Cr)/V ({printed}; the plus reproduces the study's ζ column), c "
              "carries a leading minus, the initial yaw acceleration is N_δ δ / I_z, and the "
              "underdamped phase Φ and constant X include that initial acceleration.", ""]
    return lines


def modes_section(scenarios: list[Scenario]) -> list[str]:
    """The linearised modes of each car at its speed: Exudyn's linearisation of the multibody
    model (body frame, straight running; :mod:`exu_bicycle.linearisation`) beside the linear
    theory's eigenvalues. Lines of Markdown."""

    def pole(modes):
        first, second = modes.lateral
        return (f"{first.real:.4f} ± {abs(first.imag):.4f}j" if first.imag
                else f"{first.real:.4f}, {second.real:.4f}")

    lines = ["## Modes of the linearised car", "",
             "Exudyn's linearisation of the multibody model at straight running "
             "(`exu-bicycle modes`, docs/modes.md) beside the eigenvalues of the linear theory's "
             "state matrix. Excluded: the speed mode (the constant-speed controller's −k_u, or the "
             "drag's −2c_d u/m) and the rigid-body modes x, y, ψ.", "",
             "| car | V [m/s] | poles, multibody [1/s] | poles, theory [1/s] | ω_n multibody / "
             "theory [rad/s] | ζ multibody / theory | speed pole [1/s] |",
             "|---|---|---|---|---|---|---|"]
    for s in scenarios:
        mine, theirs = straight_running(s).modes, theory_modes(s)
        lines.append(f"| {s.name} | {s.speed.initial:g} | {pole(mine)} | {pole(theirs)} | "
                     f"{number(mine.natural_frequency, 6)} / {number(theirs.natural_frequency, 6)} | "
                     f"{number(mine.damping_ratio, 6)} / {number(theirs.damping_ratio, 6)} | "
                     f"{mine.speed_pole.real:.4g} |")
    return lines + [""]


def _figures_section(comparisons: list[Comparison]) -> list[str]:
    from ..plotting.manoeuvres import figure_names  # matplotlib: only where figures are
    modes = sorted({(c.scenario.speed.mode, c.scenario.speed.drive_force, c.scenario.speed.drag_coefficient,
                     c.scenario.speed.initial) for c in comparisons})
    speed_text = "; ".join(
        f"{mode} mode" + (f", {force / 1e3:g} kN drive against {drag:g}·u·|u| drag" if mode == "drive"
                          else f", from {v0:g} m/s" if mode in ("brake", "lift_off")
                          else f", held at {v0:g} m/s") for mode, force, drag, v0 in modes)
    theory_speeds = ", ".join(sorted({f"{c.scenario.speed.initial:g} m/s" for c in comparisons}))
    lines = ["## Figures", "", "![speed](fig2_speed.png)", "",
             f"*Fig. 2 — speed of the multibody cars ({speed_text}).*", "",
             "![multibody](fig3_yaw_rate_multibody.png)", "",
             "*Fig. 3 — yaw rate, multibody model (ζ in the legend: linear theory at the "
             "initial speed).*", "",
             "![theory](fig4_yaw_rate_theory.png)", "",
             f"*Fig. 4 — yaw rate, linear theory at {theory_speeds} ("
             + "; ".join(sorted({c.theory.info.get("model", "") for c in comparisons})) + ").*", ""]
    for figure_number, c in enumerate(comparisons, start=5):
        lines += [f"![{c.scenario.name}]({c.scenario.name}_overlay.png)", "",
                  f"*Fig. {figure_number} — {c.scenario.name}: multibody and theory, and "
                  "multibody − theory.*",
                  ""]
        lines += [line for name in figure_names(c.scenario.steer)
                  for line in (f"![{c.scenario.name} {name}]({c.scenario.name}_{name}.png)", "",
                               f"*{c.scenario.name}: the {c.scenario.steer.SHAPE.replace('_', ' ')}'s "
                               f"{name} figure.*", "")]
    return lines


def _metrics_section(comparisons: list[Comparison]) -> list[str]:
    lines = ["## Metrics of each manoeuvre", "",
             "Each car's metrics are its manoeuvre's (the step: ISO 7401, with the theory's exact "
             "r∞ and a_y∞ as its steady values and the multibody's the mean of the last 0.5 s). "
             "— : does not exist (a peak the response never comes back down from, overshoot 0; "
             "a metric that needs the car after a spin; theory past its critical speed).", ""]
    for c in comparisons:
        lines += [f"**{c.scenario.name}** — {c.scenario.steer.describe()}; "
                  f"{reference_text(c.scenario.steer)}", "",
                  "| metric | multibody | theory | unit |", "|---|---|---|---|"]
        stable = c.theory.info["stable"]
        lines += [f"| {name} | {number(mb, 4)} | {number(th if stable else None, 4)} | {unit} |"
                  for name, mb, th, unit in c.metric_rows()]
        if not stable:
            lines.append("\n*The linear car is past its critical speed: theory has no metrics.*")
        if c.multibody.info.get("spun_out"):
            threshold = c.multibody.info.get("spin_sideslip_deg", 30.0)
            lines.append(f"\n*The multibody car spun out at {c.multibody.info['spin_time_s']:g} s "
                         f"(|sideslip| > {threshold:g}°): metrics that need the car after that (a "
                         "steady state, a later peak) are empty.*")
        lines += [f"\n*Note: {note}.*" for note in c.notes()]
        lines.append("")
    return lines


def render(comparisons: list[Comparison], reconciliations: list[Reconciliation]) -> str:
    """The report as Markdown (figures referenced by file name beside it)."""
    lines = ["# Steering response of a system — reproduced with exu_bicycle", "",
             f"Generated by exu_bicycle {__version__} (`exu-bicycle report`). The study (Milliken's "
             "small hatchback, 5° step steer at 120 km/h) built a three-block ADAMS bicycle and a "
             "spreadsheet of the linear closed form and found them 5–13 °/s apart. Here the car is "
             "an Exudyn multibody model, checked against an independent ODE of the same equations, "
             "and the theory is the corrected closed form. Every number below comes from this run; "
             "the scenarios are in each CSV's metadata.", ""]
    lines += _cars_section(comparisons) + modes_section([c.scenario for c in comparisons])
    lines += _figures_section(comparisons) + _metrics_section(comparisons)
    study = {c.scenario.name: study_numbers(c.scenario) for c in comparisons}
    lines += reconciliation_section(reconciliations, {n: v for n, v in study.items() if v})
    held = [c.scenario.name for c in comparisons if not reconciles(c.scenario.steer)]
    if held and reconciliations:
        lines += [f"*Not reconciled: {', '.join(held)} — their inputs return to straight ahead, "
                  "so there is no steady state to reconcile; compare their metrics above.*", ""]
    return "\n".join(lines) + "\n"


def write_report(scenarios: list[Scenario], out: pathlib.Path,
                 sweep: pathlib.Path | None = None, progress: bool = False) -> tuple[pathlib.Path, list]:
    """Run the study (and a sweep definition, if given) and write ``out/report.md`` with all
    the files it refers to; ``progress`` shows a tqdm bar of its stages on stderr."""
    from tqdm import tqdm
    stages = ["runs and figures", "animations", "reconciliation", "frequency responses",
              "steady states"] + (["sweep"] if sweep is not None else [])
    with tqdm(total=len(stages), unit="stage", disable=not progress, leave=True,
              dynamic_ncols=True, file=sys.stderr) as bar:
        def stage(name: str):
            bar.set_description(f"report: {name}")

        def done():
            bar.update()
        stage(stages[0])
        comparisons, paths = write_outputs(scenarios, out)
        done(), stage(stages[1])
        animations = write_animations(comparisons, out)
        done(), stage(stages[2])
        text = render(comparisons, [reconcile(s) for s in scenarios if reconciles(s.steer)])
        done(), stage(stages[3])
        studies, frequency_paths = write_frequency_outputs(scenarios, out)
        done(), stage(stages[4])
        steady_lines, steady_paths = steady_state_section(scenarios, out)
        done()
        sections = [frequency_section(studies), steady_lines, motion_lines(comparisons, animations)]
        paths += [*animations.values(), *frequency_paths, *steady_paths]
        text += "".join("\n" + "\n".join(lines) + "\n" for lines in sections if lines)
        if sweep is not None:
            stage(stages[5])
            section = run_sweep_section(sweep, out)
            paths += [section.table, section.figure]
            text += "\n" + "\n".join(sweep_lines(section))
            done()
    return write_text(out / "report.md", text), paths


__all__ = ["STUDY_PRINTED", "modes_section", "render", "study_numbers", "write_outputs", "write_report"]
