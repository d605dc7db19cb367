"""The whole study in one go: runs, theory, comparison, figures, reconciliation, report.md.

The reconciliation answers the study's open question — why its ADAMS model and its
spreadsheet disagreed — with the tool's own runs, one effect at a time:

1. model vs theory where theory holds: constant speed, 0.05° (linear regime);
2. steer size: constant speed at 0.5° and 5°, scaled to 5° (nonlinear kinematics:
   atan slip angles, cos δ of the steered wheel, large sideslip);
3. speed: drive mode (the study's setup) settles at sqrt(F/c_d) = 33.65 m/s before the
   steer, not the theory's 33.3 m/s, and slows in the turn; theory evaluated at those
   speeds shows how much of the gap that is;
4. the finite steer ramp: the theory's ideal step at the ramp's midpoint against the real
   0.01 s ramp (and a 0.2 s one), as the largest transient difference.
"""
from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass

import numpy as np

from .compare import Comparison, compare, write_comparison, write_derivation, write_figures
from .linear import (characteristic_speed, damping_class, derivation, steady_yaw_gain,
                     understeer_gradient, yaw_rate_step_response)
from .metrics import has_settled, steady_value
from .parameters import Scenario
from .simulate import simulate

#: The study's printed numbers (reference/steering-response-report.txt): its ζ column and
#: the steady yaw-rate gaps between its ADAMS model and its spreadsheet [deg/s].
STUDY_PRINTED = {"critical": {"zeta": 0.99, "gap_deg_s": 13.0},
                 "under": {"zeta": 0.65, "gap_deg_s": 5.0},
                 "over": {"zeta": 1.69, "gap_deg_s": 10.0}}

STEER_ANGLES_DEG = (0.05, 0.5, 5.0)
RAMPS_S = (0.01, 0.2)
SETTLE_END_TIME_S = 20.0
"""The reconciliation runs last this long so that even the overdamped car's slow mode
(1/f = 1.4 s) has settled to 1e-5 when the steady value is taken."""


@dataclass(frozen=True)
class Reconciliation:
    """The effects that separate multibody and theory for one car (all yaw rates at the
    scenario's steer angle, linear runs scaled to it) [deg/s, m/s]. A run that does not
    settle within :data:`SETTLE_END_TIME_S` has None as its steady yaw rate."""

    name: str
    zeta: float | None
    steer_deg: float
    theory: float
    constant: dict[float, float | None]
    drive: float | None
    speed_at_steer: float
    final_speed: float
    theory_at_steer_speed: float
    theory_at_final_speed: float
    ramp_difference_percent: dict[float, float]
    theory_lateral_acceleration_g: float
    speed: float
    speed_kind: str
    speed_limit: float


def _settled_yaw_rate(result) -> float | None:
    """Steady yaw rate of a run, or None if it has not settled or the car has spun."""
    if result.info["spun_out"] or not has_settled(result.time, result["yaw_rate_deg_s"]):
        return None
    return steady_value(result.time, result["yaw_rate_deg_s"])


def reconcile(scenario: Scenario) -> Reconciliation:
    """Run the reconciliation set for one car (module docstring)."""
    from .parameters import GRAVITY
    steer_deg = math.degrees(scenario.steer.angle)
    long = scenario.updated({"simulation.end_time": max(SETTLE_END_TIME_S, scenario.simulation.end_time)})
    constant_speed = long.updated({"speed.mode": "constant"})
    constant = {}
    for angle in STEER_ANGLES_DEG:
        steady = _settled_yaw_rate(simulate(constant_speed.updated({"steer.angle_deg": angle})))
        constant[angle] = None if steady is None else steady * steer_deg / angle
    drive_run = simulate(long.updated({"speed.mode": "drive"}))
    speed_at_steer = float(np.interp(scenario.steer.start, drive_run.time, drive_run["speed_m_s"]))
    final_speed = float(drive_run["speed_m_s"][-1])
    ramps = {}
    for ramp in RAMPS_S:
        small = scenario.updated({"speed.mode": "constant", "steer.angle_deg": 0.05,
                                  "steer.duration": ramp})
        run = simulate(small)
        theory = np.degrees(yaw_rate_step_response(small, run.time))
        steady = math.degrees(steady_yaw_gain(small) * small.steer.angle)
        ramps[ramp] = 100.0 * float(np.abs(run["yaw_rate_deg_s"] - theory).max()) / abs(steady)
    gain = steady_yaw_gain(scenario)
    table = {row.symbol: row.value for row in derivation(scenario)}
    kind, limit = characteristic_speed(scenario)

    def theory_at(speed):
        return math.degrees(steady_yaw_gain(scenario, speed) * scenario.steer.angle)
    return Reconciliation(
        name=scenario.name, zeta=table["zeta"], steer_deg=steer_deg,
        theory=math.degrees(gain * scenario.steer.angle), constant=constant,
        drive=_settled_yaw_rate(drive_run), speed_at_steer=speed_at_steer, final_speed=final_speed,
        theory_at_steer_speed=theory_at(speed_at_steer), theory_at_final_speed=theory_at(final_speed),
        ramp_difference_percent=ramps,
        theory_lateral_acceleration_g=gain * scenario.steer.angle * scenario.speed.initial / GRAVITY,
        speed=scenario.speed.initial, speed_kind=kind, speed_limit=limit)


