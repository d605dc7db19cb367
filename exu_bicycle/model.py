"""The three-block Exudyn bicycle: the only module that creates Exudyn items.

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
(no ADAMS counterpart)                 a closed-loop steer (``steer.shape = "path"``): a
                                       pre-step function runs the driver once per step and
                                       sets the MOTION's angle; a sensor records it
LAT_F_LEAD_TYRE / LAT_F_REAR_TYRE      user-defined force on each block from its slip angle
ACCELERATION_F - RETARDING_F           user-defined force on the body along its heading
=====================================  ========================================================

Each user-defined force is the user function of a zero-stiffness
``ObjectConnectorRigidBodySpringDamper`` between the part (marker 0) and ground (marker 1):
Exudyn hands that function the relative velocity in the part's frame, which is what a tyre
needs, and applies the returned force to the part in its own frame. The functions are
written once against a math namespace and run either as Exudyn symbolic functions
(recorded once, evaluated in C++; ``simulation.user_functions = "symbolic"``, default) or
as plain-Python callbacks (``"python"``). Both call the pure physics of
:mod:`exu_bicycle.physics.tyres`, :mod:`exu_bicycle.physics.speed_control` and the scenario's
manoeuvre (:meth:`exu_bicycle.manoeuvres.Manoeuvre.steer_angle`).

Axes are ISO 8855: x forward, y left, z up; the car starts at the origin heading along +x.

The ``exudyn`` fast module (no range checks, AVX2) is loaded when this module is the first
to import exudyn and nobody chose: Exudyn's own switches win (``sys.exudynFast`` set before
the import, or the environment variable ``EXUDYN_MODULE``; ``EXUDYN_MODULE=regular`` keeps
the range-checked module).
"""
from __future__ import annotations

import contextlib
import io
import math
import os
import sys
import time
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any, Callable

if "exudyn" not in sys.modules and not hasattr(sys, "exudynFast") and "EXUDYN_MODULE" not in os.environ:
    sys.exudynFast = True  # Exudyn's own switches (sys.exudynFast, EXUDYN_MODULE) win if set
with contextlib.redirect_stdout(io.StringIO()):  # exudyn announces the fast module on stdout
    import exudyn as exu
import exudyn.itemInterface as items
import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.rigidBodyUtilities import RigidBodyInertia

from .mathops import MATH, interp_bisection
from .parameters import Scenario
from .result import SolverFailure
from .schedule import fixed_schedule, step_schedule, time_scales
from .physics.speed_control import longitudinal_force, traction_limit
from .physics.tyres import axle_velocity, lateral_force, slip_angle

_symbolic = exu.symbolic
SYMBOLIC = SimpleNamespace(sin=_symbolic.sin, cos=_symbolic.cos, atan=_symbolic.atan,
                           atan2=_symbolic.atan2, abs=_symbolic.abs, exp=_symbolic.exp,
                           minimum=_symbolic.min, maximum=_symbolic.max,
                           where=_symbolic.IfThenElse)
SYMBOLIC.interp = interp_bisection(SYMBOLIC)
"""Exudyn's symbolic math in the :mod:`exu_bicycle.mathops` layout."""

NEWTON_RELATIVE_TOLERANCE = 1e-5
"""Newton relative tolerance. Exudyn's default 1e-8 costs ~1.7x the iterations for no
accuracy at h = 0.01 s (the step's discretisation error dominates); 1e-4 already costs
accuracy on the overdamped car (0.029 deg/s from the converged ODE), 1e-5 does not."""

NEWTON_ABSOLUTE_TOLERANCE = 0.01
"""Newton absolute tolerance of a scheduled solve of a linear-tyre car (Exudyn's
``newton.absoluteTolerance`` on its residual norm; default 1e-10): a step whose residual is that
small after an update stops there. Measured: 1.4-3.4 % fewer Newton iterations on the study's
cars (critical 537 -> 523, over 1001 -> 987, under 412 -> 398) at the same error from the
independent ODE (to 1e-4 deg/s); a constant-speed car at 0.05 deg steer keeps its speed within
2.7e-7 m/s (default 5.4e-9; 0.1: 2.8e-6; 1: 1.8e-5: the residual left is a force the speed
controller has to hold). 1-2 saves 20-28 % but leaves the constant speed drifting and moved
the study's tyre function from 0.059 to 0.118 deg/s. The fixed schedule and nonlinear tyres
keep Exudyn's default (the fixed step bit for bit as before the schedule)."""

JACOBIAN_CONTRACTIVITY = 0.2
JACOBIAN_AFTER_ITERATIONS = 2
"""Modified Newton keeps its Jacobian across steps; the tyre forces' Jacobian turns with
the car's heading, so a stale one slows convergence. Updating it when an iteration
contracts the error by less than 0.2, or after two iterations, measured 1700-1900
iterations per 7 s run (Exudyn's defaults 0.5 and 8: 2000-3100) at unchanged accuracy."""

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
    """What a scheduled solve checks after each segment (:func:`exu_bicycle.schedule.response_bounds`)."""


