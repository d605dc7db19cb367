"""An independent route to the multibody answer: the planar bicycle as six first-order ODEs.

Written from the equations, not from the package's code: body-frame Newton-Euler for a
rigid body with two axles. u, v, r are the velocity of the reference point O (the body's own
CoG, where the drive force acts) along the body axes and the yaw rate. The tyre blocks may
carry point masses m_t at x = +a (front) and x = -b (rear) on the body axis, rigidly carried by
the body (the front block turns with the steer about its own centre, but a point mass has no
inertia, so its rotation does not matter). With M = m + 2 m_t, the combined CoG at
c = m_t (a - b) / M ahead of O and I_O = I_z + m_t (a^2 + b^2) about O, the acceleration of a
body point at x = p is (du/dt - r v - p r^2, dv/dt + r u + p dr/dt), and summing m a and the
moments p m a_y over the parts gives

    M (du/dt - r v - c r^2)       = F_x - F_yf sin(delta)
    M (dv/dt + r u + c dr/dt)     = F_yf cos(delta) + F_yr
    I_O dr/dt + M c (dv/dt + r u) = a F_yf cos(delta) - b F_yr
    dx/dt = u cos(psi) - v sin(psi),  dy/dt = u sin(psi) + v cos(psi),  dpsi/dt = r

(for m_t = 0: m (du/dt - r v) = ..., m (dv/dt + r u) = ..., I_z dr/dt = ..., and the code
then evaluates exactly the massless expressions). The last two are solved for dv/dt, dr/dt
in ``body_accelerations``. Each tyre's slip angle is taken from the velocity of its axle point
in the tyre frame and its force from one of three tyre laws (``axle_force``), written here
from the issue's text:
linear F = -C alpha; the study's printed function F = -(M 15 sin(10 alpha) - 0.95 (10 alpha -
atan(10 alpha))) with M the static axle mass; the Magic Formula F = -D sin(C atan(B alpha -
E (B alpha - atan(B alpha)))) with D = mu m g (b or a)/l and B = C_alpha/(C D) (m is the
body mass: the axle loads do not include the tyre blocks).
The longitudinal force F_x is the drive law F - c_d u |u|, or at constant speed the force
that makes du/dt = k (u0 - u) in the first equation,
F_x = M (k (u0 - u) - r v - c r^2) + F_yf sin(delta), clipped to +-mu m g: the tyres cannot
transmit more (k = 20 1/s as docs/scenarios.md states). The speed ramp (docs/scenarios.md,
"Speed control") is that controller following u_0(t) = u_i + min(rate max(t - t_r, 0),
u_end - u_i) with du_0/dt fed forward: F_x = M (du_0/dt + k (u_0 - u) - r v - c r^2) +
F_yf sin(delta), clipped the same way. The brake step (mode brake, docs/scenarios.md) is the
same controller on u_0(t) = u_i - min(d max(t - t_b, 0), u_i - u_e) with -d fed forward; mode
lift_off holds u_i until t_l, then F_x = -F_c - c_a u |u|. Every mode with the controller
(constant, ramp, brake, lift_off before t_l, table) adds the front pull F_yf sin(delta).
With relaxation lengths (sigma_f, sigma_r) > 0 (``lags``) each such axle carries one more state,
its lagged slip angle alpha', and the force is the tyre law at alpha' instead of alpha:

    sigma / u_axle * d(alpha')/dt + alpha' = alpha,   u_axle = |v_x| of the axle point,

(the issue's first-order lag), the constant-speed force then cancelling the pull of that force.
Only the scenario's numbers are read from the package. The benchmark uses the same
function as "a user's own scipy ODE" (RK45, one call, no break points).
"""
import functools
import pathlib
from math import atan, atan2, cos, sin

import numpy as np
from scipy.integrate import solve_ivp

from . import combined_axle
from .pacejka_reference import axle_force as tir_axle_force
from .pacejka_reference import coefficients, reference, tyre_side


