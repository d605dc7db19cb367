"""ISO 3888-1 double lane change: the driver follows the centre line of a cone lane.

The track (ISO 3888-1:2018, *Passenger cars — Test track for a severe lane-change manoeuvre —
Part 1: Double lane-change*, Table 1 and Figure 1), w the vehicle's width
(``vehicle.width``):

=======  ==========  =====================  ==========================================
section  length [m]  lane width [m]         lateral position
=======  ==========  =====================  ==========================================
1        15          1.1 w + 0.25           entry lane, centre y = 0
2        30          —                      (no cones: the lane change)
3        25          1.2 w + 0.25           right limit ``lateral_offset`` (3.5 m) left of
                                            section 1's right limit
4        25          —                      (no cones: the change back)
5        15          1.3 w + 0.25           right limit in line with section 1's
6        15          1.3 w + 0.25           as section 5
=======  ==========  =====================  ==========================================

What was checked and what was not: the standard itself was not available. The section
lengths 15/30/25/25/15 m and the three width formulas are those of two independent
implementations of ISO 3888-1 (Project Chrono's ``demo_VEH_HMMWV_DoubleLaneChange``,
github.com/projectchrono/chrono, and a public Python layout script); they agree. How the
3.5 m lateral offset is measured is not agreed between them (Chrono puts section 3's right
limit 3.5 m left of section 1's centre line, MathWorks' Simscape Vehicle Templates puts the lane
centres 3.5 m apart); this project measures it between the right-hand limits of sections 1 and
3 (a shift of one 3.5 m traffic lane) and makes it a key. Section 6 (the second 15 m of the exit
lane) and the cone spacing are not in either implementation: they are this project's reading.

Cones: :data:`CONES_PER_LIMIT` cones, evenly spaced along each lane limit of each gate (1, 3
and 5 + 6), base radius :data:`CONE_RADIUS_M`, the limit tangent to their bases (as ISO 3888-2
places them). The pass test (the course completed with no cone touched by the body) and the
other metrics are registered in :mod:`exu_bicycle.analysis.path_metrics`.

The centre line the driver follows: straight through the gates at each lane's centre, and
y_a + (y_b - y_a)(1 - cos πξ)/2 over sections 2 and 4 (ξ from 0 to 1 along the section) — the
standard only fixes the gates; the path between them is the driver's, and this is a choice.
A straight ``approach`` (default 20 m) runs from the car's start at the origin to the first
cones, and a straight ``exit_length`` follows the last ones.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..schema import key_field, keys_from_fields, not_a_key
from .path import Path, PolylinePath

SECTION_LENGTHS_M = (15.0, 30.0, 25.0, 25.0, 15.0, 15.0)
"""Lengths of sections 1-6 [m]."""
WIDTH_FACTORS = {1: (1.1, 0.25), 3: (1.2, 0.25), 5: (1.3, 0.25), 6: (1.3, 0.25)}
"""Lane width = factor · w + add [m] of the coned sections."""
CONES_PER_LIMIT = 5
"""Cones along each lane limit of a gate (sections 5 and 6 form one gate of 30 m)."""
CONE_RADIUS_M = 0.15
"""Cone base radius [m] (a 300 mm base; ISO 3888-2 asks for cones at least 500 mm high)."""
PATH_SPACING_M = 0.25
"""Spacing of the centre line's points [m]."""


@dataclass(frozen=True)
class Gate:
    """One coned lane: x range [m] and its right and left limits y [m]."""

    section: str
    x_start: float
    x_end: float
    right: float
    left: float

    @property
    def centre(self) -> float:
        return 0.5 * (self.right + self.left)