def build_model(scenario: Scenario, graphics: bool = False) -> Model:
    """Create and assemble the three-block bicycle for a scenario.

    Parameters
    ----------
    scenario : Scenario
    graphics : bool
        Give the parts Exudyn graphics (:func:`_part_graphics`: the body and the tyre blocks as
        boxes, a ground grid; the joints are drawn by Exudyn) for its renderer and
        ``SolutionViewer``. Graphics only draw: the default (False) builds the parts exactly as
        without this option.

    Returns
    -------
    Model
    """
    started = time.perf_counter()
    vehicle = scenario.vehicle
    a, b = vehicle.cog_to_front_axle, vehicle.cog_to_rear_axle
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    velocity = [scenario.speed.initial, 0.0, 0.0]
    # a planar body uses only I_zz; the other two just keep the tensor physical
    body_inertia = RigidBodyInertia(mass=vehicle.mass, inertiaTensor=vehicle.yaw_inertia * np.eye(3))
    block_inertia = RigidBodyInertia(mass=vehicle.tyre_block_mass, inertiaTensor=np.zeros((3, 3)))

    shapes = _part_graphics(scenario) if graphics else {}

    def part(inertia, x, name=None):
        drawn = {"graphicsDataList": shapes[name], "show": True} if name in shapes else {"show": False}
        return mbs.CreateRigidBody(inertia=inertia, referencePosition=[x, 0.0, 0.0],
                                   initialVelocity=velocity, create2D=True, **drawn)

    ground = mbs.CreateGround(**({"graphicsDataList": shapes["ground"]} if graphics else {}))
    parts = {"body": part(body_inertia, 0.0, "body"), "front": part(block_inertia, a, "front"),
             "rear": part(block_inertia, -b, "rear")}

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
    steer_item = mbs.AddObject(items.ObjectConnectorCoordinate(markerNumbers=[body_yaw, yaw("front")]))

    symbolic = scenario.simulation.user_functions == "symbolic"
    closed_loop = scenario.steer.CLOSED_LOOP
    command = DriverCommand(symbolic) if closed_loop else None
    functions = _user_functions(scenario, SYMBOLIC if symbolic else MATH, command)
    kept = [_attach(mbs, steer_item, "offsetUserFunction", functions["steer"], symbolic)]
    ground_frame = mbs.AddMarker(items.MarkerBodyRigid(bodyNumber=ground))
    zero = np.zeros((6, 6))
    for name, target in (("front", "front"), ("rear", "rear"), ("drive", "body")):
        frame = mbs.AddMarker(items.MarkerBodyRigid(bodyNumber=parts[target]))
        item = mbs.AddObject(items.ObjectConnectorRigidBodySpringDamper(
            markerNumbers=[frame, ground_frame], stiffness=zero, damping=zero))
        kept.append(_attach(mbs, item, "springForceTorqueUserFunction", functions[name], symbolic))

    from .schedule import response_bounds  # looked up at each build (a test replaces it)
    planned = scenario.simulation.step_schedule != "fixed" and not closed_loop
    scales = time_scales(scenario) if planned else None  # computed once for both
    segments = step_schedule(scenario, scales)
    scheduled = segments != fixed_schedule(scenario)
    bounds = response_bounds(scenario, scales) if scheduled else None
    sensors = {name: mbs.AddSensor(items.SensorBody(bodyNumber=parts[p], storeInternal=True,
                                                    writeToFile=False, outputVariableType=kind))
               for name, (p, kind) in (KINEMATICS if scheduled else SENSORS).items()}
    if closed_loop:  # the applied steer: the front block's yaw relative to the body
        sensors["steer"] = mbs.AddSensor(items.SensorObject(
            objectNumber=steer_item, storeInternal=True, writeToFile=False,
            outputVariableType=exu.OutputVariableType.Displacement))
        kept.append(_attach_driver(mbs, scenario, parts["body"], command))
    mbs.Assemble()
    return Model(scenario=scenario, system=system, mbs=mbs, settings=_settings(scenario, scheduled and bounds.response is None),
                 parts=parts, sensors=sensors, build_time_s=time.perf_counter() - started,
                 user_functions=kept, segments=segments, scheduled=scheduled, bounds=bounds)


GROUND_TILES = 40
"""Tiles along each side of the ground checkerboard in the Exudyn graphics: a fixed count
(1600 tiles), each sized to the car's reach, so the graphics cost the same for any run
length (a fixed 5-m tile grew to 800 x 800 tiles and minutes of building on long runs)."""
GROUND_REACH_M = (50.0, 2000.0)
"""Smallest and largest half-width of the ground checkerboard [m]."""


