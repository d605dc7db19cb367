"""Wheel loads of the planar car from its accelerations: static loads, longitudinal and lateral
load transfer (pure functions on an ``ops`` namespace, :mod:`exu_bicycle.mathops`).

The car has no roll or pitch degree of freedom: the loads are the quasi-static ones for the
accelerations a_x, a_y of the CoG (body frame, ISO 8855: x forward, y left, so a_y > 0 in a
left turn loads the right wheels, a_x > 0 when speeding up loads the rear axle). The vehicle's
data are read in Python (constants); only the accelerations go through ``ops``, so every
function runs on floats, numpy arrays and (when wired) Exudyn symbolic expressions. No Python
``if`` touches a state value: the clipping at lift-off is ``ops.minimum``/``ops.maximum``.

Equations (Milliken & Milliken, *Race Car Vehicle Dynamics*, 1995, ch. 18 "Suspension
geometry / load transfer", steady state, rigid wheels, roll angle small):

.. math::
    F_{zf}^0 = m g\\,b/l, \\qquad F_{zr}^0 = m g\\,a/l

    \\Delta F_x = m\\,a_x\\,h / l \\quad (\\text{off the front axle, onto the rear})

    h_r = h_{rf} + (h_{rr} - h_{rf})\\,a/l \\quad (\\text{roll axis under the CoG})

    \\Delta F_{zf} = \\frac{m a_y}{t_f}\\left(h_{rf}\\frac{b}{l}
        + (h - h_r)\\frac{K_{\\varphi f}}{K_\\varphi}\\right), \\qquad
    \\Delta F_{zr} = \\frac{m a_y}{t_r}\\left(h_{rr}\\frac{a}{l}
        + (h - h_r)\\frac{K_{\\varphi r}}{K_\\varphi}\\right)

the first term of each the geometric transfer (the axle's share m a_y b/l of the lateral force
acting at its roll centre), the second the elastic one (the roll moment m a_y (h - h_r) about
the roll axis, shared by the roll stiffnesses, K_φr/K_φ = 1 - K_φf/K_φ). The outer wheel of
an axle gains ΔF_z, the inner loses it.

Lift-off: a wheel's load is clipped at 0. The axle's load stays what the longitudinal balance
gives it (the outer wheel then carries all of it): the lateral transfer on that axle
saturates at half the axle load. The excess roll moment is *not* passed to the other axle (a
real body would twist and pass it on until the car tips; a planar model without roll cannot
say how much), so beyond an inner wheel's lift-off the moment balance about the roll axis no
longer holds; the loads still sum to m g. The same holds for an axle lifting under a large
a_x (its load clipped at 0, the other axle carrying m g).

``vehicle.cog_height = 0`` (the default) means no load transfer at all (:func:`transfer_on`):
the study's planar car, whose results must not move.
"""
from __future__ import annotations

from ..mathops import NUMPY
from ..parameters import Vehicle
from ..schema import GRAVITY

LOAD_FLOOR = 1.0
"""The smallest axle load [N] an axle's longitudinal force is shared by (the friction ellipse
of :mod:`.loaded_axles`, the tyres' shares of :mod:`.file_combined_axles`): an axle lifted off
then takes no longitudinal force."""


def transfer_on(vehicle: Vehicle) -> bool:
    """Whether the car has load transfer: a CoG height h > 0 is given (a constant, not a state).
    """
    return vehicle.cog_height > 0.0


def static_axle_loads(vehicle: Vehicle) -> tuple[float, float]:
    """Static axle loads (F_zf0, F_zr0) = (m g b / l, m g a / l) [N] (the moment balance about
    each contact patch; g = :data:`~exu_bicycle.schema.GRAVITY`)."""
    weight = vehicle.mass * GRAVITY
    return (weight * vehicle.cog_to_rear_axle / vehicle.wheelbase,
            weight * vehicle.cog_to_front_axle / vehicle.wheelbase)


def longitudinal_transfer(vehicle: Vehicle, ax):
    """Load moved from the front axle to the rear by a_x [m/s^2]: ΔF_x = m a_x h / l [N]
    (Milliken & Milliken ch. 18: the moment of the inertial force m a_x at the CoG height about
    a contact patch, taken by the wheelbase); 0 for h = 0."""
    return vehicle.mass * ax * vehicle.cog_height / vehicle.wheelbase


