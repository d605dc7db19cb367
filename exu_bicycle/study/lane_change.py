"""The ISO 3888-1 double lane change as a procedure: one run at an entry speed, and the highest
passing entry speed by bisection through the sweep engine (:func:`exu_bicycle.sweeps.run.run_sweep`).

The car is driven at constant speed (``speed.mode = "constant"``, the entry speed held) by the
path-following driver (:mod:`exu_bicycle.physics.driver`) along the centre line of the cone
lane (:mod:`exu_bicycle.manoeuvres.lane_change`); the run lasts until the car has covered the
course and its exit straight.
"""
from __future__ import annotations

import math
from typing import Any

from ..manoeuvres.lane_change import LaneChange
from ..parameters import Scenario

LIMIT_RANGE_M_S = (5.0, 60.0)
"""[m/s] the bracket the bisection searches (18-216 km/h)."""
LIMIT_TOLERANCE_M_S = 0.25
"""[m/s] the bisection stops when the bracket is narrower (0.9 km/h)."""


def lane_change_scenario(scenario: Scenario, speed: float) -> Scenario:
    """The scenario's car on the lane change at entry speed ``speed`` [m/s]: its
    ``steer.shape = "lane_change"`` keys kept if it has them (defaults otherwise), constant
    speed, ``simulation.end_time`` = course length / speed rounded up to an output step."""
    steer = scenario.steer if isinstance(scenario.steer, LaneChange) else LaneChange()
    step = scenario.simulation.output_step
    end = math.ceil(steer.course_length / speed / step - 1e-9) * step
    return scenario.updated({**{f"steer.{k}": v for k, v in steer.file_values().items()},
                             "speed.mode": "constant", "speed.initial": float(speed),
                             "simulation.end_time": float(f"{end:.10g}")})


def passes(scenario: Scenario, speed: float) -> dict[str, Any]:
    """One point through the sweep engine: its row (``passed``, ``cones_hit``, ...)."""
    from ..sweeps.run import run_sweep
    base = lane_change_scenario(scenario, speed)
    (row,) = run_sweep(base, {"speed.initial": [float(speed)]})
    return row


def find_limit(scenario: Scenario, low: float = LIMIT_RANGE_M_S[0], high: float = LIMIT_RANGE_M_S[1],
               tolerance: float = LIMIT_TOLERANCE_M_S) -> tuple[float | None, list[dict]]:
    """The highest passing entry speed [m/s] by bisection on [low, high], and every row run.

    Assumes one pass/fail boundary in the bracket (below it the car passes, above it fails).
    Returns None if the car fails at ``low``, ``high`` if it passes there. A failed run (solver)
    counts as a fail.
    """
    rows = []

    def ok(speed):
        row = passes(scenario, speed)
        rows.append(row)
        return row["status"] == "ok" and bool(row["passed"])
    if not ok(low):
        return None, rows
    if ok(high):
        return high, rows
    while high - low > tolerance:
        middle = 0.5 * (low + high)
        if ok(middle):
            low = middle
        else:
            high = middle
    return low, rows