def ground_reach(scenario: Scenario) -> float:
    """Half-width of the ground checkerboard [m]: as far as the car gets at its initial speed
    in the run, within :data:`GROUND_REACH_M`."""
    low, high = GROUND_REACH_M
    return min(max(scenario.speed.initial * scenario.simulation.end_time, low), high)


def _part_graphics(scenario: Scenario) -> dict[str, list]:
    """Exudyn graphics of the parts, in each part's frame, from :mod:`exu_bicycle.geometry`
    (the same shapes as the matplotlib drawings): the body as a translucent box, each tyre
    block as a dark box, and a ground checkerboard of :data:`GROUND_TILES` x
    :data:`GROUND_TILES` tiles reaching as far as the car can get at its initial speed
    (:func:`ground_reach`)."""
    from exudyn import graphics
    from .geometry import (DRAWING_BODY_HEIGHT_M, DRAWING_TYRE_LENGTH_M, DRAWING_TYRE_WIDTH_M,
                           CarGeometry)
    car = CarGeometry.of(scenario.vehicle)
    tyre = graphics.Brick(centerPoint=[0.0, 0.0, 0.5 * DRAWING_TYRE_LENGTH_M],
                          size=[DRAWING_TYRE_LENGTH_M, DRAWING_TYRE_WIDTH_M, DRAWING_TYRE_LENGTH_M],
                          color=graphics.color.grey)
    body = graphics.Brick(centerPoint=[car.body_centre, 0.0, 0.5 * DRAWING_BODY_HEIGHT_M],
                          size=[car.length, car.width, 0.6 * DRAWING_BODY_HEIGHT_M],
                          color=[0.29, 0.48, 0.71, 0.5])
    ground = graphics.CheckerBoard(point=[0.0, 0.0, -0.01], size=2.0 * ground_reach(scenario),
                                   nTiles=GROUND_TILES)
    return {"body": [body], "front": [tyre], "rear": [tyre], "ground": [ground]}


def write_solution_file(scenario: Scenario, path: str, progress: bool = False) -> dict:
    """Solve the scenario with graphics (``build_model(scenario, graphics=True)``) and let
    Exudyn write its own solution file (``settings.solution.file``: every coordinate of the
    three nodes, one row per output step from t = 0, as the sensors: the write period of
    :func:`sensor_write_period`).

    The file replays in Exudyn's ``SolutionViewer`` on a model built the same way. This is a
    solve of its own: the default run's model has no graphics and writes no file. It takes
    fixed steps (``simulation.step_schedule = "fixed"``), so that Exudyn writes a row at every
    output step; a scheduled run's steps may be longer than the output step.

    Parameters
    ----------
    scenario : Scenario
    path : str
        The solution file.
    progress : bool
        Show a tqdm bar of the simulated time on stderr (a pre-step function that only reads
        the time and then runs the driver's, if any: the solve is the same).

    Returns
    -------
    dict
        The solver info of :func:`solve`.

    Raises
    ------
    SolverFailure
        As :func:`solve` (the file then ends at the last completed step).
    """
    model = build_model(scenario.updated({"simulation.step_schedule": "fixed"}), graphics=True)
    file = model.settings.solution.file
    file.write, file.name = True, str(path)
    file.writePeriod = sensor_write_period(scenario.simulation)
    file.writeInitialValues = True
    if not progress:
        return solve(model)[1]
    from tqdm import tqdm
    end = scenario.simulation.end_time
    driver = next((f for f in model.user_functions if hasattr(f, "reset")), None)
    with tqdm(total=end, unit="s", desc=f"{scenario.name} (Exudyn solution file)", leave=True,
              dynamic_ncols=True, file=sys.stderr,
              bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.3g}/{total:g} s [{elapsed}<{remaining}]") as bar:
        def pre_step(mbs, t):
            ok = driver(mbs, t) if driver is not None else True
            if t - bar.n >= 0.01 * end or t >= end:
                bar.update(min(t, end) - bar.n)
            return ok
        model.mbs.SetPreStepUserFunction(pre_step)
        model.user_functions.append(pre_step)
        info = solve(model)[1]
        bar.update(end - bar.n)  # reached the end (a failure raised above)
        return info


def replay_solution(scenario: Scenario, path: str) -> int:
    """Replay a solution file of :func:`write_solution_file` in Exudyn's ``SolutionViewer``
    (``exudyn.interactive.SolutionViewer``) on the same model with graphics, the view
    following the body. Needs a display (the caller checks: without one Exudyn's renderer
    aborts the process). Returns the file's row count.

    Raises
    ------
    exu_bicycle.errors.InputError
        If the file cannot be read or its coordinates are not this model's (another
        scenario's model has the same coordinates, so that is not caught).
    """
    from exudyn.interactive import SolutionViewer
    from exudyn.utilities import LoadSolutionFile
    from .errors import InputError
    model = build_model(scenario, graphics=True)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            solution = LoadSolutionFile(str(path), safeMode=True, verbose=False)
    except (OSError, ValueError, IndexError) as error:
        raise InputError(f"not an Exudyn solution file ({error})", source=str(path)) from None
    coordinates = model.mbs.systemData.ODE2Size()
    if solution["nRows"] < 1 or solution["columnsExported"][0] != coordinates:
        raise InputError(f"{solution['nRows']} rows of {solution['columnsExported'][0]} "
                         f"coordinates; this model has {coordinates}", source=str(path))
    view = model.system.visualizationSettings
    view.general.autoFitScene = False
    body_frame = items.MarkerBodyRigid(bodyNumber=model.parts["body"])
    view.view0.camera.trackMarker = model.mbs.AddMarker(body_frame)
    model.mbs.Assemble()
    SolutionViewer(model.mbs, solution)
    return int(solution["nRows"])


