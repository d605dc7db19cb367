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

The node's other coordinates (:func:`~exu_bicycle.physics.loaded_axles.node_layout`) are,
for a car with a tyre relaxation length σ > 0 on an axle, that axle's lagged slip angle α'
with the residual (:func:`node_residuals`)

.. math:: f_k = s\\,(\\sigma\\,\\dot\\alpha' - |v_x|\\,(\\alpha - \\alpha')),
          \\qquad s = C_\\alpha / u_0,

the lag σ/|v_x| dα'/dt + α' = α of the lag rotors (:mod:`.lag`), the axle's pure-slip force
then taken at α'; and for a car without a lag, F̃_y0f and F̃_y0r, each axle's pure-slip
lateral force (:func:`~exu_bicycle.physics.loaded_axles.pure_slip`) with the residual

.. math:: f_k = F_{y0,k}(\\alpha_k; F_{zL}, F_{zR}) - \\tilde F_{y0,k},

the rest of the force function (the speed controller's pull, the ellipse's bound and
reduction, the forces on the body) reading the coordinates. That changes nothing in the model
(the solver holds f_k at 0 to its Newton tolerance); it changes the Exudyn symbolic
expression: a tree, in which Exudyn evaluates a subexpression again wherever it is used, so
the tyre formula, used a dozen times downstream of F_y0, was evaluated a dozen times per call.
With the coordinates it is evaluated once per axle (the recorded expression of the tir
sedan's forces from 1.1 M to 0.17 M characters; CPU time in docs/performance.md). The node
has room for 4 coordinates (:data:`~exu_bicycle.physics.loaded_axles.NODE_LIMIT`: Exudyn
1.13.6 crashes on a symbolic vector of 8), so a lagged car's node does not hold the forces.
The Python user function has the same coordinates, so both give the same run.

On a tyre file with its own combined slip (:mod:`~exu_bicycle.physics.file_combined_axles`)
the node holds, after any lagged slip angles, one slip ratio κ_i per tyre group of each such
axle (``kappa_<axle>_<i>``: each side of the axle), with the residual

.. math:: f_i = F_x(\\alpha, \\kappa_i, F_{z,i}) - \\hat d_i,

d̂_i the tyre's share of the axle's longitudinal force clipped to what it gives between its
slip bracket's ends (:func:`~exu_bicycle.physics.file_combined_axles.axle_forces`), and no
held pure-slip forces. κ_i is the coordinate's **rate** q̇ (:func:`slip_ratios`), not its
value: an algebraic coordinate held at the position level gets a ringing velocity and
acceleration from the generalized-α scheme wherever the demand jumps (a brake step), which
threw the next step's predictor far off the root (the 185/80 R14 file braking in a turn: 554
Jacobian updates, 60 with the rate); its value, the integral of κ, is read by nothing. Its
rate at t = 0 is the slip ratio of the start's demand (:func:`initial_rates`). A node of more
than :data:`~exu_bicycle.physics.loaded_axles.NODE_LIMIT` coordinates (four slip ratios on a
car with two tyres an axle) is past Exudyn's symbolic limit: the builder records this item as
Python then, whatever ``simulation.user_functions`` says (:func:`symbolic_fits`).

