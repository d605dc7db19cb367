"""The linear bicycle as the exact 2x2 state-space solution (the matrix exponential of the
augmented system), an independent route to the closed forms of exu_bicycle.theory.bicycle
(only the stability derivatives are taken from the package; they are checked against
hand-written formulas in test_linear_theory.py).

The exponential of the augmented matrix M = [[A, b], [0, 0]] is taken from its
eigen-decomposition, M = V diag(w) V^-1, so that exp(M t) = V diag(exp(w t)) V^-1 for all
samples at once (numpy's LAPACK ``eig``; milliseconds for thousands of samples). That is exact
up to rounding of order eps * cond(V); where V is ill-conditioned (A nearly defective: a
damping ratio within about 1e-9 of 1, as cond(V) ~ 0.3 / sqrt|1 - zeta|) scipy's ``expm``
(Pade approximation with scaling and squaring) is used per sample instead.
test_linear_theory.py checks that both give the same state at a few points.
"""
import numpy as np
from scipy.linalg import expm

from exu_bicycle.theory.bicycle import stability_derivatives

#: the largest condition number of the eigenvector matrix for which the eigen-decomposition
#: is used: its rounding error, ~ eps * cond(V) = 2e-12 of the largest state here, stays more
#: than two orders below the tightest tolerance it is used with (1e-9, test_linear_theory.py)
MAX_EIGENVECTOR_CONDITION = 1e4


def state_matrices(scenario):
    """x' = A x + b for x = (beta, r) after a step of the scenario's steer angle."""
    d = stability_derivatives(scenario)
    mv, iz = scenario.vehicle.mass * scenario.speed.initial, scenario.vehicle.yaw_inertia
    A = np.array([[d.Y_beta / mv, d.Y_r / mv - 1.0], [d.N_beta / iz, d.N_r / iz]])
    b = np.array([d.Y_delta / mv, d.N_delta / iz]) * scenario.steer.angle
    return A, b


def augmented_matrix(scenario):
    """M = [[A, b], [0, 0]]: exp(M t) applied to (0, 0, 1) is (x(t), 1) for x(0) = 0 and the
    constant input b, exactly."""
    A, b = state_matrices(scenario)
    M = np.zeros((3, 3))
    M[:2, :2], M[:2, 2] = A, b
    return M


def eigen_states(M, taus):
    """x(tau) for each of ``taus`` (a 1-D array) from the eigen-decomposition of ``M``; None
    where its eigenvectors are too close to parallel (cond(V) > MAX_EIGENVECTOR_CONDITION)."""
    w, V = np.linalg.eig(M)
    if np.linalg.cond(V) > MAX_EIGENVECTOR_CONDITION:
        return None
    coefficients = np.linalg.solve(V, [0.0, 0.0, 1.0])  # V^-1 e3
    states = (np.exp(np.multiply.outer(taus, w)) * coefficients) @ V.T
    return states[:, :2].real


def expm_states(M, taus):
    """x(tau) for each of ``taus`` from scipy's ``expm`` of M tau, one sample at a time."""
    return np.array([(expm(M * t) @ [0.0, 0.0, 1.0])[:2] for t in taus])


def exact_state(scenario, tau):
    """x(tau), x(0) = 0, after the step: ``tau`` a number or a sequence."""
    M = augmented_matrix(scenario)
    taus = np.atleast_1d(np.asarray(tau, dtype=float))
    states = eigen_states(M, taus)
    if states is None:
        states = expm_states(M, taus)
    return states if np.ndim(tau) else states[0]
