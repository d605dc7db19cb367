"""Synthetic logs for the fit's tests: the independent ODE of the car
(:mod:`tests.references.bicycle_ode`) sampled like a logger would sample it.

The ODE is integrated once (DOP853, rtol = atol = 1e-10, the steer's corners as break
points) with dense output and read at a logger's times: a nominal rate (97 Hz, unlike the
model's 100 Hz) with each interval jittered by up to ``jitter`` of it. The lateral acceleration
is the body-frame CoG acceleration a_y = dv/dt + r u, from the ODE's own right-hand side.
Gaussian noise is added per channel (defaults: 0.2 deg/s on the yaw rate, 0.05 m/s^2 on a_y,
the issue's IMU figures); the steer and speed are written without noise.
"""

import numpy as np
from scipy.integrate import solve_ivp

from .bicycle_ode import right_hand_side, steer_input

YAW_NOISE_DEG_S = 0.2
LATERAL_NOISE = 0.05


def logger_times(duration, rate=97.0, jitter=0.3, seed=0):
    """Sample times [s] from 0 to at most ``duration``: steps of (1 + U(-jitter, jitter)) / rate."""
    rng = np.random.default_rng(10_000 + seed)
    steps = (1.0 + rng.uniform(-jitter, jitter, int(duration * rate * 1.5) + 10)) / rate
    times = np.concatenate([[0.0], np.cumsum(steps)])
    return times[times <= duration]


def clean_log(scenario, times):
    """The ODE's channels at ``times``: dict of time_s, steer_deg, forward_speed_m_s,
    yaw_rate_deg_s, lateral_acceleration_m_s2, sideslip_deg (no noise)."""
    delta, corners = steer_input(scenario)
    rhs = right_hand_side(scenario, delta)
    end = float(times[-1])
    breaks = [0.0, *sorted(c for c in set(corners) if 0.0 < c < end), end]
    state = [0.0, 0.0, 0.0, scenario.speed.initial, 0.0, 0.0]
    rows = np.empty((times.size, 6))
    for t0, t1 in zip(breaks[:-1], breaks[1:]):
        sol = solve_ivp(rhs, (t0, t1), state, method="DOP853", rtol=1e-10, atol=1e-10,
                        dense_output=True)
        inside = (times >= t0) & (times <= t1)
        rows[inside] = sol.sol(times[inside]).T
        state = sol.sol(t1)
    u, v, r = rows[:, 3], rows[:, 4], rows[:, 5]
    a_y = np.array([rhs(t, s)[4] for t, s in zip(times, rows)]) + r * u
    return {"time_s": times, "steer_deg": np.degrees([delta(t) for t in times]),
            "forward_speed_m_s": u, "yaw_rate_deg_s": np.degrees(r),
            "lateral_acceleration_m_s2": a_y, "sideslip_deg": np.degrees(np.arctan2(v, u))}


def noisy(columns, seed, yaw_noise=YAW_NOISE_DEG_S, lateral_noise=LATERAL_NOISE):
    """The columns with Gaussian noise on yaw rate and a_y (the sideslip left out)."""
    rng = np.random.default_rng(seed)
    out = {k: v for k, v in columns.items() if k != "sideslip_deg"}
    out["yaw_rate_deg_s"] = columns["yaw_rate_deg_s"] + rng.normal(0, yaw_noise, len(columns["time_s"]))
    out["lateral_acceleration_m_s2"] = (columns["lateral_acceleration_m_s2"]
                                        + rng.normal(0, lateral_noise, len(columns["time_s"])))
    return out


def write_log(path, columns, names=None):
    """A CSV of the columns (renamed by ``names``: column -> logger name)."""
    names = names or {}
    header = [names.get(k, k) for k in columns]
    lines = [",".join(header)]
    for row in zip(*columns.values()):
        lines.append(",".join(repr(float(x)) for x in row))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
