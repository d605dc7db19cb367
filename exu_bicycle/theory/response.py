"""The theory's :class:`~exu_bicycle.result.Result`: the multibody Result's columns from the
linear bicycle's sideslip, yaw rate, lateral acceleration and steer histories (for the closed
form of :mod:`.step` and the forced response of :mod:`.forced` alike).
"""
from __future__ import annotations

import numpy as np

from ..parameters import Scenario
from ..result import Result
from .bicycle import cornering_stiffnesses, lagged, theory_stable, yaw_equation


def finish_linear(scenario: Scenario, v: float, time: np.ndarray, response: dict,
                  model: str) -> Result:
    """A theory Result from β, r, a_y and δ histories: the other columns, the stability record,
    and NaN from the first sample where an unstable car's response leaves the float range."""
    with np.errstate(over="ignore", invalid="ignore"):  # unstable cars overflow: NaN'd below
        columns = _linear_columns(scenario, v, time, response)
    eq = yaw_equation(scenario, v)
    stable = theory_stable(scenario, v)
    info = {"source": "linear", "model": model, "speed_m_s": v, "stable": stable}
    if lagged(scenario):
        info["model"] = model.replace("2-DOF bicycle", "2-DOF bicycle with tyre lag")
        if not stable:
            info["warning"] = (f"unstable: the bicycle with tyre lag has an eigenvalue in the "
                               f"right half-plane at {v:g} m/s, the response diverges")
    elif not stable:
        info["warning"] = (f"unstable: k = {eq.stiffness:.4g} N m, c = {eq.damping:.4g} N m s; "
                           f"{v:g} m/s is past the car's critical speed, the response diverges")
    finite = np.isfinite(np.column_stack(list(columns.values()))).all(axis=1)
    if not finite.all():  # an unstable car's response leaves the float range
        first = int(np.argmin(finite))
        for name, values in columns.items():
            if name != "time_s":
                values[first:] = np.nan
        info["warning"] = (info.get("warning", "") + f"; the response leaves the float range at "
                           f"t = {time[first]:g} s: later samples are NaN").lstrip("; ")
    return Result(columns=columns, scenario=scenario, info=info)


def _integral(values: np.ndarray, time: np.ndarray) -> np.ndarray:
    """The running trapezoidal integral from 0, ∫₀ᵗ f dt at every sample: the formula of
    ``scipy.integrate.cumulative_trapezoid(values, time, initial=0)``, the same numbers, without
    importing scipy.integrate (~1 s, with scipy.optimize and scipy.sparse) in every sweep point."""
    return np.concatenate([[0.0], np.cumsum(np.diff(time) * (values[1:] + values[:-1]) / 2.0)])


def _linear_columns(scenario: Scenario, v: float, time: np.ndarray, response: dict) -> dict:
    beta, r, steer = response["sideslip"], response["yaw_rate"], response["steer"]
    a, b = scenario.vehicle.cog_to_front_axle, scenario.vehicle.cog_to_rear_axle
    heading = _integral(r, time)
    course = heading + beta
    alpha_front, alpha_rear = beta + a * r / v - steer, beta - b * r / v
    stiffness_front, stiffness_rear = cornering_stiffnesses(scenario)
    # with a tyre lag the forces follow the lagged slip angles (theory.bicycle.lag_state_space)
    force_front = response.get("lagged_slip_front", alpha_front)
    force_rear = response.get("lagged_slip_rear", alpha_rear)
    return {
        "time_s": time.copy(),
        "steer_deg": np.degrees(steer),
        "yaw_rate_deg_s": np.degrees(r),
        "speed_m_s": np.full_like(time, v),
        "forward_speed_m_s": np.full_like(time, v),
        "lateral_speed_m_s": v * beta,
        "lateral_acceleration_m_s2": response["lateral_acceleration"],
        "sideslip_deg": np.degrees(beta),
        "x_m": _integral(v * np.cos(course), time),
        "y_m": _integral(v * np.sin(course), time),
        "heading_deg": np.degrees(heading),
        "slip_angle_front_deg": np.degrees(alpha_front),
        "slip_angle_rear_deg": np.degrees(alpha_rear),
        "lateral_force_front_N": -stiffness_front * force_front,
        "lateral_force_rear_N": -stiffness_rear * force_rear,
        "steering_wheel_deg": np.degrees(steer) * scenario.vehicle.steering_ratio,
    }
