"""Step steer (ISO 7401, step input): the study's manoeuvre.

δ(t) is the ADAMS ``STEP(t, start, 0, start + duration, angle)`` cubic blend

.. math:: δ(t) = δ_1\\,Λ^2 (3 - 2Λ), \\quad Λ = \\min(\\max((t - t_s)/T, 0), 1)

(MSC Adams/Solver function reference, STEP): its slope is continuous, zero at both ends.
Reference instant t0 (ISO 7401): the steer at 50 % of its final value, ``start +
duration/2`` (the cubic is symmetric about its midpoint). Registered elsewhere: its
metrics, the ISO 7401 step set (:mod:`exu_bicycle.analysis.input_metrics`); its theory, the
closed-form response of the linear bicycle to an ideal step at t0
(:mod:`exu_bicycle.theory.manoeuvres`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from ..errors import ScenarioError
from ..mathops import NUMPY
from ..schema import key_field, keys_from_fields, tidy
from .base import OpenLoop, angle_field, degrees, start_field


def adams_step(t, t0: float, h0: float, t1: float, h1: float, ops=NUMPY):
    """The ADAMS ``STEP(t, t0, h0, t1, h1)`` function: a cubic blend from h0 to h1.

    .. math:: h(t) = h_0 + (h_1 - h_0)\\,Λ^2 (3 - 2Λ),
              \\quad Λ = \\min\\left(\\max\\left(\\frac{t - t_0}{t_1 - t_0}, 0\\right), 1\\right)

    Source: MSC Adams/Solver function reference, STEP.
    """
    lam = ops.minimum(ops.maximum((t - t0) * (1.0 / (t1 - t0)), 0.0), 1.0)
    return h0 + (h1 - h0) * lam * lam * (3.0 - 2.0 * lam)


@keys_from_fields
@dataclass(frozen=True)
class Step(OpenLoop):
    """Step steer: a cubic ramp of ``duration`` from 0 to ``angle``, then held.

    Attributes
    ----------
    start : float
        Time the ramp starts [s].
    duration : float
        Ramp duration [s] (the study: 0.01 s).
    angle : float
        Final road-wheel steer angle [rad].
    """

    start: float = start_field("time the steer ramp starts")
    duration: float = key_field(0.01, "s", "duration of the steer ramp", minimum=0.0,
                                open_minimum=True)
    angle: float = angle_field("final road-wheel steer angle, + turns left")

    SHAPE: ClassVar[str] = "step"

    def steer_angle(self, t, ops=NUMPY):
        return adams_step(t, self.start, 0.0, self.start + self.duration, self.angle, ops)

    def breakpoints(self) -> tuple[float, ...]:
        return (self.start, self.start + self.duration)

    @property
    def reference_time(self) -> float:
        """t0 of ISO 7401: the instant the steer reaches 50 % of its final value [s]."""
        return self.start + 0.5 * self.duration

    def describe(self) -> str:
        return f"{degrees(self.angle)} step at {self.start:g} s ({self.duration:g} s ramp)"

    def check_timing(self, end_time: float) -> None:
        if self.start + self.duration >= end_time:
            raise ScenarioError(
                f"the steer ramp (start + duration = {self.start + self.duration:g} s) must end "
                f"before simulation.end_time = {end_time:g} s", key="steer.start",
                value=tidy(self.start))
