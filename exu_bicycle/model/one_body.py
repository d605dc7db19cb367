"""The one-body formulation (``simulation.formulation = "one_body"``): the three-block bicycle's
exact reduction for massless tyre blocks, one planar rigid body, explicit RK4. With
:mod:`.build`, the only module that creates Exudyn items.

The tyre blocks of :mod:`.build` have no mass (``vehicle.tyre_block_mass`` = 0) and sit on
joints at the axles: each passes its tyre's force to the body at its axle, the front one
turned by δ, and the joints add nothing else. So the three-block equations are exactly those
of the body alone (``ObjectRigidBody2D`` at the CoG, mass m, yaw inertia I_z) with the tyre
forces applied at the axles (:func:`exu_bicycle.model.forces.body_forces`, every force in one
zero-stiffness ``ObjectConnectorRigidBodySpringDamper`` from a marker at the front axle to
ground). The axle force laws come from the same seam
(:func:`exu_bicycle.model.forces.axle_laws`). Without constraints the equations are ODEs,
m u̇ = ..., and Exudyn's explicit solvers run them: classical RK4
(``DynamicSolverType.RK44``) on the step schedule (:mod:`exu_bicycle.schedule`, the segments
landing on every breakpoint of δ(t), where RK4 is 4th order inside each segment; two bounds of
its own, :data:`SPEED_STEP` and :data:`ROTATION_STEP`), through
:class:`exu_bicycle.model.scheduled.ScheduledSolve` with the explicit solver. The sensors are
:data:`exu_bicycle.model.build.KINEMATICS` every solver step, so the output columns (tyre
blocks' velocities from the joints' kinematics) are those of the three-block model
(:func:`exu_bicycle.simulate.kinematics_on_grid`).

A closed-loop steer (a driver) runs its pre-step function before every RK4 step as before
every implicit step; its run takes the fixed step ``simulation.solver_step`` (the driver's
sample time), and a sensor records the command.
"""
from __future__ import annotations

import time
from collections.abc import Callable

import exudyn.itemInterface as items
import numpy as np
from exudyn.rigidBodyUtilities import RigidBodyInertia

from ..mathops import MATH, NUMPY
from ..parameters import Scenario
from ..physics.speed_control import SPEED_GAIN
from ..schedule import ROTATION_STEP as SCHEDULE_ROTATION_STEP
from ..schedule import Bounds, refined, response_bounds, step_schedule, time_scales
from .build import KINEMATICS, Model, _sensors, attach
from .driver import DriverCommand, closed_loop, driver_pre_step
from .engine import exu
from .forces import SYMBOLIC, axle_laws, body_forces
from .graphics import part_graphics
from .settings import solver_settings

SPEED_STEP = 1.0
"""h·k_u of a one-body step at controlled speed (``speed.mode`` constant or ramp): RK4 follows
the speed controller's mode -k_u (k_u = :data:`exu_bicycle.physics.speed_control.SPEED_GAIN`)
to (h k_u)^5 / 120 a step; the implicit schedule's 0.1 s steps (h k_u = 2) left the ramp
scenario's speed 0.01 m/s and its yaw rate 0.005 deg/s off the independent ODE."""

ROTATION_STEP = 1.5 * SCHEDULE_ROTATION_STEP
"""h·|r|^(3/2) [s (rad/s)^(3/2)] of a one-body step (the schedule's rule 5, 0.0825 instead of
the implicit solver's 0.055: RK4's error from the turning velocities is of higher order).
Measured against the independent ODE (max yaw-rate error, steps of a 7 s run): critical
1.0e-4 °/s, 190 steps at 0.055; 6.0e-4, 151 at 0.0825; 1.7e-3, 137 at 0.11; over 7.6e-6, 354;
3.9e-5, 260; 1.3e-4, 217; baseline 1.3e-4 (200 steps) at 0.0825."""

UNBOUNDED = Bounds(rotation=float("inf"), response=None)
"""A driver's run keeps its fixed step (the driver's sample time): no response check."""