def steer(t, start, duration, angle):
    """The study's ADAMS STEP cubic, written here from its definition (the step tests' input)."""
    lam = min(max((t - start) / duration, 0.0), 1.0)
    return angle * lam * lam * (3.0 - 2.0 * lam)


def steer_input(scenario):
    """delta(t) [rad] and its break points: the step's cubic as written above; any other
    manoeuvre drives the ODE with the same input the model gets (its own steer function,
    evaluated with scalar math) - the equations of motion stay this file's own."""
    from exu_bicycle.mathops import MATH
    st = scenario.steer
    if st.shape == "step":
        return (lambda t: steer(t, st.start, st.duration, st.angle)), [st.start, st.start + st.duration]
    return (lambda t: float(st.steer_angle(t, MATH))), list(st.breakpoints())


G = 9.81  # m/s^2
SPEED_GAIN = 20.0  # 1/s: the constant-speed mode's du/dt = k (u0 - u) (docs/scenarios.md, "Speed control")


def axle_force(scenario, front, alpha):
    """Lateral force [N] of the front (``front=True``) or rear axle at slip angle alpha [rad]."""
    veh, tyr = scenario.vehicle, scenario.tyres
    a, l = veh.cog_to_front_axle, veh.wheelbase
    mass_on_axle = veh.mass * ((l - a) if front else a) / l
    c = tyr.cornering_stiffness_front if front else tyr.cornering_stiffness_rear
    if tyr.model == "linear":
        return -c * alpha
    if tyr.model == "report":
        return -(mass_on_axle * 15.0 * sin(10.0 * alpha) - 0.95 * (10.0 * alpha - atan(10.0 * alpha)))
    if tyr.model == "magic_formula":
        d = tyr.friction_coefficient * mass_on_axle * G
        shape, e = tyr.shape_factor, tyr.curvature_factor
        bx = c / (shape * d) * alpha
        return -d * sin(shape * atan(bx - e * (bx - atan(bx))))
    if tyr.model == "tir":  # the published equations of the file's coefficients, own reader
        text = pathlib.Path(tyr.tyre("front" if front else "rear").path).read_text(
            encoding="latin-1")
        return tir_axle_force(text, alpha, mass_on_axle * G, veh.tyre_count)
    raise ValueError(tyr.model)


def body_accelerations(m, iz, a, b, tyre_block_mass, u, v, r, fx, fy, n):
    """du/dt, dv/dt, dr/dt of O from the body-frame force (fx, fy) [N] and moment n [N m] about O.

    Solves the module docstring's equations, with point masses ``tyre_block_mass`` [kg] at
    x = +a and x = -b; for a mass of 0 every added term is an exact zero.
    """
    big_m = m + 2.0 * tyre_block_mass
    c = tyre_block_mass * (a - b) / big_m
    i_o = iz + tyre_block_mass * (a * a + b * b)
    k = big_m * c / i_o
    p = fy / big_m - r * u            # = dv/dt + c dr/dt
    q = n / i_o                       # = dr/dt + k (dv/dt + r u)
    r_dot = (q - k * (fy / big_m)) / (1.0 - k * c)
    return fx / big_m + r * v + c * r * r, p - c * r_dot, r_dot


def speed_reference(spd, t):
    """u_0(t) [m/s] and du_0/dt [m/s^2] the speed controller follows (module docstring):
    the initial speed held, the speed ramp, the brake step or a speed table."""
    if spd.mode == "brake":
        fall = spd.deceleration * max(t - spd.brake_start, 0.0)
        if fall >= spd.initial - spd.brake_end_speed:
            return spd.brake_end_speed, 0.0
        return spd.initial - fall, (-spd.deceleration if t >= spd.brake_start else 0.0)
    if spd.mode == "table":  # docs/scenarios.md: linear between rows, slopes between midpoints
        t_k, u_k = np.asarray(spd.times), np.asarray(spd.speeds)
        slopes = np.diff(u_k) / np.diff(t_k)
        return float(np.interp(t, t_k, u_k)), float(np.interp(t, 0.5 * (t_k[1:] + t_k[:-1]), slopes))
    if spd.mode != "ramp":
        return spd.initial, 0.0
    rise = spd.ramp_rate * max(t - spd.ramp_start, 0.0)
    if rise >= spd.ramp_end_speed - spd.initial:
        return spd.ramp_end_speed, 0.0
    return spd.initial + rise, (spd.ramp_rate if t > spd.ramp_start else 0.0)