def _attach(mbs, item, name: str, function: Callable, symbolic: bool):
    """Set a user function on an item, recorded as an Exudyn symbolic function if asked."""
    if symbolic:
        function = CreateSymbolicUserFunction(mbs, function, name, item)
    mbs.SetObjectParameter(item, name, function)
    return function


class DriverCommand:
    """The driver's steer command as the user functions read it: an Exudyn symbolic variable
    (``exu.symbolic.variables``, read by the recorded C++ functions) or, for plain-Python user
    functions, a float attribute; :meth:`set` writes it once per step.

    Exudyn's variables are global to the process, so every model shares one: each model's
    pre-step function sets it before every step of its own solve, and one process solves one
    model at a time (a sweep of 1000 points adds no variables)."""

    NAME = "exu_bicycle_driver_steer"

    def __init__(self, symbolic: bool):
        self.value = 0.0
        self.symbolic = symbolic
        if symbolic:
            self.name = self.NAME
            variables = exu.symbolic.variables
            if variables.Exists(self.name):
                variables.Set(self.name, 0.0)
            else:
                variables.Add(self.name, 0.0)

    def read(self, ops):
        """The command inside a user function: the symbolic variable, or the float."""
        return exu.symbolic.variables.Get(self.name) if self.symbolic else self.value

    def set(self, value: float) -> None:
        self.value = value
        if self.symbolic:
            exu.symbolic.variables.Set(self.name, value)


def _attach_driver(mbs, scenario: Scenario, body: int, command: DriverCommand):
    """The pre-step user function that runs the driver (:func:`exu_bicycle.physics.driver.steer_command`)
    once per solver step from the body's state at the step's start, and sets ``command``."""
    from .physics.driver import DriverMemory, steer_command
    node = mbs.GetObject(body)["nodeNumber"]
    coordinates = []  # the body's first ODE2 coordinate, known once the model is assembled
    driver, wheelbase = scenario.driver, scenario.vehicle.wheelbase
    path = scenario.steer.reference_path(scenario)
    data = mbs.systemData
    memory = [DriverMemory()]
    start_of_step = exu.ConfigurationType.StartOfStep

    def pre_step(mbs, t):  # t: the step's end; the state: its start
        step = t - data.GetTime(start_of_step)  # the solver step (shorter if it was halved)
        if not coordinates:
            coordinates.append(mbs.GetNodeODE2Index(node))
        index = coordinates[0]
        q = data.GetODE2Coordinates()
        v = data.GetODE2Coordinates_t()
        x, y, psi = q[index], q[index + 1], q[index + 2]
        vx, vy = v[index], v[index + 1]
        u = math.cos(psi) * vx + math.sin(psi) * vy
        delta, memory[0] = steer_command(driver, wheelbase, path, x, y, psi, u, memory[0], step)
        command.set(delta)
        return True

    def reset():
        """Back to the start: the car straight, the driver's memory empty (before each solve:
        the variable is shared, and a model may be solved twice, see :func:`solve`)."""
        memory[0] = DriverMemory()
        command.set(0.0)

    pre_step.reset = reset
    mbs.SetPreStepUserFunction(pre_step)
    return pre_step


