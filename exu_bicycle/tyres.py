"""Tyre kinematics, slip and lateral force (pure, vectorised functions).

Sign convention (ISO 8855): a tyre frame has x along the wheel heading and y to its left.
The slip angle is the angle of the contact-point velocity in that frame and the lateral
force opposes it. Each function takes an ``ops`` math namespace
(:mod:`exu_bicycle.mathops`) so the same formula serves numpy, plain-Python and Exudyn
symbolic evaluation.
"""
from __future__ import annotations

from .mathops import NUMPY
from .parameters import Tyres


def axle_velocity(forward_speed, lateral_speed, yaw_rate, axle_position, steer, ops=NUMPY):
    """Velocity of an axle point in its tyre frame [m/s].

    The point sits ``axle_position`` [m] ahead of the CoG on the body x axis (a for the
    front, -b for the rear); the tyre frame is turned by ``steer`` [rad] from the body:

    .. math:: v_x = u\\cos\\delta + (v + x r)\\sin\\delta,
              \\quad v_y = -u\\sin\\delta + (v + x r)\\cos\\delta

    Returns
    -------
    (v_x, v_y)
    """
    lateral = lateral_speed + axle_position * yaw_rate
    cos, sin = ops.cos(steer), ops.sin(steer)
    return forward_speed * cos + lateral * sin, -forward_speed * sin + lateral * cos


def slip_angle(longitudinal_velocity, lateral_velocity, ops=NUMPY):
    """Slip angle α = atan2(v_y, |v_x|) [rad] of a tyre moving with (v_x, v_y) in its frame.

    The absolute value keeps α in [-π/2, π/2] and its sign with the lateral velocity
    when the tyre rolls backwards. Source: DESIGN.md, Conventions.
    """
    return ops.atan2(lateral_velocity, ops.abs(longitudinal_velocity))


def lateral_force(tyres: Tyres, axle: str, alpha, ops=NUMPY):
    """Axle lateral force F_y [N] in the tyre frame for slip angle α [rad].

    ``model = "linear"``: :math:`F_y = -C_\\alpha\\,\\alpha` with C_α the axle cornering
    stiffness magnitude [N/rad] (Milliken & Milliken 1995, ch. 5).

    Parameters
    ----------
    tyres : Tyres
    axle : {"front", "rear"}
    alpha : float or numpy.ndarray
        Slip angle [rad].
    ops : namespace, optional
    """
    stiffness = cornering_stiffness(tyres, axle)
    if tyres.model == "linear":
        return -stiffness * alpha
    raise ValueError(f"unknown tyre model {tyres.model!r}")


def cornering_stiffness(tyres: Tyres, axle: str) -> float:
    """Cornering stiffness magnitude C_α [N/rad] of the front or rear axle."""
    if axle == "front":
        return tyres.cornering_stiffness_front
    if axle == "rear":
        return tyres.cornering_stiffness_rear
    raise ValueError(f"axle must be 'front' or 'rear', not {axle!r}")