def right_hand_side(scenario, delta, lags=(0.0, 0.0)):
    """rhs(t, s) of the six ODEs, s = (x, y, psi, u, v, r), for the steer delta(t) [rad]
    (the module docstring's equations); with ``lags`` = (sigma_f, sigma_r) [m], one lagged
    slip angle more per axle with sigma > 0, s = (..., alpha'_f, alpha'_r)."""
    veh, spd = scenario.vehicle, scenario.speed
    m, iz, a = veh.mass, veh.yaw_inertia, veh.cog_to_front_axle
    b = veh.wheelbase - a
    m_t = veh.tyre_block_mass
    big_m, c = m + 2.0 * m_t, m_t * (a - b) / (m + 2.0 * m_t)  # for the constant-speed force
    drive = spd.mode == "drive"
    pulled = spd.mode in ("constant", "ramp", "brake", "lift_off", "table")  # the controller
    traction = scenario.tyres.friction_coefficient * m * G  # mu m g, m the body mass

    lagged = [i for i in (0, 1) if lags[i] > 0.0]

    def rhs(t, s):
        _, _, psi, u, v, r = s[:6]
        d = delta(t)
        cd, sd = cos(d), sin(d)
        vx_f = u * cd + (v + a * r) * sd
        vy_f = -u * sd + (v + a * r) * cd
        slips = [atan2(vy_f, abs(vx_f)), atan2(v - b * r, abs(u))]
        speeds = [abs(vx_f), abs(u)]
        applied = list(slips)
        rates = []
        for k, i in enumerate(lagged):
            applied[i] = s[6 + k]
            rates.append(speeds[i] / lags[i] * (slips[i] - applied[i]))
        fyf = axle_force(scenario, True, applied[0])
        fyr = axle_force(scenario, False, applied[1])
        if drive:
            fx = spd.drive_force - spd.drag_coefficient * u * abs(u)
        elif spd.mode == "lift_off" and t >= spd.lift_off_time:
            fx = -spd.coast_force - spd.coast_drag_coefficient * u * abs(u)
        else:  # hold u: the force that makes du/dt = k (u0 - u), within what friction allows
            target, rate = speed_reference(spd, t)
            fx = (big_m * (rate + SPEED_GAIN * (target - u) - r * v - c * r * r)
                  + (fyf * sd if pulled else 0.0))
            fx = min(max(fx, -traction), traction)
        u_dot, v_dot, r_dot = body_accelerations(m, iz, a, b, m_t, u, v, r, fx - fyf * sd,
                                                 fyf * cd + fyr, a * fyf * cd - b * fyr)
        return [u * cos(psi) - v * sin(psi), u * sin(psi) + v * cos(psi), r, u_dot, v_dot, r_dot,
                *rates]
    return rhs


LOAD_SENSITIVITY = -0.15  # k of the Magic Formula wheel's load-sensitivity law (below)
ELLIPSE_EPSILON = 0.05  # the friction ellipse's smoothing (below)


def loaded(scenario):
    """Whether the car has load transfer (CoG height h > 0) or a driven axle."""
    veh = scenario.vehicle
    return veh.cog_height > 0.0 or veh.driven_axle != "body"


