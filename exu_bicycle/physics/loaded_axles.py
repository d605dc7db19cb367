"""An axle of two tyres at their own loads, and the longitudinal force it can carry (pure
functions on ``ops``, :mod:`exu_bicycle.mathops`): what the Exudyn model's load transfer and
combined slip run (:mod:`exu_bicycle.model.loaded`).

**Lateral force of the axle** at slip angle α with its left and right wheel loads F_zL, F_zR
(:func:`loaded_axle_force`), by ``tyres.model``:

- ``tir``: the file's F_y(α, F_z) (:func:`exu_bicycle.physics.pacejka.lateral_force`), the
  left tyres (the odd one on the left) at F_zL shared, the right ones (mirrored) at F_zR;
  below F_z = f = 10⁻³ F'_z0 a tyre's force is F_y(f) F_z / f (continuous to 0 at lift-off,
  as :mod:`.axle_characteristics`);
- ``magic_formula``: per wheel the Magic Formula with the load-sensitivity law of
  :mod:`.axle_characteristics` (D_w = μ (1 + k df_z) F_z, C_αw = (C_α/2)(1 + k df_z) F_z/F_z0,
  df_z = (F_z − F_z0)/F_z0, F_z0 the static wheel load, k = −0.15): at the static loads it is
  the scenario's axle exactly;
- ``linear`` and ``report``: the scenario's axle law at the static load. These tyres have no
  load sensitivity, so the loads change nothing in their lateral force; the loads still bound
  the longitudinal force and set the friction-ellipse reduction (:func:`axle_force_pair`).

**Combined slip** (friction ellipse, :mod:`.combined_slip`): the axle's longitudinal force F_x
[N] is shared by its tyres in proportion to their loads (each then uses the same share of its
friction; the yaw moment of a left/right difference does not exist in the bicycle, which has
one contact point per axle), so the ellipse is the axle's. The longitudinal force is bounded by
what the friction ellipse leaves beside the pure-slip lateral force the slip angle asks
(:func:`axle_force_pair`; Milliken & Milliken, *Race Car Vehicle Dynamics*, 1995, ch. 2, the
friction ellipse (F_x / μ_x F_z)² + (F_y / μ_y F_z)² <= 1; Pacejka, *Tire and Vehicle
Dynamics*, 2nd ed., 2006, sec. 4.3: a tyre sliding at full friction has no force left along
any other direction), and the longitudinal force then reduces the lateral one:

.. math:: s_y = \\min\\left(\\frac{|F_{y0}|}{\\mu_y F_z}, 1\\right), \\quad
          F_x = \\operatorname{clip}\\left(F_x^{demand},
                \\pm\\mu_x F_z \\sqrt{1 - s_y^2}\\right), \\quad
          F_y = F_{y0}(\\alpha; F_{zL}, F_{zR})\\,\\sqrt{1 - (F_x / \\mu_x F_z)^2}

(both square roots smoothed, :func:`.combined_slip.smooth_root`: exact at 0 and 1), F_z =
F_zL + F_zR. An axle whose slip angle alone takes its friction (s_y = 1: sliding, or a linear
tyre past μ_y F_z / C_α) carries no drive or brake force; at small α the bound is μ_x F_z
(s_y² ≈ 0). μ_x and μ_y are constants of the axle (:func:`longitudinal_friction`,
:func:`lateral_friction`): ``tyres.friction_coefficient``, or for a tyre file |μ_x| (|μ_y|
without longitudinal coefficients) and |μ_y| at the static wheel load.

**A file with its own combined slip** (:func:`.combined_slip.has_combined_slip`) takes the
file's instead on its axle (:mod:`.file_combined_axles`): the same share by load, each tyre's
ask clipped to the file's F_x at the slip angle it runs, F_y the file's combined F_y at the
tyres' slip ratios κ_i, which the model carries as coordinates of its node
(:func:`slip_ratio_names`; a bisection, :func:`.combined_slip.slip_ratio`, would be too deep
a symbolic expression) and :func:`car_forces` finds by bisection on numpy and floats.
"""
from __future__ import annotations

from ..mathops import NUMPY
from ..parameters import Scenario
from . import pacejka
from .axle_characteristics import LIFT_FLOOR, LOAD_SENSITIVITY
from .combined_slip import bounded_force, ellipse_factor, smooth_root
from .file_combined_axles import axle_constants, axle_forces, file_combined_axles, tyre_groups
from .force_distribution import axle_longitudinal_forces
from .load_transfer import LOAD_FLOOR, static_axle_loads, wheel_loads
from .longitudinal_slip import friction_coefficient_x, has_longitudinal
from .speed_control import CONTROLLED_MODES, longitudinal_force, traction_limit
from .tyres import (
    axle_velocity,
    lateral_force,
    magic_formula,
    relaxation_lengths,
    slip_angle,
)

