"""An independent route to the multibody answer: the planar bicycle as six first-order ODEs.

Written from the equations, not from the package's code: body-frame Newton-Euler for a
rigid body with two massless axles,

    m (du/dt - r v) = F_x - F_yf sin(delta)
    m (dv/dt + r u) = F_yf cos(delta) + F_yr
    I_z dr/dt       = a F_yf cos(delta) - b F_yr
    dx/dt = u cos(psi) - v sin(psi),  dy/dt = u sin(psi) + v cos(psi),  dpsi/dt = r

with each tyre's slip angle taken from the velocity of its axle point in the tyre frame and
its force from one of three tyre laws (``axle_force``), written here from the issue's text:
linear F = -C alpha; the study's printed function F = -(M 15 sin(10 alpha) - 0.95 (10 alpha -
atan(10 alpha))) with M the static axle mass; the Magic Formula F = -D sin(C atan(B alpha -
E (B alpha - atan(B alpha)))) with D = mu m g (b or a)/l and B = C_alpha/(C D).
Only the scenario's numbers are read from the package. The benchmark uses the same
function as "a user's own scipy ODE" (RK45, one call, no break points).
"""
from math import atan, atan2, cos, sin

import numpy as np
from scipy.integrate import solve_ivp


def steer(t, start, duration, angle):
    lam = min(max((t - start) / duration, 0.0), 1.0)
    return angle * lam * lam * (3.0 - 2.0 * lam)


G = 9.81  # m/s^2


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
    raise ValueError(tyr.model)


def solve_reference(scenario, method="DOP853", rtol=1e-10, atol=1e-10, break_points=True):
    """x, y [m], forward speed [m/s] and yaw rate [deg/s] on the scenario's output grid.

    ``break_points`` integrates the steer ramp as its own segment (tight reference).
    """
    veh, spd, st, sim = scenario.vehicle, scenario.speed, scenario.steer, scenario.simulation
    m, iz, a = veh.mass, veh.yaw_inertia, veh.cog_to_front_axle
    b = veh.wheelbase - a
    drive = spd.mode == "drive"

    def rhs(t, s):
        _, _, psi, u, v, r = s
        d = steer(t, st.start, st.duration, st.angle)
        cd, sd = cos(d), sin(d)
        vx_f = u * cd + (v + a * r) * sd
        vy_f = -u * sd + (v + a * r) * cd
        fyf = axle_force(scenario, True, atan2(vy_f, abs(vx_f)))
        fyr = axle_force(scenario, False, atan2(v - b * r, abs(u)))
        if drive:
            fx = spd.drive_force - spd.drag_coefficient * u * abs(u)
        else:  # hold u: whatever force makes du/dt = 0
            fx = -m * r * v + fyf * sd
        return [u * cos(psi) - v * sin(psi), u * sin(psi) + v * cos(psi), r,
                (fx - fyf * sd) / m + r * v,
                (fyf * cd + fyr) / m - r * u,
                (a * fyf * cd - b * fyr) / iz]

    grid = np.arange(sim.sample_count) * sim.output_step
    breaks = [0.0, st.start, st.start + st.duration, sim.end_time] if break_points else [
        0.0, sim.end_time]
    state = [0.0, 0.0, 0.0, spd.initial, 0.0, 0.0]
    out = np.empty((6, grid.size))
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
    return {"time_s": grid, "yaw_rate_deg_s": np.degrees(out[5]), "forward_speed_m_s": out[3],
            "x_m": out[0], "y_m": out[1], "sideslip_deg": np.degrees(np.arctan2(out[4], out[3]))}
