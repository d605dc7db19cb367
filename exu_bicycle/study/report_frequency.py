"""The report's frequency-response section: the cars' chirps (:mod:`.frequency`), their Bode
figure and ISO 7401 characteristic values, multibody beside theory."""
from __future__ import annotations

import pathlib

from ..analysis.frequency import CHARACTERISTIC_VALUES
from ..parameters import Scenario
from .frequency import CHIRP_SETTINGS, chirp_scenario, run_frequency, write_frequency
from .markdown import number


def frequency_section(studies) -> list[str]:
    """The frequency-response section: the cars' Bode figure (``frequency_bode.png``) and their
    ISO 7401 frequency characteristic values, multibody (chirp) and theory
    (:mod:`exu_bicycle.study.frequency`)."""
    if not studies:
        return []
    names = [s.scenario.name for s in studies]
    lines = ["## Frequency response", "",
             "Each car at its speed.initial, constant speed, driven by a "
             f"{CHIRP_SETTINGS['steer.angle_deg']:g}° logarithmic swept sine "
             f"{CHIRP_SETTINGS['steer.frequency_start_hz']:g}–"
             f"{CHIRP_SETTINGS['steer.frequency_end_hz']:g} Hz over "
             f"{CHIRP_SETTINGS['steer.duration']:g} s; the multibody response is its H1 estimate "
             "(Welch segments), the theory the linear bicycle's transfer function. Gains per "
             "radian of road-wheel steer.", "", "![bode](frequency_bode.png)", "",
             f"*Frequency response of {', '.join(names)}: theory as lines, multibody as markers, "
             "coherence below.*", "",
             "| metric | unit | " + " | ".join(f"{n} multibody | {n} theory" for n in names) + " |",
             "|---|---|" + "---|---|" * len(names)]
    for metric, unit in CHARACTERISTIC_VALUES.items():
        cells = " | ".join(f"{number(s.multibody_values[metric], 4)} | {number(s.theory_values[metric], 4)}"
                           for s in studies)
        lines.append(f"| {metric} | {unit} | {cells} |")
    lowest = ", ".join(f"{s.scenario.name} {s.frequency[0]:.3g} Hz" for s in studies if s.frequency.size)
    lines += ["", "— : does not exist (no resonance: the yaw-rate gain only falls). The multibody "
              "steady gain (the reference of the ratio and the bandwidth) is that of a step of "
              "the same amplitude held 30 s, the theory's its exact 0-Hz gain. The multibody "
              f"estimate starts at {lowest}: a bandwidth below that cannot be read from it and is "
              "empty (exu-bicycle frequency --method stepped reaches lower frequencies).", ""]
    return lines


def write_frequency_outputs(scenarios: list[Scenario], out: pathlib.Path) -> tuple[list, list]:
    """The frequency studies of the cars (:func:`exu_bicycle.study.frequency.chirp_scenario`),
    their CSVs and the Bode figure of all of them; (studies, paths)."""
    from ..plotting import save
    from ..plotting.frequency import bode_figure
    studies = [run_frequency(chirp_scenario(s), "chirp") for s in scenarios]
    combined = out / "frequency_bode.png"
    if len(studies) == 1:  # bode_figure([study]) is bode_figure(study): drawn once, written twice
        return studies, write_frequency(studies[0], out, bode_also=combined)
    paths = [path for study in studies for path in write_frequency(study, out)]
    if studies:
        paths.append(save(bode_figure(studies), combined))
    return studies, paths