The forces (body frame; front tyre frame turned by the steer δ)
----------------------------------------------------------------
Loads F_zfL, F_zfR, F_zrL, F_zrR = :func:`~exu_bicycle.physics.load_transfer.wheel_loads` (ã_x, ã_y);
each axle's pure-slip F_y0 (:func:`~exu_bicycle.physics.loaded_axles.loaded_axle_force`) at
its slip angle; the speed controller's force D (:func:`~exu_bicycle.physics.speed_control.longitudinal_force`,
holding the front pull F_y0f sin δ at held speed, the pull of the pure-slip force: the combined
one would need D first) split by :func:`~exu_bicycle.physics.force_distribution.axle_longitudinal_forces`
into (D_body, D_f, D_r); each axle's (F_x, F_y) by :func:`~exu_bicycle.physics.loaded_axles.axle_force_pair`
(bounded by what the friction ellipse leaves beside the axle's pure-slip F_y0, then
reducing F_y by the ellipse), or on a file with its own combined slip by
:func:`~exu_bicycle.physics.file_combined_axles.axle_forces` at the node's slip ratios. The
driven front axle's F_x acts along the front wheel:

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
from ..physics.loaded_axles import (
    AXLES,
    NODE_LIMIT,
    car_constants,
    car_forces,
    node_layout,
    pure_slip,
)
from .driver import closed_loop
from .forces import axle_law


def loaded_model(scenario: Scenario) -> bool:
    """Whether the model runs :func:`loaded_forces`: load transfer or a driven axle is on.

    Raises a :class:`~exu_bicycle.errors.ScenarioError` for what is not wired with it: the
    one-body formulation."""
    vehicle = scenario.vehicle
    if not (transfer_on(vehicle) or vehicle.driven_axle != "body"):
        return False
    if scenario.simulation.formulation != "three_block":
        raise ScenarioError("load transfer and a driven axle are wired in the three-block "
                            "model only", key="simulation.formulation",
                            value=scenario.simulation.formulation)
    return True


def loaded_forces(scenario: Scenario, ops, steer_at: Callable) -> Callable:
    """The force function of the ``ObjectGenericODE2`` on the body's node and the lag node
    (module docstring): q = (x, y, ψ, then the node's :func:`node_layout`) and q̇ -> the
    generalized forces; the car's forces from
    :func:`~exu_bicycle.physics.loaded_axles.car_forces`."""
    vehicle = scenario.vehicle
    mass, a, b = vehicle.mass, vehicle.cog_to_front_axle, vehicle.cog_to_rear_axle
    tau = vehicle.load_transfer_time_constant
    index = {name: 3 + k for k, name in enumerate(node_layout(scenario))}
    laws = {axle: axle_law(scenario, axle) for axle in AXLES if f"slip_{axle}" in index}
    constants = car_constants(scenario)  # not again at every call

    def forces(mbs, t, itemNumber, q, q_t):
        cos, sin = ops.cos(q[2]), ops.sin(q[2])
        u, v, r = cos * q_t[0] + sin * q_t[1], -sin * q_t[0] + cos * q_t[1], q_t[2]
        delta = steer_at(t)
        cd, sd = ops.cos(delta), ops.sin(delta)
        held = ((q[index["force_front"]], q[index["force_rear"]]) if "force_front" in index
                else None)
        car = car_forces(scenario, u, v, r, delta, q[3], q[4], t, ops, lateral=held,
                         slips={axle: q[index[f"slip_{axle}"]] for axle in laws},
                         slip_ratios=slip_ratios(index, q_t), constants=constants)
        (fxf, fyf), (fxr, fyr) = car["front"], car["rear"]
        side_front = fxf * sd + fyf * cd
        fx = car["body"] + fxf * cd - fyf * sd + fxr
        fy = side_front + fyr
        moment = a * side_front - b * fyr
        return [fx * cos - fy * sin, fx * sin + fy * cos, moment,
                fx - mass * (q[3] + tau * q_t[3]), fy - mass * (q[4] + tau * q_t[4]),
                *node_residuals(index, laws, car, q, q_t, ops)]
    return forces


