"""Numbers in the report's Markdown: "—" where a value does not exist (None, NaN, infinite)."""
from __future__ import annotations

import math


def number(value, digits=3) -> str:
    """A value to ``digits`` significant digits."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return f"{value:.{digits}g}"


def yaw_rate(value) -> str:
    """A yaw rate [deg/s] to two decimals."""
    return "—" if value is None else f"{value:.2f}"


def percent(value, reference) -> str:
    """Relative difference; + means larger in magnitude (for either steer direction)."""
    if value is None or not reference:
        return "—"
    return f"{100 * (value - reference) / reference:+.3g} %"


def angle(value: float) -> str:
    """An angle [deg]: ``5°``."""
    return f"{value:g}°"
