"""Longitudinal force on the body along its heading (pure functions).

``drive``: the study's ACCELERATION_F minus RETARDING_F,

.. math:: F_x = F_{drive} - c_d\\,u\\,|u|

which settles at u = sqrt(F_drive / c_d) (33.65 m/s for 60 kN and 53 N s²/m²).

``constant``: feedback linearisation of the body-frame equation
m (du/dt - r v) = F_x - F_yf sin δ (F_yf the front tyre's lateral force, δ the steer):

.. math:: F_x^{demand} = m\\,\\left(k_u\\,(u_0 - u) - r\\,v\\right) + F_{yf}\\sin\\delta

cancels the centripetal term and the steered tyre's longitudinal pull, leaving
du/dt = k_u (u_0 - u): u stays at u_0 to the solver's tolerance, and k_u only pulls back
numerical drift. This is what the linear theory assumes (constant forward speed).

The force applied is the demand bounded by what the tyres can transmit,

.. math:: F_x = \\min(\\max(F_x^{demand}, -\\mu m g), \\mu m g)

(:func:`traction_limit`).

``ramp``: the same controller and bound, following a reference speed that rises linearly
(:func:`reference_speed`, the slowly increasing speed of ISO 4138's constant-radius and
constant-steer methods),

.. math:: u_0(t) = u_i + \\min(\\dot u_0\\,\\max(t - t_0, 0),\\; u_e - u_i), \\qquad
          F_x^{demand} = m\\,\\left(\\dot u_0(t) + k_u\\,(u_0(t) - u) - r\\,v\\right)
                         + F_{yf}\\sin\\delta

with the ramp's own acceleration u̇_0 fed forward, so that u follows u_0 without the lag
u̇_0/k_u of feedback alone (u_i = ``initial``, u̇_0 = ``ramp_rate``, t_0 = ``ramp_start``,
u_e = ``ramp_end_speed``).

``brake``: the same controller and bound on a reference speed that is held at u_i until
t_b = ``brake_start``, then falls at d = ``deceleration`` down to u_e = ``brake_end_speed``
(the brake step of ISO 7975 braking in a turn and of a straight-line stop):

.. math:: u_0(t) = u_i - \\min(d\\,\\max(t - t_b, 0),\\; u_i - u_e), \\qquad
          \\dot u_0 = -d \\text{ for } t_b < t < t_b + (u_i - u_e)/d

fed forward like the ramp's, so u(t) = u_i - d (t - t_b) while the tyres can transmit m d
(d <= μ g). The braking force acts on the body like every controller force here (no brake
force distribution, no load transfer: the planar model of today).

``lift_off``: the constant-speed controller until t_l = ``lift_off_time``, then no drive
force at all (ISO 9816 power-off in a turn): the car coasts against a constant retarding
force F_c (``coast_force``: engine braking, rolling resistance) and aerodynamic drag,

.. math:: F_x = -F_c - c_a\\,u\\,|u| \\quad (t > t_l)

with c_a = ``coast_drag_coefficient``; the tyres' own drag (the front force's component
F_yf sin δ against the motion) acts through the tyre block, as in every mode.

``table``: the same controller and bound following the speed of a table (t_k, u_k)
(``speed.file``, :mod:`exu_bicycle.parameters.speed_table`), linear between rows and held
outside them, its slope fed forward as the ramp's is:

.. math:: u_0(t) = \\operatorname{interp}(t;\\ t_k, u_k), \\qquad
          \\dot u_0(t) ≈ \\operatorname{interp}(t;\\ \\bar t_k, s_k), \\quad
          s_k = \\frac{u_{k+1} - u_k}{t_{k+1} - t_k}, \\ \\bar t_k = \\frac{t_k + t_{k+1}}{2}

(the feedforward interpolates the segments' slopes between their midpoints: the staircase of
the exact slopes, smoothed over each segment; the feedback k_u takes the rest). The car starts
at ``initial``: set it to the table's first speed. In every controlled mode
(:data:`CONTROLLED_MODES`) the model passes the front tyre's pull F_yf sin δ (the
``front_pull`` argument), so the controller holds it as well.

The tyres are the car's only contact with the road: whatever
drives or brakes it goes through them, and a tyre transmits at most μ times its load
(Coulomb friction: the same μ F_z that is the Magic Formula's peak, :mod:`.tyres`), μ m g
for the whole car (no load transfer here). The model applies F_x to the body directly, not
through the tyres, so nothing else
keeps it physical: unbounded, a spun car - u falling as it slides sideways - got whatever
force held u (tens of kN) and was pushed on to thousands of m/s. The bound uses the
longitudinal force alone; with the lateral force the tyres carry at the same time (the
friction circle) they could transmit less, so it is an upper bound, not a combined-slip
model. On the study's cars at 5° the demand stays below it (tested), so the bound changes
nothing there. ``drive`` is the study's prescribed force and is not bounded, nor is the coasting force of
``lift_off``.
"""
from __future__ import annotations