def wheel_loads(veh, ax, ay):
    """(front left, front right, rear left, rear right) [N] at the CoG accelerations a_x, a_y
    (body frame): Milliken & Milliken ch. 18, quasi-static, written here from the equations.
    Front load m g b / l - m a_x h / l, clipped to [0, m g]; per axle the lateral transfer
    dF = m a_y / t (h_rc l_other / l + (h - h_r) K_share), h_r the roll axis under the CoG;
    left = clip(F_axle / 2 - dF, 0, F_axle), right = F_axle - left."""
    m, l, a, h = veh.mass, veh.wheelbase, veh.cog_to_front_axle, veh.cog_height
    b, weight = l - a, veh.mass * G
    front = min(max(weight * b / l - m * ax * h / l, 0.0), weight)
    rear = weight - front
    if h == 0.0:
        transfer = (0.0, 0.0)
    else:
        hf, hr_ = veh.roll_centre_height_front, veh.roll_centre_height_rear
        h_axis = hf + (hr_ - hf) * a / l
        share = veh.roll_stiffness_front_share
        transfer = (m * ay / veh.track_front * (hf * b / l + (h - h_axis) * share),
                    m * ay / veh.track_rear * (hr_ * a / l + (h - h_axis) * (1.0 - share)))
    out = []
    for load, dfz in zip((front, rear), transfer):
        left = min(max(0.5 * load - dfz, 0.0), load)
        out += [left, load - left]
    return out


@functools.cache
def _file(path):
    """The test's own reading of a .tir file: (coefficients, its side)."""
    text = pathlib.Path(path).read_text(encoding="latin-1")
    return coefficients(text), tyre_side(text)


def loaded_axle_force(scenario, front, alpha, left, right):
    """Pure-slip lateral force [N] of an axle whose tyres carry ``left``, ``right`` [N]:
    tir: the file's tyres at their loads (the right ones mirrored), continuous to 0 below
    1e-3 F'_z0; Magic Formula: per wheel D_w = mu (1 + k dfz) F_z, C_w = (C/2)(1 + k dfz)
    F_z / F_z0 (same B), dfz = F_z / F_z0 - 1, F_z0 half the static axle load; linear and the
    study's function: no load sensitivity (the static axle law)."""
    veh, tyr = scenario.vehicle, scenario.tyres
    if tyr.model == "magic_formula":
        l, a = veh.wheelbase, veh.cog_to_front_axle
        nominal = 0.5 * veh.mass * G * ((l - a) if front else a) / l
        c = tyr.cornering_stiffness_front if front else tyr.cornering_stiffness_rear
        total = 0.0
        for fz in (left, right):
            scale = 1.0 + LOAD_SENSITIVITY * (fz / nominal - 1.0)
            d = tyr.friction_coefficient * scale * fz
            bx = 0.5 * c * scale * fz / nominal / (tyr.shape_factor * d) * alpha
            total += -d * sin(tyr.shape_factor * atan(bx - tyr.curvature_factor
                                                      * (bx - atan(bx))))
        return total
    if tyr.model == "tir":
        p, side = _file(tyr.tyre("front" if front else "rear").path)
        floor = 1e-3 * p["FNOMIN"] * p.get("LFZO", 1.0)

        def tyre(fz, own):
            f = float(reference(p, alpha, max(fz, floor))[0]) if own else \
                -float(reference(p, -alpha, max(fz, floor))[0])
            return f * min(fz / floor, 1.0)
        n = veh.tyre_count
        if n == 1:
            return tyre(left + right, side == "left")
        nl, nr = (n + 1) // 2, n // 2
        return nl * tyre(left / nl, side == "left") + nr * tyre(right / nr, side == "right")
    return axle_force(scenario, front, alpha)


def longitudinal_friction(scenario, front):
    """mu_x of an axle: the tyres' friction coefficient, or for a file (PDX1 + PDX2 dfz) LMUX
    (PAC2002 (4.E13)) at the static wheel load ((PDY1 + PDY2 dfz) LMUY without PDX1)."""
    p, dfz = _static_wheel(scenario, front)
    if p is None:
        return scenario.tyres.friction_coefficient
    if "PDX1" in p:
        return abs((p["PDX1"] + p.get("PDX2", 0.0) * dfz) * p.get("LMUX", 1.0))
    return abs((p["PDY1"] + p["PDY2"] * dfz) * p.get("LMUY", 1.0))