DERIVED = ("body_acceleration", "body_angular_acceleration")
"""The sensors of :data:`exu_bicycle.model.build.KINEMATICS` an open-loop one-body run does
not record: :func:`body_accelerations` computes them from the recorded states."""


def build_one_body(scenario: Scenario, graphics: bool = False) -> Model:
    """Create and assemble the one-body bicycle for a scenario (module docstring).

    Parameters
    ----------
    scenario : Scenario
    graphics : bool
        Give the body and ground Exudyn graphics
        (:func:`exu_bicycle.model.graphics.part_graphics`).

    Returns
    -------
    Model
        ``formulation`` "one_body", ``scheduled`` True (the sensors write
        :data:`exu_bicycle.model.build.KINEMATICS` every solver step), ``parts`` the body.
    """
    started = time.perf_counter()
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    vehicle = scenario.vehicle
    shapes = part_graphics(scenario) if graphics else {}
    drawn = {"graphicsDataList": shapes["body"], "show": True} if shapes else {"show": False}
    inertia = RigidBodyInertia(mass=vehicle.mass, inertiaTensor=vehicle.yaw_inertia * np.eye(3))
    body = mbs.CreateRigidBody(inertia=inertia, referencePosition=[0.0, 0.0, 0.0],
                               initialVelocity=[scenario.speed.initial, 0.0, 0.0],
                               create2D=True, **drawn)
    ground = mbs.CreateGround(**({"graphicsDataList": shapes["ground"]} if shapes else {}))
    laws = axle_laws(scenario)
    extra = {axle: law.states for axle, law in laws.items() if law.states}
    if extra:
        raise NotImplementedError(
            f"axle force laws with their own states are not built yet: {extra}")
    driven = closed_loop(scenario)
    symbolic = scenario.simulation.user_functions == "symbolic"
    command = DriverCommand(symbolic) if driven else None
    item = _forces_connector(mbs, body, ground, vehicle.cog_to_front_axle)
    forces = body_forces(scenario, laws, SYMBOLIC if symbolic else MATH, command)
    kept = [attach(mbs, item, "springForceTorqueUserFunction", forces, symbolic)]

    segments, bounds = _schedule(scenario, driven)
    parts = {"body": body}
    # an open-loop run's accelerations from its states (body_accelerations), not from RK4's
    # end-of-step evaluation of the forces (a fifth a step: 15 % of the solve's instructions)
    recorded = KINEMATICS if driven else {k: v for k, v in KINEMATICS.items() if k not in DERIVED}
    sensors = _sensors(mbs, parts, recorded)
    if driven:
        kept.append(driver_pre_step(mbs, scenario, body, command))
        kept.append(_command_sensor(command))
        sensors["steer"] = mbs.AddSensor(items.SensorUserFunction(
            sensorNumbers=[sensors["body_position"]], factors=[0.0], storeInternal=True,
            writeToFile=False, sensorUserFunction=kept[-1]))
    mbs.Assemble()
    return Model(scenario=scenario, system=system, mbs=mbs, settings=_settings(scenario, driven),
                 parts=parts, sensors=sensors, build_time_s=time.perf_counter() - started,
                 user_functions=kept, segments=segments, scheduled=True, bounds=bounds,
                 formulation="one_body",
                 derived=None if driven else body_accelerations(scenario, laws))


