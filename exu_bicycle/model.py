"""The three-block Exudyn bicycle: the only module that creates Exudyn items.

The study's ADAMS model, in Exudyn terms (DESIGN.md, "The model"):

========================================  ==================================================
ADAMS (the study)                         here
========================================  ==================================================
BODY part, planar joint at BODY.CM        rigid body at the CoG; ``ObjectJointGeneric`` to
                                          ground with x, y and yaw free
rear tyre block, fixed joint              rigid body b behind the CoG, ``ObjectJointGeneric``
                                          with all six axes locked
front tyre block, revolute + MOTION       rigid body a ahead of the CoG, all axes locked, its
                                          yaw offset prescribed by the steer input
LAT_F_LEAD_TYRE / LAT_F_REAR_TYRE         body-fixed ``LoadForceVector`` on each block, from
                                          the block's own slip angle
ACCELERATION_F - RETARDING_F              body-fixed ``LoadForceVector`` on the body
========================================  ==================================================

Axes are ISO 8855: x forward, y left, z up; the car starts at the origin heading along +x.
The loads are Python user functions that call the pure physics in :mod:`.tyres`,
:mod:`.speed_control` and :mod:`.steer`; :func:`_python_loads` is the one place that binds
them to Exudyn, so a faster implementation can replace it without touching the rest.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import exudyn as exu
import exudyn.itemInterface as items
import numpy as np
from exudyn.rigidBodyUtilities import RigidBodyInertia

from .parameters import Scenario
from .speed_control import longitudinal_force
from .steer import steer_angle
from .tyres import lateral_force, slip_angle

_VELOCITY_LOCAL = exu.OutputVariableType.VelocityLocal
_ANGULAR_VELOCITY = exu.OutputVariableType.AngularVelocity
_CURRENT = exu.ConfigurationType.Current
_ORIGIN = [0.0, 0.0, 0.0]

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


class SolverFailure(RuntimeError):
    """The Exudyn solver stopped before the end time."""


@dataclass
class Model:
    """An assembled Exudyn model of one scenario, ready to solve."""

    scenario: Scenario
    system: exu.SystemContainer
    mbs: exu.MainSystem
    settings: exu.SimulationSettings
    parts: dict[str, int]
    sensors: dict[str, int]
    build_time_s: float
    user_functions: list[Callable] = field(default_factory=list)


def build_model(scenario: Scenario) -> Model:
    """Create and assemble the three-block bicycle for a scenario.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    Model
    """
    started = time.perf_counter()
    vehicle, speed = scenario.vehicle, scenario.speed
    a, b = vehicle.cog_to_front_axle, vehicle.cog_to_rear_axle
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    velocity = [speed.initial, 0.0, 0.0]

    ground = mbs.CreateGround()
    body_inertia = RigidBodyInertia(
        mass=vehicle.mass,
        # roll and pitch are locked by the planar joint; their inertias only need to be regular
        inertiaTensor=np.diag([vehicle.yaw_inertia, vehicle.yaw_inertia, vehicle.yaw_inertia]))
    block_inertia = RigidBodyInertia(mass=vehicle.tyre_block_mass, inertiaTensor=np.zeros((3, 3)))
    parts = {
        "body": mbs.CreateRigidBody(inertia=body_inertia, referencePosition=[0.0, 0.0, 0.0],
                                    initialVelocity=velocity, show=False),
        "front": mbs.CreateRigidBody(inertia=block_inertia, referencePosition=[a, 0.0, 0.0],
                                     initialVelocity=velocity, show=False),
        "rear": mbs.CreateRigidBody(inertia=block_inertia, referencePosition=[-b, 0.0, 0.0],
                                    initialVelocity=velocity, show=False),
    }

    def marker(part, position=(0.0, 0.0, 0.0)):
        return mbs.AddMarker(items.MarkerBodyRigid(bodyNumber=part, localPosition=list(position)))

    body_marker = marker(parts["body"])
    # planar joint at the CoG: x, y and yaw free
    mbs.AddObject(items.ObjectJointGeneric(markerNumbers=[marker(ground), body_marker],
                                           constrainedAxes=[0, 0, 1, 1, 1, 0]))
    # rear block: fixed joint
    rear_marker = marker(parts["rear"])
    mbs.AddObject(items.ObjectJointGeneric(markerNumbers=[marker(parts["body"], (-b, 0, 0)),
                                                          rear_marker],
                                           constrainedAxes=[1, 1, 1, 1, 1, 1]))
    # front block: revolute about z with prescribed yaw = steer angle
    front_marker = marker(parts["front"])
    steer = scenario.steer

    def steer_offset(mbs_, t, item_number, parameters):
        return [0.0, 0.0, 0.0, 0.0, 0.0, steer_angle(steer, t)]

    mbs.AddObject(items.ObjectJointGeneric(markerNumbers=[marker(parts["body"], (a, 0, 0)),
                                                          front_marker],
                                           constrainedAxes=[1, 1, 1, 1, 1, 1],
                                           offsetUserFunction=steer_offset))

    functions = _python_loads(scenario, parts)
    mbs.AddLoad(items.LoadForceVector(markerNumber=front_marker, bodyFixed=True,
                                      loadVectorUserFunction=functions["front"]))
    mbs.AddLoad(items.LoadForceVector(markerNumber=rear_marker, bodyFixed=True,
                                      loadVectorUserFunction=functions["rear"]))
    mbs.AddLoad(items.LoadForceVector(markerNumber=body_marker, bodyFixed=True,
                                      loadVectorUserFunction=functions["drive"]))

    sensors = {name: mbs.AddSensor(items.SensorBody(bodyNumber=parts[part], storeInternal=True,
                                                    writeToFile=False, outputVariableType=kind))
               for name, (part, kind) in SENSORS.items()}
    mbs.Assemble()
    settings = _settings(scenario)
    return Model(scenario=scenario, system=system, mbs=mbs, settings=settings, parts=parts,
                 sensors=sensors, build_time_s=time.perf_counter() - started,
                 user_functions=[steer_offset, *functions.values()])


def _python_loads(scenario: Scenario, parts: dict[str, int]) -> dict[str, Callable]:
    """Plain-Python ``loadVectorUserFunction`` s: tyre lateral forces and speed control.

    Each reads the velocity of its block in the block's own frame at the current Newton
    iterate and returns a body-fixed force vector.
    """
    tyres, speed, mass, steer = scenario.tyres, scenario.speed, scenario.vehicle.mass, scenario.steer

    def tyre_force(mbs, axle: str) -> float:
        velocity = mbs.GetObjectOutputBody(parts[axle], _VELOCITY_LOCAL, _ORIGIN, _CURRENT)
        return float(lateral_force(tyres, axle, slip_angle(velocity[0], velocity[1])))

    def front_load(mbs, t, load_vector):
        return [0.0, tyre_force(mbs, "front"), 0.0]

    def rear_load(mbs, t, load_vector):
        return [0.0, tyre_force(mbs, "rear"), 0.0]

    body = parts["body"]

    def drive_load(mbs, t, load_vector):
        velocity = mbs.GetObjectOutputBody(body, _VELOCITY_LOCAL, _ORIGIN, _CURRENT)
        yaw_rate = mbs.GetObjectOutputBody(body, _ANGULAR_VELOCITY, _ORIGIN, _CURRENT)[2]
        pull = tyre_force(mbs, "front") * np.sin(steer_angle(steer, t)) if speed.mode == "constant" else 0.0
        return [float(longitudinal_force(speed, mass, velocity[0], velocity[1], yaw_rate, pull)),
                0.0, 0.0]

    return {"front": front_load, "rear": rear_load, "drive": drive_load}


def _settings(scenario: Scenario) -> exu.SimulationSettings:
    """Generalized-alpha (index 3) with modified Newton, one step per output sample.

    Modified Newton is Exudyn's default and is kept on purpose: full Newton, or a Jacobian
    update every step, gave yaw rates 0.6-16 deg/s off on this model (DESIGN.md).
    """
    simulation = scenario.simulation
    settings = exu.SimulationSettings()
    integration = settings.timeIntegration
    integration.endTime = simulation.end_time
    integration.numberOfSteps = simulation.sample_count - 1
    integration.verboseMode = 0
    integration.newton.useModifiedNewton = True
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = 0.0  # every step: exactly one row per output step
    settings.show.statistics = False
    settings.show.computationTime = False
    return settings


def solve(model: Model) -> tuple[dict[str, np.ndarray], dict]:
    """Run the dynamic solver and read the sensors back.

    Returns
    -------
    histories : dict of str -> numpy.ndarray
        ``time`` [s] and each sensor of :data:`SENSORS` as an (n, 3) array in SI.
    info : dict
        Solver statistics: solve and build time [s], Newton iterations, Jacobian updates.

    Raises
    ------
    SolverFailure
        If the solver did not reach the end time.
    """
    started = time.perf_counter()
    ok = model.mbs.SolveDynamic(model.settings, showHints=False, showCausingItems=False)
    solve_time = time.perf_counter() - started
    stats = model.mbs.sys["dynamicSolver"].it
    if not ok:
        raise SolverFailure(f"{model.scenario.name}: the Exudyn solver stopped at "
                            f"t = {stats.currentTime:.4g} s of {model.scenario.simulation.end_time:g} s")
    histories = {}
    for name, sensor in model.sensors.items():
        data = model.mbs.GetSensorStoredData(sensor)
        histories.setdefault("time", data[:, 0])
        histories[name] = data[:, 1:4]
    info = {
        "solver": "Exudyn GeneralizedAlpha (index 3), modified Newton",
        "exudyn_version": exu.__version__,
        "step_size_s": model.scenario.simulation.output_step,
        "build_time_s": model.build_time_s,
        "solve_time_s": solve_time,
        "newton_iterations": int(stats.newtonStepsCount),
        "jacobian_updates": int(stats.newtonJacobiCount),
    }
    return histories, info