def write_outputs(scenarios: list[Scenario], out: pathlib.Path) -> tuple[list[Comparison], list]:
    """Every per-scenario file of the study: run CSV/ADAMS, linear CSV, derivation,
    comparison and metrics CSV, and the figures. Returns the comparisons and paths."""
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


def printed_nr_stiffness(scenario: Scenario) -> float:
    """k [N m] computed with the study's printed sign, N_r = -(a²Cf + b²Cr)/V (erratum)."""
    from .linear import stability_derivatives
    d = stability_derivatives(scenario)
    mv = scenario.vehicle.mass * scenario.speed.initial
    return d.N_beta + (d.Y_beta * -d.N_r - d.N_beta * d.Y_r) / mv


def _number(value, digits=3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return f"{value:.{digits}g}" if abs(value) < 1e4 else f"{value:.4g}"


def render(comparisons: list[Comparison], reconciliations: list[Reconciliation]) -> str:
    """The report as Markdown (figures referenced by file name beside it)."""
    from . import __version__
    lines = ["# Steering response of a system — reproduced with exu_bicycle", "",
             f"Generated by exu_bicycle {__version__} (`exu-bicycle report`). The study "
             "(Milliken's small hatchback, 5° step steer at 120 km/h) built a three-block ADAMS "
             "bicycle and a spreadsheet of the linear closed form and found them 5–13 °/s apart. "
             "Here the same car is an Exudyn multibody model, checked against an independent ODE "
             "of the same equations, and the theory is the corrected closed form. All figures and "
             "tables below come from this run; the scenarios are in each CSV's metadata.",
             "", "## The cars and the linear theory", "",
             "| car | a [m] | F/R | ζ (study) | ζ | class | ω_n [rad/s] | r∞ at 5° [°/s] | "
             "K [°/g] | characteristic / critical speed [m/s] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for c in comparisons:
        s = c.scenario
        table = {row.symbol: row.value for row in derivation(s)}
        label, speed = characteristic_speed(s)
        front = 100 * s.vehicle.cog_to_rear_axle / s.vehicle.wheelbase
        printed = STUDY_PRINTED.get(s.name, {}).get("zeta")
        lines.append(
            f"| {s.name} | {s.vehicle.cog_to_front_axle:.2f} | {front:.0f}/{100 - front:.0f} | "
            f"{_number(printed)} | {_number(table['zeta'], 4)} | {damping_class(table['zeta'])} | "
            f"{_number(table['omega_n'], 4)} | {_number(math.degrees(table['r_inf']), 4)} | "
            f"{_number(math.degrees(understeer_gradient(s)), 3)} | "
            f"{label.replace('_', ' ')} {_number(speed, 4)} |")
    unstable = [c.scenario.name for c in comparisons if printed_nr_stiffness(c.scenario) <= 0.0]
    printed_note = (f"with the printed minus, k <= 0 — an unstable car — for {', '.join(unstable)}"
                    if unstable else "the printed minus changes every ζ")
    speed = comparisons[0].scenario.speed if comparisons else None
    lines += ["", "The derivation tables are in `<car>_derivation.csv` (SI units). Corrections to the "
              f"study's printed formulas: N_r = +(a²Cf + b²Cr)/V ({printed_note}; the plus "
              "reproduces the study's own ζ column), c carries a leading minus, the initial yaw "
              "acceleration is N_δ δ / I_z, and the underdamped phase Φ and constant X include "
              "that initial acceleration.", "",
              "## Figures", "",
              "![speed](fig2_speed.png)", "",
              (f"*Fig. 2 — speed, {speed.mode} mode ({speed.drive_force / 1e3:g} kN drive against "
               f"{speed.drag_coefficient:g}·u·|u| drag).*" if speed else "*Fig. 2 — speed.*"), "",
              "![multibody](fig3_yaw_rate_multibody.png)", "",
              "*Fig. 3 — yaw rate, multibody model.*", "",
              "![theory](fig4_yaw_rate_theory.png)", "",
              "*Fig. 4 — yaw rate, linear theory (ideal step at the ramp's midpoint, 33.3 m/s).*", ""]
    for number, c in enumerate(comparisons, start=5):
        lines += [f"![{c.scenario.name}]({c.scenario.name}_overlay.png)", "",
                  f"*Fig. {number} — {c.scenario.name}: multibody vs theory, and their difference.*", ""]
    lines += ["## Step-steer metrics (ISO 7401; times from t0 = steer at 50 %)", ""]
    for c in comparisons:
        lines += [f"**{c.scenario.name}**", "", "| metric | multibody | theory | unit |",
                  "|---|---|---|---|"]
        lines += [f"| {name} | {_number(mb, 4)} | {_number(th, 4)} | {unit} |"
                  for name, mb, th, unit in c.metric_rows()]
        for kind, metrics in (("multibody", c.multibody_metrics), ("theory", c.theory_metrics)):
            if not metrics.settled:
                lines.append(f"\n*The {kind} yaw rate has not settled by the end of the 7 s run: "
                             "its steady values are provisional.*")
        lines.append("")
    lines += _reconciliation_section(reconciliations)
    return "\n".join(lines) + "\n"


def _yaw(value) -> str:
    return "no steady state" if value is None else f"{value:.2f}"


def _percent(value, reference) -> str:
    return "—" if value is None else f"{100 * (value - reference) / reference:+.3g} %"


def _reconciliation_section(reconciliations: list[Reconciliation]) -> list[str]:
    angle = reconciliations[0].steer_deg if reconciliations else 5.0
    lines = ["## Reconciliation: why multibody and theory part, in numbers", "",
             f"Steady yaw rates in °/s at {angle:g}° of steer (mean of the last 0.5 s of a "
             f"{SETTLE_END_TIME_S:g} s run, so every car has settled); runs at smaller angles are "
             f"scaled linearly to {angle:g}°. \"MB\" is the multibody model. Theory at the "
             "scenario's 33.3 m/s unless stated.", "",
             "| car | theory | MB const 0.05° | MB const 0.5° | MB const 5° | MB drive 5° | "
             "drive − theory | study's gap | speed at steer → end [m/s] | theory at those speeds |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in reconciliations:
        printed = STUDY_PRINTED.get(r.name, {}).get("gap_deg_s")
        gap = "—" if r.drive is None else f"{r.drive - r.theory:+.2f}"
        lines.append(
            f"| {r.name} | {r.theory:.2f} | {_yaw(r.constant[0.05])} | {_yaw(r.constant[0.5])} | "
            f"{_yaw(r.constant[5.0])} | {_yaw(r.drive)} | {gap} | "
            f"{'±%g' % printed if printed else '—'} | {r.speed_at_steer:.2f} → {r.final_speed:.2f} | "
            f"{r.theory_at_steer_speed:.2f} → {r.theory_at_final_speed:.2f} |")
    lines += ["", "What the numbers say:", ""]
    for r in reconciliations:
        text = (f"- **{r.name}** (ζ = {_number(r.zeta, 3)}): in the linear regime (constant speed, "
                f"0.05°) the multibody car is {_percent(r.constant[0.05], r.theory)} from theory, "
                f"at 0.5° {_percent(r.constant[0.5], r.theory)}. ")
        big = r.constant[5.0]
        text += (f"At {r.steer_deg:g}° the linear tyres are asked for "
                 f"{r.theory_lateral_acceleration_g:.1f} g of lateral acceleration; ")
        text += ("at constant speed the car then never settles (it spins: linear tyres do not "
                 "saturate and the speed is held). " if big is None else
                 f"at constant speed the large slip and steer angles (atan, cos δ) move it "
                 f"{_percent(big, r.theory)}. ")
        if r.drive is not None:
            text += (f"In drive mode it enters the steer at {r.speed_at_steer:.2f} m/s and ends at "
                     f"{r.final_speed:.2f} m/s: the tyres' lateral forces have components against "
                     f"the direction of travel that the fixed drive force does not make up. "
                     f"Theory at the end speed gives {r.theory_at_final_speed:.2f} °/s against the "
                     f"multibody {r.drive:.2f} °/s ({_percent(r.drive, r.theory_at_final_speed)}).")
        lines.append(text)
    ramp_small = max(r.ramp_difference_percent[RAMPS_S[0]] for r in reconciliations)
    ramp_long = max(r.ramp_difference_percent[RAMPS_S[1]] for r in reconciliations)
    lines += [
        f"- **Steer ramp**: the theory applies an ideal step at the midpoint of the ramp. With the "
        f"study's {RAMPS_S[0]:g} s ramp the largest transient difference (constant speed, 0.05°) is "
        f"{ramp_small:.3f} % of the steady yaw rate; a {RAMPS_S[1]:g} s ramp makes it "
        f"{ramp_long:.2f} %, all of it in the first few tenths of a second.", ""]
    lines += _study_paragraph(reconciliations)
    return lines


def _study_paragraph(reconciliations: list[Reconciliation]) -> list[str]:
    """The study's printed numbers beside ours (only what this run's numbers support)."""
    by_name = {r.name: r for r in reconciliations}
    lines = ["**The study's own numbers beside these.**", ""]
    printed = [(n, STUDY_PRINTED[n]["zeta"], by_name[n].zeta) for n in STUDY_PRINTED if n in by_name]
    if printed:
        lines.append("- ζ column: " + ", ".join(
            f"{n} {z_study:g} (here {_number(z, 3)})" for n, z_study, z in printed)
            + (" — reproduced to the two printed decimals." if all(
                z is not None and round(z, 2) == zs for _, zs, z in printed) else "."))
    gaps = [(n, STUDY_PRINTED[n]["gap_deg_s"], by_name[n]) for n in STUDY_PRINTED if n in by_name]
    linear = [abs(r.constant[0.05] - r.theory) / r.theory for _, _, r in gaps
              if r.constant[0.05] is not None]
    if gaps:
        lines.append(
            "- Gaps: the study's ADAMS and spreadsheet curves were "
            + ", ".join(f"±{g:g} °/s ({n})" for n, g, _ in gaps) + " apart. Here, in the linear "
            f"regime, model and theory agree to {100 * max(linear):.2f} % at most; at 5° in drive "
            "mode they are " + ", ".join(
                f"{r.drive - r.theory:+.1f} °/s ({n})" for n, _, r in gaps if r.drive is not None)
            + ", the multibody car below the theory because it slows in the turn. A correct "
            "model and a correct spreadsheet do not leave the study's gaps.")
    if "over" in by_name and "critical" in by_name:
        over, critical = by_name["over"], by_name["critical"]
        lines.append(
            f"- The overdamped curve: the study's ADAMS model had the 50/50 car turning faster than "
            f"the critical one and its spreadsheet refuted that. The corrected theory gives "
            f"{over.theory:.1f} °/s against {critical.theory:.1f} °/s at 5° "
            f"({over.theory / critical.theory:.1f}×): "
            + ("it agrees with ADAMS. " if over.theory > critical.theory else "it agrees with the spreadsheet. ")
            + _speed_note(over))
    return lines + [""]


def _speed_note(r: Reconciliation) -> str:
    text = (f"ζ = {_number(r.zeta, 3)} says how the yaw rate approaches its steady value, not how "
            "large that is")
    if r.speed_kind == "critical_speed":
        text += (f"; this car oversteers and runs at {r.speed:g} m/s, "
                 f"{100 * r.speed / r.speed_limit:.0f} % of its critical speed "
                 f"{r.speed_limit:.1f} m/s, where the steady yaw gain grows without bound")
    return text + "."


@dataclass(frozen=True)
class SweepSection:
    """A parameter study shown in the report: its rows, varied key, marks and figure."""

    rows: list
    key: str
    marks: dict[str, float]
    figure: pathlib.Path
    table: pathlib.Path


def run_sweep_section(definition: pathlib.Path, out: pathlib.Path, workers: int | None = None) -> SweepSection:
    """Run a sweep definition (:func:`exu_bicycle.parameter_study.load_sweep`) on the local cores and
    draw its curves with the marks."""
    from . import plotting
    from .executors import open_engine
    from .parameter_study import load_sweep, run_sweep
    base, variations, marks = load_sweep(definition)
    key = next(iter(variations))
    table = out / f"{base.name}_sweep.csv"
    with open_engine("local", workers) as engine:
        rows = run_sweep(base, variations, executor=engine.executor, path=table,
                         workers=engine.workers)
    figure = plotting.save(plotting.sweep_figure(rows, key, marks), out / f"{base.name}_sweep.png")
    return SweepSection(rows, key, marks, figure, table)


def _sweep_lines(section: SweepSection) -> list[str]:
    rows = sorted(section.rows, key=lambda r: r[section.key])
    unstable = [r[section.key] for r in rows if not r["stable"]]
    spun = [r[section.key] for r in rows if r["spun_out"]]
    critical = [(a[section.key], b[section.key]) for a, b in zip(rows, rows[1:])
                if a["zeta"] is not None and b["zeta"] is not None and (a["zeta"] - 1) * (b["zeta"] - 1) <= 0]
    lines = ["## The CoG curve", "",
             f"![sweep]({section.figure.name})", "",
             f"*{len(rows)} runs of `{section.key}` from {rows[0][section.key]:g} to "
             f"{rows[-1][section.key]:g} (table: `{section.table.name}`); the study's cars are "
             "marked. Theory as lines, multibody as points, crosses where the car spun.*", ""]
    if critical:
        lines.append(f"- ζ = 1 between {critical[0][0]:g} and {critical[0][1]:g}: forward of it the "
                     "response is underdamped, behind it overdamped.")
    if unstable:
        lines.append(f"- From {min(unstable):g} on the linear car is past its critical speed "
                     "(unstable) at this speed.")
    if spun:
        lines.append(f"- The multibody car spins (sideslip beyond the spin threshold) from "
                     f"{min(spun):g} on.")
    lines += ["", "| mark | " + section.key + " | ζ | theory gain [1/s] | multibody gain [1/s] | "
              "overshoot theory / multibody [%] | spun out |", "|---|---|---|---|---|---|---|"]
    for name, value in section.marks.items():
        row = min(rows, key=lambda r: abs(r[section.key] - value))
        lines.append(f"| {name} | {row[section.key]:g} | {_number(row['zeta'], 3)} | "
                     f"{_number(row['theory_yaw_gain_1_s'], 4)} | {_number(row['yaw_gain_1_s'], 4)} | "
                     f"{_number(row['theory_overshoot_percent'], 3)} / {_number(row['overshoot_percent'], 3)} | "
                     f"{row['spun_out']} |")
    return lines + [""]


def write_report(scenarios: list[Scenario], out: pathlib.Path,
                 sweep: pathlib.Path | None = None) -> tuple[pathlib.Path, list]:
    """Run the study (and a sweep definition, if given) and write ``out/report.md`` with all
    the files it refers to."""
    from .export import _write_atomically
    comparisons, paths = write_outputs(scenarios, out)
    reconciliations = [reconcile(s) for s in scenarios]
    text = render(comparisons, reconciliations)
    if sweep is not None:
        section = run_sweep_section(sweep, out)
        paths += [section.table, section.figure]
        text += "\n" + "\n".join(_sweep_lines(section))
    report = _write_atomically(out / "report.md", text)
    return report, paths


__all__ = ["Reconciliation", "reconcile", "render", "write_outputs", "write_report"]
