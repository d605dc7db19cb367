"""Frequency response of the linear bicycle: road-wheel steer δ to yaw rate r, sideslip β and
lateral acceleration a_y, from its state space.

With the state space of :func:`exu_bicycle.theory.bicycle.state_space` (x = (β, r), input δ,
outputs (β, r, a_y))

.. math:: H_q(s) = C_q (s I - A)^{-1} B + D_q
          = \\frac{\\det(sI - A + B C_q) + (D_q - 1)\\det(sI - A)}{\\det(sI - A)},
          \\qquad q ∈ \\{β, r, a_y\\}

(the single-input determinant identity det(M + B C) = det M (1 + C M⁻¹ B)), the polynomials
from numpy's characteristic polynomial ``numpy.poly`` and evaluated at s = jω by
``numpy.polyval``: what ``scipy.signal.ss2tf`` + ``freqs`` compute, the same numbers to the last
bit (tests/test_frequency.py), without their 1.5-2 s import in every sweep point. It agrees
with ``scipy.signal.freqresp`` of each output's ``StateSpace`` to 1e-12 and with the closed-form
yaw equation to 1e-9. Gains are per radian of road-wheel
steer: r in (rad/s)/rad = 1/s, β in rad/rad, a_y in (m/s²)/rad; phases in degrees, unwrapped
along the grid, 0 at 0 Hz for a positive steady gain. The 0-Hz (steady-state) gains are the DC
gains -C A⁻¹ B + D (the responses at s = 0).

Source of the model: Milliken & Milliken, *Race Car Vehicle Dynamics* (1995), ch. 5 (module
:mod:`exu_bicycle.theory.bicycle`).
"""
from __future__ import annotations

import functools

import numpy as np

from ..analysis.frequency import CHARACTERISTIC_VALUES
from ..analysis.frequency import characteristic_values as values
from ..parameters import Scenario
from .bicycle import state_space, theory_stable

QUANTITIES = ("yaw_rate", "sideslip", "lateral_acceleration")
"""The responses, in the order of the frequency-response CSV."""
OUTPUT_ROW = {"sideslip": 0, "yaw_rate": 1, "lateral_acceleration": 2}
"""Row of each quantity in the state space's C and D."""
GAIN_UNITS = {"yaw_rate": "1/s", "sideslip": "rad/rad", "lateral_acceleration": "m/s^2/rad"}
"""Unit of each gain: per radian of road-wheel steer."""


def systems(scenario: Scenario, speed: float | None = None) -> dict:
    """One single-input single-output ``scipy.signal.StateSpace`` per quantity (at forward speed
    ``speed`` [m/s], default ``scenario.speed.initial``)."""
    from scipy.signal import StateSpace
    v = scenario.speed.initial if speed is None else speed
    A, B, C, D = state_space(scenario, v)
    return {q: StateSpace(A, B, C[row:row + 1], D[row:row + 1]) for q, row in OUTPUT_ROW.items()}


def frequency_response(scenario: Scenario, frequency_hz, speed: float | None = None) -> dict:
    """Complex frequency responses H_q(j 2π f) of the linear bicycle.

    Parameters
    ----------
    scenario : Scenario
        The car, tyres (their slopes at zero slip) and ``speed.initial``.
    frequency_hz : array_like
        Frequencies f [Hz], >= 0.
    speed : float, optional
        Forward speed [m/s] (default ``scenario.speed.initial``).

    Returns
    -------
    dict
        quantity -> complex numpy.ndarray of H_q (per radian of road-wheel steer; units
        :data:`GAIN_UNITS`).
    """
    omega = 2.0 * np.pi * np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    return _responses(scenario, 1j * omega, QUANTITIES, speed)


def _responses(scenario: Scenario, s, quantities, speed: float | None) -> dict:
    """H_q(s) of :func:`frequency_response` for ``quantities`` at the points ``s`` (the
    denominator det(sI - A) evaluated once for all of them)."""
    A, B, C, D = state_space(scenario, scenario.speed.initial if speed is None else speed)
    denominator = np.poly(A)  # det(sI - A)
    at_s = np.polyval(denominator, s)
    response = {}
    for q in quantities:  # N_q(s) = det(sI - A + B C_q) + (D_q - 1) det(sI - A)
        row = OUTPUT_ROW[q]
        numerator = np.poly(A - B @ C[row:row + 1]) + (D[row] - 1.0) * denominator
        response[q] = np.polyval(numerator, s) / at_s
    return response


def steady_gains(scenario: Scenario, speed: float | None = None) -> dict:
    """The 0-Hz gains H_q(0) (real; r: the steady yaw gain r/δ [1/s] of
    :func:`exu_bicycle.theory.bicycle.steady_yaw_gain`)."""
    return {q: float(h[0].real) for q, h in frequency_response(scenario, [0.0], speed).items()}


THEORY_GRID_HZ = (0.005, 20.0, 2000)
"""The theory's characteristic values are read off a logarithmic grid of 2000 frequencies
from 0.005 to 20 Hz (the resonance refined between grid points; grid spacing 0.3 %)."""


def characteristic_values(scenario: Scenario, speed: float | None = None) -> dict:
    """The ISO 7401 frequency characteristic values of the linear bicycle
    (:func:`exu_bicycle.analysis.frequency.characteristic_values` on :data:`THEORY_GRID_HZ`,
    with the exact 0-Hz yaw gain as the reference); all NaN past the critical speed (no
    steady state, no frequency response)."""
    v = scenario.speed.initial if speed is None else speed
    if not theory_stable(scenario, v):
        return {name: float("nan") for name in CHARACTERISTIC_VALUES}
    grid, s = _theory_grid()
    response = _responses(scenario, s, ("yaw_rate", "lateral_acceleration"), v)  # 0 Hz first
    yaw, lateral = response["yaw_rate"], response["lateral_acceleration"]
    return values(grid, yaw[1:], lateral[1:], abs(yaw[0]))


@functools.lru_cache(maxsize=1)
def _theory_grid():
    """:data:`THEORY_GRID_HZ` [Hz] and s = j 2π f at 0 Hz and on it, computed once per process
    (the sweep evaluates the theory at every point; read-only arrays)."""
    low, high, count = THEORY_GRID_HZ
    grid = np.geomspace(low, high, count)
    s = 1j * (2.0 * np.pi * np.concatenate([[0.0], grid]))
    grid.flags.writeable = s.flags.writeable = False
    return grid, s


__all__ = ["GAIN_UNITS", "QUANTITIES", "THEORY_GRID_HZ", "characteristic_values",
           "frequency_response", "steady_gains", "systems"]
