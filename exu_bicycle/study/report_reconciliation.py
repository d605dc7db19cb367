"""The report's reconciliation section: the runs of :mod:`.reconciliation` as a table and, car by
car, what the numbers say; and the study's own printed numbers beside this run's."""
from __future__ import annotations

from .markdown import angle, number, percent, yaw_rate
from .reconciliation import RAMPS_S, SETTLE_END_TIME_S, SMALL_STEER_DEG, Reconciliation


def _tyres(r: Reconciliation) -> str:
    return "linear tyres" if r.tyre_model == "linear" else f"{r.tyre_model.replace('_', ' ')} tyres"


def _car_sentence(r: Reconciliation) -> str:
    steer = angle(r.steer_deg)
    text = f"- **{r.name}** (ζ = {number(r.zeta, 3)}, {_tyres(r)}): "
    if r.steer_deg == 0.0:
        return text + "no steer, nothing to reconcile."
    if r.theory is None:
        return text + (f"at {r.speed:g} m/s the linear car is past its critical speed "
                       f"({r.speed_limit:.1f} m/s): theory has no steady state to compare with.")
    text += (f"in the linear regime (constant speed, {angle(SMALL_STEER_DEG[0])}) the multibody car "
             f"is {percent(r.small_steer[SMALL_STEER_DEG[0]], r.theory)} from theory, at "
             f"{angle(SMALL_STEER_DEG[1])} {percent(r.small_steer[SMALL_STEER_DEG[1]], r.theory)}. "
             f"At {steer} the theory asks for {r.theory_lateral_acceleration_g:.2g} g of lateral "
             "acceleration; ")
    if r.constant is None:
        text += ("at constant speed the car " + ("spins" if r.constant_spun else "does not settle")
                 + " there. ")
    else:
        text += f"at constant speed the multibody car is {percent(r.constant, r.theory)} from it. "
    if r.drive is None:
        return text + ("In drive mode it " + (f"spins at {r.drive_spin_time_s:g} s; after a spin the "
                       "drive force along the heading and the drag on u describe no real car, so "
                       "its speed and yaw rate are not compared." if r.drive_spin_time_s is not None
                       else f"has not settled within {SETTLE_END_TIME_S:g} s."))
    lost = r.final_speed < r.speed_at_steer
    text += (f"In drive mode (the study's setup) it enters the steer at {r.speed_at_steer:.2f} m/s "
             f"— not the theory's {r.speed:g} m/s — and ends at {r.final_speed:.2f} m/s, turning at "
             f"{r.drive:.2f} °/s ({percent(r.drive, r.theory)} from theory at {r.speed:g} m/s). ")
    if r.theory_at_final_speed is None:
        return text + "At that end speed the linear car would be unstable."
    text += (f"Theory at the end speed gives {r.theory_at_final_speed:.2f} °/s "
             f"({percent(r.drive, r.theory_at_final_speed)}): ")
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


def reconciliation_section(reconciliations: list[Reconciliation],
                           study: dict[str, dict]) -> list[str]:
    """The section's Markdown lines; ``study``: the study's printed numbers of the cars that are
    the study's own (:func:`exu_bicycle.study.report.study_numbers`)."""
    if not reconciliations:
        return []
    steer = angle(reconciliations[0].steer_deg)
    small = [angle(a) for a in SMALL_STEER_DEG]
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
            f"| {r.name} | {angle(r.steer_deg)} | {yaw_rate(r.theory)} | "
            f"{yaw_rate(r.small_steer[SMALL_STEER_DEG[0]])} | "
            f"{yaw_rate(r.small_steer[SMALL_STEER_DEG[1]])} | "
            f"{yaw_rate(r.constant)} | {yaw_rate(r.drive)} | {gap} | "
            f"{f'±{printed:g}' if printed else '—'} | "
            f"{r.speed_at_steer:.2f} → {r.final_speed:.2f} | {yaw_rate(r.theory_at_steer_speed)} → "
            f"{yaw_rate(r.theory_at_final_speed)} |")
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
    lines.append("- ζ: " + ", ".join(f"{n} {zs:g} in the study, {number(z, 3)} here" for n, zs, z in zetas)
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
                + f". ζ = {number(over.zeta, 3)} says how the yaw rate approaches its steady value, "
                "not how large it is")
        if over.speed_kind == "critical_speed":
            text += (f"; the over car oversteers and runs at {100 * over.speed / over.speed_limit:.0f} % "
                     f"of its critical speed ({over.speed_limit:.1f} m/s), where the steady yaw gain "
                     "grows without bound")
        lines.append(text + ".")
    return lines + [""]