def _user_functions(scenario: Scenario, ops, command: DriverCommand | None = None) -> dict[str, Callable]:
    """The steer offset and the three forces, written once for any math namespace ``ops``.

    Parameter names follow Exudyn's interfaces (symbolic recording matches them by name).
    In a connector function marker 0 is the part and marker 1 ground, so ``velocity`` and
    ``angularVelocity`` are ground relative to the part, in the part's frame: the part's own
    velocity is their negative. The returned force acts on the part, in its frame. With a
    driver (``command``) the steer is its command instead of the manoeuvre's δ(t).
    """
    tyres, speed, steer = scenario.tyres, scenario.speed, scenario.steer
    vehicle = scenario.vehicle
    mass, a = vehicle.mass, vehicle.cog_to_front_axle
    limit = traction_limit(scenario)

    def steer_at(t):
        return steer.steer_angle(t, ops) if command is None else command.read(ops)

    def steer_offset(mbs, t, itemNumber, lOffset):
        return steer_at(t)

    def tyre(axle):
        def force(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity,
                  stiffness, damping, rotJ0, rotJ1, offset):
            alpha = slip_angle(-velocity[0], -velocity[1], ops)
            return [0.0, lateral_force(tyres, axle, alpha, ops, vehicle), 0.0, 0.0, 0.0, 0.0]
        return force

    def drive(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity,
              stiffness, damping, rotJ0, rotJ1, offset):
        u, v, r = -velocity[0], -velocity[1], -angularVelocity[2]
        pull = 0.0
        if speed.mode in ("constant", "ramp"):  # the front tyre's pull, from the body state
            delta = steer_at(t)
            front_x, front_y = axle_velocity(u, v, r, a, delta, ops)
            alpha = slip_angle(front_x, front_y, ops)
            pull = lateral_force(tyres, "front", alpha, ops, vehicle) * ops.sin(delta)
        force = longitudinal_force(speed, mass, u, v, r, pull, ops, force_limit=limit, t=t)
        return [force, 0.0, 0.0, 0.0, 0.0, 0.0]

    return {"steer": steer_offset, "front": tyre("front"), "rear": tyre("rear"), "drive": drive}


def _settings(scenario: Scenario, absolute: bool = False):
    """Generalized-alpha (index 3) with modified Newton, ``solver_substeps`` steps per output
    sample (steps of ``simulation.solver_step`` <= ``max_solver_step``); the sensors write
    every output step (:func:`sensor_write_period`). ``absolute``: Newton also stops at
    :data:`NEWTON_ABSOLUTE_TOLERANCE` (a scheduled solve of a car whose modes decay, linear
    tyres).

    Modified Newton is Exudyn's default and is kept on purpose: on the first, 3D-node version
    of this model (Exudyn 1.13), full Newton or a Jacobian update every step gave wrong yaw
    rates; on the planar model full Newton is right but slower (855 Jacobians a run).
    """
    simulation = scenario.simulation
    settings = exu.SimulationSettings()
    integration = settings.timeIntegration
    integration.endTime = simulation.end_time
    integration.numberOfSteps = (simulation.sample_count - 1) * simulation.solver_substeps
    integration.verboseMode = 0
    integration.newton.useModifiedNewton = True
    integration.newton.relativeTolerance = NEWTON_RELATIVE_TOLERANCE
    integration.newton.modifiedNewtonContractivity = JACOBIAN_CONTRACTIVITY
    integration.newton.maxModifiedNewtonIterations = JACOBIAN_AFTER_ITERATIONS
    if absolute:
        integration.newton.absoluteTolerance = NEWTON_ABSOLUTE_TOLERANCE
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = sensor_write_period(simulation)
    settings.show.statistics = False
    settings.show.computationTime = False
    return settings


def sensor_write_period(simulation) -> float:
    """Exudyn's sensor write period [s] that gives one row at each output sample.

    Exudyn writes the sensors at the first step with time t >= t_w - 1e-10 and then advances
    t_w by the write period. Its clock t is the running sum of the steps: after 3600 s at
    h = 0.01 s it is 3e-8 s off the grid (measured), past the 1e-10 s tolerance from ~270 s
    on, and a period of exactly ``output_step`` then writes each sample one solver step late.
    The period used is shorter by the fraction h / (2 T) (h the solver step, T the end time):
    t_w falls behind the grid by t h / (2 T) <= h / 2, ahead of the clock's drift (~ t^2 eps / h)
    yet less than one step, so each write lands on the solver step at the sample. When the
    solver has halved steps and regrown them off the grid no period can do it; the rows then
    miss samples and :func:`exu_bicycle.simulate.simulate` solves again writing every step.
    """
    return simulation.output_step * (1.0 - 0.5 * simulation.solver_step / simulation.end_time)