def _static_wheel(scenario, front):
    """(the axle's file coefficients, dfz at its static wheel load), (None, None) without a
    file."""
    veh, tyr = scenario.vehicle, scenario.tyres
    if tyr.model != "tir":
        return None, None
    p, _ = _file(tyr.tyre("front" if front else "rear").path)
    l, a = veh.wheelbase, veh.cog_to_front_axle
    fz = veh.mass * G * ((l - a) if front else a) / l / veh.tyre_count
    fz0 = p["FNOMIN"] * p.get("LFZO", 1.0)
    return p, (fz - fz0) / fz0


def _root(w):
    """sqrt(w) smoothed as (sqrt(w + e^2) - e) / (sqrt(1 + e^2) - e), e = 0.05."""
    e = ELLIPSE_EPSILON
    return ((w + e * e) ** 0.5 - e) / ((1.0 + e * e) ** 0.5 - e)


def combined(fy0, demand, fz, mu, mu_y):
    """(F_x, F_y) of an axle asked F_x = ``demand``: the friction ellipse
    (F_x / mu F_z)^2 + (F_y / mu_y F_z)^2 <= 1 leaves |F_x| <= mu F_z sqrt(1 - s^2) beside the
    pure-slip F_y0, s = min(|F_y0| / (mu_y F_z), 1) (a sliding tyre has nothing left), and F_x
    then takes F_y = F_y0 sqrt(1 - (F_x / mu F_z)^2); both roots smoothed (``_root``), F_z
    floored at 1 N."""
    fz = max(fz, 1.0)
    s = min(abs(fy0) / (mu_y * fz), 1.0)
    limit = mu * fz * _root(1.0 - s * s)
    fx = min(max(demand, -limit), limit)
    return fx, fy0 * _root(1.0 - (fx / (mu * fz)) ** 2)


def lateral_friction(scenario, front):
    """mu_y of an axle: the tyres' friction coefficient, or for a file |(PDY1 + PDY2 dfz) LMUY|
    (PAC2002 (4.E23)) at the static wheel load."""
    p, dfz = _static_wheel(scenario, front)
    if p is None:
        return scenario.tyres.friction_coefficient
    return abs((p["PDY1"] + p["PDY2"] * dfz) * p.get("LMUY", 1.0))


def _combined_file(scenario, front):
    """(coefficients, side) of the axle's file if it has its own combined slip
    (``combined_axle.has_combined``), else None (the friction ellipse)."""
    if scenario.tyres.model != "tir":
        return None
    p, side = _file(scenario.tyres.tyre("front" if front else "rear").path)
    return (p, side) if combined_axle.has_combined(p) else None


