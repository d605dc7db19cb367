"""Eigenvalues of a linearised car -> its modes: natural frequency, damping ratio, stability
(pure numpy).

The linearised car (:func:`exu_bicycle.model.linear.linearise`) has six first-order states. In the
body frame they are the position x, y and heading ψ of the body and its velocities u, v
(forward, lateral, body axes) and yaw rate r. Nothing in the car depends on where it is or
where it points, so x, y, ψ do not feed back: they are the three *rigid-body modes*, each
with an eigenvalue exactly 0, and they are left out here by working with the 3×3 Jacobian
of (u, v, r) alone (:func:`body_frame_jacobian`). Of its three eigenvalues

- one is the *speed mode*: with ``speed.mode = "constant"`` the controller of
  :mod:`exu_bicycle.physics.speed_control` makes du/dt = k_u (u_0 - u) exactly, an eigenvalue
  -k_u = -20 1/s (:data:`~exu_bicycle.physics.speed_control.SPEED_GAIN`) that belongs to the
  controller, not to the car; with ``drive`` it is the drag's -2 c_d u / m. Its row of the
  Jacobian is (∂u̇/∂u, 0, 0) - u̇ does not depend on v or r - so the other two eigenvectors
  have no u component: the speed mode is the one whose eigenvector has the largest u share
  (:func:`body_frame_modes`), and it is excluded from the car's modes;
- the other two are the *lateral pair* (sideslip and yaw), the linear theory's two
  eigenvalues at straight running. As a pair they are the roots of
  s² + 2 ζ ω_n s + ω_n² = (s - λ1)(s - λ2), so

  .. math:: \\omega_n = \\sqrt{\\lambda_1 \\lambda_2}, \\qquad
            \\zeta = -\\frac{\\lambda_1 + \\lambda_2}{2 \\omega_n}

  which for a complex pair is ω_n = |λ|, ζ = -Re λ / |λ|, and for a real pair (an
  overdamped car, ζ > 1) still the yaw equation's ω_n = sqrt(k/I) and ζ = c/(2 I ω_n)
  (:func:`pair_frequency_damping`; the second-order system's characteristic polynomial,
  e.g. Ogata, *Modern Control Engineering*, ch. 5). Past the critical speed λ1 λ2 < 0: one
  real root is positive, no ω_n or ζ exists, and the pair is unstable.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

STATES = ("u", "v", "r")
"""The body-frame states of :func:`body_frame_jacobian`: forward and lateral speed [m/s] of
the CoG along the body axes and yaw rate [rad/s]."""
RIGID_BODY_STATES = ("x", "y", "psi")
"""The rigid-body states, each an eigenvalue 0, left out of the modes."""


def body_frame_jacobian(mass, damping, heading: float, velocity) -> np.ndarray:
    """3×3 Jacobian of (u̇, v̇, ṙ) with respect to (u, v, r) from a ground-frame linearisation.

    The ground-frame linearisation about the body's (x, y, ψ) is M δq̈ + D δq̇ + K δq = 0.
    The body-frame velocities are w = (u, v, r) = P(ψ) q̇, P the rotation into the body axes
    (u = cos ψ ẋ + sin ψ ẏ, v = -sin ψ ẋ + cos ψ ẏ). Perturbing w at a fixed heading
    (δq̇ = Pᵀ δw, δq̈ = -M⁻¹D δq̇) and differentiating ẇ = P q̈ + ψ̇ P'(ψ) q̇ gives

    .. math::

        J = P\\,(-M^{-1} D)\\,P^T + r\\,P' P^T + (v, -u, 0)^T e_r^T,
        \\qquad P' P^T = \\begin{pmatrix} 0 & 1 & 0\\\\ -1 & 0 & 0\\\\ 0 & 0 & 0 \\end{pmatrix}

    the last two terms from the rotation of the body axes at the yaw rate r. A steady turn
    is an equilibrium of (u, v, r) - constant in the body frame - but not of the ground-frame
    velocities, which turn at r: the eigenvalues of the ground-frame first-order matrix
    (:func:`ground_frame_matrix`) are not the small-signal dynamics about a turn, those of J
    are. At straight running (r = v = 0) J is the ground-frame damping block rotated into the
    body axes. Only M and D enter: the position Jacobian K would give the heading's column,
    which is zero by symmetry (docs/modes.md).

    Parameters
    ----------
    mass, damping : array_like
        3×3 M and D of the linearisation in (x, y, ψ) (:class:`exu_bicycle.model.linear.Linearisation`).
    heading : float
        ψ [rad].
    velocity : array_like
        (ẋ, ẏ, ψ̇) [m/s, m/s, rad/s] in the ground frame.

    Returns
    -------
    numpy.ndarray
        J [SI: 1/s and the states' unit ratios] for the states :data:`STATES`.
    """
    c, s = math.cos(heading), math.sin(heading)
    P = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    u, v, r = P @ np.asarray(velocity, dtype=float)
    ground = -np.linalg.solve(np.asarray(mass, dtype=float), np.asarray(damping, dtype=float))
    turning = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    jacobian = P @ ground @ P.T + r * turning
    jacobian[:, 2] += (v, -u, 0.0)
    return jacobian


def lagged_body_frame_jacobian(mass, stiffness, damping, heading: float, velocity) -> np.ndarray:
    """(3 + n)×(3 + n) Jacobian of (u̇, v̇, ṙ, α̇'...) with respect to (u, v, r, α'...): the car
    with n first-order tyre lag states (a linearisation in (x, y, ψ, α'...),
    :class:`exu_bicycle.model.linear.Linearisation` with ``lags``).

    With w = (x, y, ψ) and a the lagged slip angles, the linearisation reads
    M q̈_w + D_ww q̇_w + D_wa ȧ + K_wa a = 0 (the rows of w) and
    D_aw q̇_w + D_aa ȧ + K_aa a = 0 (the lag rows: no mass); the w columns of K drop out in
    the body frame as in :func:`body_frame_jacobian` (heading held). Eliminating ȧ,

    .. math::

        \\dot a = -D_{aa}^{-1} (D_{aw} P^T \\delta w + K_{aa}\\,a), \\qquad
        J_{ww} = J(M, D_{ww} - D_{wa} D_{aa}^{-1} D_{aw}), \\qquad
        J_{wa} = -P M^{-1} (K_{wa} - D_{wa} D_{aa}^{-1} K_{aa})

    (J(M, D) of :func:`body_frame_jacobian`, P the rotation into the body axes). Without lag
    states it is :func:`body_frame_jacobian`.
    """
    mass, stiffness, damping = (np.asarray(x, dtype=float) for x in (mass, stiffness, damping))
    w, a = slice(0, 3), slice(3, mass.shape[0])
    if mass.shape[0] == 3:
        return body_frame_jacobian(mass, damping, heading, velocity)
    c, s = math.cos(heading), math.sin(heading)
    P = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    rate_from_velocity = -np.linalg.solve(damping[a, a], damping[a, w])   # ȧ per δq̇_w
    rate_from_lag = -np.linalg.solve(damping[a, a], stiffness[a, a])      # ȧ per δa
    schur = damping[w, w] + damping[w, a] @ rate_from_velocity
    top_left = body_frame_jacobian(mass[w, w], schur, heading, velocity)
    top_right = -P @ np.linalg.solve(mass[w, w], stiffness[w, a] + damping[w, a] @ rate_from_lag)
    return np.block([[top_left, top_right], [rate_from_velocity @ P.T, rate_from_lag]])


def lagged_body_frame_modes(jacobian, near) -> Modes:
    """The lateral pair of a :func:`lagged_body_frame_jacobian`: the speed mode (the largest
    u share, as in :func:`body_frame_modes`) excluded, the two eigenvalues nearest ``near``
    (the pair without lag, e.g. the theory's) one by one; the rest are the tyre lags' own.
    ``stable`` says whether every eigenvalue but the speed mode decays."""
    values, vectors = np.linalg.eig(np.asarray(jacobian, dtype=float))
    share = np.abs(vectors[0]) / np.maximum(np.abs(vectors[0]) + np.abs(vectors[1]), 1e-300)
    speed = int(np.argmax(share))
    rest = [complex(values[i]) for i in range(len(values)) if i != speed]
    pair = []
    for target in near:
        nearest = min(range(len(rest)), key=lambda i: abs(rest[i] - complex(target)))
        pair.append(rest.pop(nearest))
    modes = pair_modes(pair, speed_pole=complex(values[speed]))
    return Modes(lateral=modes.lateral, natural_frequency=modes.natural_frequency,
                 damping_ratio=modes.damping_ratio,
                 stable=max(e.real for e in pair + rest) < 0.0, speed_pole=modes.speed_pole)


def ground_frame_matrix(mass, stiffness, damping) -> np.ndarray:
    """6×6 first-order matrix [[0, I], [-M⁻¹K, -M⁻¹D]] of (δq, δq̇) in ground coordinates.

    Its eigenvalues are the modes only at straight running (plus the three rigid-body zeros);
    about a steady turn they are not (:func:`body_frame_jacobian`). Kept for the comparison.
    """
    mass = np.asarray(mass, dtype=float)
    n = mass.shape[0]
    return np.block([[np.zeros((n, n)), np.eye(n)],
                     [-np.linalg.solve(mass, np.asarray(stiffness, dtype=float)),
                      -np.linalg.solve(mass, np.asarray(damping, dtype=float))]])


def pair_frequency_damping(first: complex, second: complex) -> tuple[float | None, float | None]:
    """(ω_n [rad/s], ζ) of a pair of eigenvalues: ω_n = sqrt(λ1 λ2), ζ = -(λ1 + λ2) / (2 ω_n).

    A complex pair (λ, λ̄) gives ω_n = |λ|, ζ = -Re λ / |λ|; a real pair of the same sign
    gives the overdamped (ζ > 1) or a diverging (ζ < -1) system's values; (None, None) when
    λ1 λ2 <= 0 (a saddle or a zero root: no oscillator).
    """
    product = (complex(first) * complex(second)).real
    if product <= 0.0:
        return None, None
    omega = math.sqrt(product)
    return omega, -(complex(first) + complex(second)).real / (2.0 * omega)


def ordered(eigenvalues) -> list[complex]:
    """Eigenvalues in a fixed order: largest imaginary part first, then the larger real part
    (a complex pair: +j then -j; a real pair: the slower, less negative root first)."""
    return sorted((complex(e) for e in eigenvalues), key=lambda e: (-round(e.imag, 12), -e.real))


@dataclass(frozen=True)
class Modes:
    """The lateral pair of a linearised car, and what was excluded.

    Attributes
    ----------
    lateral : tuple of complex
        The two eigenvalues [1/s] of the sideslip-yaw pair, :func:`ordered`.
    natural_frequency : float or None
        ω_n [rad/s] of the pair (:func:`pair_frequency_damping`); None if λ1 λ2 <= 0.
    damping_ratio : float or None
        ζ of the pair; None if λ1 λ2 <= 0.
    stable : bool
        Both lateral eigenvalues have negative real parts.
    speed_pole : complex or None
        The excluded speed-mode eigenvalue [1/s] (module docstring); None for a 2×2 system.
    """

    lateral: tuple[complex, complex]
    natural_frequency: float | None
    damping_ratio: float | None
    stable: bool
    speed_pole: complex | None = None

    def rows(self) -> list[dict]:
        """One row per lateral eigenvalue: ``mode`` (lateral_1, lateral_2), ``real_1_s``,
        ``imag_rad_s``, the pair's ``natural_frequency_rad_s``, ``damping_ratio`` and
        ``stable``."""
        return [{"mode": f"lateral_{i}", "real_1_s": e.real, "imag_rad_s": e.imag,
                 "natural_frequency_rad_s": self.natural_frequency,
                 "damping_ratio": self.damping_ratio, "stable": self.stable}
                for i, e in enumerate(self.lateral, start=1)]


def pair_modes(eigenvalues, speed_pole: complex | None = None) -> Modes:
    """:class:`Modes` of two eigenvalues (the lateral pair)."""
    first, second = ordered(eigenvalues)
    omega, zeta = pair_frequency_damping(first, second)
    return Modes(lateral=(first, second), natural_frequency=omega, damping_ratio=zeta,
                 stable=max(first.real, second.real) < 0.0, speed_pole=speed_pole)


def body_frame_modes(jacobian) -> Modes:
    """The lateral pair of a body-frame Jacobian in (u, v, r), the speed mode excluded.

    The speed mode is the eigenvalue whose eigenvector (u, v, r) has the largest share
    |u| / (|u| + |v|) of forward speed in its velocity (both in m/s; module docstring).
    """
    values, vectors = np.linalg.eig(np.asarray(jacobian, dtype=float))
    share = np.abs(vectors[0]) / np.maximum(np.abs(vectors[0]) + np.abs(vectors[1]), 1e-300)
    speed = int(np.argmax(share))
    lateral = [values[i] for i in range(3) if i != speed]
    return pair_modes(lateral, speed_pole=complex(values[speed]))


__all__ = ["Modes", "RIGID_BODY_STATES", "STATES", "body_frame_jacobian", "body_frame_modes",
           "ground_frame_matrix", "lagged_body_frame_jacobian", "lagged_body_frame_modes",
           "ordered", "pair_frequency_damping", "pair_modes"]
