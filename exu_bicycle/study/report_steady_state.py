"""The report's ISO 4138 section: the study's cars with Magic Formula tyres through the three
steady-state methods (:mod:`.steady_state`), their handling diagrams and how each ends."""
from __future__ import annotations

import math
import pathlib

from ..analysis.steady_state import FIT_M_S2
from ..parameters import Scenario
from ..schema import GRAVITY
from .markdown import number
from .printed import STUDY_PRINTED, study_numbers
from .steady_state import magic_formula_diagrams


def steady_state_section(scenarios: list[Scenario], out: pathlib.Path) -> tuple[list[str], list]:
    """ISO 4138 on the study's cars with Magic Formula tyres: the three methods' handling
    diagrams (``handling_diagrams.png``), K at low a_y and how and where each diagram ends.
    Empty unless the report has the study's three cars (:func:`.printed.study_numbers`)."""
    cars = [s for s in scenarios if study_numbers(s) is not None]
    if {s.name for s in cars} != set(STUDY_PRINTED):
        return [], []
    from ..plotting import save
    from ..plotting.steady_state import handling_diagrams_figure
    diagrams = magic_formula_diagrams(cars)
    figure = save(handling_diagrams_figure(diagrams), out / "handling_diagrams.png")
    lines = ["## Steady-state circular driving (ISO 4138), Magic Formula tyres", "",
             "The study's cars with Magic Formula tyres (peak μ·axle load, μ = "
             f"{cars[0].tyres.friction_coefficient:g}, slope at zero slip the linear cornering "
             "stiffness) through the three ISO 4138 methods at their defaults "
             "(`exu-bicycle steady-state CAR --method ...`; docs/steady_state.md has "
             f"them). K: the slope of δ − l/R over {FIT_M_S2[0]:g}–{FIT_M_S2[1]:g} m/s²; the "
             "limit: the largest a_y, with the axle slip angles there (the axle that saturates "
             "slips more).", "", "![handling diagrams](handling_diagrams.png)", "",
             "*Handling diagrams: understeer δ − l/R against a_y, each method, with the linear "
             "theory's K·a_y (dashed).*", "",
             "| car | method | K [°/g] | theory K [°/g] | ends in | at a_y [m/s²] | [g] | "
             "\\|α_f\\| [°] | \\|α_r\\| [°] | largest \\|β\\| after [°] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name, states in diagrams.items():
        for method, state in states.items():
            limit = state.limit
            lines.append(f"| {name} | {method} | {number(state.understeer_gradient_deg_g, 3)} | "
                         f"{number(state.theory_gradient_deg_g, 3)} | {limit.kind} | "
                         f"{number(limit.lateral_acceleration, 3)} | "
                         f"{number(limit.lateral_acceleration / GRAVITY, 3)} | "
                         f"{number(limit.slip_angle_front_deg, 3)} | "
                         f"{number(limit.slip_angle_rear_deg, 3)} | "
                         f"{number(limit.sideslip_after_deg, 3)} |")
    lines.append("")
    threshold = math.degrees(cars[0].simulation.spin_sideslip)
    for name, states in diagrams.items():
        ends = {}
        for method, state in states.items():
            ends.setdefault(state.limit.kind, []).append((method, state))
        parts = []
        for kind, found in ends.items():
            methods = ", ".join(method for method, _ in found)
            if kind == "not reached":
                parts.append(f"{methods}: no limit before the run ended (largest a_y "
                             + ", ".join(f"{s.limit.lateral_acceleration:.2f}" for _, s in found) + " m/s²)")
                continue
            at = [s.limit.lateral_acceleration for _, s in found]
            slide = max(s.limit.sideslip_after_deg for _, s in found)
            parts.append(f"{kind} at {min(at):.2f}–{max(at):.2f} m/s² ({min(at) / GRAVITY:.3f}–"
                         f"{max(at) / GRAVITY:.3f} g; {methods}); |β| past it up to {slide:.1f}°"
                         + ("" if kind == "spin" else f", below the spin threshold {threshold:g}°"))
        lines.append(f"- **{name}**: " + "; ".join(parts) + ".")
    lines.append("")
    return lines, [figure]