AXLES = ("front", "rear")



ACCELERATIONS = ("accel_x", "accel_y")
"""The node's first two coordinates: ã_x, ã_y [m/s²]."""

NODE_LIMIT = 4
"""The most coordinates of the node: with the body's 3 the most a symbolic
``ObjectGenericODE2`` may have in Exudyn 1.13.6
(:data:`exu_bicycle.model.build.SYMBOLIC_VECTOR_LIMIT`: a symbolic vector of 8 crashes the
process)."""


def node_layout(scenario: Scenario) -> tuple[str, ...]:
    """The coordinates of the loaded model's massless node by name
    (:mod:`exu_bicycle.model.loaded`): :data:`ACCELERATIONS`, then
    ``slip_<axle>`` (the lagged slip angle α' [rad]) for each axle with a relaxation length
    σ > 0, then :func:`slip_ratio_names` (a file's combined slip: the slip ratios κ_i, which
    the coordinates' rates carry); with neither, ``force_front``, ``force_rear`` (the
    pure-slip F̃_y0 [N], which only make the symbolic expression smaller: the node has room
    for :data:`NODE_LIMIT`)."""
    lagged = tuple(f"slip_{axle}" for axle, length
                   in zip(AXLES, relaxation_lengths(scenario.tyres, scenario.vehicle))
                   if length > 0.0)
    states = lagged + slip_ratio_names(scenario)
    return ACCELERATIONS + (states or ("force_front", "force_rear"))


def slip_ratio_names(scenario: Scenario) -> tuple[str, ...]:
    """``kappa_<axle>_<group>`` for each tyre group (:func:`.file_combined_axles.tyre_groups`)
    of each axle whose file has its own combined slip (:func:`.file_combined_axles.file_combined_axles`)."""
    return tuple(f"kappa_{axle}_{k}" for axle in file_combined_axles(scenario)
                 for k in range(len(tyre_groups(scenario, axle))))


def _file_tyre(tyre, alpha, load, side: str, ops):
    """The file tyre's F_y at ``load``, continuous down to 0 at lift-off (module docstring)."""
    floor = LIFT_FLOOR * pacejka.nominal_load(tyre)
    return (pacejka.lateral_force(tyre, alpha, ops.maximum(load, floor), ops, side)
            * ops.minimum(load / floor, 1.0))


def loaded_axle_force(scenario: Scenario, axle: str, alpha, left_load, right_load, ops=NUMPY):
    """Lateral force F_y0 [N] of ``axle`` at slip angle α [rad] with its wheel loads [N]
    (module docstring; pure slip)."""
    tyres, vehicle = scenario.tyres, scenario.vehicle
    if tyres.model == "tir":
        tyre, count = tyres.tyre(axle), vehicle.tyre_count
        if count == 1:
            return _file_tyre(tyre, alpha, left_load + right_load, "left", ops)
        left, right = (count + 1) // 2, count // 2
        return (left * _file_tyre(tyre, alpha, left_load / left, "left", ops)
                + right * _file_tyre(tyre, alpha, right_load / right, "right", ops))
    if tyres.model == "magic_formula":
        nominal = 0.5 * static_axle_loads(vehicle)[AXLES.index(axle)]
        stiffness = getattr(tyres, f"cornering_stiffness_{axle}")
        wheel = magic_formula(alpha, 0.5 * stiffness, tyres.friction_coefficient * nominal,
                              tyres.shape_factor, tyres.curvature_factor, ops)
        total = 0.0
        for load in (left_load, right_load):
            change = (load - nominal) / nominal
            total = total + (1.0 + LOAD_SENSITIVITY * change) * load / nominal * wheel
        return total
    return lateral_force(tyres, axle, alpha, ops, vehicle)  # no load sensitivity


def longitudinal_friction(scenario: Scenario, axle: str) -> float:
    """μ_x of ``axle`` [-], a constant (module docstring)."""
    tyres, vehicle = scenario.tyres, scenario.vehicle
    if tyres.model != "tir":
        return float(tyres.friction_coefficient)
    tyre = tyres.tyre(axle)
    load = static_axle_loads(vehicle)[AXLES.index(axle)] / vehicle.tyre_count
    mu = (friction_coefficient_x(tyre, load) if has_longitudinal(tyre)
          else pacejka.friction_coefficient(tyre, load))
    return abs(float(mu))


