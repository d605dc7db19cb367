"""The whole study in one go: runs, theory, comparison, figures, reconciliation, report.md.

:func:`write_report` writes every per-car file (multibody CSV and ADAMS-style, theory CSV,
derivation table, comparison and metrics), the study's figures, the reconciliation
(:mod:`exu_bicycle.study.reconciliation`), an optional parameter sweep, and ``report.md`` that
puts them together. Every number and every comparative statement in the text is computed
from this run's results; only the study's own printed numbers (:data:`STUDY_PRINTED`) are
typed in, and they are labelled as the study's.
"""
from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass

from .compare import (Comparison, compare, write_comparison, write_derivation, write_figures,
                      yes_no)
from ..theory.bicycle import characteristic_speed, understeer_gradient
from ..theory.derivation import damping_class, derivation_values, printed_nr_stiffness
from .._version import __version__
from ..errors import ScenarioError, SweepDefinitionError
from ..parameters import Scenario
from .reconciliation import RAMPS_S, SETTLE_END_TIME_S, SMALL_STEER_DEG, Reconciliation, reconcile

#: The study's printed numbers (reference/steering-response-report.txt): its ζ column and
#: the steady yaw-rate gaps between its ADAMS model and its spreadsheet [deg/s], by car (a [m]).
STUDY_PRINTED = {"critical": {"a": 1.15, "zeta": 0.99, "gap_deg_s": 13.0},
                 "under": {"a": 0.89, "zeta": 0.65, "gap_deg_s": 5.0},
                 "over": {"a": 1.27, "zeta": 1.69, "gap_deg_s": 10.0}}


def study_numbers(scenario: Scenario) -> dict | None:
    """The study's printed numbers if this scenario is one of the study's cars (its name, CoG
    and otherwise the study's car, tyres, speed control and steer), else None."""
    printed = STUDY_PRINTED.get(scenario.name)
    if printed is None:
        return None
    study_car = Scenario(name=scenario.name).updated({"vehicle.cog_to_front_axle": printed["a"]})
    same = all(getattr(scenario, part) == getattr(study_car, part)
               for part in ("vehicle", "tyres", "speed", "steer"))
    return printed if same else None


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


# --- formatting ---------------------------------------------------------------------------------

