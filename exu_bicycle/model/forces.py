"""The model's user functions: the steer offset and the three forces, and the axle force law.

The seam for the axle force law
-------------------------------
The force law of an axle (tyre model × axle × transient) is chosen in one place,
:func:`axle_law`; everything else asks it. It returns an :class:`AxleLaw`: ``lateral(v_x, v_y,
ops)``, the axle's lateral force [N] in its tyre frame from the velocity [m/s] of the axle point
in that frame, written against a math namespace ``ops`` (:mod:`exu_bicycle.mathops`),
``force(alpha, ops)``, the tyre model at a slip angle, and ``states``, how many extra
first-order coordinates the law needs (1 with a relaxation length: the lagged slip angle α').
The Exudyn builder (:mod:`exu_bicycle.model.build`) does not know which tyre it runs: it gets
the laws from :func:`axle_laws`, hands them to :func:`user_functions`, which wraps each in an
Exudyn connector function (and the front one in the drive's pull), and gives a law with a
state its lag rotor (:func:`exu_bicycle.model.lag.lag_rotor`) as the connector's second
marker; that law's function is :func:`lagged_tyre`. A new tyre model (a tyre file) is one
more branch of :func:`exu_bicycle.physics.tyres.lateral_force` or of :func:`axle_law`.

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

from collections.abc import Callable
from dataclasses import dataclass
from types import SimpleNamespace

from ..mathops import interp_bisection
from ..parameters import Scenario
from ..physics.speed_control import CONTROLLED_MODES, longitudinal_force, traction_limit
from ..physics.tyres import (
    axle_velocity,
    lateral_force,
    relaxation_lengths,
    slip_angle,
    slope_at_zero,
)
from .engine import exu

_symbolic = exu.symbolic
SYMBOLIC = SimpleNamespace(sin=_symbolic.sin, cos=_symbolic.cos, atan=_symbolic.atan,
                           atan2=_symbolic.atan2, abs=_symbolic.abs, exp=_symbolic.exp, sqrt=_symbolic.sqrt,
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
        the axle point in that frame (x along the wheel heading, y to its left, ISO 8855):
        the steady force F(α).
    states : int
        Extra first-order coordinates the law needs (0: the force follows the slip at once;
        1: the lagged slip angle α' of :meth:`lag_rate`).
    force : callable
        ``force(alpha, ops)`` -> F_y [N], the tyre model at a slip angle α [rad]; with a lag
        it is applied to the lagged slip angle α'.
    relaxation_length : float
        σ [m] of the lag σ/u dα'/dt + α' = α (0: none).
    scale : float
        C_α / u_0 [N s/m]: the lag residual's scale in the model (:mod:`.lag`).
    """

    axle: str
    lateral: Callable
    states: int = 0
    force: Callable | None = None
    relaxation_length: float = 0.0
    scale: float = 1.0

    def lag_rate(self, longitudinal_velocity, lateral_velocity, lagged, ops):
        """dα'/dt = |v_x| / σ (α − α') [rad/s]: the relaxation lag σ/u dα'/dt + α' = α with
        u = |v_x| and α = atan2(v_y, |v_x|) (Pacejka, *Tire and Vehicle Dynamics*, 2nd ed.,
        sec. 7.2, with the slip angle for v_y / u)."""
        alpha = slip_angle(longitudinal_velocity, lateral_velocity, ops)
        return ops.abs(longitudinal_velocity) / self.relaxation_length * (alpha - lagged)


def axle_law(scenario: Scenario, axle: str) -> AxleLaw:
    """The axle's force law: the one place it is chosen (module docstring).

    The force follows the slip angle, F_y = F(α), α = atan2(v_y, |v_x|)
    (:func:`exu_bicycle.physics.tyres.slip_angle`), with F the scenario's tyre model
    (:func:`exu_bicycle.physics.tyres.lateral_force`: linear, the study's function, the
    Magic Formula or a tyre file, on the static axle load). With a relaxation length σ > 0
    on the axle (:func:`exu_bicycle.physics.tyres.relaxation_lengths`) the law has one
    state, the lagged slip angle α' (σ/u dα'/dt + α' = α, :meth:`AxleLaw.lag_rate`), and
    the applied force is F(α').
    """
    tyres, vehicle = scenario.tyres, scenario.vehicle

    def force(alpha, ops):
        return lateral_force(tyres, axle, alpha, ops, vehicle)

    def lateral(longitudinal_velocity, lateral_velocity, ops):
        return force(slip_angle(longitudinal_velocity, lateral_velocity, ops), ops)

    sigma = relaxation_lengths(tyres, vehicle)[AXLES.index(axle)]
    if sigma <= 0.0:
        return AxleLaw(axle=axle, lateral=lateral, force=force)
    scale = slope_at_zero(tyres, axle, vehicle) / max(abs(scenario.speed.initial), 1.0)
    return AxleLaw(axle=axle, lateral=lateral, states=1, force=force,
                   relaxation_length=sigma, scale=scale)