import math

import numpy as np

from ..mathops import NUMPY
from ..parameters import Scenario, Speed
from ..schema import GRAVITY, tidy

SPEED_GAIN = 20.0
"""k_u [1/s] of the constant-speed controller: a 0.05 s time constant for drift."""

CONTROLLED_MODES = ("constant", "ramp", "brake", "lift_off", "table")
"""The modes in which the bounded speed controller acts (in ``lift_off`` until
``lift_off_time``; ``drive`` is a prescribed force)."""


def traction_limit(scenario: Scenario) -> float:
    """μ m g [N]: the largest longitudinal force the tyres can transmit.

    μ is ``tyres.friction_coefficient``, m the body mass (the axle loads carry the body
    only, as in :func:`exu_bicycle.physics.tyres.axle_load`), g = :data:`~exu_bicycle.schema.GRAVITY`.
    """
    return scenario.tyres.friction_coefficient * scenario.vehicle.mass * GRAVITY


def reference_speed(speed: Speed, t, ops=NUMPY):
    """The speed the controller holds, u_0(t) [m/s]: ``initial`` in modes ``constant`` and
    ``lift_off``; in mode ``ramp`` u_i + min(u̇_0 max(t - t_0, 0), u_e - u_i), in mode
    ``brake`` u_i - min(d max(t - t_b, 0), u_i - u_e) (module docstring).

    >>> from exu_bicycle.parameters import Speed
    >>> ramp = Speed(mode="ramp", initial=10.0, ramp_rate=0.5, ramp_start=2.0, ramp_end_speed=20.0)
    >>> [float(reference_speed(ramp, t)) for t in (0.0, 2.0, 12.0, 22.0, 40.0)]
    [10.0, 10.0, 15.0, 20.0, 20.0]
    >>> brake = Speed(mode="brake", initial=20.0, brake_start=1.0, deceleration=4.0,
    ...               brake_end_speed=2.0)
    >>> [float(reference_speed(brake, t)) for t in (0.0, 1.0, 3.0, 5.5, 9.0)]
    [20.0, 20.0, 12.0, 2.0, 2.0]
    """
    if speed.mode == "brake":
        fall = ops.minimum(speed.deceleration * ops.maximum(t - speed.brake_start, 0.0),
                           speed.initial - speed.brake_end_speed)
        return speed.initial - fall
    if speed.mode == "table":
        return ops.interp(t, speed.times, speed.speeds)
    if speed.mode != "ramp":
        return speed.initial + 0.0 * t
    rise = ops.minimum(speed.ramp_rate * ops.maximum(t - speed.ramp_start, 0.0),
                       speed.ramp_end_speed - speed.initial)
    return speed.initial + rise