def node_residuals(index: dict, laws: dict, car: dict, q, q_t, ops) -> list:
    """The residuals of the node's coordinates after ã_x, ã_y (module docstring): a held
    pure-slip force F_y0 - F̃_y0, a lagged slip angle s (σ dα'/dt - |v_x| (α - α')) with
    s = C_α / u_0 (:meth:`.forces.AxleLaw.lag_rate`, as the lag rotor's, :mod:`.lag`), a slip
    ratio's F_x(α, κ_i) - d̂_i [N] (:func:`slip_ratios`)."""
    residuals = []
    for name, k in index.items():
        axle = name.split("_")[-1]
        if name.startswith("kappa_"):
            _, axle, group = name.split("_")
            residuals.append(car["slip_residuals"][axle][int(group)])
        elif name.startswith("force_"):
            residuals.append(car["pure"][AXLES.index(axle)] - q[k])
        elif name.startswith("slip_"):
            law = laws[axle]
            rate = law.lag_rate(*car["velocity"][AXLES.index(axle)], q[k], ops)
            residuals.append(law.scale * law.relaxation_length * (q_t[k] - rate))
    return residuals


def slip_ratios(index: dict, q_t) -> dict | None:
    """Axle name -> its slip ratios κ_i (``kappa_<axle>_<i>`` of :func:`node_layout`): the
    *rates* of those coordinates (module docstring); None on a car without them."""
    kappas: dict = {}
    for name, k in index.items():
        if name.startswith("kappa_"):
            kappas.setdefault(name.split("_")[1], []).append(q_t[k])
    return kappas or None


def initial_rates(scenario: Scenario) -> list[float]:
    """The node's coordinate rates at t = 0: 0, but each slip ratio's (module docstring), where
    its tyre gives its share of the longitudinal force asked at the start (the straight run of
    :func:`initial_states`; κ by bisection on floats)."""
    layout = node_layout(scenario)
    steer, start = _straight_start(scenario)
    slips = {axle: start["alpha"][k] for k, axle in enumerate(AXLES) if f"slip_{axle}" in layout}
    forces = car_forces(scenario, scenario.speed.initial, 0.0, 0.0, steer, 0.0, 0.0, 0.0, MATH,
                        slips=slips)  # the lagged slip angles at the start: the kinematic ones
    rates = []
    for name in layout:
        _, axle, group = (name.split("_") + ["", ""])[:3]
        rates.append(float(forces["slip_ratios"][axle][int(group)])
                     if name.startswith("kappa_") else 0.0)
    return rates


def _straight_start(scenario: Scenario) -> tuple[float, dict]:
    """The steer δ(0) [rad] (0 for a driver, who starts from the straight line) and
    :func:`~exu_bicycle.physics.loaded_axles.pure_slip` of the car running straight at
    ``speed.initial`` with it: the start of :func:`initial_states` and :func:`initial_rates`."""
    steer = 0.0 if closed_loop(scenario) else float(scenario.steer.steer_angle(0.0))
    return steer, pure_slip(scenario, scenario.speed.initial, 0.0, 0.0, steer, 0.0, 0.0, MATH)


def symbolic_fits(scenario: Scenario) -> bool:
    """Whether the loaded item can be an Exudyn symbolic function: its node has at most
    :data:`~exu_bicycle.physics.loaded_axles.NODE_LIMIT` coordinates (module docstring); a
    larger one (the slip ratios of a file's combined slip on two tyres an axle) runs as
    Python whatever ``simulation.user_functions`` says."""
    return len(node_layout(scenario)) <= NODE_LIMIT


def initial_states(scenario: Scenario) -> list[float]:
    """The node's coordinates at t = 0: no acceleration, the kinematic slip angles as the
    lagged ones, and the pure-slip forces of the car running straight at ``speed.initial``
    with the steer δ(0) of an open-loop input (0 for a driver, who starts from the straight
    line)."""
    _, start = _straight_start(scenario)
    values = {"force_front": start["lateral"][0], "force_rear": start["lateral"][1],
              "slip_front": start["alpha"][0], "slip_rear": start["alpha"][1]}
    return [float(values.get(name, 0.0)) for name in node_layout(scenario)]


__all__ = ["initial_rates", "initial_states", "loaded_forces", "loaded_model", "node_residuals",
           "slip_ratios", "symbolic_fits"]
