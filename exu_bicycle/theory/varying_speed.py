"""The linear bicycle at a varying forward speed: the theory of the braking, lift-off and
straight-stop manoeuvres (ISO 7975, ISO 9816).

At a varying speed u(t) the linear bicycle is not time-invariant (its matrices hold 1/u), so
there is no transfer function and no ``lsim``: the theory integrates the same linear lateral
equations with u(t) from the longitudinal equation of the scenario's speed mode. In body
velocities (v, r) (Milliken & Milliken 1995, ch. 5, with u not constant),

.. math::
    F_{yf} = -C_f\\left(\\frac{v + a r}{u} - δ\\right), \\quad
    F_{yr} = -C_r\\,\\frac{v - b r}{u}

    m(\\dot v + u r) = F_{yf} + F_{yr}, \\qquad I_z \\dot r = a F_{yf} - b F_{yr}

    m(\\dot u - r v) = F_x(t, u, v, r) - F_{yf}\\,δ

(small angles: cos δ = 1, sin δ = δ), F_x the speed control's force
(:func:`exu_bicycle.physics.speed_control.longitudinal_force`, with the front pull F_yf δ it
cancels), C_f, C_r the linearised tyres' slopes (:func:`.bicycle.cornering_stiffnesses`).
The outputs are β = v/u and a_y = \\dot v + u r. Integrated with the classical 4th-order
Runge-Kutta method on the theory's grid (:func:`.forced.theory_grid`, at most 2.5 ms: the
local error ~h^5 is far below the output's digits; the step of the yaw mode at 1 m/s,
-C/(m u) ~ -100 1/s, is within RK4's stability bound 2.8/h). No tyre lag.

Quasi-static reading (not used for the numbers): a car slowing slowly stays on its steady
state at each speed, r(t) = u(t) δ / (l + K u(t)^2); for ISO 7975's 1 s after the brake step
the yaw mode's time constants (0.1-0.3 s) are not short enough for that to be exact, hence the
integration.
"""
from __future__ import annotations

import numpy as np

from ..mathops import MATH
from ..parameters import Scenario
from ..physics.speed_control import longitudinal_force, traction_limit
from ..result import Result
from .bicycle import cornering_stiffnesses
from .forced import theory_grid


def _derivatives(scenario: Scenario, stiffness: tuple[float, float], limit: float):
    vehicle, speed = scenario.vehicle, scenario.speed
    m, iz = vehicle.mass, vehicle.yaw_inertia
    a, b = vehicle.cog_to_front_axle, vehicle.cog_to_rear_axle
    cf, cr = stiffness

    def rates(t: float, state: np.ndarray, delta: float):
        v, r, u = state
        front = -cf * ((v + a * r) / u - delta)
        rear = -cr * (v - b * r) / u
        pull = front * delta
        # on floats (MATH: numpy on a scalar costs ~20x), the same numbers: the speed modes of
        # these manoeuvres (brake, lift_off) take only minimum, maximum, where and abs
        fx = float(longitudinal_force(speed, m, u, v, r, pull, MATH, force_limit=limit, t=t))
        return np.array([(front + rear) / m - u * r, (a * front - b * rear) / iz,
                         (fx - pull) / m + r * v]), front, rear
    return rates


def varying_speed_response(scenario: Scenario) -> Result:
    """The linear theory's Result at the speed mode's varying speed (module docstring), the
    same columns as the other theories' (:mod:`.response`)."""
    fine, stride = theory_grid(scenario)
    steer = np.asarray(scenario.steer.steer_angle(fine), dtype=float) + 0.0 * fine
    rates = _derivatives(scenario, cornering_stiffnesses(scenario), traction_limit(scenario))
    state = np.array([0.0, 0.0, scenario.speed.initial])
    states = np.empty((fine.size, 3))
    accel = np.empty(fine.size)
    forces = np.empty((fine.size, 2))
    for i, t in enumerate(fine):
        states[i] = state
        k1, front, rear = rates(t, state, steer[i])
        forces[i] = front, rear
        accel[i] = k1[0] + state[2] * state[1]
        if i + 1 == fine.size:
            break
        h = fine[i + 1] - t
        mid = 0.5 * (steer[i] + steer[i + 1])  # the input between samples, linear
        k2 = rates(t + h / 2, state + h / 2 * k1, mid)[0]
        k3 = rates(t + h / 2, state + h / 2 * k2, mid)[0]
        k4 = rates(t + h, state + h * k3, steer[i + 1])[0]
        state = state + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return Result(columns=_columns(scenario, fine, steer, states, accel, forces, stride),
                  scenario=scenario,
                  info={"source": "linear", "stable": True, "speed_m_s": scenario.speed.initial,
                        "model": "linear 2-DOF bicycle at the speed mode's varying speed "
                                 "(RK4 on the theory grid, no tyre lag)"})


def _columns(scenario, fine, steer, states, accel, forces, stride) -> dict:
    vehicle = scenario.vehicle
    a, b = vehicle.cog_to_front_axle, vehicle.cog_to_rear_axle
    v, r, u = states[:, 0], states[:, 1], states[:, 2]
    heading = np.concatenate([[0.0], np.cumsum(np.diff(fine) * (r[1:] + r[:-1]) / 2.0)])
    beta = v / u
    course = heading + beta
    speed = np.hypot(u, v)

    def integral(values):
        return np.concatenate([[0.0], np.cumsum(np.diff(fine) * (values[1:] + values[:-1]) / 2.0)])

    columns = {
        "time_s": fine,
        "steer_deg": np.degrees(steer),
        "yaw_rate_deg_s": np.degrees(r),
        "speed_m_s": speed,
        "forward_speed_m_s": u,
        "lateral_speed_m_s": v,
        "lateral_acceleration_m_s2": accel,
        "sideslip_deg": np.degrees(beta),
        "x_m": integral(speed * np.cos(course)),
        "y_m": integral(speed * np.sin(course)),
        "heading_deg": np.degrees(heading),
        "slip_angle_front_deg": np.degrees((v + a * r) / u - steer),
        "slip_angle_rear_deg": np.degrees((v - b * r) / u),
        "lateral_force_front_N": forces[:, 0],
        "lateral_force_rear_N": forces[:, 1],
        "steering_wheel_deg": np.degrees(steer) * vehicle.steering_ratio,
    }
    return {name: np.ascontiguousarray(values[::stride]) for name, values in columns.items()}