def solve(model: Model, every_solver_step: bool = False) -> tuple[dict[str, np.ndarray], dict]:
    """Run the dynamic solver and read the sensors back.

    Parameters
    ----------
    model : Model
    every_solver_step : bool
        Write the sensors at every completed solver step instead of every output step. A
        scheduled model (``model.scheduled``: :mod:`exu_bicycle.schedule`) always writes its
        :data:`KINEMATICS` every solver step, segment by segment (:func:`_solve_segments`).

    Returns
    -------
    histories : dict of str -> numpy.ndarray
        ``time`` [s] and each sensor of :data:`SENSORS` as an (n, k) array in SI: one row per
        output sample, at the first solver step at or after it (the sample itself while the
        solver's steps stay on the output grid), or one row per completed solver step.
    info : dict
        Solver statistics: solver and output step [s], completed solver steps, how the
        sensors wrote, solve and build time [s], Newton iterations, Jacobian updates.

    Raises
    ------
    SolverFailure
        If the solver did not reach the end time; it carries the histories up to the last
        completed step. Exudyn's own failure banner (printed to stdout) is swallowed.
    """
    if model.scheduled:
        return _solve_segments(model)
    simulation = model.scenario.simulation
    model.settings.solution.sensors.writePeriod = (
        0.0 if every_solver_step else sensor_write_period(simulation))
    for function in model.user_functions:  # a driver starts from its initial state
        getattr(function, "reset", lambda: None)()
    started = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        try:
            ok = model.mbs.SolveDynamic(model.settings, showHints=False, showCausingItems=False)
        except exu.SolverError:
            ok = False
    solve_time = time.perf_counter() - started
    stats = model.mbs.sys["dynamicSolver"].it
    histories = {}
    for name, sensor in model.sensors.items():
        data = np.asarray(model.mbs.GetSensorStoredData(sensor), dtype=float)
        data = data if data.ndim == 2 else data.reshape(0, 1)  # nothing stored yet
        histories.setdefault("time", data[:, 0])
        histories[name] = data[:, 1:]
    info = {
        "solver": "Exudyn GeneralizedAlpha (index 3), modified Newton",
        "user_functions": model.scenario.simulation.user_functions,
        "exudyn_version": exu.__version__,
        "exudyn_module": getattr(exu, "_compiledModuleName", "exudynCPP"),
        "solver_step_s": simulation.solver_step,
        "output_step_s": simulation.output_step,
        "solver_steps": max(int(stats.currentStepIndex) - 1, 0),
        "sensor_rows": "every solver step" if every_solver_step else "every output step",
        "build_time_s": model.build_time_s,
        "solve_time_s": solve_time,
        "newton_iterations": int(stats.newtonStepsCount),
        "jacobian_updates": int(stats.newtonJacobiCount),
    }
    if not ok:
        raise SolverFailure(f"{model.scenario.name}: the Exudyn solver stopped at "
                            f"t = {stats.currentTime:.4g} s of {model.scenario.simulation.end_time:g} s",
                            histories=histories, info=info)
    return histories, info


@dataclass
class Linearisation:
    """Exudyn's linearisation of the assembled model, in the body's planar coordinates.

    The equations of the small motion δq = (δx, δy, δψ) of the body (its CoG position in
    the ground frame and its heading; the tyre blocks follow it through the joints) are
    ``mass @ δq'' + damping @ δq' + stiffness @ δq = 0``.

    Attributes
    ----------
    time : float
        Time of the linearisation [s] (the steer offset is read at it).
    mass, stiffness, damping : numpy.ndarray
        3×3 in x [m], y [m], ψ [rad] of the body (SI: kg, kg m², N/m, N m/rad, N s/m, ...).
    position : numpy.ndarray
        (x [m], y [m], ψ [rad]) of the body at the linearisation.
    velocity : numpy.ndarray
        (ẋ [m/s], ẏ [m/s], ψ̇ [rad/s]) of the body in the ground frame.
    """

    time: float
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    position: np.ndarray
    velocity: np.ndarray