def loaded_right_hand_side(scenario, delta, lags=(0.0, 0.0)):
    """rhs(t, s), s = (x, y, psi, u, v, r, a~_x, a~_y, then the lagged slip angle of each axle
    with a relaxation length sigma = ``lags`` > 0: sigma / |v_x| dalpha'/dt + alpha' = alpha,
    the axle's pure-slip force at alpha'): the bicycle with load transfer and the
    driven axle's combined slip (massless tyre blocks), the loads at the lagged accelerations
    tau da~/dt + a~ = a, a = (F_x, F_y) / m the body-frame force over the mass. The speed
    controller's force (held speed: m (du_0/dt + k (u_0 - u) - r v) + F_y0f sin(delta), the
    pure-slip front pull; clipped to +-mu m g) goes to the driven axle (all: shared by axle
    load; a braking force: front share beta), each axle's (F_x, F_y) from ``combined`` (the
    drive bounded by what the ellipse leaves beside F_y0), or for a file with its own combined
    slip from ``combined_axle.axle`` (the slip ratio of each tyre by brentq); a front F_x acts
    along the front wheel."""
    veh, spd = scenario.vehicle, scenario.speed
    m, iz, a = veh.mass, veh.yaw_inertia, veh.cog_to_front_axle
    b, tau = veh.wheelbase - a, veh.load_transfer_time_constant
    traction = scenario.tyres.friction_coefficient * m * G
    mu = (longitudinal_friction(scenario, True), longitudinal_friction(scenario, False))
    mu_y = (lateral_friction(scenario, True), lateral_friction(scenario, False))
    files = (_combined_file(scenario, True), _combined_file(scenario, False))

    def axle_pair(front, alpha, fy0, demand, left, right):
        """(F_x, F_y) of an axle: the file's own combined slip where it has it
        (``combined_axle``), else the friction ellipse (``combined``)."""
        k = 0 if front else 1
        if files[k] is None:
            return combined(fy0, demand, left + right, mu[k], mu_y[k])
        p, side = files[k]
        static = m * G * (b if front else a) / veh.wheelbase / veh.tyre_count
        return combined_axle.axle(p, side, alpha, demand, left, right, veh.tyre_count, static)

    lagged = [k for k, length in enumerate(lags) if length > 0.0]

    def rhs(t, s):
        _, _, psi, u, v, r, ax_lag, ay_lag = s[:8]
        d = delta(t)
        cd, sd = cos(d), sin(d)
        fl, fr, rl, rr = wheel_loads(veh, ax_lag, ay_lag)
        vx_f, vy_f = u * cd + (v + a * r) * sd, -u * sd + (v + a * r) * cd
        slips = [atan2(vy_f, abs(vx_f)), atan2(v - b * r, abs(u))]
        rolling, follows = [abs(vx_f), abs(u)], list(slips)
        for j, k in enumerate(lagged):
            follows[k] = s[8 + j]
        fy0f = loaded_axle_force(scenario, True, follows[0], fl, fr)
        fy0r = loaded_axle_force(scenario, False, follows[1], rl, rr)
        if spd.mode == "drive":
            fx = spd.drive_force - spd.drag_coefficient * u * abs(u)
        else:
            target, rate = speed_reference(spd, t)
            fx = m * (rate + SPEED_GAIN * (target - u) - r * v) + fy0f * sd
            fx = min(max(fx, -traction), traction)
        body, front_share = 0.0, 0.0
        drive, brake = max(fx, 0.0), min(fx, 0.0)
        if veh.driven_axle == "body":
            body, drive, brake = fx, 0.0, 0.0
        elif veh.driven_axle == "front":
            front_share = 1.0
        elif veh.driven_axle == "all":
            front_share = (fl + fr) / (m * G)
        beta = veh.brake_front_share
        fxf, fyf = axle_pair(True, follows[0], fy0f,
                             front_share * drive + beta * brake, fl, fr)
        fxr, fyr = axle_pair(False, follows[1], fy0r,
                             (1.0 - front_share) * drive + (1.0 - beta) * brake, rl, rr)
        side_f = fxf * sd + fyf * cd
        force_x, force_y = body + fxf * cd - fyf * sd + fxr, side_f + fyr
        u_dot, v_dot, r_dot = body_accelerations(m, iz, a, b, 0.0, u, v, r, force_x, force_y,
                                                 a * side_f - b * fyr)
        return [u * cos(psi) - v * sin(psi), u * sin(psi) + v * cos(psi), r, u_dot, v_dot,
                r_dot, (force_x / m - ax_lag) / tau, (force_y / m - ay_lag) / tau,
                *(rolling[k] / lags[k] * (slips[k] - s[8 + j]) for j, k in enumerate(lagged))]
    return rhs


