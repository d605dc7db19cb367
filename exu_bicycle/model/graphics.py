"""Exudyn graphics of the parts (for Exudyn's renderer and ``SolutionViewer``): the shapes
of :mod:`exu_bicycle.geometry`, the same as the matplotlib drawings. Graphics only draw: the
builder (:func:`exu_bicycle.model.build.build_model`) adds them to the parts it creates."""
from __future__ import annotations

from exudyn import graphics

from ..geometry import (
    DRAWING_BODY_HEIGHT_M,
    DRAWING_TYRE_LENGTH_M,
    DRAWING_TYRE_WIDTH_M,
    CarGeometry,
)
from ..parameters import Scenario

GROUND_TILES = 40
"""Tiles along each side of the ground checkerboard in the Exudyn graphics: a fixed count
(1600 tiles), each sized to the car's reach, so the graphics cost the same for any run
length (a fixed 5-m tile grew to 800 x 800 tiles and minutes of building on long runs)."""
GROUND_REACH_M = (50.0, 2000.0)
"""Smallest and largest half-width of the ground checkerboard [m]."""


def ground_reach(scenario: Scenario) -> float:
    """Half-width of the ground checkerboard [m]: as far as the car gets at its initial speed
    in the run, within :data:`GROUND_REACH_M`."""
    low, high = GROUND_REACH_M
    return min(max(scenario.speed.initial * scenario.simulation.end_time, low), high)


def part_graphics(scenario: Scenario) -> dict[str, list]:
    """Exudyn graphics of the parts, in each part's frame, from :mod:`exu_bicycle.geometry`
    (the same shapes as the matplotlib drawings): the body as a translucent box, each tyre
    block as a dark box, and a ground checkerboard of :data:`GROUND_TILES` x
    :data:`GROUND_TILES` tiles reaching as far as the car can get at its initial speed
    (:func:`ground_reach`)."""
    car = CarGeometry.of(scenario.vehicle)
    tyre = graphics.Brick(centerPoint=[0.0, 0.0, 0.5 * DRAWING_TYRE_LENGTH_M],
                          size=[DRAWING_TYRE_LENGTH_M, DRAWING_TYRE_WIDTH_M, DRAWING_TYRE_LENGTH_M],
                          color=graphics.color.grey)
    body = graphics.Brick(centerPoint=[car.body_centre, 0.0, 0.5 * DRAWING_BODY_HEIGHT_M],
                          size=[car.length, car.width, 0.6 * DRAWING_BODY_HEIGHT_M],
                          color=[0.29, 0.48, 0.71, 0.5])
    ground = graphics.CheckerBoard(point=[0.0, 0.0, -0.01], size=2.0 * ground_reach(scenario),
                                   nTiles=GROUND_TILES)
    return {"body": [body], "front": [tyre], "rear": [tyre], "ground": [ground]}