def linearise(model: Model, state: str | list = "initial", time: float | None = None) -> Linearisation:
    """Linearise the Exudyn model at a state and time (``mbs.ComputeLinearizedSystem``).

    Exudyn's ``ComputeLinearizedSystem(settings, projectIntoConstraintNullspace=True)``
    linearises the model at its *initial* values and at the static solver's start time
    (``staticSolver.loadStepStart``), with the nine coordinates of the three blocks projected
    into the nullspace of the six joint equations (an SVD of the constraint Jacobian):
    M z'' + D z' + K z = 0 in three nullspace coordinates z, with δq_all = Nᵀ z. So the
    state is written into the initial values and the time into ``loadStepStart`` first, and
    both are put back afterwards, as is the current state, which Exudyn's static solver
    overwrites with the initial values (the model solves and linearises as before). The result is expressed in
    the body's own coordinates, δq_body = N_bᵀ z (N_b the body's three columns of N):
    M_b = N_b⁻¹ M N_b⁻ᵀ, and the same for K and D.

    Parameters
    ----------
    model : Model
    state : "initial", "current" or list
        The model's initial values (the scenario's straight running at t = 0), its current
        state (after :func:`solve`: the end of the run), or an Exudyn system state list
        ``[ODE2, ODE2_t, ODE1, AE, data]``.
    time : float, optional
        [s]; default 0 for "initial", the current time for "current" (required for a list).

    Returns
    -------
    Linearisation

    Notes
    -----
    Only ``mass`` and ``damping`` are exact away from straight running: about a loaded
    state (a steady turn), the projection with a constant nullspace leaves out the change of
    the joint reactions' directions with the configuration (∂(C_qᵀλ)/∂q, λ the joint forces)
    and the change of the blocks' velocities with the heading at a given yaw rate; both
    vanish in straight running. :func:`exu_bicycle.analysis.modes.body_frame_jacobian` needs
    only ``mass`` and ``damping`` (docs/modes.md).
    """
    mbs, configuration = model.mbs, exu.ConfigurationType
    initial = mbs.systemData.GetSystemState(configuration.Initial)
    current = mbs.systemData.GetSystemState(configuration.Current)  # the solver resets it
    current_time = mbs.systemData.GetTime(configuration.Current)
    if isinstance(state, str):
        if state not in ("initial", "current"):
            raise ValueError(f"state must be 'initial', 'current' or a state list, not {state!r}")
        chosen = mbs.systemData.GetSystemState(getattr(configuration, state.capitalize()))
        if time is None:
            time = 0.0 if state == "initial" else mbs.systemData.GetTime(configuration.Current)
    else:
        if time is None:
            raise ValueError("a state list needs its time")
        chosen = state
    node = mbs.GetObject(model.parts["body"])["nodeNumber"]
    body = list(mbs.systemData.GetNodeLTGODE2(node))
    statics = model.settings.staticSolver
    start = statics.loadStepStart
    try:
        mbs.systemData.SetSystemState(chosen, configuration.Initial)
        statics.loadStepStart = float(time)
        with contextlib.redirect_stdout(io.StringIO()):
            mass, stiffness, damping, _, nullspace = mbs.ComputeLinearizedSystem(
                model.settings, projectIntoConstraintNullspace=True, returnConstraintNullspace=True)
    finally:
        statics.loadStepStart = start
        mbs.systemData.SetSystemState(initial, configuration.Initial)
        mbs.systemData.SetSystemState(current, configuration.Current)
        mbs.systemData.SetTime(current_time, configuration.Current)
    to_body = np.linalg.inv(np.asarray(nullspace)[:, body])  # N_b^-1

    def in_body(matrix):
        return to_body @ np.asarray(matrix) @ to_body.T

    reference = np.asarray(mbs.GetNode(node)["referenceCoordinates"], dtype=float)
    return Linearisation(time=float(time), mass=in_body(mass), stiffness=in_body(stiffness),
                         damping=in_body(damping),
                         position=reference + np.asarray(chosen[0], dtype=float)[body],
                         velocity=np.asarray(chosen[1], dtype=float)[body])


