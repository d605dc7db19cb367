"""A multibody run in words, for the command line: its headline line (the manoeuvre's own
metrics, final speed, spin, speed force limit, solve time) and the drive-mode speed note."""
from __future__ import annotations

import math

import numpy as np

from .manoeuvre_metrics import summary_text


def summary_line(result) -> str:
    """One line of headline numbers for a multibody Result (the manoeuvre's own words)."""
    s = result.summary()
    headline = summary_text(result.scenario.steer, s)
    return (f"{result.scenario.name}: {headline}, final speed "
            f"{s['final_speed_m_s']:.3f} m/s, {_spin_words(result.info)}"
            f"{_force_limit_words(result.info)}, solve {1e3 * s['solve_time_s']:.0f} ms")


def _force_limit_words(info) -> str:
    if not info.get("speed_force_limited"):
        return ""
    return f", speed force limited from {info['speed_force_limit_time_s']:.2f} s"


def _spin_words(info) -> str:
    if "spun_out" not in info:
        return "spin not checked"
    if not info["spun_out"]:
        return "no spin"
    return f"SPUN OUT at {info['spin_time_s']:.2f} s (|sideslip| > {info['spin_sideslip_deg']:g} deg)"


def drive_speed_note(result) -> str | None:
    """In drive mode, what the speed at the steer is when it is not ``speed.initial``.

    The drive force and the drag set the speed, u -> sqrt(drive_force / drag_coefficient),
    whatever the car starts at. Returns a one-line note when the speed at ``steer.start``
    (interpolated between samples) differs from ``speed.initial`` by more than 1 %, else
    None: also in constant mode, where the controller holds ``speed.initial``, and for the
    study's own drive (``speed.initial``, ``drive_force`` and ``drag_coefficient`` all at
    their defaults: 33.3 m/s becomes 33.65 m/s, as the docs say once) — so a command over the
    study's files is not told the same thing for every file.
    """
    scenario = result.scenario
    speed, start = scenario.speed, scenario.steer.start
    if speed.mode != "drive" or not len(result) or result.time[-1] < start:
        return None
    study = type(speed)()
    if all(getattr(speed, key) == getattr(study, key)
           for key in ("initial", "drive_force", "drag_coefficient")):
        return None
    at_steer = float(np.interp(start, result.time, result["speed_m_s"]))
    if abs(at_steer - speed.initial) <= 0.01 * speed.initial:
        return None
    if speed.drag_coefficient > 0.0:
        tends = (f"the drive force and drag take it to sqrt(drive_force/drag_coefficient) = "
                 f"{math.sqrt(speed.drive_force / speed.drag_coefficient):.2f} m/s whatever it starts at")
    else:
        tends = "with no drag the drive force keeps accelerating it"
    return (f"{scenario.name}: in drive mode the speed at the steer (t = {start:g} s) is "
            f"{at_steer:.2f} m/s, not speed.initial = {speed.initial:g} m/s: {tends}; "
            f'use speed.mode = "constant" to run at speed.initial')
