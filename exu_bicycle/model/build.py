"""The three-block Exudyn bicycle: with :mod:`.one_body` (its one-body reduction,
``simulation.formulation = "one_body"``) the only modules that create Exudyn items (bodies,
joints, markers, loads, sensors).

The study's ADAMS model (the three-part bicycle of the report "Steering response of a
system": a body and two massless tyre blocks), in Exudyn terms:

=====================================  ========================================================
ADAMS (the study)                      here
=====================================  ========================================================
BODY part, planar joint at BODY.CM     planar rigid body (``ObjectRigidBody2D``) at the CoG: its
                                       node has exactly the planar joint's freedoms x, y, yaw
rear tyre block, fixed joint           planar rigid body b behind the CoG; revolute joint
                                       (``ObjectJointRevolute2D``) at the axle + its yaw locked
                                       to the body's (``ObjectConnectorCoordinate``)
front tyre block, revolute + MOTION    planar rigid body a ahead; revolute joint at the axle +
                                       its yaw relative to the body prescribed = steer input
(no ADAMS counterpart)                 a closed-loop steer (a driver, :mod:`.driver`): a
                                       pre-step function runs the driver once per step and
                                       sets the MOTION's angle; a sensor records it
LAT_F_LEAD_TYRE / LAT_F_REAR_TYRE      user-defined force on each block from the axle's force
                                       law (:func:`exu_bicycle.model.forces.axle_law`)
ACCELERATION_F - RETARDING_F           user-defined force on the body along its heading
(no ADAMS counterpart)                 a tyre relaxation length: the axle's connector goes to
                                       a massless lag rotor pinned to ground instead of to
                                       ground (:mod:`.lag`)
=====================================  ========================================================

Each user-defined force is the user function (:mod:`exu_bicycle.model.forces`) of a
zero-stiffness ``ObjectConnectorRigidBodySpringDamper`` between the part and ground. The
builder does not know which tyre it runs: it asks :func:`exu_bicycle.model.forces.axle_laws`
for each axle's law and gives the laws to the user functions.

Axes are ISO 8855: x forward, y left, z up; the car starts at the origin heading along +x.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import exudyn.itemInterface as items
import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.rigidBodyUtilities import RigidBodyInertia

from ..mathops import MATH
from ..parameters import Scenario
from ..schedule import fixed_schedule, response_bounds, step_schedule, time_scales
from .driver import DriverCommand, closed_loop, driver_pre_step
from .engine import exu
from .forces import SYMBOLIC, axle_laws, steer_function, user_functions
from .graphics import part_graphics
from .lag import lag_rotor, lag_settings, rotor_sensors
from .loaded import (
    initial_rates,
    initial_states,
    loaded_forces,
    loaded_model,
    node_layout,
    symbolic_fits,
)
from .settings import solver_settings

#: Sensors recorded at every output step: name -> (part, output variable).
SENSORS = {
    "body_position": ("body", exu.OutputVariableType.Position),
    "body_rotation": ("body", exu.OutputVariableType.Rotation),
    "body_velocity_local": ("body", exu.OutputVariableType.VelocityLocal),
    "body_angular_velocity": ("body", exu.OutputVariableType.AngularVelocity),
    "body_acceleration": ("body", exu.OutputVariableType.Acceleration),
    "front_velocity_local": ("front", exu.OutputVariableType.VelocityLocal),
    "rear_velocity_local": ("rear", exu.OutputVariableType.VelocityLocal),
}

#: Sensors of a scheduled solve (:mod:`exu_bicycle.schedule`), recorded at every solver step:
#: the body's planar motion with its time derivatives, from which
#: :func:`exu_bicycle.simulate.kinematics_on_grid` interpolates :data:`SENSORS` onto the
#: output grid (cubic Hermite; the tyre blocks' velocities through the joints).
#: name -> (part, output variable).
KINEMATICS = {
    "body_position": ("body", exu.OutputVariableType.Position),
    "body_velocity": ("body", exu.OutputVariableType.Velocity),
    "body_acceleration": ("body", exu.OutputVariableType.Acceleration),
    "body_rotation": ("body", exu.OutputVariableType.Rotation),
    "body_angular_velocity": ("body", exu.OutputVariableType.AngularVelocity),
    "body_angular_acceleration": ("body", exu.OutputVariableType.AngularAcceleration),
}


@dataclass
class Model:
    """An assembled Exudyn model of one scenario, ready to solve."""

    scenario: Scenario
    system: Any
    mbs: Any
    settings: Any
    parts: dict[str, int]
    sensors: dict[str, int]
    build_time_s: float
    user_functions: list[Any] = field(default_factory=list)  # kept alive with the model
    segments: tuple = ()
    """The solver's schedule (:func:`exu_bicycle.schedule.step_schedule`)."""
    scheduled: bool = False
    """Whether the schedule is not the fixed step (then the sensors are :data:`KINEMATICS`)."""
    bounds: Any = None
    """What a scheduled solve checks after each segment
    (:func:`exu_bicycle.schedule.response_bounds`)."""
    formulation: str = "three_block"
    """``simulation.formulation``: this module's model or :mod:`exu_bicycle.model.one_body`'s."""
    derived: Callable | None = None
    """Histories the solver does not record, from those it does: ``derived(histories)`` ->
    name -> (n, k) array (the one-body model's accelerations,
    :func:`exu_bicycle.model.one_body.body_accelerations`); None: every sensor is recorded."""


