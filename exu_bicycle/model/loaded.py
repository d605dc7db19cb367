"""Load transfer and the driven axle's combined slip in the Exudyn model: every force on the
body from one ``ObjectGenericODE2`` that also carries the two lagged accelerations and the two
axles' pure-slip lateral forces.

Used when the car has load transfer (``vehicle.cog_height > 0``) or a driven axle
(``vehicle.driven_axle`` front / rear / all, :func:`loaded_model`); otherwise the model builds
exactly as without this module.

The loop and its lag
--------------------
The wheel loads follow the CoG accelerations a_x, a_y (:mod:`exu_bicycle.physics.load_transfer`),
which follow the forces, which follow the loads: an algebraic loop. It is broken by a
first-order lag of the accelerations the loads are computed from,

.. math:: \\tau\\,\\dot{\\tilde a} + \\tilde a = a, \\qquad a_x = F_x / m,\\; a_y = F_y / m,

τ = ``vehicle.load_transfer_time_constant`` (default 0.05 s, of the order of a car's roll
response time: the loads of a real car also lag the lateral acceleration by its roll
dynamics), F_x, F_y the forces on the body in its frame (massless tyre blocks: the CoG
acceleration in the body frame is the force over the body mass).

The states
----------
ã_x, ã_y are two coordinates of a ``NodeGenericODE2`` without mass. The item's force
function (:func:`loaded_forces`) gets q and q̇ of the body's node (x, y, ψ) and of that node:
from them u, v, r, the loads at ã, the axles' forces, and it returns the forces on the body
(global x, y and the moment) and, on the two state coordinates, the residuals

.. math:: f_j = m\\,(a_j - \\tilde a_j - \\tau\\,\\dot{\\tilde a}_j),

which the implicit solver holds at 0 (no mass on them): the lag equation met at every step,
like F's tyre lag rotor (:mod:`.lag`) but with no body, pin or connector.

Two more coordinates of the node, F̃_y0f and F̃_y0r, hold each axle's pure-slip lateral force
(:func:`~exu_bicycle.physics.loaded_axles.pure_slip`) with the residuals

.. math:: f_k = F_{y0,k}(\\alpha_k; F_{zL}, F_{zR}) - \\tilde F_{y0,k},

and the rest of the force function (the speed controller's pull, the ellipse's bound and
reduction, the forces on the body) reads the coordinates. The model is the same (the solver
holds f_k at 0 to its Newton tolerance); what changes is the Exudyn symbolic expression: it is
a tree, and Exudyn evaluates a subexpression again wherever it is used, so the tyre formula,
used a dozen times downstream of F_y0, was evaluated a dozen times per call. With the
coordinates it is evaluated once per axle (the recorded expression of the tir sedan's forces
from 1.0 M to ~0.1 M characters; CPU time in docs/limit.md). The Python user function has the
same coordinates, so both give the same run.

The forces (body frame; front tyre frame turned by the steer δ)
----------------------------------------------------------------
Loads F_zfL, F_zfR, F_zrL, F_zrR = :func:`~exu_bicycle.physics.load_transfer.wheel_loads` (ã_x, ã_y);
each axle's pure-slip F_y0 (:func:`~exu_bicycle.physics.loaded_axles.loaded_axle_force`) at
its slip angle; the speed controller's force D (:func:`~exu_bicycle.physics.speed_control.longitudinal_force`,
holding the front pull F_y0f sin δ at held speed, the pull of the pure-slip force: the combined
one would need D first) split by :func:`~exu_bicycle.physics.force_distribution.axle_longitudinal_forces`
into (D_body, D_f, D_r); each axle's (F_x, F_y) by :func:`~exu_bicycle.physics.loaded_axles.axle_force_pair`
(bounded by what the friction ellipse leaves beside the axle's pure-slip F_y0, then
reducing F_y by the ellipse). The driven front axle's F_x acts along the front wheel:

.. math::
    F_x = D_{body} + F_{xf}\\cos\\delta - F_{yf}\\sin\\delta + F_{xr}, \\quad
    F_y = F_{xf}\\sin\\delta + F_{yf}\\cos\\delta + F_{yr}, \\quad
    M_z = a (F_{xf}\\sin\\delta + F_{yf}\\cos\\delta) - b F_{yr}.

The tyre blocks keep their joints (and the steer MOTION) but carry no force of their own:
with massless blocks the joints pass an axle's force to the body unchanged, so applying it to
the body at the axle is the same model (as :func:`.forces.body_forces` for the one-body model).
"""
from __future__ import annotations

