"""Which linear theory answers each manoeuvre, registered by class
(:func:`functools.singledispatch` on the manoeuvre).

- any open-loop input (the default): the exact response of the linear bicycle to the sampled,
  linearly interpolated δ(t) (:func:`exu_bicycle.theory.forced.forced_response`);
- step: the closed-form response to an ideal step at t0
  (:func:`exu_bicycle.theory.step.simulate_linear`);
- path and lane change: a path has no open-loop input, so there is no "response to δ(t)" to
  compare with; the theory is the linear 2-DOF bicycle driven by the same driver law in
  closed loop (:func:`exu_bicycle.theory.closed_loop.closed_loop_response`);
- braking and power-off in a turn, the straight-line stop: the linear bicycle at the speed
  mode's varying speed, integrated (:func:`exu_bicycle.theory.varying_speed.varying_speed_response`:
  not time-invariant, so no lsim).

A new manoeuvre whose theory is not the forced response registers its own:
``@linear_response.register`` on a function of (steer: TheClass, scenario).
"""
from __future__ import annotations

import functools

from ..manoeuvres import BrakingInTurn, ClosedLoop, LiftOffInTurn, Manoeuvre, Step, StraightStop
from ..parameters import Scenario
from ..result import Result
from .closed_loop import closed_loop_response
from .forced import forced_response
from .step import simulate_linear
from .varying_speed import varying_speed_response


@functools.singledispatch
def linear_response(steer: Manoeuvre, scenario: Scenario) -> Result:
    """The linear theory's Result for ``scenario`` whose input is ``steer`` (default: the
    forced response to the sampled δ(t))."""
    return forced_response(scenario)


@linear_response.register
def _step(steer: Step, scenario: Scenario) -> Result:
    return simulate_linear(scenario)


@linear_response.register
def _closed_loop(steer: ClosedLoop, scenario: Scenario) -> Result:
    return closed_loop_response(scenario)


@linear_response.register(BrakingInTurn)
@linear_response.register(LiftOffInTurn)
@linear_response.register(StraightStop)
def _varying_speed(steer, scenario: Scenario) -> Result:
    return varying_speed_response(scenario)


def linear_theory(scenario: Scenario) -> Result:
    """The linear theory's Result of a scenario: :func:`linear_response` of its manoeuvre."""
    return linear_response(scenario.steer, scenario)
