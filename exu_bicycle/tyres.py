"""Tyre slip and lateral force (pure, vectorised numpy functions).

Sign convention (ISO 8855): a tyre frame has x along the wheel heading and y to its left.
The slip angle is the angle of the contact-point velocity in that frame and the lateral
force opposes it.
"""
from __future__ import annotations

import numpy as np

from .parameters import Tyres


def slip_angle(longitudinal_velocity, lateral_velocity):
    """Slip angle α = atan2(v_y, |v_x|) [rad] of a tyre moving with (v_x, v_y) in its frame.

    The absolute value keeps α in [-π/2, π/2] and its sign with the lateral velocity
    when the tyre rolls backwards. Source: DESIGN.md, Conventions.
    """
    return np.arctan2(lateral_velocity, np.abs(longitudinal_velocity))


def lateral_force(tyres: Tyres, axle: str, alpha):
    """Axle lateral force F_y [N] in the tyre frame for slip angle α [rad].

    ``model = "linear"``: :math:`F_y = -C_\\alpha\\,\\alpha` with C_α the axle cornering
    stiffness magnitude [N/rad] (Milliken & Milliken 1995, ch. 5).

    Parameters
    ----------
    tyres : Tyres
    axle : {"front", "rear"}
    alpha : float or numpy.ndarray
        Slip angle [rad].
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