def axle_laws(scenario: Scenario) -> dict[str, AxleLaw]:
    """:func:`axle_law` of each axle: axle -> law."""
    return {axle: axle_law(scenario, axle) for axle in AXLES}


def steer_function(scenario: Scenario, ops, command=None) -> Callable:
    """δ(t) [rad] as the user functions read it: the manoeuvre's
    (:meth:`exu_bicycle.manoeuvres.OpenLoop.steer_angle` on ``ops``), or with a driver
    (``command``, :class:`exu_bicycle.model.driver.DriverCommand`) its command."""
    if command is None:
        steer = scenario.steer
        return lambda t: steer.steer_angle(t, ops)
    return lambda t: command.read(ops)


def user_functions(scenario: Scenario, laws: dict[str, AxleLaw], ops,
                   command=None) -> dict[str, Callable]:
    """The steer offset and the three forces, written once for any math namespace ``ops``.

    Parameter names follow Exudyn's interfaces (symbolic recording matches them by name).
    In a connector function marker 0 is the part and marker 1 ground, so ``velocity`` and
    ``angularVelocity`` are ground relative to the part, in the part's frame: the part's own
    velocity is their negative. The returned force acts on the part, in its frame. With a
    driver (``command``, :class:`exu_bicycle.model.driver.DriverCommand`) the steer is its
    command instead of the manoeuvre's δ(t).

    The drive force (:func:`exu_bicycle.physics.speed_control.longitudinal_force`) in every
    controlled speed mode holds the front tyre's pull F_y,f sin δ, F_y,f from the front axle's law
    at the front axle's velocity from the body state (u, v, r) and δ
    (:func:`exu_bicycle.physics.tyres.axle_velocity`); with a lagged front axle the pull is
    that of F(α'_f), and the drive is :func:`lagged_drive` (``lagged_drive``), which sees α'_f.

    Returns
    -------
    dict
        ``steer``, ``front``, ``rear``, ``drive``: Exudyn user functions.
    """
    speed = scenario.speed
    mass, a = scenario.vehicle.mass, scenario.vehicle.cog_to_front_axle
    limit = traction_limit(scenario)
    front = laws["front"]
    steer_at = steer_function(scenario, ops, command)

    def steer_offset(mbs, t, itemNumber, lOffset):
        return steer_at(t)

    held = speed.mode in CONTROLLED_MODES  # the controller holds the front tyre's pull

    def tyre(law):
        if law.states:
            return lagged_tyre(law, ops)

        def force(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity,
                  stiffness, damping, rotJ0, rotJ1, offset):
            return [0.0, law.lateral(-velocity[0], -velocity[1], ops), 0.0, 0.0, 0.0, 0.0]
        return force

    def drive(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity,
              stiffness, damping, rotJ0, rotJ1, offset):
        u, v, r = -velocity[0], -velocity[1], -angularVelocity[2]
        pull = 0.0
        if held:  # the front tyre's pull, from the body state
            delta = steer_at(t)
            front_x, front_y = axle_velocity(u, v, r, a, delta, ops)
            pull = front.lateral(front_x, front_y, ops) * ops.sin(delta)
        force = longitudinal_force(speed, mass, u, v, r, pull, ops, force_limit=limit, t=t)
        return [force, 0.0, 0.0, 0.0, 0.0, 0.0]

    functions = {"steer": steer_offset, "front": tyre(laws["front"]), "rear": tyre(laws["rear"]),
                 "drive": drive}
    if held and front.states:  # the pull of the lagged force: the drive reads the rotor
        functions["lagged_drive"] = lagged_drive(scenario, front, ops, steer_at)
    return functions


def lagged_tyre(law: AxleLaw, ops) -> Callable:
    """The connector function of an axle with a relaxation lag (:mod:`exu_bicycle.model.lag`).

    The connector joins the tyre block (marker 0) and the axle's lag rotor (marker 1), a
    massless body pinned to ground whose yaw relative to the block is the lagged slip angle
    α' (``rotation[2]``, its rate ``angularVelocity[2]``); ``velocity`` is still the block's
    velocity, negated, in its frame (the rotor's pin does not move). It returns the force
    F(α') on the block and, about z, the lag's residual

    .. math:: M = s\\,\\left(\\sigma \\dot\\alpha' - |v_x| (\\alpha - \\alpha')\\right),
              \\qquad s = C_\\alpha / u_0,

    which the massless rotor holds at zero: the solver meets σ/u dα'/dt + α' = α at every
    step (:meth:`AxleLaw.lag_rate`) and the block gets no moment.
    """
    sigma, scale = law.relaxation_length, law.scale

    def force(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity,
              stiffness, damping, rotJ0, rotJ1, offset):
        lagged, rate = rotation[2], angularVelocity[2]
        residual = scale * sigma * (rate - law.lag_rate(-velocity[0], -velocity[1], lagged, ops))
        return [0.0, law.force(lagged, ops), 0.0, 0.0, 0.0, residual]
    return force


