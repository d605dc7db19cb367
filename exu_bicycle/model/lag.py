"""The tyre relaxation lag in the Exudyn model: one massless lag rotor per lagged axle.

An axle with a relaxation length σ > 0 carries one extra coordinate, its lagged slip angle α'
(σ/u dα'/dt + α' = α, :meth:`exu_bicycle.model.forces.AxleLaw.lag_rate`). Exudyn's
first-order items (``NodeGenericODE1`` + ``ObjectGenericODE1``) cannot carry it on the
symbolic (C++) path: their right-hand side sees only its own coordinates and time, and a
symbolic function reading the tyre's velocity from ``mbs`` freezes it when it is recorded.
The coordinate is therefore a mechanical one that the tyre connector sees as an argument:
the yaw φ of a *lag rotor*, a planar rigid body of zero mass and inertia pinned to ground
(``ObjectJointRevolute2D`` at its centre). The tyre's connector
(:func:`exu_bicycle.model.forces.lagged_tyre`) joins the tyre block to the rotor instead of
to ground; its relative rotation φ − ψ_block is α', its relative yaw rate dα'/dt, and its
relative velocity is still the block's own (the pin does not move). It returns F(α') and a
moment M = s (σ dα'/dt − |v_x| (α − α')); the rotor has no inertia, so the implicit solver's
equation for its yaw is M = 0: the lag equation itself, met at every step like the
mechanics (an index-1 first-order equation integrated by the generalized-α scheme; the
rotor's Jacobian term is s σ from the moment's rate). Nothing else acts on the rotor, the
block gets no moment at the solution, and the force is the tyre model at α' for any tyre.

Cost: per lagged axle one body (3 coordinates, 2 of them held by the pin), one joint, and a
connector function of the same size; no item is added on an axle with σ = 0.

The formulation serves any builder that applies an axle's force through a connector with
the block (or body) frame as marker 0: it calls :func:`lag_rotor` for each law with
``states`` and gives the returned marker as the connector's marker 1, with
:func:`exu_bicycle.model.forces.lagged_tyre` as its function.
"""
from __future__ import annotations

import exudyn.itemInterface as items
import numpy as np
from exudyn.rigidBodyUtilities import RigidBodyInertia

from .engine import exu

#: Sensors of a lag rotor (the lagged slip angle is its yaw less the block's):
#: name suffix -> output variable.
ROTOR_SENSORS = {"rotation": exu.OutputVariableType.Rotation,
                 "angular_velocity": exu.OutputVariableType.AngularVelocity}


def lag_rotor(mbs, ground: int) -> tuple[int, int]:
    """Create a lag rotor pinned to ground at the origin; returns (body, rigid marker)."""
    massless = RigidBodyInertia(mass=0.0, inertiaTensor=np.zeros((3, 3)))
    body = mbs.CreateRigidBody(inertia=massless, referencePosition=[0.0, 0.0, 0.0],
                               create2D=True, show=False)
    pin = [mbs.AddMarker(items.MarkerBodyPosition(bodyNumber=number, localPosition=[0.0] * 3))
           for number in (ground, body)]
    mbs.AddObject(items.ObjectJointRevolute2D(markerNumbers=pin))
    return body, mbs.AddMarker(items.MarkerBodyRigid(bodyNumber=body))


def lag_settings(settings) -> None:
    """Solver settings for a model with lag rotors: the generalized-α solver starts from the
    stored accelerations instead of computing them (``computeInitialAccelerations = False``).

    Exudyn computes initial accelerations from the mass matrix, which has a zero row for a
    rotor's yaw (it has no inertia and no constraint): at every restart of a scheduled solve
    (:class:`exu_bicycle.model.scheduled.ScheduledSolve`, which hands the solver the last
    accelerations) that gave a spike in the yaw acceleration, the response check refined the
    steps and the run took 4770 steps instead of 500 (sine_with_dwell.toml, σ = 0.4 m). The
    first solve starts from rest (zero accelerations: exact for the lateral motion at t = 0).
    """
    settings.timeIntegration.generalizedAlpha.computeInitialAccelerations = False


def rotor_sensors(mbs, axle: str, body: int) -> dict[str, int]:
    """Stored sensors of an axle's rotor: ``lag_<axle>_rotation`` [rad], ``lag_<axle>_angular_velocity``
    [rad/s] (:data:`ROTOR_SENSORS`)."""
    return {f"lag_{axle}_{name}": mbs.AddSensor(items.SensorBody(
                bodyNumber=body, storeInternal=True, writeToFile=False, outputVariableType=kind))
            for name, kind in ROTOR_SENSORS.items()}
