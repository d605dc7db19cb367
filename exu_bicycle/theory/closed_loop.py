"""The linear bicycle driven by the path-following driver: the theory of a closed-loop run.

A path has no open-loop input δ(t), so the theory of a ``steer.shape = "path"`` run is the
linear 2-DOF bicycle of :mod:`exu_bicycle.theory.bicycle` (Milliken & Milliken 1995, ch. 5) at
constant forward speed V, steered by the same law as the multibody car
(:func:`exu_bicycle.physics.driver.steer_command`), evaluated at the same instants (once per
solver step h, the command held over the step):

.. math:: z_{k+1} = Φ z_k + Γ δ_k, \\quad z = (β, r, ψ), \\quad
          [Φ\\ Γ] = \\text{the top rows of } \\exp\\left(h\\begin{bmatrix} A_z & b_z \\\\ 0 & 0
          \\end{bmatrix}\\right)

(exact for the held δ; ``scipy.linalg.expm``), with ψ' = r. The CoG moves with speed V along
the course angle ψ + β; its position is the trapezoid rule over each step
(x_{k+1} = x_k + h V (cos χ_k + cos χ_{k+1})/2, χ = ψ + β, likewise y), an O(h²) error of
V h³ χ'²/12 per step (5e-9 m at 20 m/s, h = 0.01 s on a 100 m circle).

On a circle the settled state is the linear theory's steady turn, whose steer is
δ = l/R + K a_y with a_y = V²/R (Milliken & Milliken 1995, ch. 5): the integral action drives
the lateral error to 0 whatever the steer takes.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import ScenarioError
from ..physics.driver import DriverMemory, steer_command
from .bicycle import lagged, stability_derivatives, state_matrices
from .response import finish_linear


def discrete_matrices(scenario, speed: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    """(Φ, Γ) of z = (β, r, ψ) over one step [s] with δ held (module docstring)."""
    from scipy.linalg import expm

    A, b = state_matrices(scenario, speed)
    block = np.zeros((4, 4))
    block[:2, :2], block[:2, 3] = A, b
    block[2, 1] = 1.0  # ψ' = r
    exponential = expm(block * step)
    return exponential[:3, :3], exponential[:3, 3]


def closed_loop_response(scenario, speed: float | None = None):
    """The theory's :class:`~exu_bicycle.result.Result` of a closed-loop (path) scenario.

    ``info["model"]`` says how it was computed; ``info["stable"]`` is the open-loop car's (the
    driver may hold a car past its critical speed on the path).
    """

    if lagged(scenario):
        raise ScenarioError("the closed-loop (path) theory does not carry the tyre lag yet; "
                            "set 0", key="tyres.relaxation_length_front",
                            value=scenario.tyres.relaxation_length_front)

    v = scenario.speed.initial if speed is None else speed
    simulation = scenario.simulation
    h = simulation.solver_step
    substeps = simulation.solver_substeps
    phi, gamma = discrete_matrices(scenario, v, h)
    phi, gamma = phi.tolist(), gamma.tolist()
    d = stability_derivatives(scenario, v)
    mass = scenario.vehicle.mass
    driver, wheelbase = scenario.driver, scenario.vehicle.wheelbase
    path = scenario.steer.reference_path(scenario)
    samples = simulation.sample_count
    beta_out, r_out, ay_out, steer_out = (np.zeros(samples) for _ in range(4))
    beta = r = psi = x = y = 0.0
    memory = DriverMemory()
    delta = 0.0
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(1, samples):
            for _ in range(substeps):
                delta, memory = steer_command(driver, wheelbase, path, x, y, psi, v, memory, h)
                chi = psi + beta
                beta, r, psi = (phi[0][0] * beta + phi[0][1] * r + phi[0][2] * psi + gamma[0] * delta,
                                phi[1][0] * beta + phi[1][1] * r + phi[1][2] * psi + gamma[1] * delta,
                                phi[2][0] * beta + phi[2][1] * r + phi[2][2] * psi + gamma[2] * delta)
                if not (math.isfinite(beta) and abs(beta) < 10.0):
                    break
                x += 0.5 * h * v * (math.cos(chi) + math.cos(psi + beta))
                y += 0.5 * h * v * (math.sin(chi) + math.sin(psi + beta))
            else:
                beta_out[k], r_out[k], steer_out[k] = beta, r, delta
                ay_out[k] = (d.Y_beta * beta + d.Y_r * r + d.Y_delta * delta) / mass
                continue
            beta_out[k:] = r_out[k:] = ay_out[k:] = steer_out[k:] = np.nan
            break
    time = np.arange(samples) * simulation.output_step
    response = {"sideslip": beta_out, "yaw_rate": r_out, "lateral_acceleration": ay_out,
                "steer": steer_out}
    return finish_linear(scenario, v, time, response,
                         f"linear 2-DOF bicycle at V = {v:g} m/s with the same driver in closed "
                         f"loop (held over each {h:g} s step, exact matrix exponential)")