def lateral_friction(scenario: Scenario, axle: str) -> float:
    """μ_y of ``axle`` [-], a constant: ``tyres.friction_coefficient``, or a file's |μ_y| at
    the static wheel load (module docstring)."""
    tyres, vehicle = scenario.tyres, scenario.vehicle
    if tyres.model != "tir":
        return float(tyres.friction_coefficient)
    load = static_axle_loads(vehicle)[AXLES.index(axle)] / vehicle.tyre_count
    return abs(float(pacejka.friction_coefficient(tyres.tyre(axle), load)))


def axle_force_pair(lateral, demand, axle_load, mu_x: float, mu_y: float, ops=NUMPY):
    """(F_x, F_y) [N] of an axle asked the longitudinal force ``demand`` [N] with the pure-slip
    lateral force ``lateral`` [N] at axle load F_z [N]: F_x bounded by μ_x F_z √(1 - s_y²),
    s_y = min(|F_y0| / (μ_y F_z), 1), F_y reduced by the friction ellipse (module docstring)."""
    load = ops.maximum(axle_load, LOAD_FLOOR)
    used = ops.minimum(ops.abs(lateral) / (mu_y * load), 1.0)
    fx = bounded_force(demand, load, mu_x * smooth_root(1.0 - used * used, ops), ops)
    return fx, lateral * ellipse_factor(fx, load, mu_x, ops)


def pure_slip(scenario: Scenario, forward_speed, lateral_speed, yaw_rate, steer, ax, ay,
              ops=NUMPY, slips=None) -> dict:
    """The wheel loads at the accelerations a_x, a_y [m/s²] and each axle's pure-slip lateral
    force F_y0 [N] (:func:`loaded_axle_force`) at its slip angle, from the body state u, v
    [m/s], r [rad/s] and the steer δ [rad].

    Parameters
    ----------
    slips : dict, optional
        Axle name -> the lagged slip angle α' [rad] the force of that axle follows (a tyre
        relaxation lag, :mod:`exu_bicycle.model.loaded`) in place of the kinematic α.

    Returns
    -------
    dict
        ``loads`` (front left, front right, rear left, rear right) [N], ``lateral`` (F_y0f,
        F_y0r) [N], the kinematic ``alpha`` (α_f, α_r) [rad], ``follows`` (the slip angles the
        forces follow: α or α') [rad] and ``velocity`` ((v_xf, v_yf), (v_xr, v_yr)) [m/s], each
        axle's velocity in its tyre frame.
    """
    vehicle, slips = scenario.vehicle, slips or {}
    a, b = vehicle.cog_to_front_axle, vehicle.cog_to_rear_axle
    loads = wheel_loads(vehicle, ax, ay, ops)
    front = axle_velocity(forward_speed, lateral_speed, yaw_rate, a, steer, ops)
    rear = axle_velocity(forward_speed, lateral_speed, yaw_rate, -b, 0.0, ops)
    alpha = (slip_angle(*front, ops), slip_angle(*rear, ops))
    follows = [slips.get(axle, kinematic) for axle, kinematic in zip(AXLES, alpha)]
    return {"loads": loads, "alpha": alpha, "velocity": (front, rear), "follows": follows,
            "lateral": (loaded_axle_force(scenario, "front", follows[0], loads[0], loads[1], ops),
                        loaded_axle_force(scenario, "rear", follows[1], loads[2], loads[3], ops))}


def car_constants(scenario: Scenario) -> dict:
    """What :func:`car_forces` takes from the scenario alone: the traction limit
    (:func:`.speed_control.traction_limit`), each axle's (μ_x, μ_y), the axles with a file's
    own combined slip and their :func:`.file_combined_axles.axle_constants`; a force function
    computes them once for all its calls."""
    combined = file_combined_axles(scenario)
    return {"limit": traction_limit(scenario), "combined": combined,
            "brackets": {axle: axle_constants(scenario, axle) for axle in combined},
            "friction": {axle: (longitudinal_friction(scenario, axle),
                                lateral_friction(scenario, axle)) for axle in AXLES}}