def build_model(scenario: Scenario, graphics: bool = False) -> Model:
    """Create and assemble the three-block bicycle for a scenario.

    Parameters
    ----------
    scenario : Scenario
    graphics : bool
        Give the parts Exudyn graphics (:func:`exu_bicycle.model.graphics.part_graphics`: the
        body and the tyre blocks as boxes, a ground grid; the joints are drawn by Exudyn) for
        its renderer and ``SolutionViewer``. Graphics only draw: the default (False) builds
        the parts exactly as without this option.

    Returns
    -------
    Model
        With ``simulation.formulation = "one_body"`` the one-body model
        (:func:`exu_bicycle.model.one_body.build_one_body`).
    """
    loaded = loaded_model(scenario)  # refuses the one-body formulation with load transfer
    if scenario.simulation.formulation == "one_body":
        from .one_body import build_one_body  # it builds on this module's helpers
        return build_one_body(scenario, graphics)
    started = time.perf_counter()
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    ground, parts = _parts(mbs, scenario, part_graphics(scenario) if graphics else {})
    steer_item = _joints(mbs, scenario, parts)
    driven = closed_loop(scenario)
    symbolic = scenario.simulation.user_functions == "symbolic"
    command = DriverCommand(symbolic) if driven else None
    kept = _loads(mbs, scenario, ground, parts, steer_item, command, symbolic, loaded)

    planned = scenario.simulation.step_schedule != "fixed" and not driven
    scales = time_scales(scenario) if planned else None  # computed once for both
    segments = step_schedule(scenario, scales)
    scheduled = segments != fixed_schedule(scenario)
    bounds = response_bounds(scenario, scales) if scheduled else None
    sensors = _sensors(mbs, parts, KINEMATICS if scheduled else SENSORS)
    for axle in ("front", "rear"):
        if f"lag_{axle}" in parts:  # the lagged slip angle: the rotor's yaw less the block's
            sensors.update(rotor_sensors(mbs, axle, parts[f"lag_{axle}"]))
    if "loaded" in parts:  # the lagged accelerations (.loaded) and their rates
        for name, kind in (("loaded_accelerations", exu.OutputVariableType.Coordinates),
                           ("loaded_accelerations_t", exu.OutputVariableType.Coordinates_t)):
            sensors[name] = mbs.AddSensor(items.SensorNode(
                nodeNumber=parts["loaded"], storeInternal=True, writeToFile=False,
                outputVariableType=kind))
    if driven:  # the applied steer: the front block's yaw relative to the body
        sensors["steer"] = mbs.AddSensor(items.SensorObject(
            objectNumber=steer_item, storeInternal=True, writeToFile=False,
            outputVariableType=exu.OutputVariableType.Displacement))
        kept.append(driver_pre_step(mbs, scenario, parts["body"], command))
    mbs.Assemble()
    settings = solver_settings(scenario, scheduled and bounds.response is None)
    if any(name.startswith("lag_") or name == "loaded" for name in parts):
        lag_settings(settings)
    return Model(scenario=scenario, system=system, mbs=mbs, settings=settings,
                 parts=parts, sensors=sensors, build_time_s=time.perf_counter() - started,
                 user_functions=kept, segments=segments, scheduled=scheduled, bounds=bounds)