def _number(value, digits=3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return f"{value:.{digits}g}"


def _yaw(value) -> str:
    return "—" if value is None else f"{value:.2f}"


def _percent(value, reference) -> str:
    """Relative difference; + means larger in magnitude (for either steer direction)."""
    if value is None or not reference:
        return "—"
    return f"{100 * (value - reference) / reference:+.3g} %"


def _angle(value: float) -> str:
    return f"{value:g}°"


# --- sections -----------------------------------------------------------------------------------

def _cars_section(comparisons: list[Comparison]) -> list[str]:
    angles = sorted({math.degrees(c.scenario.steer.final_angle) for c in comparisons})
    lines = ["## The cars and the linear theory", "",
             "| car | a [m] | F/R | V [m/s] | ζ (study) | ζ | class | ω_n [rad/s] | r∞ [°/s] | "
             "K [°/g] | characteristic / critical speed [m/s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in comparisons:
        s = c.scenario
        table = derivation_values(s)
        label, speed = characteristic_speed(s)
        front = 100 * s.vehicle.cog_to_rear_axle / s.vehicle.wheelbase
        r_inf = None if table["zeta"] is None else math.degrees(table["r_inf"])
        lines.append(
            f"| {s.name} | {s.vehicle.cog_to_front_axle:.2f} | {front:.0f}/{100 - front:.0f} | "
            f"{s.speed.initial:g} | {_number((study_numbers(s) or {}).get('zeta'))} | "
            f"{_number(table['zeta'], 4)} | {damping_class(table['zeta'])} | "
            f"{_number(table['omega_n'], 4)} | {_number(r_inf, 4)} | "
            f"{_number(math.degrees(understeer_gradient(s)), 3)} | "
            f"{label.replace('_', ' ')} {_number(speed, 4)} |")
    unstable = [c.scenario.name for c in comparisons if printed_nr_stiffness(c.scenario) <= 0.0]
    printed = (f"with the printed minus, k ≤ 0 — an unstable car — for {', '.join(unstable)}"
               if unstable else "the printed minus gives other ζ values")
    lines += ["", f"r∞ at the scenario's held steer angle ({', '.join(map(_angle, angles))}); — where "
              "the car is past its critical speed. The derivation tables are in "
              "`<car>_derivation.csv` (SI units). Corrections to the study's printed formulas: "
              f"N_r = +(a²Cf + b²Cr)/V ({printed}; the plus reproduces the study's ζ column), c "
              "carries a leading minus, the initial yaw acceleration is N_δ δ / I_z, and the "
              "underdamped phase Φ and constant X include that initial acceleration.", ""]
    return lines


def _figures_section(comparisons: list[Comparison]) -> list[str]:
    modes = sorted({(c.scenario.speed.mode, c.scenario.speed.drive_force, c.scenario.speed.drag_coefficient,
                     c.scenario.speed.initial) for c in comparisons})
    speed_text = "; ".join(
        f"{mode} mode" + (f", {force / 1e3:g} kN drive against {drag:g}·u·|u| drag" if mode == "drive"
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
    for number, c in enumerate(comparisons, start=5):
        lines += [f"![{c.scenario.name}]({c.scenario.name}_overlay.png)", "",
                  f"*Fig. {number} — {c.scenario.name}: multibody and theory, and multibody − theory.*",
                  ""]
    return lines


def _metrics_section(comparisons: list[Comparison]) -> list[str]:
    lines = ["## Metrics of each manoeuvre", "",
             "Each car's metrics are its manoeuvre's (the step: ISO 7401, with the theory's exact "
             "r∞ and a_y∞ as its steady values and the multibody's the mean of the last 0.5 s). "
             "— : does not exist (a peak the response never comes back down from, overshoot 0; "
             "a metric that needs the car after a spin; theory past its critical speed).", ""]
    for c in comparisons:
        lines += [f"**{c.scenario.name}** — {c.scenario.steer.describe()}; "
                  f"{c.scenario.steer.reference_text()}", "",
                  "| metric | multibody | theory | unit |", "|---|---|---|---|"]
        stable = c.theory.info["stable"]
        lines += [f"| {name} | {_number(mb, 4)} | {_number(th if stable else None, 4)} | {unit} |"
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


def _tyres(r: Reconciliation) -> str:
    return "linear tyres" if r.tyre_model == "linear" else f"{r.tyre_model.replace('_', ' ')} tyres"


def _car_sentence(r: Reconciliation) -> str:
    steer = _angle(r.steer_deg)
    text = f"- **{r.name}** (ζ = {_number(r.zeta, 3)}, {_tyres(r)}): "
    if r.steer_deg == 0.0:
        return text + "no steer, nothing to reconcile."
    if r.theory is None:
        return text + (f"at {r.speed:g} m/s the linear car is past its critical speed "
                       f"({r.speed_limit:.1f} m/s): theory has no steady state to compare with.")
    text += (f"in the linear regime (constant speed, {_angle(SMALL_STEER_DEG[0])}) the multibody car "
             f"is {_percent(r.small_steer[SMALL_STEER_DEG[0]], r.theory)} from theory, at "
             f"{_angle(SMALL_STEER_DEG[1])} {_percent(r.small_steer[SMALL_STEER_DEG[1]], r.theory)}. "
             f"At {steer} the theory asks for {r.theory_lateral_acceleration_g:.2g} g of lateral "
             "acceleration; ")
    if r.constant is None:
        text += ("at constant speed the car " + ("spins" if r.constant_spun else "does not settle")
                 + " there. ")
    else:
        text += f"at constant speed the multibody car is {_percent(r.constant, r.theory)} from it. "
    if r.drive is None:
        return text + ("In drive mode it " + (f"spins at {r.drive_spin_time_s:g} s; after a spin the "
                       "drive force along the heading and the drag on u describe no real car, so "
                       "its speed and yaw rate are not compared." if r.drive_spin_time_s is not None
                       else f"has not settled within {SETTLE_END_TIME_S:g} s."))
    lost = r.final_speed < r.speed_at_steer
    text += (f"In drive mode (the study's setup) it enters the steer at {r.speed_at_steer:.2f} m/s "
             f"— not the theory's {r.speed:g} m/s — and ends at {r.final_speed:.2f} m/s, turning at "
             f"{r.drive:.2f} °/s ({_percent(r.drive, r.theory)} from theory at {r.speed:g} m/s). ")
    if r.theory_at_final_speed is None:
        return text + "At that end speed the linear car would be unstable."
    text += (f"Theory at the end speed gives {r.theory_at_final_speed:.2f} °/s "
             f"({_percent(r.drive, r.theory_at_final_speed)}): ")
    gap, rest = r.drive - r.theory, r.drive - r.theory_at_final_speed
    change = f"the speed {'lost' if lost else 'gained'} in the turn"
    if abs(rest) <= 0.5 * abs(gap):
        text += f"{change} accounts for most of the gap"
    elif rest * gap < 0:
        text += f"{change} more than accounts for the gap"
    else:
        text += f"{change} explains less than half of the gap"
    large = None if r.constant is None else r.constant - r.theory
    if large is not None and rest * large > 0:
        return text + "; what remains has the sign of the large-angle effect above."
    return text + "; what remains is not the large-angle effect measured at constant speed."


def _reconciliation_section(reconciliations: list[Reconciliation],
                            study: dict[str, dict]) -> list[str]:
    if not reconciliations:
        return []
    steer = _angle(reconciliations[0].steer_deg)
    small = [_angle(a) for a in SMALL_STEER_DEG]
    lines = ["## Reconciliation: why multibody and theory part, in numbers", "",
             f"Steady yaw rates in °/s at the scenario's steer angle, the mean of the last 0.5 s "
             f"of a {SETTLE_END_TIME_S:g} s run; the {' and '.join(small)} runs are scaled linearly "
             "to that angle. MB = multibody. — : no steady state (spun, not settled, or theory past "
             "its critical speed).", "",
             f"| car | steer | theory | MB const {small[0]} | MB const {small[1]} | MB const | "
             "MB drive | drive − theory | study's gap | speed at steer → end [m/s] | "
             "theory at those speeds |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in reconciliations:
        printed = study.get(r.name, {}).get("gap_deg_s")
        gap = "—" if r.drive is None or r.theory is None else f"{r.drive - r.theory:+.2f}"
        lines.append(
            f"| {r.name} | {_angle(r.steer_deg)} | {_yaw(r.theory)} | "
            f"{_yaw(r.small_steer[SMALL_STEER_DEG[0]])} | {_yaw(r.small_steer[SMALL_STEER_DEG[1]])} | "
            f"{_yaw(r.constant)} | {_yaw(r.drive)} | {gap} | {'±%g' % printed if printed else '—'} | "
            f"{r.speed_at_steer:.2f} → {r.final_speed:.2f} | {_yaw(r.theory_at_steer_speed)} → "
            f"{_yaw(r.theory_at_final_speed)} |")
    lines += ["", "What the numbers say:", ""] + [_car_sentence(r) for r in reconciliations]
    ramps = {ramp: [r.ramp_difference_percent[ramp] for r in reconciliations
                    if r.ramp_difference_percent[ramp] is not None] for ramp in RAMPS_S}
    if all(ramps.values()):
        lines.append(
            f"- **Steer ramp**: the theory applies an ideal step at the midpoint of the ramp. With a "
            f"{RAMPS_S[0]:g} s ramp the largest transient difference (constant speed, {small[0]}) is "
            f"{max(ramps[RAMPS_S[0]]):.3g} % of the steady yaw rate, with a {RAMPS_S[1]:g} s ramp "
            f"{max(ramps[RAMPS_S[1]]):.3g} %.")
    return lines + [""] + _study_lines(reconciliations, study, steer)


def _study_lines(reconciliations: list[Reconciliation], study: dict[str, dict], steer: str) -> list[str]:
    """The study's printed numbers beside this run's (only for the study's own cars)."""
    by_name = {r.name: r for r in reconciliations if r.name in study}
    if not by_name:
        return []
    lines = ["**The study's printed numbers beside these.**", ""]
    zetas = [(n, study[n]["zeta"], r.zeta) for n, r in by_name.items()]
    same = all(z is not None and round(z, 2) == zs for _, zs, z in zetas)
    lines.append("- ζ: " + ", ".join(f"{n} {zs:g} in the study, {_number(z, 3)} here" for n, zs, z in zetas)
                 + (" — the same to the study's two decimals." if same else "."))
    linear = [abs(r.small_steer[SMALL_STEER_DEG[0]] - r.theory) / abs(r.theory) for r in by_name.values()
              if r.theory and r.small_steer[SMALL_STEER_DEG[0]] is not None]
    gaps = [(n, study[n]["gap_deg_s"], r.drive - r.theory) for n, r in by_name.items()
            if r.drive is not None and r.theory is not None]
    if gaps:
        text = ("- Gaps: the study's ADAMS and spreadsheet steady yaw rates were "
                + ", ".join(f"±{g:g} °/s apart ({n})" for n, g, _ in gaps) + ". ")
        if linear:
            text += (f"Here model and theory agree to {100 * max(linear):.2g} % or better in the "
                     f"linear regime; at {steer} in drive mode they are "
                     + ", ".join(f"{d:+.1f} °/s ({n})" for n, _, d in gaps) + ". ")
        larger = [n for n, g, d in gaps if abs(d) > g]
        text += ("Every gap here is smaller than the study's." if not larger else
                 f"Larger than the study's for {', '.join(larger)}, smaller for the rest; the "
                 "sentences above say which effect makes each.")
        lines.append(text)
    if "over" in by_name and "critical" in by_name and by_name["over"].theory and by_name["critical"].theory:
        over, critical = by_name["over"], by_name["critical"]
        ratio = over.theory / critical.theory
        text = (f"- The overdamped curve: the study's ADAMS model had the over car turning faster "
                f"than the critical one, which its spreadsheet refuted. The corrected theory gives "
                f"{over.theory:.1f} against {critical.theory:.1f} °/s ({ratio:.2g}×) and so "
                + ("agrees with the ADAMS model" if ratio > 1 else "agrees with the spreadsheet")
                + f". ζ = {_number(over.zeta, 3)} says how the yaw rate approaches its steady value, "
                "not how large it is")
        if over.speed_kind == "critical_speed":
            text += (f"; the over car oversteers and runs at {100 * over.speed / over.speed_limit:.0f} % "
                     f"of its critical speed ({over.speed_limit:.1f} m/s), where the steady yaw gain "
                     "grows without bound")
        lines.append(text + ".")
    return lines + [""]


def render(comparisons: list[Comparison], reconciliations: list[Reconciliation]) -> str:
    """The report as Markdown (figures referenced by file name beside it)."""
    lines = ["# Steering response of a system — reproduced with exu_bicycle", "",
             f"Generated by exu_bicycle {__version__} (`exu-bicycle report`). The study (Milliken's "
             "small hatchback, 5° step steer at 120 km/h) built a three-block ADAMS bicycle and a "
             "spreadsheet of the linear closed form and found them 5–13 °/s apart. Here the car is "
             "an Exudyn multibody model, checked against an independent ODE of the same equations, "
             "and the theory is the corrected closed form. Every number below comes from this run; "
             "the scenarios are in each CSV's metadata.", ""]
    lines += _cars_section(comparisons) + _figures_section(comparisons) + _metrics_section(comparisons)
    study = {c.scenario.name: study_numbers(c.scenario) for c in comparisons}
    lines += _reconciliation_section(reconciliations, {n: v for n, v in study.items() if v})
    held = [c.scenario.name for c in comparisons if not c.scenario.steer.RECONCILE]
    if held and reconciliations:
        lines += [f"*Not reconciled: {', '.join(held)} — their inputs return to straight ahead, "
                  "so there is no steady state to reconcile; compare their metrics above.*", ""]
    return "\n".join(lines) + "\n"


# --- the CoG curve ------------------------------------------------------------------------------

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
    from ..sweeps.grid import load_sweep, prepare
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


def run_sweep_section(definition: pathlib.Path, out: pathlib.Path, workers: int | None = None) -> SweepSection:
    """Run a report sweep definition (:func:`load_report_sweep`) on the local cores and draw
    its curves with the marks.

    The table, ``out/<definition stem>_sweep.csv``, is the report's own: a rerun of the same
    sweep resumes it, and after an edit of the definition or of its scenario (another sweep)
    the report replaces its earlier table instead of refusing it. A file of
    ``exu-bicycle sweep`` at that path is never replaced (SweepFileError: use another --out).
    """
    from ..plotting import save
    from ..plotting.sweeps import sweep_figure
    from ..sweeps.executors import open_engine
    from ..sweeps.run import run_sweep
    base, variations, marks = load_report_sweep(definition)
    key = next(iter(variations))
    stem = pathlib.Path(definition).stem  # cog.toml -> cog_sweep.csv
    table = out / f"{stem}_sweep.csv"
    with open_engine("local", workers) as engine:
        rows = run_sweep(base, variations, executor=engine.executor, path=table, workers=engine.workers,
                         report=stem)
    panels = {name: base.steer.METRICS[name] for name in base.steer.SWEEP_PANELS}
    figure = save(sweep_figure(rows, key, marks, metrics=panels),
                           out / f"{stem}_sweep.png")
    return SweepSection(rows, key, marks, figure, table, base)


def _sweep_lines(section: SweepSection) -> list[str]:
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
    shown = list(steer.SWEEP_PANELS[:2])
    lines += ["", f"| mark | {section.key} | ζ | "
              + " | ".join(f"{name} theory / multibody [{steer.METRICS[name]}]" for name in shown)
              + " | spun out |", "|---|---|---|" + "---|" * len(shown) + "---|"]
    for name, value in section.marks.items():
        row = min(rows, key=lambda r: abs(r[section.key] - value))
        cells = " | ".join(f"{_number(row.get('theory_' + metric), 4)} / {_number(row.get(metric), 4)}"
                           for metric in shown)
        lines.append(f"| {name} | {row[section.key]:g} | {_number(row['zeta'], 3)} | {cells} | "
                     f"{'—' if row['spun_out'] is None else yes_no(row['spun_out'])} |")
    return lines + [""]


def write_report(scenarios: list[Scenario], out: pathlib.Path,
                 sweep: pathlib.Path | None = None) -> tuple[pathlib.Path, list]:
    """Run the study (and a sweep definition, if given) and write ``out/report.md`` with all
    the files it refers to."""
    from ..export.atomic import write_text
    comparisons, paths = write_outputs(scenarios, out)
    text = render(comparisons, [reconcile(s) for s in scenarios if s.steer.RECONCILE])
    if sweep is not None:
        section = run_sweep_section(sweep, out)
        paths += [section.table, section.figure]
        text += "\n" + "\n".join(_sweep_lines(section))
    return write_text(out / "report.md", text), paths


__all__ = ["STUDY_PRINTED", "SweepSection", "render", "run_sweep_section", "write_outputs",
           "write_report"]