def lagged_drive(scenario: Scenario, front: AxleLaw, ops, steer_at) -> Callable:
    """The drive at held speed with a lagged front axle, as the force function of an
    ``ObjectGenericODE2`` on the body's node and the front lag rotor's node.

    A connector sees only relative quantities, so none gives both the body's yaw rate and the
    rotor's yaw; this function gets the coordinates q = (x, y, ψ, x_L, y_L, φ_L) and their
    rates of both nodes (their reference values are 0). From them u, v = R(ψ)ᵀ (ẋ, ẏ),
    r = ψ̇, α'_f = φ_L − ψ − δ, the pull F(α'_f) sin δ and the drive of
    :func:`exu_bicycle.physics.speed_control.longitudinal_force` as without lag; returned as
    the generalized force (D cos ψ, D sin ψ) on the body's x, y and nothing on the rotor.
    """
    speed, mass = scenario.speed, scenario.vehicle.mass
    limit = traction_limit(scenario)

    def forces(mbs, t, itemNumber, q, q_t):
        heading, cos, sin = q[2], ops.cos(q[2]), ops.sin(q[2])
        u, v, r = cos * q_t[0] + sin * q_t[1], -sin * q_t[0] + cos * q_t[1], q_t[2]
        delta = steer_at(t)
        pull = front.force(q[5] - heading - delta, ops) * ops.sin(delta)
        drive = longitudinal_force(speed, mass, u, v, r, pull, ops, force_limit=limit, t=t)
        return [drive * cos, drive * sin, 0.0, 0.0, 0.0, 0.0]
    return forces


def body_forces(scenario: Scenario, laws: dict[str, AxleLaw], ops, command=None) -> Callable:
    """Every force of the one-body formulation (:mod:`exu_bicycle.model.one_body`) as one
    connector user function on the body at its front axle, written once for any math namespace.

    With massless tyre blocks the joints pass each block's force to the body unchanged, so
    the three-block equations are those of one planar rigid body with the tyre forces applied
    at the axles (the front one turned by δ). The connector's body marker is at the front axle
    (x = a): Exudyn hands the function that point's velocity (u, v_a = v + a r) and the yaw rate
    r in the body frame (negated: marker 0 is the body) and applies the returned force and
    moment there. Each axle's velocity is :func:`exu_bicycle.physics.tyres.axle_velocity` (the
    front at the marker turned by δ, the rear a + b behind it), its lateral force F_f, F_r the
    axle's law, and the drive D (:func:`exu_bicycle.physics.speed_control.longitudinal_force`
    at the CoG's v = v_a - a r, with the front pull F_f sin δ in every controlled speed mode, as
    :func:`user_functions`; D lies on the body's x axis, so it has no moment about the marker).
    Returned in the body frame, about the front axle (Newton-Euler of the planar body):

        F_x = D - F_f sin δ,   F_y = F_f cos δ + F_r,   M_z = -(a + b) F_r,

    the same as F_y and M_z = a F_f cos δ - b F_r about the CoG. About the front axle the
    expression holds F_f twice instead of three times: Exudyn's expression tree evaluates a
    subexpression once for each use (the solve 13 % fewer instructions).
    """
    speed, vehicle = scenario.speed, scenario.vehicle
    mass, a, b = vehicle.mass, vehicle.cog_to_front_axle, vehicle.cog_to_rear_axle
    limit = traction_limit(scenario)
    front, rear = laws["front"], laws["rear"]
    pulled = speed.mode in CONTROLLED_MODES
    steer_at = steer_function(scenario, ops, command)

    def forces(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity,
               stiffness, damping, rotJ0, rotJ1, offset):
        u, lateral, r = -velocity[0], -velocity[1], -angularVelocity[2]  # at the front axle
        delta = steer_at(t)
        cos, sin = ops.cos(delta), ops.sin(delta)
        front_force = front.lateral(*axle_velocity(u, lateral, r, 0.0, delta, ops), ops)
        rear_force = rear.lateral(*axle_velocity(u, lateral, r, -(a + b), 0.0, ops), ops)
        pull = front_force * sin if pulled else 0.0
        drive = longitudinal_force(speed, mass, u, lateral - a * r, r, pull, ops,
                                   force_limit=limit, t=t)
        return [drive - front_force * sin, front_force * cos + rear_force, 0.0, 0.0, 0.0,
                -(a + b) * rear_force]

    return forces