def straight_speed(scenario, t: float) -> float:
    """Forward speed u(t) [m/s] of the car running straight from u₀ at t = 0.

    Constant speed: u₀. Drive mode, m du/dt = F − c_d u² (u > 0), the separable Riccati
    equation's solution: with u_b = √(F/c_d), k = c_d u_b / m and T = tanh(k t),

    .. math:: u(t) = u_b \\frac{u_0 + u_b T}{u_b + u_0 T};

    u₀ + F t / m for c_d = 0, u₀ / (1 + c_d u₀ t / m) for F = 0 (coasting).
    """
    speed, mass = scenario.speed, scenario.vehicle.mass
    u0, force, drag = speed.initial, speed.drive_force, speed.drag_coefficient
    if speed.mode != "drive":
        return u0
    if drag == 0.0:
        return u0 + force * t / mass
    if force == 0.0:
        return u0 / (1.0 + drag * u0 * t / mass)
    balance = math.sqrt(force / drag)
    tanh = math.tanh(drag * balance * t / mass)
    return balance * (u0 + balance * tanh) / (balance + u0 * tanh)


def speed_breakpoints(speed: Speed) -> tuple[float, ...]:
    """Times [s] where the reference speed's slope jumps: the ramp's start and end (mode
    ``ramp``), the brake step's start and end (mode ``brake``), the lift-off (mode
    ``lift_off``); none in the other modes. The solver's schedule lands on them as on the
    steer's (:mod:`exu_bicycle.schedule`): the fed-forward acceleration or the force jumps
    there.

    >>> from exu_bicycle.parameters import Speed
    >>> speed_breakpoints(Speed(mode="ramp", initial=10.0, ramp_rate=0.5, ramp_start=2.0,
    ...                         ramp_end_speed=20.0))
    (2.0, 22.0)
    """
    if speed.mode == "brake":
        return (speed.brake_start, speed.brake_end)
    if speed.mode == "lift_off":
        return (speed.lift_off_time,)
    if speed.mode == "table":
        return tuple(speed.times)
    return (speed.ramp_start, speed.ramp_end) if speed.mode == "ramp" else ()


def reference_acceleration(speed: Speed, t, ops=NUMPY):
    """du_0/dt [m/s^2]: ``ramp_rate`` while the ramp rises (t_0 < t < its end),
    -``deceleration`` while the brake step lasts (t_b <= t < its end), else 0; in mode
    ``table`` the segments' slopes interpolated between their midpoints (module docstring)."""
    if speed.mode == "brake":
        # on from t_b itself (t >= t_b): a solver step that starts at the brake instant sees
        # the deceleration at its first stage, as it sees the held speed after t_e
        falling = ops.where(t < speed.brake_end, -speed.deceleration + 0.0 * t, 0.0 * t)
        return ops.where(t < speed.brake_start, 0.0 * t, falling)
    if speed.mode == "table":
        mids, slopes = table_slopes(speed)
        return ops.interp(t, mids, slopes)
    if speed.mode != "ramp":
        return 0.0 * t
    rising = ops.where(t < speed.ramp_end, speed.ramp_rate + 0.0 * t, 0.0 * t)
    return ops.where(t > speed.ramp_start, rising, 0.0 * t)


def table_slopes(speed: Speed) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The speed table's segment midpoints [s] and slopes [m/s^2] (module docstring); one
    segment's slope is held before and after it."""
    t, u = speed.times, speed.speeds
    mids = tuple(0.5 * (t[k] + t[k + 1]) for k in range(len(t) - 1))
    slopes = tuple((u[k + 1] - u[k]) / (t[k + 1] - t[k]) for k in range(len(t) - 1))
    return mids, slopes


def speed_demand(speed: Speed, mass: float, forward_speed, lateral_speed, yaw_rate,
                 front_pull=0.0, t=0.0, ops=NUMPY):
    """The controller's unbounded force m (u̇_0 + k_u (u_0 - u) - r v) + F_yf sin δ [N]
    (u_0 = :func:`reference_speed` at time ``t`` [s]; u̇_0 = 0 in mode ``constant``).

    Parameters as :func:`longitudinal_force`; works on floats, numpy arrays and Exudyn
    symbolic values alike.
    """
    target = reference_speed(speed, t, ops)
    feedforward = reference_acceleration(speed, t, ops)
    return (mass * (feedforward + SPEED_GAIN * (target - forward_speed) - yaw_rate * lateral_speed)
            + front_pull)