def axle_loads(vehicle: Vehicle, ax, ops=NUMPY):
    """Axle loads (F_zf, F_zr) [N] at the longitudinal acceleration a_x [m/s^2].

    F_zf = min(max(F_zf0 - ΔF_x, 0), m g), F_zr = m g - F_zf: an axle that would carry a
    negative load lifts off and the other carries the whole car (module docstring).
    """
    weight = vehicle.mass * GRAVITY
    front0, _ = static_axle_loads(vehicle)
    front = ops.minimum(ops.maximum(front0 - longitudinal_transfer(vehicle, ax), 0.0), weight)
    return front, weight - front


def roll_axis_height(vehicle: Vehicle) -> float:
    """h_r = h_rf + (h_rr - h_rf) a / l [m]: the roll axis (the line through the two roll
    centres) under the CoG."""
    front, rear = vehicle.roll_centre_height_front, vehicle.roll_centre_height_rear
    return front + (rear - front) * vehicle.cog_to_front_axle / vehicle.wheelbase


def lateral_transfer_parts(vehicle: Vehicle, ay):
    """The lateral load transfer of each axle in its two parts [N], at a_y [m/s^2]:
    ``(geometric_front, elastic_front, geometric_rear, elastic_rear)``.

    .. math::
        \\Delta F^{geo}_{zf} = \\frac{m a_y}{t_f} h_{rf}\\frac{b}{l},\\quad
        \\Delta F^{el}_{zf} = \\frac{m a_y}{t_f}(h - h_r)\\frac{K_{\\varphi f}}{K_\\varphi}

    and likewise rear with a/l, t_r and K_φr/K_φ = 1 - K_φf/K_φ (Milliken & Milliken ch. 18;
    module docstring). All 0 when h = 0 (:func:`transfer_on`).
    """
    if not transfer_on(vehicle):
        zero = 0.0 * ay
        return zero, zero, zero, zero
    l, a, b = vehicle.wheelbase, vehicle.cog_to_front_axle, vehicle.cog_to_rear_axle
    share = vehicle.roll_stiffness_front_share
    arm = vehicle.cog_height - roll_axis_height(vehicle)
    force = vehicle.mass * ay
    return (force / vehicle.track_front * vehicle.roll_centre_height_front * b / l,
            force / vehicle.track_front * arm * share,
            force / vehicle.track_rear * vehicle.roll_centre_height_rear * a / l,
            force / vehicle.track_rear * arm * (1.0 - share))


def lateral_transfer(vehicle: Vehicle, ay):
    """(ΔF_zf, ΔF_zr) [N]: each axle's lateral load transfer at a_y [m/s^2], geometric plus
    elastic (:func:`lateral_transfer_parts`), before any lift-off clipping."""
    geometric_front, elastic_front, geometric_rear, elastic_rear = \
        lateral_transfer_parts(vehicle, ay)
    return geometric_front + elastic_front, geometric_rear + elastic_rear


def side_loads(axle_load, transfer, ops=NUMPY):
    """(left, right) wheel loads [N] of an axle of load F_z with lateral transfer ΔF_z to the
    right (a_y > 0): left = max(F_z/2 - ΔF_z, 0) clipped at F_z, right = F_z - left (a wheel
    lifts off at 0 and the other carries the axle, module docstring)."""
    left = ops.minimum(ops.maximum(0.5 * axle_load - transfer, 0.0), axle_load)
    return left, axle_load - left


def wheel_loads(vehicle: Vehicle, ax, ay, ops=NUMPY):
    """The four wheel loads [N] at the CoG accelerations a_x, a_y [m/s^2] (body frame, ISO):
    ``(front_left, front_right, rear_left, rear_right)``, each >= 0, summing to m g.

    :func:`axle_loads` for the axles, then :func:`lateral_transfer` split by
    :func:`side_loads`; with h = 0 the static loads, half an axle each.
    """
    front, rear = axle_loads(vehicle, ax, ops)
    transfer_front, transfer_rear = lateral_transfer(vehicle, ay)
    front_left, front_right = side_loads(front, transfer_front, ops)
    rear_left, rear_right = side_loads(rear, transfer_rear, ops)
    return front_left, front_right, rear_left, rear_right


__all__ = ["LOAD_FLOOR", "axle_loads", "lateral_transfer", "lateral_transfer_parts", "longitudinal_transfer",
           "roll_axis_height", "side_loads", "static_axle_loads", "transfer_on", "wheel_loads"]
