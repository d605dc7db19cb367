"""The model's user functions: the steer offset and the three forces, and the axle force law.

The seam for the axle force law
-------------------------------
The force law of an axle (tyre model × axle × transient) is chosen in one place,
:func:`axle_law`; everything else asks it. It returns an :class:`AxleLaw`: ``lateral(v_x, v_y,
ops)``, the axle's lateral force [N] in its tyre frame from the velocity [m/s] of the axle point
in that frame, written against a math namespace ``ops`` (:mod:`exu_bicycle.mathops`), and
``states``, how many extra first-order (ODE1) coordinates the law needs (none today). The
Exudyn builder (:mod:`exu_bicycle.model.build`) does not know which tyre it runs: it gets the
laws from :func:`axle_laws`, hands them to :func:`user_functions`, which wraps each in an
Exudyn connector function (and the front one in the drive's pull), and checks ``states``.
A law with its own states (a first-order relaxation lag per axle) adds them in the builder
from ``states``, and its ``lateral`` then also reads them; a new tyre model (a tyre file)
is one more branch of :func:`exu_bicycle.physics.tyres.lateral_force` or of :func:`axle_law`.

The user functions
------------------
Each force is the user function of a zero-stiffness ``ObjectConnectorRigidBodySpringDamper``
between the part (marker 0) and ground (marker 1): Exudyn hands that function the relative
velocity in the part's frame, which is what a tyre needs, and applies the returned force to
the part in its own frame. The functions are written once against a math namespace and run
either as Exudyn symbolic functions (recorded once, evaluated in C++;
``simulation.user_functions = "symbolic"``, default, namespace :data:`SYMBOLIC`) or as
plain-Python callbacks (``"python"``, :data:`exu_bicycle.mathops.MATH`). Both call the pure
physics of :mod:`exu_bicycle.physics.tyres`, :mod:`exu_bicycle.physics.speed_control` and the
scenario's manoeuvre (:meth:`exu_bicycle.manoeuvres.Manoeuvre.steer_angle`).
"""
from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace
from collections.abc import Callable

from ..mathops import interp_bisection
from ..parameters import Scenario
from ..physics.speed_control import longitudinal_force, traction_limit
from ..physics.tyres import axle_velocity, lateral_force, slip_angle
from .engine import exu

_symbolic = exu.symbolic
SYMBOLIC = SimpleNamespace(sin=_symbolic.sin, cos=_symbolic.cos, atan=_symbolic.atan,
                           atan2=_symbolic.atan2, abs=_symbolic.abs, exp=_symbolic.exp,
                           minimum=_symbolic.min, maximum=_symbolic.max,
                           where=_symbolic.IfThenElse)
SYMBOLIC.interp = interp_bisection(SYMBOLIC)
"""Exudyn's symbolic math in the :mod:`exu_bicycle.mathops` layout."""

AXLES = ("front", "rear")


@dataclass(frozen=True)
class AxleLaw:
    """The lateral force law of one axle, as the model runs it.

    Attributes
    ----------
    axle : {"front", "rear"}
    lateral : callable
        ``lateral(v_x, v_y, ops)`` -> F_y [N] in the tyre frame, from the velocity [m/s] of
        the axle point in that frame (x along the wheel heading, y to its left, ISO 8855).
    states : int
        Extra first-order coordinates the law needs (0: the force follows the slip at once).
    """

    axle: str
    lateral: Callable
    states: int = 0


def axle_law(scenario: Scenario, axle: str) -> AxleLaw:
    """The axle's force law: the one place it is chosen (module docstring).

    Today the force follows the slip angle at once, F_y = F(α), α = atan2(v_y, |v_x|)
    (:func:`exu_bicycle.physics.tyres.slip_angle`), with F the scenario's tyre model
    (:func:`exu_bicycle.physics.tyres.lateral_force`: linear, the study's function or the
    Magic Formula, on the static axle load).
    """
    tyres, vehicle = scenario.tyres, scenario.vehicle

    def lateral(longitudinal_velocity, lateral_velocity, ops):
        alpha = slip_angle(longitudinal_velocity, lateral_velocity, ops)
        return lateral_force(tyres, axle, alpha, ops, vehicle)

    return AxleLaw(axle=axle, lateral=lateral)


def axle_laws(scenario: Scenario) -> dict[str, AxleLaw]:
    """:func:`axle_law` of each axle: axle -> law."""
    return {axle: axle_law(scenario, axle) for axle in AXLES}


