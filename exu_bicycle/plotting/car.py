"""The car seen from above, to scale, as matplotlib patches: the one drawing of the body, the
two tyre blocks and the lateral tyre-force vectors, shared by the path figure (:mod:`.path`)
and the animation (:mod:`.animation`). Its shape and dimensions are
:mod:`exu_bicycle.geometry`'s (the drawing defaults, e.g. a body 1.6 m wide, are there).
"""
from __future__ import annotations

import numpy as np
from matplotlib.patches import Polygon

from ..geometry import CarGeometry, car_shapes, force_vectors


class CarDrawing:
    """The car as matplotlib patches on an axes, moved with :meth:`place`.

    Parameters
    ----------
    axes : matplotlib.axes.Axes
    geometry : CarGeometry
    forces : bool
        Also draw the two lateral-force arrows (needs the forces in :meth:`place`).
    alpha : float
        Opacity of the outline (the path figure draws faint ghosts).
    """

    BODY_COLOUR, TYRE_COLOUR, FORCE_COLOUR = "#4a7ab5", "0.15", "C3"

    def __init__(self, axes, geometry: CarGeometry, forces: bool = False, alpha: float = 1.0,
                 mass: float | None = None):
        self.axes, self.geometry, self.mass = axes, geometry, mass
        empty = np.zeros((4, 2))
        self.patches = {
            "body": Polygon(empty, closed=True, facecolor=self.BODY_COLOUR, edgecolor="0.1",
                            linewidth=0.8, alpha=0.55 * alpha, zorder=4),
            "front": Polygon(empty, closed=True, facecolor=self.TYRE_COLOUR, edgecolor="none",
                             alpha=alpha, zorder=5),
            "rear": Polygon(empty, closed=True, facecolor=self.TYRE_COLOUR, edgecolor="none",
                            alpha=alpha, zorder=5),
        }
        for patch in self.patches.values():
            axes.add_patch(patch)
        self.arrows = None
        if forces:
            self.arrows = axes.quiver(np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2),
                                      color=self.FORCE_COLOUR, angles="xy", scale_units="xy",
                                      scale=1.0, width=0.006, zorder=6)

    def place(self, x: float, y: float, heading: float, steer: float,
              front_force: float = 0.0, rear_force: float = 0.0) -> list:
        """Move the car to a state (SI: m, rad, N); returns the changed artists."""
        for name, vertices in car_shapes(self.geometry, x, y, heading, steer).items():
            self.patches[name].set_xy(vertices)
        artists = list(self.patches.values())
        if self.arrows is not None:
            vectors = force_vectors(self.geometry, self.mass, x, y, heading, steer,
                                    front_force, rear_force)
            self.arrows.set_offsets(vectors[:, :2])
            self.arrows.set_UVC(vectors[:, 2], vectors[:, 3])
            artists.append(self.arrows)
        return artists