def car_forces(scenario: Scenario, forward_speed, lateral_speed, yaw_rate, steer, ax, ay, t,
               ops=NUMPY, lateral=None, slips=None, slip_ratios=None,
               constants: dict | None = None) -> dict:
    """Every force of the car with its wheel loads at the accelerations a_x, a_y [m/s²] (the
    model's lagged ones) from the body state u, v [m/s], r [rad/s] and the steer δ [rad].

    The four loads and each axle's pure-slip F_y0 (:func:`pure_slip`), the speed controller's
    force D (:func:`.speed_control.longitudinal_force`; at held speed its pull is F_y0f sin δ,
    the front axle's pure-slip force: the combined one would need D first), D split into
    (body, front, rear) by :func:`.force_distribution.axle_longitudinal_forces`, and each
    axle's (F_x, F_y) by :func:`axle_force_pair`, or where the axle's file has its own combined
    slip by :func:`.file_combined_axles.axle_forces` (its tyres' slip ratios κ).

    Parameters
    ----------
    lateral : tuple, optional
        (F_y0f, F_y0r) [N] to use in place of the pure-slip forces of :func:`pure_slip` (the
        model's coordinates that hold them, :mod:`exu_bicycle.model.loaded`); the returned
        ``pure`` are still the forces at this state.
    slips : dict, optional
        Lagged slip angles [rad] by axle name (:func:`pure_slip`).
    slip_ratios : dict, optional
        Axle name -> its κ_i (:func:`.file_combined_axles.tyre_groups`) for each axle of
        :func:`.file_combined_axles.file_combined_axles` (the model's coordinates; its keys
        name those axles); None: found by bisection (numpy and floats only).
    constants : dict, optional
        :func:`car_constants` of the scenario, if the caller has it.

    Returns
    -------
    dict
        ``loads`` (front left, front right, rear left, rear right) [N], ``pure`` (F_y0f,
        F_y0r) [N], ``alpha`` and ``velocity`` of :func:`pure_slip`, ``body`` (D on the body)
        and ``front``, ``rear``: (F_x, F_y) of each axle in its tyre frame [N];
        ``slip_ratios``, ``slip_residuals``: axle name -> κ_i and the residuals
        F_x(α, κ_i) - d̂_i [N] of the axles with the file's combined slip.
    """
    vehicle, speed = scenario.vehicle, scenario.speed
    constants = car_constants(scenario) if constants is None else constants
    state = pure_slip(scenario, forward_speed, lateral_speed, yaw_rate, steer, ax, ay, ops,
                      slips)
    loads = state["loads"]
    front_load, rear_load = loads[0] + loads[1], loads[2] + loads[3]
    lateral_front, lateral_rear = state["lateral"] if lateral is None else lateral
    pull = lateral_front * ops.sin(steer) if speed.mode in CONTROLLED_MODES else 0.0
    demand = longitudinal_force(speed, vehicle.mass, forward_speed, lateral_speed, yaw_rate, pull,
                                ops, force_limit=constants["limit"], t=t)
    body, demand_front, demand_rear = axle_longitudinal_forces(vehicle, demand, front_load,
                                                               rear_load, ops)
    forces = {"loads": loads, "pure": state["lateral"], "alpha": state["alpha"],
              "velocity": state["velocity"], "body": body}
    forces.update(_axles(scenario, state, (lateral_front, lateral_rear),
                         (demand_front, demand_rear), slip_ratios, constants, ops))
    return forces


def _axles(scenario: Scenario, state: dict, lateral, demands, slip_ratios, constants: dict,
           ops) -> dict:
    """``front``, ``rear``, ``slip_ratios``, ``slip_residuals`` of :func:`car_forces`: each
    axle by the friction ellipse (:func:`axle_force_pair`) or by its file's combined slip
    (:func:`.file_combined_axles.axle_forces`)."""
    loads = state["loads"]
    wheels = {"front": (loads[0], loads[1]), "rear": (loads[2], loads[3])}
    combined = constants["combined"] if slip_ratios is None else slip_ratios
    out = {"slip_ratios": {}, "slip_residuals": {}}
    for k, axle in enumerate(AXLES):
        if axle in combined:
            given = None if slip_ratios is None else slip_ratios[axle]
            tyres = axle_forces(scenario, axle, state["follows"][k], demands[k], *wheels[axle],
                                given, ops, constants["brackets"].get(axle))
            out[axle] = tyres["force"]
            out["slip_ratios"][axle] = tyres["kappas"]
            out["slip_residuals"][axle] = tyres["residuals"]
        else:
            out[axle] = axle_force_pair(lateral[k], demands[k], wheels[axle][0] + wheels[axle][1],
                                        *constants["friction"][axle], ops)
    return out


__all__ = ["ACCELERATIONS", "LOAD_FLOOR", "NODE_LIMIT", "axle_force_pair", "car_constants", "car_forces",
           "lateral_friction", "loaded_axle_force", "longitudinal_friction", "node_layout",
           "pure_slip", "slip_ratio_names"]