def _parts(mbs, scenario: Scenario, shapes: dict) -> tuple[int, dict[str, int]]:
    """Ground and the three planar bodies (the body at the CoG, the tyre blocks at the
    axles), all moving at ``speed.initial`` along x; drawn if ``shapes`` has them."""
    vehicle = scenario.vehicle
    a, b = vehicle.cog_to_front_axle, vehicle.cog_to_rear_axle
    velocity = [scenario.speed.initial, 0.0, 0.0]
    # a planar body uses only I_zz; the other two just keep the tensor physical
    body_inertia = RigidBodyInertia(mass=vehicle.mass,
                                    inertiaTensor=vehicle.yaw_inertia * np.eye(3))
    block_inertia = RigidBodyInertia(mass=vehicle.tyre_block_mass, inertiaTensor=np.zeros((3, 3)))

    def part(inertia, x, name):
        drawn = ({"graphicsDataList": shapes[name], "show": True} if name in shapes
                 else {"show": False})
        return mbs.CreateRigidBody(inertia=inertia, referencePosition=[x, 0.0, 0.0],
                                   initialVelocity=velocity, create2D=True, **drawn)

    ground = mbs.CreateGround(**({"graphicsDataList": shapes["ground"]} if shapes else {}))
    parts = {"body": part(body_inertia, 0.0, "body"), "front": part(block_inertia, a, "front"),
             "rear": part(block_inertia, -b, "rear")}
    return ground, parts


def _joints(mbs, scenario: Scenario, parts: dict[str, int]) -> int:
    """The rear block fixed to the body, the front block on a revolute joint with its yaw
    relative to the body prescribed (the MOTION); returns that coordinate connector."""
    a, b = scenario.vehicle.cog_to_front_axle, scenario.vehicle.cog_to_rear_axle

    def point(name, x=0.0):
        return mbs.AddMarker(items.MarkerBodyPosition(bodyNumber=parts[name],
                                                      localPosition=[x, 0.0, 0.0]))

    def yaw(name):
        node = mbs.GetObject(parts[name])["nodeNumber"]
        return mbs.AddMarker(items.MarkerNodeCoordinate(nodeNumber=node, coordinate=2))

    body_yaw = yaw("body")
    # rear block: fixed joint = revolute at the axle + yaw_rear - yaw_body = 0
    mbs.AddObject(items.ObjectJointRevolute2D(markerNumbers=[point("body", -b), point("rear")]))
    mbs.AddObject(items.ObjectConnectorCoordinate(markerNumbers=[body_yaw, yaw("rear")]))
    # front block: revolute at the axle + MOTION yaw_front - yaw_body = steer(t)
    mbs.AddObject(items.ObjectJointRevolute2D(markerNumbers=[point("body", a), point("front")]))
    return mbs.AddObject(items.ObjectConnectorCoordinate(markerNumbers=[body_yaw, yaw("front")]))


def _loads(mbs, scenario: Scenario, ground: int, parts: dict[str, int], steer_item: int,
           command, symbolic: bool, loaded: bool = False) -> list:
    """The steer offset on the MOTION and the three forces (each tyre block, the drive on the
    body) as user functions of zero-stiffness connectors to ground; the axles' force laws
    from the seam (:func:`exu_bicycle.model.forces.axle_laws`). Returns the functions (kept
    alive with the model)."""
    laws = axle_laws(scenario)
    functions = user_functions(scenario, laws, SYMBOLIC if symbolic else MATH, command)
    kept = [attach(mbs, steer_item, "offsetUserFunction", functions["steer"], symbolic)]
    if loaded:  # every force on the body, with the lagged accelerations
        kept.append(_loaded(mbs, scenario, parts, command, SYMBOLIC if symbolic else MATH,
                            symbolic))
        return kept
    ground_frame = mbs.AddMarker(items.MarkerBodyRigid(bodyNumber=ground))
    zero = np.zeros((6, 6))
    for name, target in (("front", "front"), ("rear", "rear"), ("drive", "body")):
        frame = mbs.AddMarker(items.MarkerBodyRigid(bodyNumber=parts[target]))
        other = ground_frame
        if name in laws and laws[name].states:  # the axle's lag rotor (.lag) instead of ground
            parts[f"lag_{name}"], other = lag_rotor(mbs, ground)
        if name == "drive" and "lagged_drive" in functions:  # it reads the front rotor (.lag)
            nodes = [mbs.GetObject(parts[p])["nodeNumber"] for p in ("body", "lag_front")]
            item = mbs.AddObject(items.ObjectGenericODE2(nodeNumbers=nodes))
            kept.append(attach(mbs, item, "forceUserFunction", functions["lagged_drive"], symbolic))
            continue
        item = mbs.AddObject(items.ObjectConnectorRigidBodySpringDamper(
            markerNumbers=[frame, other], stiffness=zero, damping=zero))
        kept.append(attach(mbs, item, "springForceTorqueUserFunction", functions[name], symbolic))
    return kept


