"""Which axle carries the longitudinal force: the drive on the driven axle(s), a braking force
shared by the brake force distribution (pure, on ``ops``).

With the default ``vehicle.driven_axle = "body"`` (the study's ACCELERATION_F) the speed
controller's force acts on the body at the CoG and no tyre carries it; otherwise the model's
:mod:`exu_bicycle.model.loaded` gives each axle its share from here.
"""
from __future__ import annotations

from ..mathops import NUMPY
from ..parameters import Vehicle


def axle_longitudinal_forces(vehicle: Vehicle, fx, front_load=None, rear_load=None, ops=NUMPY):
    """Split the car's longitudinal force F_x [N] into (body, front axle, rear axle) [N].

    - ``driven_axle = "body"``: (F_x, 0, 0), today's model;
    - otherwise a drive F_x > 0 goes to the driven axle, ``"all"`` sharing it in proportion
      to the axle loads F_zf, F_zr (``front_load``, ``rear_load`` [N]: an equal use of the
      friction on both axles, an assumption: a real centre differential splits by torque),
      and a braking force F_x < 0 to both axles, the front taking ``brake_front_share`` β:
      F_xf = β F_x, F_xr = (1 - β) F_x (a fixed brake force distribution).

    The axle is a constant of the car (a Python choice once, not on a state); the sign of F_x
    is decided by ``ops.minimum``/``ops.maximum``.
    """
    zero = 0.0 * fx
    if vehicle.driven_axle == "body":
        return fx, zero, zero
    drive, brake = ops.maximum(fx, 0.0), ops.minimum(fx, 0.0)
    share = vehicle.brake_front_share
    if vehicle.driven_axle == "front":
        drive_front = drive
    elif vehicle.driven_axle == "rear":
        drive_front = zero
    elif vehicle.driven_axle == "all":
        if front_load is None or rear_load is None:
            raise ValueError("driven_axle 'all' needs the axle loads")
        drive_front = drive * front_load / (front_load + rear_load)
    else:
        raise ValueError(f"unknown driven axle {vehicle.driven_axle!r}")
    return zero, drive_front + share * brake, (drive - drive_front) + (1.0 - share) * brake


__all__ = ["axle_longitudinal_forces"]