def solve_reference(scenario, method="DOP853", rtol=1e-10, atol=1e-10, break_points=True,
                    lags=(0.0, 0.0)):
    """x, y [m], forward speed [m/s] and yaw rate [deg/s] on the scenario's output grid
    (with ``lags`` = (sigma_f, sigma_r) [m] > 0 the tyre lag, and the lagged slip angles
    ``lagged_slip_front_deg`` / ``lagged_slip_rear_deg`` of the lagged axles).

    ``break_points`` integrates the steer ramp as its own segment (tight reference). The tyre
    blocks carry the scenario's ``vehicle.tyre_block_mass`` (0 for every study file).
    """
    spd, sim = scenario.speed, scenario.simulation
    delta, corners = steer_input(scenario)
    if spd.mode == "ramp":  # the speed ramp's corners: du_0/dt jumps
        corners = [*corners, spd.ramp_start,
                   spd.ramp_start + (spd.ramp_end_speed - spd.initial) / spd.ramp_rate]
    if spd.mode == "brake":  # the brake step's corners
        corners = [*corners, spd.brake_start,
                   spd.brake_start + (spd.initial - spd.brake_end_speed) / spd.deceleration]
    if spd.mode == "lift_off":  # the drive force jumps
        corners = [*corners, spd.lift_off_time]
    if spd.mode == "table":  # the table's rows: its slope changes there
        corners = [*corners, *spd.times]
    rhs = right_hand_side(scenario, delta, lags)
    lagged = [axle for axle, length in zip(("front", "rear"), lags) if length > 0.0]
    if loaded(scenario):  # the loads' two lagged accelerations, then the lagged slips
        rhs = loaded_right_hand_side(scenario, delta, lags)
        lagged = ["a_x", "a_y", *lagged]

    grid = np.arange(sim.sample_count) * sim.output_step
    inside_run = sorted({c for c in corners if 0.0 < c < sim.end_time})
    breaks = [0.0, *inside_run, sim.end_time] if break_points else [0.0, sim.end_time]
    state = [0.0, 0.0, 0.0, spd.initial, 0.0, 0.0] + [0.0] * len(lagged)
    out = np.empty((6 + len(lagged), grid.size))
    for t0, t1 in zip(breaks[:-1], breaks[1:]):
        if t1 <= t0:
            continue
        last = t1 == breaks[-1]
        inside = (grid >= t0) & ((grid <= t1) if last else (grid < t1))
        sol = solve_ivp(rhs, (t0, t1), state, method=method, rtol=rtol, atol=atol,
                        t_eval=grid[inside], dense_output=not last)
        assert sol.success, sol.message
        out[:, inside] = sol.y
        if not last:
            state = sol.sol(t1)
    result = {"time_s": grid, "yaw_rate_deg_s": np.degrees(out[5]), "forward_speed_m_s": out[3],
              "x_m": out[0], "y_m": out[1], "sideslip_deg": np.degrees(np.arctan2(out[4], out[3]))}
    for k, axle in enumerate(lagged):
        if axle.startswith("a_"):
            result[f"lagged_{axle}_m_s2"] = out[6 + k]
        else:
            result[f"lagged_slip_{axle}_deg"] = np.degrees(out[6 + k])
    return result


def solve_driven_reference(scenario):
    """The yaw rate [deg/s] and forward speed [m/s] on the output grid of a closed-loop run
    (a driver, ``steer.shape`` path or lane_change), the ODEs above integrated step by step.

    The driver (the package's ``physics.driver.steer_command``: the input, as ``steer_input``
    takes the package's steer functions) is sampled as the model samples it: once per solver
    step h = ``simulation.solver_step``, from the state at the step's start, its command held
    over the step (a zero-order hold); each step is one DOP853 solve at rtol = atol = 1e-10.
    """
    from exu_bicycle.physics.driver import DriverMemory, steer_command
    sim = scenario.simulation
    h = sim.solver_step
    path = scenario.steer.reference_path(scenario)
    command, memory = [0.0], DriverMemory()
    rhs = right_hand_side(scenario, lambda t: command[0])
    state = np.array([0.0, 0.0, 0.0, scenario.speed.initial, 0.0, 0.0])
    rows = [state]
    for k in range(int(round(sim.end_time / h))):
        x, y, psi, u = state[:4]
        command[0], memory = steer_command(scenario.driver, scenario.vehicle.wheelbase, path,
                                           x, y, psi, u, memory, h)
        sol = solve_ivp(rhs, (k * h, (k + 1) * h), state, method="DOP853", rtol=1e-10, atol=1e-10)
        assert sol.success, sol.message
        state = sol.y[:, -1]
        rows.append(state)
    every = int(round(sim.output_step / h))
    out = np.array(rows)[::every].T
    return {"time_s": np.arange(out.shape[1]) * sim.output_step,
            "yaw_rate_deg_s": np.degrees(out[5]), "forward_speed_m_s": out[3]}