from collections.abc import Callable

from ..errors import ScenarioError
from ..mathops import MATH
from ..parameters import Scenario
from ..physics.load_transfer import transfer_on
from ..physics.loaded_axles import car_forces, pure_slip
from ..physics.tyres import relaxation_lengths
from ..schema import tidy
from .driver import closed_loop

STATES = 4
"""Coordinates of the node: ã_x, ã_y [m/s²], F̃_y0f, F̃_y0r [N] (module docstring). With the
body's 3 that is the most a symbolic ``ObjectGenericODE2`` may have in Exudyn 1.13.6
(:data:`.build.SYMBOLIC_VECTOR_LIMIT`: a symbolic vector of 8 crashes the process)."""


def loaded_model(scenario: Scenario) -> bool:
    """Whether the model runs :func:`loaded_forces`: load transfer or a driven axle is on.

    Raises a :class:`~exu_bicycle.errors.ScenarioError` for what is not wired with it: a tyre
    relaxation length, the one-body formulation."""
    vehicle = scenario.vehicle
    if not (transfer_on(vehicle) or vehicle.driven_axle != "body"):
        return False
    for axle, length in zip(("front", "rear"), relaxation_lengths(scenario.tyres, vehicle)):
        if length > 0.0:
            raise ScenarioError("a tyre relaxation length is not wired with load transfer or "
                                "a driven axle yet; expected 0",
                                key=f"tyres.relaxation_length_{axle}", value=tidy(length))
    if scenario.simulation.formulation != "three_block":
        raise ScenarioError("load transfer and a driven axle are wired in the three-block "
                            "model only", key="simulation.formulation",
                            value=scenario.simulation.formulation)
    return True


def loaded_forces(scenario: Scenario, ops, steer_at: Callable) -> Callable:
    """The force function of the ``ObjectGenericODE2`` on the body's node and the lag node
    (module docstring): q = (x, y, ψ, ã_x, ã_y, F̃_y0f, F̃_y0r) and q̇ -> the generalized
    forces; the car's forces from :func:`~exu_bicycle.physics.loaded_axles.car_forces`."""
    vehicle = scenario.vehicle
    mass, a, b = vehicle.mass, vehicle.cog_to_front_axle, vehicle.cog_to_rear_axle
    tau = vehicle.load_transfer_time_constant

    def forces(mbs, t, itemNumber, q, q_t):
        cos, sin = ops.cos(q[2]), ops.sin(q[2])
        u, v, r = cos * q_t[0] + sin * q_t[1], -sin * q_t[0] + cos * q_t[1], q_t[2]
        delta = steer_at(t)
        cd, sd = ops.cos(delta), ops.sin(delta)
        car = car_forces(scenario, u, v, r, delta, q[3], q[4], t, ops, lateral=(q[5], q[6]))
        (fxf, fyf), (fxr, fyr) = car["front"], car["rear"]
        side_front = fxf * sd + fyf * cd
        fx = car["body"] + fxf * cd - fyf * sd + fxr
        fy = side_front + fyr
        moment = a * side_front - b * fyr
        return [fx * cos - fy * sin, fx * sin + fy * cos, moment,
                fx - mass * (q[3] + tau * q_t[3]), fy - mass * (q[4] + tau * q_t[4]),
                car["pure"][0] - q[5], car["pure"][1] - q[6]]
    return forces


def initial_states(scenario: Scenario) -> list[float]:
    """The node's coordinates at t = 0: no acceleration, and the pure-slip forces of the car
    running straight at ``speed.initial`` with the steer δ(0) of an open-loop input (0 for a
    driver, who starts from the straight line)."""
    steer = 0.0 if closed_loop(scenario) else float(scenario.steer.steer_angle(0.0))
    start = pure_slip(scenario, scenario.speed.initial, 0.0, 0.0, steer, 0.0, 0.0, MATH)
    return [0.0, 0.0, *(float(force) for force in start["lateral"])]


__all__ = ["STATES", "initial_states", "loaded_forces", "loaded_model"]
