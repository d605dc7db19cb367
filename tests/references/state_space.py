"""The linear bicycle as the exact 2x2 state-space solution (scipy's matrix exponential),
an independent route to the closed forms of exu_bicycle.theory.bicycle (only the stability
derivatives are taken from the package; they are checked against hand-written formulas in
test_linear_theory.py)."""
import numpy as np
from scipy.linalg import expm

from exu_bicycle.theory.bicycle import stability_derivatives


def state_matrices(scenario):
    """x' = A x + b for x = (beta, r) after a step of the scenario's steer angle."""
    d = stability_derivatives(scenario)
    mv, iz = scenario.vehicle.mass * scenario.speed.initial, scenario.vehicle.yaw_inertia
    A = np.array([[d.Y_beta / mv, d.Y_r / mv - 1.0], [d.N_beta / iz, d.N_r / iz]])
    b = np.array([d.Y_delta / mv, d.N_delta / iz]) * scenario.steer.angle
    return A, b


def exact_state(scenario, tau):
    """x(tau), x(0) = 0, through the augmented exponential [[A, b], [0, 0]], which integrates
    the constant input exactly. ``tau`` a number or a sequence."""
    A, b = state_matrices(scenario)
    M = np.zeros((3, 3))
    M[:2, :2], M[:2, 2] = A, b
    taus = np.atleast_1d(tau)
    states = np.array([(expm(M * t) @ [0.0, 0.0, 1.0])[:2] for t in taus])
    return states if np.ndim(tau) else states[0]