@functools.lru_cache(maxsize=64)
def layout(width: float, lateral_offset: float = 3.5, approach: float = 20.0) -> tuple[Gate, ...]:
    """The three gates of ISO 3888-1 for a vehicle ``width`` [m] (module docstring), section 1
    starting at x = ``approach`` with its centre on y = 0."""
    a = WIDTH_FACTORS[1][0] * width + WIDTH_FACTORS[1][1]
    b = WIDTH_FACTORS[3][0] * width + WIDTH_FACTORS[3][1]
    c = WIDTH_FACTORS[5][0] * width + WIDTH_FACTORS[5][1]
    edges = np.concatenate([[approach], approach + np.cumsum(SECTION_LENGTHS_M)])
    right = -0.5 * a
    return (Gate("1", edges[0], edges[1], right, right + a),
            Gate("3", edges[2], edges[3], right + lateral_offset, right + lateral_offset + b),
            Gate("5-6", edges[4], edges[6], right, right + c))


def cones(gates) -> np.ndarray:
    """(n, 2) cone centres [m]: :data:`CONES_PER_LIMIT` along each limit of each gate, their
    bases tangent to the limit from outside."""
    out = []
    for gate in gates:
        for x in np.linspace(gate.x_start, gate.x_end, CONES_PER_LIMIT):
            out += [(x, gate.right - CONE_RADIUS_M), (x, gate.left + CONE_RADIUS_M)]
    return np.array(out)


def centre_line(gates, exit_length: float) -> np.ndarray:
    """(n, 2) points [m] of the centre line from the origin (module docstring)."""
    g1, g3, g5 = gates
    x = np.arange(0.0, g5.x_end + exit_length + 0.5 * PATH_SPACING_M, PATH_SPACING_M)

    def blend(x, x0, x1, y0, y1):
        xi = np.clip((x - x0) / (x1 - x0), 0.0, 1.0)
        return y0 + (y1 - y0) * (xi - np.sin(2.0 * math.pi * xi) / (2.0 * math.pi))
    y = np.where(x < g3.x_start, blend(x, g1.x_end, g3.x_start, g1.centre, g3.centre),
                 blend(x, g3.x_end, g5.x_start, g3.centre, g5.centre))
    return np.column_stack([x, y])


@functools.lru_cache(maxsize=64)
def _path(width: float, lateral_offset: float, approach: float, exit_length: float):
    points = centre_line(layout(width, lateral_offset, approach), exit_length)
    return PolylinePath(points[:, 0], points[:, 1])


@keys_from_fields
@dataclass(frozen=True)
class LaneChange(Path):
    """ISO 3888-1 double lane change driven by the path-following driver.

    Attributes
    ----------
    lateral_offset : float
        Section 3's right limit left of section 1's [m] (module docstring).
    approach : float
        Straight from the start (the origin) to the first cones [m].
    exit_length : float
        Straight path after the last cones [m].
    """

    radius: float = not_a_key(0.0)  # the path is the course's, built from the car's width
    file: str = not_a_key("")
    lateral_offset: float = key_field(3.5, "m", "ISO 3888-1: section 3's right limit left of "
                                      "section 1's", minimum=0.0, maximum=20.0)
    approach: float = key_field(20.0, "m", "straight from the start to the first cones",
                                minimum=0.0, maximum=1000.0)
    exit_length: float = key_field(30.0, "m", "straight path after the last cones",
                                   minimum=0.0, maximum=1000.0)

    SHAPE: ClassVar[str] = "lane_change"

    def _check_together(self) -> None:
        """Nothing to read: the path is built from the car's width."""

    def gates(self, vehicle) -> tuple[Gate, ...]:
        return layout(vehicle.width, self.lateral_offset, self.approach)

    def reference_path(self, scenario=None):
        return _path(scenario.vehicle.width, self.lateral_offset, self.approach, self.exit_length)

    @property
    def geometry(self):
        raise TypeError("the lane change's path depends on the vehicle: reference_path(scenario)")

    @property
    def course_length(self) -> float:
        """[m] from the start to the end of the straight after the last cones."""
        return self.approach + sum(SECTION_LENGTHS_M) + self.exit_length

    def describe(self) -> str:
        return (f"ISO 3888-1 double lane change ({self.lateral_offset:g} m offset, "
                f"{self.approach:g} m approach), driver closed loop")