def _loaded(mbs, scenario: Scenario, parts: dict[str, int], command, ops, symbolic: bool):
    """The node of the lagged accelerations and the axles' pure-slip forces
    (``parts["loaded"]``, the coordinates of :func:`.loaded.node_layout` without mass, at
    :func:`.loaded.initial_states`) and the ``ObjectGenericODE2`` on it and the body's node
    whose force function is :func:`.loaded.loaded_forces`; returns that function. A node too
    large for a symbolic function (:func:`.loaded.symbolic_fits`) gets the Python one."""
    count = len(node_layout(scenario))
    parts["loaded"] = mbs.AddNode(items.NodeGenericODE2(
        referenceCoordinates=[0.0] * count, initialCoordinates=initial_states(scenario),
        initialCoordinates_t=initial_rates(scenario), numberOfODE2Coordinates=count))
    nodes = [mbs.GetObject(parts["body"])["nodeNumber"], parts["loaded"]]
    item = mbs.AddObject(items.ObjectGenericODE2(nodeNumbers=nodes))
    if symbolic and not symbolic_fits(scenario):  # Exudyn's symbolic vector limit
        symbolic, ops = False, MATH
    steer_at = steer_function(scenario, ops, command)
    return attach(mbs, item, "forceUserFunction", loaded_forces(scenario, ops, steer_at), symbolic)


def _sensors(mbs, parts: dict[str, int], kinds: dict) -> dict[str, int]:
    """A stored body sensor for each name -> (part, output variable) of ``kinds``."""
    return {name: mbs.AddSensor(items.SensorBody(bodyNumber=parts[p], storeInternal=True,
                                                 writeToFile=False, outputVariableType=kind))
            for name, (p, kind) in kinds.items()}


def attach(mbs, item, name: str, function: Callable, symbolic: bool):
    """Set a user function on an item, recorded as an Exudyn symbolic function if asked.

    Exudyn records an ``ObjectGenericODE2`` force function with q and q̇ as *empty* symbolic
    vectors; an index into them is out of range while recording (Exudyn's range-checked module
    raises, the fast one reads past the end: with 8 coordinates or more that corrupted the
    heap, ``free(): invalid pointer``). The function is therefore recorded with both sized to
    the item's coordinates (:func:`_sized`); the evaluation sets them to the state anyway."""
    if symbolic:
        if str(mbs.GetObject(item)["objectType"]) == "GenericODE2":
            function = _sized(function, _coordinates(mbs, mbs.GetObject(item)["nodeNumbers"]))
        function = CreateSymbolicUserFunction(mbs, function, name, item)
    mbs.SetObjectParameter(item, name, function)
    return function


def _coordinates(mbs, nodes) -> int:
    """The ODE2 coordinates of ``nodes`` (a planar rigid body's 3, a generic node's own)."""
    return sum(len(mbs.GetNode(node)["referenceCoordinates"]) for node in nodes)


SYMBOLIC_VECTOR_LIMIT = 7
"""The most entries of a named Exudyn symbolic vector: in Exudyn 1.13.6 one of 8 or more
crashes the process when it is read or freed (``esym.Vector("q", [0.0] * 8)``, then
``NumberOfItems()``: ``free(): invalid pointer``; 7 works), so a symbolic ``ObjectGenericODE2``
force function has at most 7 coordinates (the body's 3 and a node of 4)."""


def _sized(function: Callable, count: int) -> Callable:
    """``function`` (mbs, t, itemNumber, q, q_t) recorded with q, q̇ of ``count`` entries;
    more than :data:`SYMBOLIC_VECTOR_LIMIT` is refused here rather than crash Exudyn."""
    if count > SYMBOLIC_VECTOR_LIMIT:
        raise RuntimeError(f"a symbolic ObjectGenericODE2 of {count} coordinates: Exudyn 1.13 "
                           f"crashes on symbolic vectors of more than {SYMBOLIC_VECTOR_LIMIT}; "
                           f"record this item as Python")

    def sized(mbs, t, itemNumber, q, q_t):
        q.SetVector([0.0] * count)
        q_t.SetVector([0.0] * count)
        return function(mbs, t, itemNumber, q, q_t)
    return sized


def track_body(model: Model) -> None:
    """Make the view of ``model``'s renderer follow the body (a marker on it, for
    ``visualizationSettings.view0.camera.trackMarker``) and assemble again."""
    view = model.system.visualizationSettings
    view.general.autoFitScene = False
    body_frame = items.MarkerBodyRigid(bodyNumber=model.parts["body"])
    view.view0.camera.trackMarker = model.mbs.AddMarker(body_frame)
    model.mbs.Assemble()