def user_functions(scenario: Scenario, laws: dict[str, AxleLaw], ops,
                   command=None) -> dict[str, Callable]:
    """The steer offset and the three forces, written once for any math namespace ``ops``.

    Parameter names follow Exudyn's interfaces (symbolic recording matches them by name).
    In a connector function marker 0 is the part and marker 1 ground, so ``velocity`` and
    ``angularVelocity`` are ground relative to the part, in the part's frame: the part's own
    velocity is their negative. The returned force acts on the part, in its frame. With a
    driver (``command``, :class:`exu_bicycle.model.driver.DriverCommand`) the steer is its
    command instead of the manoeuvre's δ(t).

    The drive force (:func:`exu_bicycle.physics.speed_control.longitudinal_force`) at constant
    or ramped speed holds the front tyre's pull F_y,f sin δ, F_y,f from the front axle's law
    at the front axle's velocity from the body state (u, v, r) and δ
    (:func:`exu_bicycle.physics.tyres.axle_velocity`).

    Returns
    -------
    dict
        ``steer``, ``front``, ``rear``, ``drive``: Exudyn user functions.
    """
    speed, steer = scenario.speed, scenario.steer
    mass, a = scenario.vehicle.mass, scenario.vehicle.cog_to_front_axle
    limit = traction_limit(scenario)
    front = laws["front"]

    def steer_at(t):
        return steer.steer_angle(t, ops) if command is None else command.read(ops)

    def steer_offset(mbs, t, itemNumber, lOffset):
        return steer_at(t)

    def tyre(law):
        def force(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity,
                  stiffness, damping, rotJ0, rotJ1, offset):
            return [0.0, law.lateral(-velocity[0], -velocity[1], ops), 0.0, 0.0, 0.0, 0.0]
        return force

    def drive(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity,
              stiffness, damping, rotJ0, rotJ1, offset):
        u, v, r = -velocity[0], -velocity[1], -angularVelocity[2]
        pull = 0.0
        if speed.mode in ("constant", "ramp"):  # the front tyre's pull, from the body state
            delta = steer_at(t)
            front_x, front_y = axle_velocity(u, v, r, a, delta, ops)
            pull = front.lateral(front_x, front_y, ops) * ops.sin(delta)
        force = longitudinal_force(speed, mass, u, v, r, pull, ops, force_limit=limit, t=t)
        return [force, 0.0, 0.0, 0.0, 0.0, 0.0]

    return {"steer": steer_offset, "front": tyre(laws["front"]), "rear": tyre(laws["rear"]),
            "drive": drive}


def body_forces(scenario: Scenario, laws: dict[str, AxleLaw], ops, command=None) -> Callable:
    """Every force of the one-body formulation (:mod:`exu_bicycle.model.one_body`) as one
    connector user function on the body at the CoG, written once for any math namespace.

    With massless tyre blocks the joints pass each block's force to the body unchanged, so
    the three-block equations are those of one planar rigid body with the tyre forces applied
    at the axles (the front one turned by δ). From the body's velocity (u, v) and yaw rate r
    in its frame (the negated relative velocity: marker 0 is the body), each axle's velocity
    is :func:`exu_bicycle.physics.tyres.axle_velocity` (front at x = a turned by δ, rear at
    x = -b), its lateral force F_f, F_r the axle's law, and the drive D
    (:func:`exu_bicycle.physics.speed_control.longitudinal_force`, with the front pull
    F_f sin δ at constant or ramped speed, as :func:`user_functions`). Returned in the body
    frame (Newton-Euler of the planar body, the forces summed about the CoG):

        F_x = D - F_f sin δ,   F_y = F_f cos δ + F_r,   M_z = a F_f cos δ - b F_r.
    """
    speed, steer, vehicle = scenario.speed, scenario.steer, scenario.vehicle
    mass, a, b = vehicle.mass, vehicle.cog_to_front_axle, vehicle.cog_to_rear_axle
    limit = traction_limit(scenario)
    front, rear = laws["front"], laws["rear"]
    pulled = speed.mode in ("constant", "ramp")

    def forces(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity,
               stiffness, damping, rotJ0, rotJ1, offset):
        u, v, r = -velocity[0], -velocity[1], -angularVelocity[2]
        delta = steer.steer_angle(t, ops) if command is None else command.read(ops)
        cos, sin = ops.cos(delta), ops.sin(delta)
        front_force = front.lateral(*axle_velocity(u, v, r, a, delta, ops), ops)
        rear_force = rear.lateral(*axle_velocity(u, v, r, -b, 0.0, ops), ops)
        pull = front_force * sin if pulled else 0.0
        drive = longitudinal_force(speed, mass, u, v, r, pull, ops, force_limit=limit, t=t)
        return [drive - front_force * sin, front_force * cos + rear_force, 0.0, 0.0, 0.0,
                a * front_force * cos - b * rear_force]

    return forces