def coast_force(speed: Speed, forward_speed, ops=NUMPY):
    """-F_c - c_a u |u| [N]: the force on a car after lift-off (module docstring)."""
    return -speed.coast_force - speed.coast_drag_coefficient * forward_speed * ops.abs(forward_speed)


def longitudinal_force(speed: Speed, mass: float, forward_speed, lateral_speed, yaw_rate,
                       front_pull=0.0, ops=NUMPY, *, force_limit: float, t=0.0):
    """Body-fixed longitudinal force F_x [N] of the speed controller.

    Parameters
    ----------
    speed : Speed
    mass : float
        Body mass m [kg].
    forward_speed, lateral_speed : float
        u, v of the CoG in the body frame [m/s].
    yaw_rate : float
        r [rad/s].
    front_pull : float
        F_yf sin δ [N]: minus the body-x component of the front tyre force (used by
        ``constant`` and ``ramp``).
    ops : namespace, optional
        Math functions (:mod:`exu_bicycle.mathops`).
    force_limit : float
        μ m g [N] (:func:`traction_limit`): the controller's modes (:data:`CONTROLLED_MODES`)
        apply the demand clipped to ±force_limit; ``drive`` and a lifted-off car ignore it.
    t : float
        Time [s] (the reference speed, the lift-off).
    """
    if speed.mode == "drive":
        return speed.drive_force - speed.drag_coefficient * forward_speed * ops.abs(forward_speed)
    if speed.mode in CONTROLLED_MODES:
        demand = speed_demand(speed, mass, forward_speed, lateral_speed, yaw_rate, front_pull, t, ops)
        held = ops.minimum(ops.maximum(demand, -force_limit), force_limit)
        if speed.mode != "lift_off":
            return held
        return ops.where(t < speed.lift_off_time, held, coast_force(speed, forward_speed, ops))
    raise ValueError(f"unknown speed mode {speed.mode!r}")


def force_limit_record(scenario: Scenario, columns: dict) -> dict:
    """When the constant-speed controller's demand first exceeded μ m g (``info`` fields).

    The demand is :func:`speed_demand` at each output sample, from the sampled u, v, r and
    the front tyre force and steer columns - the state the force was computed from.

    Parameters
    ----------
    scenario : Scenario
    columns : dict of str -> numpy.ndarray
        Result columns (:data:`exu_bicycle.result.COLUMNS`).

    Returns
    -------
    dict
        ``speed_force_limit_N`` (μ m g [N]; None in ``drive`` mode, which is not bounded),
        ``speed_force_limited`` (bool: some sample's demand exceeded it) and
        ``speed_force_limit_time_s`` (the first such sample's time [s], to 12 digits; None
        if none).
    """
    if scenario.speed.mode not in CONTROLLED_MODES:
        return {"speed_force_limit_N": None, "speed_force_limited": False,
                "speed_force_limit_time_s": None}
    limit = traction_limit(scenario)
    pull = columns["lateral_force_front_N"] * np.sin(np.radians(columns["steer_deg"]))
    demand = speed_demand(scenario.speed, scenario.vehicle.mass, columns["forward_speed_m_s"],
                          columns["lateral_speed_m_s"], np.radians(columns["yaw_rate_deg_s"]), pull,
                          columns["time_s"])
    acting = (columns["time_s"] < scenario.speed.lift_off_time if scenario.speed.mode == "lift_off"
              else np.ones(len(demand), dtype=bool))
    beyond = np.flatnonzero((np.abs(demand) > limit) & acting)
    return {"speed_force_limit_N": tidy(limit), "speed_force_limited": bool(beyond.size),
            "speed_force_limit_time_s": tidy(float(columns["time_s"][beyond[0]])) if beyond.size else None}
