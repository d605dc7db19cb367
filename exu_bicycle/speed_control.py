"""Longitudinal force on the body along its heading (pure functions).

``drive``: the study's ACCELERATION_F minus RETARDING_F,

.. math:: F_x = F_{drive} - c_d\\,u\\,|u|

which settles at u = sqrt(F_drive / c_d) (33.65 m/s for 60 kN and 53 N s²/m²).

``constant``: feedback linearisation of the body-frame equation
m (du/dt - r v) = F_x - F_yf sin δ (F_yf the front tyre's lateral force, δ the steer):

.. math:: F_x = m\\,\\left(k_u\\,(u_0 - u) - r\\,v\\right) + F_{yf}\\sin\\delta

cancels the centripetal term and the steered tyre's longitudinal pull, leaving
du/dt = k_u (u_0 - u): u stays at u_0 to the solver's tolerance, and k_u only pulls back
numerical drift. This is what the linear theory assumes (constant forward speed).
"""
from __future__ import annotations

from .mathops import NUMPY
from .parameters import Speed

SPEED_GAIN = 20.0
"""k_u [1/s] of the constant-speed controller: a 0.05 s time constant for drift."""


def longitudinal_force(speed: Speed, mass: float, forward_speed, lateral_speed, yaw_rate,
                       front_pull=0.0, ops=NUMPY):
    """Body-fixed longitudinal force F_x [N] of the speed controller.

    Parameters
    ----------
    speed : Speed
    mass : float
        Body mass m [kg].
    forward_speed, lateral_speed : float
        u, v of the CoG in the body frame [m/s].
    yaw_rate : float
        r [rad/s].
    front_pull : float
        F_yf sin δ [N]: minus the body-x component of the front tyre force (used by
        ``constant`` only).
    ops : namespace, optional
        Math functions (:mod:`exu_bicycle.mathops`).
    """
    if speed.mode == "drive":
        return speed.drive_force - speed.drag_coefficient * forward_speed * ops.abs(forward_speed)
    if speed.mode == "constant":
        return (mass * (SPEED_GAIN * (speed.initial - forward_speed) - yaw_rate * lateral_speed)
                + front_pull)
    raise ValueError(f"unknown speed mode {speed.mode!r}")
