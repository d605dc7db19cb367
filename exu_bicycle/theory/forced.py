"""The linear bicycle's response to any steer input δ(t), solved exactly for the sampled,
linearly interpolated input (``scipy.signal.lsim``).

State x = (β, r), input δ, at constant forward speed V (the model of :mod:`exu_bicycle.theory.bicycle`,
Milliken & Milliken 1995, ch. 5):

.. math:: \\dot x = A x + b δ, \\qquad
          a_y = V(\\dot β + r) = (Y_β β + Y_r r + Y_δ δ)/m

``lsim`` integrates this exactly for an input that is linear between samples (a first-order
hold, through the matrix exponential of the augmented system). The samples are the input on
a grid of at most :data:`INPUT_STEP` (2.5 ms) that holds every output sample, so the hold differs
from the true δ(t) by at most A (2π f h)²/8 (0.001 % of the amplitude for a 2 Hz sine at
h = 2.5 ms); the response is then picked at the output samples. The grid is the theory's own,
not the multibody solver's (whose steps follow :mod:`exu_bicycle.schedule`).
"""
from __future__ import annotations

import math

import numpy as np

from .bicycle import LAG_OUTPUTS, lagged, state_space
from .response import finish_linear

INPUT_STEP = 0.0025
"""[s] the longest step of the theory's input samples (the first-order hold)."""


def theory_grid(scenario) -> tuple[np.ndarray, int]:
    """The fine time grid [s] and the stride that picks the output samples from it: the output
    step divided into ceil(output_step / :data:`INPUT_STEP`) parts."""
    simulation = scenario.simulation
    h = simulation.output_step
    per_output = max(1, math.ceil(h / INPUT_STEP - 1e-9))
    count = (simulation.sample_count - 1) * per_output + 1
    return np.arange(count) * (h / per_output), per_output


def forced_response(scenario, speed: float | None = None):
    """The linear theory's :class:`~exu_bicycle.result.Result` for the scenario's steer input.

    Same columns as :func:`exu_bicycle.theory.step.simulate_linear`; ``info["model"]`` says how it
    was computed. Past the critical speed the response diverges: ``info["stable"]`` is False
    and the samples after it leaves the float range are NaN.
    """
    from scipy.signal import StateSpace, lsim


    v = scenario.speed.initial if speed is None else speed
    A, B, C, D = state_space(scenario, v)
    fine, stride = theory_grid(scenario)
    steer = np.asarray(scenario.steer.steer_angle(fine), dtype=float)
    with np.errstate(over="ignore", invalid="ignore"):
        _, outputs, _ = lsim(StateSpace(A, B, C, D), steer, fine)
    outputs = np.atleast_2d(outputs.T).T[::stride]
    time = fine[::stride]
    response = {"sideslip": outputs[:, 0], "yaw_rate": outputs[:, 1],
                "lateral_acceleration": outputs[:, 2], "steer": steer[::stride]}
    if lagged(scenario):  # the lagged slip angles, for the axle forces
        response.update({name: outputs[:, row] for row, name in enumerate(LAG_OUTPUTS)
                         if row >= 3})
    return finish_linear(scenario, v, time, response,
                         "linear 2-DOF bicycle, exact response to the sampled input "
                         "(scipy.signal.lsim, first-order hold)")