def body_accelerations(scenario: Scenario, laws) -> Callable[[dict], dict]:
    """The body's accelerations at the recorded rows, from their states: the function
    ``accelerations(histories)`` -> :data:`DERIVED` as (n, 3) arrays.

    The force function of the model (:func:`exu_bicycle.model.forces.body_forces`) on numpy
    arrays, at each row's time t and state: u, v = R(ψ)ᵀ (ẋ, ẏ), r, the front axle's
    v + a r as the connector sees it. Newton-Euler of the planar body, the forces (F_x, F_y)
    and the moment M_z about the front axle in the body frame:

    .. math:: (\\ddot x, \\ddot y) = R(\\psi) (F_x, F_y) / m, \\qquad
              \\dot r = (M_z + a F_y) / I_z

    (the moment about the CoG). These are the accelerations Exudyn's RK4 computes at the end
    of each step with one more evaluation of the forces, to rounding (tests/test_one_body.py);
    a closed-loop run, whose steer is the driver's command, records Exudyn's.
    """
    vehicle = scenario.vehicle
    mass, inertia, a = vehicle.mass, vehicle.yaw_inertia, vehicle.cog_to_front_axle
    forces = body_forces(scenario, laws, NUMPY)

    def accelerations(histories: dict) -> dict:
        t = np.asarray(histories["time"], dtype=float)
        if t.size == 0:
            return {name: np.zeros((0, 3)) for name in DERIVED}
        heading = histories["body_rotation"][:, -1]
        velocity, r = histories["body_velocity"], histories["body_angular_velocity"][:, -1]
        c, s = np.cos(heading), np.sin(heading)
        u, v = c * velocity[:, 0] + s * velocity[:, 1], -s * velocity[:, 0] + c * velocity[:, 1]
        zero = np.zeros_like(t)
        fx, fy, _, _, _, mz = (zero + f for f in forces(
            None, t, 0, None, None, [-u, -(v + a * r), zero], [zero, zero, -r],
            None, None, None, None, None))
        return {"body_acceleration": np.column_stack([(c * fx - s * fy) / mass,
                                                      (s * fx + c * fy) / mass, zero]),
                "body_angular_acceleration": np.column_stack([zero, zero,
                                                              (mz + a * fy) / inertia])}
    return accelerations


def _settings(scenario: Scenario, driven: bool):
    """The solver settings of :func:`exu_bicycle.model.settings.solver_settings` with Exudyn's
    explicit RK4, the sensors every solver step, and the accelerations at the end of each step
    only for a driver's run (an open-loop one derives them, :func:`body_accelerations`)."""
    settings = solver_settings(scenario)
    settings.timeIntegration.solverType = exu.DynamicSolverType.RK44
    settings.solution.sensors.writePeriod = 0.0
    settings.timeIntegration.explicit.computeEndOfStepAccelerations = driven
    return settings


def _forces_connector(mbs, body: int, ground: int, front_axle: float) -> int:
    """The zero-stiffness connector that carries every force: from a marker on the body at its
    front axle (x = ``front_axle`` [m]; :func:`exu_bicycle.model.forces.body_forces` then holds
    the front tyre's force twice a call instead of three times) to ground."""
    frames = [mbs.AddMarker(items.MarkerBodyRigid(bodyNumber=body,
                                                  localPosition=[front_axle, 0.0, 0.0])),
              mbs.AddMarker(items.MarkerBodyRigid(bodyNumber=ground))]
    zero = np.zeros((6, 6))
    return mbs.AddObject(items.ObjectConnectorRigidBodySpringDamper(
        markerNumbers=frames, stiffness=zero, damping=zero))


def _schedule(scenario: Scenario, driven: bool):
    """The one-body solve's segments and bounds: the step schedule's segments (the fixed step
    for a driver), refined to :data:`SPEED_STEP` / k_u where the speed controller acts, and
    the rotation bound :data:`ROTATION_STEP` of RK4 (no bounds with a driver)."""
    if driven:
        return step_schedule(scenario, None), UNBOUNDED
    planned = scenario.simulation.step_schedule != "fixed"
    scales = time_scales(scenario) if planned else None
    segments = step_schedule(scenario, scales)
    if scenario.speed.mode in ("constant", "ramp"):
        segments = tuple(refined(segment, SPEED_STEP / SPEED_GAIN) for segment in segments)
    return segments, Bounds(rotation=ROTATION_STEP,
                            response=response_bounds(scenario, scales).response)


def _command_sensor(command: DriverCommand):
    """A sensor user function that reads the driver's command (the steer it applied)."""
    def steer(mbs, t, sensorNumbers, factors, configuration):
        return [command.value]
    return steer
