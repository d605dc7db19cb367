"""A straight-line stop: no steer at all; the brake step is the scenario's ``[speed]`` table
(mode ``brake``, :mod:`exu_bicycle.physics.speed_control`). Its metrics (stopping distance and
time, :mod:`exu_bicycle.analysis.limit_metrics`) start at ``speed.brake_start``.

The planar bicycle with the braking force on the body has no lateral response to straight
braking (nothing is asymmetric): the yaw rate and the lateral deviation stay 0, which the
metrics report, and the linear theory is the longitudinal equation alone.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from ..errors import ScenarioError
from ..mathops import NUMPY
from ..schema import keys_from_fields, not_a_key
from .base import OpenLoop, start_field


@keys_from_fields
@dataclass(frozen=True)
class StraightStop(OpenLoop):
    """Straight-line braking: δ = 0 throughout.

    Attributes
    ----------
    start : float
        Not used by the input (δ = 0); kept as every shape's key [s].
    """

    start: float = start_field("not used: the steer is 0 throughout (the brake starts at "
                               "speed.brake_start)")
    angle: float = not_a_key(0.0)

    SHAPE: ClassVar[str] = "straight_stop"

    def steer_angle(self, t, ops=NUMPY):
        return 0.0 * t

    def breakpoints(self) -> tuple[float, ...]:
        return (self.start,)

    @property
    def final_angle(self) -> float:
        return 0.0

    def check_speed(self, speed) -> None:
        if speed.mode != "brake":
            raise ScenarioError('steer.shape = "straight_stop" needs speed.mode = "brake"',
                                key="speed.mode", value=speed.mode)

    def describe(self) -> str:
        return "straight-line stop (no steer)"
