"""The car's drawn shape, seen from above: the one geometry of the body and the two tyre blocks,
used by the matplotlib drawings (:mod:`exu_bicycle.plotting.car`: the animation and the path
figure) and by the Exudyn model's optional graphics (:func:`exu_bicycle.model.build.build_model` with
``graphics=True``). Pure functions of numbers (no matplotlib, no Exudyn).

The bicycle model has one tyre block per axle on the car's centre line (the two tyres of an
axle lumped together), so the drawing has two blocks: the rear one aligned with the body, the
front one turned by the road-wheel steer angle δ. Positions follow the result columns: the
CoG at (``x_m``, ``y_m``) in ground coordinates, heading ψ (``heading_deg``) from the ground x
axis, axles a ahead of and b behind the CoG (``vehicle.cog_to_front_axle``, ``l - a``).

The scenario has no width or overhangs; the drawing uses the constants below (a width of
1.6 m, a typical small car's track, unless the vehicle has a ``width``). They only draw; no
result depends on them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .schema import GRAVITY

DRAWING_BODY_WIDTH_M = 1.6
"""Width of the drawn body [m] when the vehicle has no ``width``: a typical small car's
track (the study's hatchback)."""

DRAWING_FRONT_OVERHANG_M = 0.75
"""Drawn body length ahead of the front axle [m] (drawing only)."""

DRAWING_REAR_OVERHANG_M = 0.65
"""Drawn body length behind the rear axle [m] (drawing only)."""

DRAWING_TYRE_LENGTH_M = 0.6
"""Drawn length of a tyre block [m]: about a 14-inch wheel's diameter (drawing only)."""

DRAWING_TYRE_WIDTH_M = 0.3
"""Drawn width of a tyre block [m] (drawing only)."""

DRAWING_BODY_HEIGHT_M = 1.4
"""Height of the body box in the Exudyn graphics [m] (drawing only; the model is planar)."""

FORCE_ARROW_M_PER_WEIGHT = 1.0
"""Force vectors are drawn to ``FORCE_ARROW_M_PER_WEIGHT * l * F / (m g)`` metres: an axle
force equal to the car's weight is as long as the wheelbase l, the same scale for every run."""


@dataclass(frozen=True)
class CarGeometry:
    """What the drawing needs of a vehicle [m]: axle distances and the drawn body size."""

    a: float
    b: float
    width: float
    front_overhang: float = DRAWING_FRONT_OVERHANG_M
    rear_overhang: float = DRAWING_REAR_OVERHANG_M

    @classmethod
    def of(cls, vehicle) -> CarGeometry:
        """The geometry of a :class:`~exu_bicycle.parameters.Vehicle` (its ``width`` if it has
        one, else :data:`DRAWING_BODY_WIDTH_M`)."""
        width = getattr(vehicle, "width", None) or DRAWING_BODY_WIDTH_M
        return cls(vehicle.cog_to_front_axle, vehicle.cog_to_rear_axle, float(width))

    @property
    def length(self) -> float:
        """Drawn body length [m]."""
        return self.front_overhang + self.a + self.b + self.rear_overhang

    @property
    def body_centre(self) -> float:
        """How far the middle of the drawn body is ahead of the CoG [m]."""
        return 0.5 * (self.front_overhang + self.a - self.b - self.rear_overhang)


def _rectangle(length: float, width: float) -> np.ndarray:
    half_l, half_w = 0.5 * length, 0.5 * width
    return np.array([[half_l, half_w], [-half_l, half_w], [-half_l, -half_w], [half_l, -half_w]])


def _placed(local: np.ndarray, x: float, y: float, angle: float) -> np.ndarray:
    """Vertices rotated by ``angle`` [rad] about the origin, then moved to (x, y):
    p = (x, y) + R(angle) p_local."""
    c, s = np.cos(angle), np.sin(angle)
    return local @ np.array([[c, s], [-s, c]]) + (x, y)


def car_shapes(geometry: CarGeometry, x: float, y: float, heading: float,
               steer: float) -> dict[str, np.ndarray]:
    """Ground-frame vertices (4 x 2 [m]) of ``body``, ``front`` and ``rear`` blocks.

    Parameters
    ----------
    geometry : CarGeometry
    x, y : float
        CoG position in ground coordinates [m].
    heading : float
        Body yaw angle ψ [rad].
    steer : float
        Road-wheel steer angle δ [rad]: the front block's yaw relative to the body.
    """
    g = geometry
    body = _rectangle(g.length, g.width) + (g.body_centre, 0.0)
    tyre = _rectangle(DRAWING_TYRE_LENGTH_M, DRAWING_TYRE_WIDTH_M)
    c, s = np.cos(heading), np.sin(heading)
    front_x, front_y = x + g.a * c, y + g.a * s
    return {"body": _placed(body, x, y, heading),
            "front": _placed(tyre, front_x, front_y, heading + steer),
            "rear": _placed(tyre, x - g.b * c, y - g.b * s, heading)}


def force_vectors(geometry: CarGeometry, mass: float, x: float, y: float, heading: float,
                  steer: float, front_force: float, rear_force: float) -> np.ndarray:
    """Arrows of the lateral tyre forces: rows (x0, y0, dx, dy) [m] of the front and rear axle.

    Each starts at its axle and points along its tyre's lateral axis (+ left), the front
    one turned by δ, with length :data:`FORCE_ARROW_M_PER_WEIGHT` · l · F / (m g).
    """
    scale = FORCE_ARROW_M_PER_WEIGHT * (geometry.a + geometry.b) / (mass * GRAVITY)
    c, s = np.cos(heading), np.sin(heading)
    rows = []
    for offset, angle, force in ((geometry.a, heading + steer, front_force),
                                 (-geometry.b, heading, rear_force)):
        rows.append((x + offset * c, y + offset * s,
                     -np.sin(angle) * force * scale, np.cos(angle) * force * scale))
    return np.array(rows)