def _solve_segments(model: Model) -> tuple[dict[str, np.ndarray], dict]:
    """:func:`solve` for a scheduled model: the segments of ``model.segments`` one after
    another on one implicit solver (``MainSolverImplicitSecondOrder.SolveSteps`` with the
    segment's end and step), started afresh (``InitializeSolver`` from the current state, which
    recomputes consistent accelerations) at t = 0 and at every breakpoint of the input, where
    the acceleration jumps. The :data:`KINEMATICS` sensors write every solver step.

    The response refines the plan (:mod:`exu_bicycle.schedule`, rules 5 and 6): each
    segment's step is held to the rotation bound at the yaw rate of the segment before and to
    the step the response check last asked for; after each segment both are checked on the
    segment itself (:func:`exu_bicycle.schedule.step_excess`), and a segment past them is
    solved again from its start (the state saved before it, on a fresh solver), 10 % finer
    than they ask.

    Returns the histories of :data:`KINEMATICS` (one row per completed solver step, t = 0
    first; ``info["sensor_rows"]`` = "every solver step (schedule)") and the solver info
    summed over the segments; raises SolverFailure as :func:`solve`, with the rows so far.
    """
    from .schedule import RESPONSE_GROWTH, refined, response_bounds, step_excess, turning_step
    scenario = model.scenario
    mbs, settings = model.mbs, model.settings
    integration = settings.timeIntegration
    settings.solution.sensors.writePeriod = 0.0
    bounds = model.bounds if model.bounds is not None else response_bounds(scenario)
    current, initial = exu.ConfigurationType.Current, exu.ConfigurationType.Initial
    late = 1e-12 * max(1.0, scenario.simulation.end_time)  # a segment ends within this of its end
    accepted = {name: [] for name in model.sensors}
    totals = {"newton": 0, "jacobians": 0, "redone": 0}
    solver = None
    rate_sensor = model.sensors["body_angular_velocity"]
    rate_rate_sensor = model.sensors["body_angular_acceleration"]
    rows = []  # the current solver's accepted rows (indices into its stored sensor data)

    def keep_rows():
        """Every sensor's accepted rows of the current solver, read once (a restart clears them)."""
        if rows:
            index = np.concatenate(rows)
            for name, sensor in model.sensors.items():
                accepted[name].append(np.asarray(mbs.GetSensorStoredData(sensor), dtype=float)[index])
            rows.clear()

    def restart(segment, state):
        """A fresh solver at the segment's start, from ``state`` (system state, accelerations)."""
        nonlocal solver
        if solver is not None:
            keep_rows()
            totals["newton"] += int(solver.it.newtonStepsCount)
            totals["jacobians"] += int(solver.it.newtonJacobiCount)
            solver.FinalizeSolver(mbs, settings)
        mbs.systemData.SetSystemState(systemStateList=state[0], configuration=initial)
        mbs.systemData.SetODE2Coordinates_tt(coordinates=state[1], configuration=initial)
        integration.startTime, integration.endTime = segment.start, segment.end
        integration.numberOfSteps = segment.count
        solver = exu.MainSolverImplicitSecondOrder()
        solver.InitializeSolver(mbs, settings)

    # the run starts from the initial values, which each restart overwrites: kept, put back
    start_state = (mbs.systemData.GetSystemState(configuration=initial),
                   mbs.systemData.GetODE2Coordinates_tt(configuration=initial))
    planned_time = (integration.startTime, integration.endTime, integration.numberOfSteps)
    ok, stopped = True, 0.0
    turning, response_step = math.inf, math.inf  # the steps rules 5 and 6 allow next
    used, taken = [], 0  # taken: the current solver's stored rows already accepted
    started = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        for index, planned in enumerate(model.segments):
            if planned.knot:  # the input changes there: the response check starts afresh
                response_step = math.inf
            segment = refined(planned, min(turning, response_step))
            state = start_state if index == 0 else (
                mbs.systemData.GetSystemState(configuration=current),
                mbs.systemData.GetODE2Coordinates_tt(configuration=current))
            fresh = solver is None or planned.knot or index == 0
            for attempt in range(4):
                if fresh:
                    restart(segment, state)
                    taken = 0
                solver.it.endTime = segment.end - late
                solver.it.currentStepSize = solver.it.maxStepSize = segment.step
                try:
                    ok = bool(solver.SolveSteps(mbs, settings))
                except exu.SolverError:
                    ok = False
                rate = np.asarray(mbs.GetSensorStoredData(rate_sensor), dtype=float)  # what the checks need
                if rate.ndim != 2:
                    break
                first = taken - 1 if taken else 0  # the segment's rows, its start included
                once = np.concatenate([[True], np.diff(rate[first:, 0]) > late])  # SolveSteps repeats its start
                new = np.arange(first, len(rate))[once]
                if not ok:
                    break
                yaw_rate = rate[new, 3]
                rotation, response = step_excess(
                    segment, bounds, yaw_rate,
                    np.asarray(mbs.GetSensorStoredData(rate_rate_sensor), dtype=float)[new, 3])
                excess = max(rotation, response)
                if excess <= 1.0 or attempt == 3:
                    break
                totals["redone"] += 1
                segment = refined(segment, segment.step / (1.1 * excess))
                fresh = True
            used.append(segment)
            skip = 0 if index == 0 else 1  # its start row is the last segment's end
            if rate.ndim == 2:
                if len(new) > skip:
                    rows.append(new[skip:])
                taken = len(rate)
            if not ok:
                stopped = float(solver.it.currentTime)
                break
            turning = turning_step(yaw_rate, bounds)
            if response > 0.0 and (segment.count > planned.count or math.isfinite(response_step)):
                response_step = segment.step * min(RESPONSE_GROWTH, 0.9 / max(response, 1e-12))
        if solver is not None:
            keep_rows()
            totals["newton"] += int(solver.it.newtonStepsCount)
            totals["jacobians"] += int(solver.it.newtonJacobiCount)
            solver.FinalizeSolver(mbs, settings)
    mbs.systemData.SetSystemState(systemStateList=start_state[0], configuration=initial)
    mbs.systemData.SetODE2Coordinates_tt(coordinates=start_state[1], configuration=initial)
    integration.startTime, integration.endTime, integration.numberOfSteps = planned_time
    solve_time = time.perf_counter() - started
    histories = {}
    for name, parts in accepted.items():
        data = np.concatenate(parts) if parts else np.zeros((0, 2))
        histories.setdefault("time", data[:, 0])
        histories[name] = data[:, 1:]
    info = {
        "solver": "Exudyn GeneralizedAlpha (index 3), modified Newton",
        "user_functions": scenario.simulation.user_functions,
        "exudyn_version": exu.__version__,
        "exudyn_module": getattr(exu, "_compiledModuleName", "exudynCPP"),
        "solver_step_s": max(segment.step for segment in used),
        "output_step_s": scenario.simulation.output_step,
        "solver_steps": max(len(histories["time"]) - 1, 0),
        "sensor_rows": "every solver step (schedule)",
        "step_schedule": scenario.simulation.step_schedule,
        "segments": len(used),
        "segments_solved_again": totals["redone"],
        "smallest_solver_step_s": min(segment.step for segment in used),
        "build_time_s": model.build_time_s,
        "solve_time_s": solve_time,
        "newton_iterations": totals["newton"],
        "jacobian_updates": totals["jacobians"],
    }
    if not ok:
        raise SolverFailure(f"{scenario.name}: the Exudyn solver stopped at t = {stopped:.4g} s "
                            f"of {scenario.simulation.end_time:g} s", histories=histories, info=info)
    return histories, info
