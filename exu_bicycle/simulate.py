"""Run a scenario through the Exudyn model and turn the sensor histories into a Result."""
from __future__ import annotations

import numpy as np

from .model import build_model, solve
from .parameters import Scenario
from .result import Result
from .steer import steer_angle
from .tyres import lateral_force, slip_angle


def simulate(scenario: Scenario) -> Result:
    """Solve the three-block multibody bicycle for a scenario.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    Result
        Columns of :data:`exu_bicycle.result.COLUMNS` at every output step, with solver info
        (build and solve time, Newton iterations) in ``info``.

    Raises
    ------
    exu_bicycle.model.SolverFailure
        If the solver stops before the end time.
    """
    model = build_model(scenario)
    histories, info = solve(model)
    columns = columns_from_histories(scenario, histories)
    return Result(columns=columns, scenario=scenario, info={"source": "multibody", **info})


def columns_from_histories(scenario: Scenario, histories: dict[str, np.ndarray]) -> dict:
    """Output columns (SI inside, degrees at the edge) from the raw sensor histories.

    Slip angles and lateral forces are recomputed from each block's sampled velocity with
    the same functions the loads use, so they are the forces applied at that state.
    """
    simulation = scenario.simulation
    time = np.arange(simulation.sample_count) * simulation.output_step
    if histories["time"].shape != time.shape or not np.allclose(histories["time"], time,
                                                                rtol=0, atol=1e-9):
        raise RuntimeError(f"solver output times do not match the {len(time)}-sample grid")
    heading = np.unwrap(histories["body_rotation"][:, -1])  # planar body: yaw only
    u, v = histories["body_velocity_local"][:, 0], histories["body_velocity_local"][:, 1]
    ax, ay = histories["body_acceleration"][:, 0], histories["body_acceleration"][:, 1]
    front, rear = histories["front_velocity_local"], histories["rear_velocity_local"]
    alpha_front = slip_angle(front[:, 0], front[:, 1])
    alpha_rear = slip_angle(rear[:, 0], rear[:, 1])
    return {
        "time_s": time,
        "steer_deg": np.degrees(steer_angle(scenario.steer, time)),
        "yaw_rate_deg_s": np.degrees(histories["body_angular_velocity"][:, 2]),
        "speed_m_s": np.hypot(u, v),
        "forward_speed_m_s": u,
        "lateral_speed_m_s": v,
        "lateral_acceleration_m_s2": -np.sin(heading) * ax + np.cos(heading) * ay,
        "sideslip_deg": np.degrees(np.arctan2(v, u)),
        "x_m": histories["body_position"][:, 0],
        "y_m": histories["body_position"][:, 1],
        "heading_deg": np.degrees(heading),
        "slip_angle_front_deg": np.degrees(alpha_front),
        "slip_angle_rear_deg": np.degrees(alpha_rear),
        "lateral_force_front_N": lateral_force(scenario.tyres, "front", alpha_front),
        "lateral_force_rear_N": lateral_force(scenario.tyres, "rear", alpha_rear),
    }
