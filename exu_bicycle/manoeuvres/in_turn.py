"""Braking in a turn (ISO 7975) and power-off in a turn (ISO 9816): the steer of both.

Both tests drive a steady circle, then change the longitudinal input with the steering wheel
held: a brake deceleration step (ISO 7975) or the throttle released (ISO 9816). The steer is
the same in both, a step to the circle's road-wheel angle (the ADAMS STEP cubic of
:class:`~exu_bicycle.manoeuvres.step.Step`, then held to the end; not a subclass of it, so
the step's registrations, its ISO 7401 metrics and the report's reconciliation, do not
apply); the longitudinal input is
the scenario's ``[speed]`` table (mode ``brake`` at ``brake_start``, mode ``lift_off`` at
``lift_off_time``, :mod:`exu_bicycle.physics.speed_control`). A manoeuvre is the steer input
here, and the speed control its own table, so these shapes are a held steer plus a speed mode
they require (:meth:`~exu_bicycle.manoeuvres.base.Manoeuvre.check_speed`); their metrics
(:mod:`exu_bicycle.analysis.limit_metrics`) take the instant t0 of the change from the speed
table.

The standards start from a circle driven closed loop at a given radius and lateral
acceleration; here the steer is open loop from straight running, so the circle is whatever the
held angle gives at ``speed.initial`` (choose ``angle_deg`` for the a_y wanted: the steady
state is reached long before t0 when t0 - start is several of the car's time constants).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from ..errors import ScenarioError
from ..mathops import NUMPY
from ..schema import key_field, keys_from_fields, tidy
from .base import OpenLoop, angle_field, degrees, start_field
from .step import adams_step


@keys_from_fields
@dataclass(frozen=True)
class HeldTurn(OpenLoop):
    """A cubic step to ``angle`` over ``duration`` from ``start``, then held (the circle).

    Attributes
    ----------
    start : float
        Time the steer ramp starts [s].
    duration : float
        Its duration [s].
    angle : float
        The held road-wheel angle [rad].
    """

    start: float = start_field("time the steer ramp to the circle starts")
    duration: float = key_field(0.5, "s", "duration of the steer ramp to the circle",
                                minimum=0.0, open_minimum=True)
    angle: float = angle_field("road-wheel angle of the circle, held; + turns left", default=2.0)

    def steer_angle(self, t, ops=NUMPY):
        return adams_step(t, self.start, 0.0, self.start + self.duration, self.angle, ops)

    def breakpoints(self) -> tuple[float, ...]:
        return (self.start, self.start + self.duration)

    def check_timing(self, end_time: float) -> None:
        if self.start + self.duration >= end_time:
            raise ScenarioError(f"the steer ramp must end before simulation.end_time = "
                                f"{end_time:g} s", key="steer.start", value=tidy(self.start))

    # what the subclasses say: the speed mode they need, its key of the change's instant t0,
    # and their words for describe()
    SPEED_MODE: ClassVar[str] = ""
    INSTANT_KEY: ClassVar[str] = ""
    WORDS: ClassVar[str] = ""

    def change_time(self, speed) -> float:
        """t0 [s]: the instant the longitudinal input changes (``speed.<INSTANT_KEY>``)."""
        return getattr(speed, self.INSTANT_KEY)

    def check_speed(self, speed) -> None:
        if speed.mode != self.SPEED_MODE:
            raise ScenarioError(f'steer.shape = "{self.SHAPE}" needs speed.mode = '
                                f'"{self.SPEED_MODE}"', key="speed.mode", value=speed.mode)
        instant, reached = self.change_time(speed), self.start + self.duration
        if instant <= reached:
            raise ScenarioError(f"the circle must be reached first: {self.INSTANT_KEY} > "
                                f"steer.start + steer.duration = {reached:g} s",
                                key=f"speed.{self.INSTANT_KEY}", value=tidy(instant))

    def describe(self) -> str:
        return f"{self.WORDS}, {degrees(self.angle)} held from {self.start:g} s"


@keys_from_fields
@dataclass(frozen=True)
class BrakingInTurn(HeldTurn):
    """ISO 7975 braking in a turn: a held steer; the brake step is ``speed.brake_start``."""

    SHAPE: ClassVar[str] = "braking_in_turn"
    SPEED_MODE: ClassVar[str] = "brake"
    INSTANT_KEY: ClassVar[str] = "brake_start"
    WORDS: ClassVar[str] = "braking in a turn"


@keys_from_fields
@dataclass(frozen=True)
class LiftOffInTurn(HeldTurn):
    """ISO 9816 power-off in a turn: a held steer; the lift-off is ``speed.lift_off_time``."""

    SHAPE: ClassVar[str] = "lift_off_in_turn"
    SPEED_MODE: ClassVar[str] = "lift_off"
    INSTANT_KEY: ClassVar[str] = "lift_off_time"
    WORDS: ClassVar[str] = "power-off in a turn"
