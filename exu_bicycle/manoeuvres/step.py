"""Step steer (ISO 7401, step input): the study's manoeuvre.

δ(t) is the ADAMS ``STEP(t, start, 0, start + duration, angle)`` cubic blend

.. math:: δ(t) = δ_1\\,Λ^2 (3 - 2Λ), \\quad Λ = \\min(\\max((t - t_s)/T, 0), 1)

(MSC Adams/Solver function reference, STEP): its slope is continuous, zero at both ends.
Reference instant t0 (ISO 7401): the steer at 50 % of its final value, ``start +
duration/2`` (the cubic is symmetric about its midpoint). Metrics: the ISO 7401 step set
(:mod:`exu_bicycle.analysis.metrics`). Theory: the closed-form response of the linear bicycle to an
ideal step at t0 (:func:`exu_bicycle.theory.step.simulate_linear`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

from ..mathops import NUMPY
from ..errors import ScenarioError
from ..schema import key_field, keys_from_fields, tidy
from .base import Manoeuvre, angle_field, degrees, start_field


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
class Step(Manoeuvre):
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
    METRICS: ClassVar[dict[str, str]] = {
        "steady_yaw_rate_deg_s": "deg/s", "peak_yaw_rate_deg_s": "deg/s",
        "overshoot_percent": "%", "response_time_s": "s", "peak_response_time_s": "s",
        "yaw_gain_1_s": "1/s", "lateral_acceleration_response_time_s": "s"}
    SWEEP_PANELS: ClassVar[tuple[str, ...]] = ("yaw_gain_1_s", "overshoot_percent",
                                               "response_time_s")
    HEADLINE: ClassVar[str] = "steady_yaw_rate_deg_s"
    SWEEP_FLAGS: ClassVar[tuple[str, ...]] = ("settled",)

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

    RECONCILE: ClassVar[bool] = True
    """The report's reconciliation (steady states, steer size, speed, ramp) applies."""

    def reference_text(self) -> str:
        return "times from t0 = steer at 50 % (ISO 7401)"

    def metrics(self, result) -> dict[str, Any]:
        from ..analysis.metrics import step_metrics
        measured = step_metrics(result)
        return {**measured.table(), "settled": measured.settled}

    def summary_text(self, metrics: dict[str, Any]) -> str:
        steady = metrics["steady_yaw_rate_deg_s"]
        if math.isnan(steady):  # spun out (or an unstable theory): no steady state
            return "no steady yaw rate or peak" + (" (spun out)" if metrics.get("spun_out") else "")
        text = (f"steady yaw rate {steady:.3f} deg/s" if metrics["settled"] else
                f"yaw rate {steady:.3f} deg/s over the last 0.5 s (NOT SETTLED)")
        peak_time = metrics["peak_response_time_s"]
        return text + (f", peak {metrics['peak_yaw_rate_deg_s']:.3f} deg/s {peak_time:.2f} s after t0"
                       if not math.isnan(peak_time) else ", no peak")

    def notes(self, metrics: dict[str, Any], kind: str) -> list[str]:
        if math.isnan(metrics["steady_yaw_rate_deg_s"]):
            return []  # a spin or an unstable theory: said by the caller
        lines = []
        if not metrics["settled"]:
            lines.append(f"the {kind} yaw rate has not settled by the end of the run")
        if math.isnan(metrics["peak_response_time_s"]):
            lines.append(f"no {kind} peak (-): the yaw rate does not come back down from its "
                         "largest value, overshoot 0")
        if math.isnan(metrics["response_time_s"]) or math.isnan(
                metrics["lateral_acceleration_response_time_s"]):
            lines.append(f"a {kind} response time is - : that response never reaches 90 % of its "
                         "steady value")
        return lines

    def theory(self, scenario):
        from ..theory.step import simulate_linear
        return simulate_linear(scenario)
