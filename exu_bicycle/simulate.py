"""Run a scenario through the Exudyn model and turn the sensor histories into a Result."""
from __future__ import annotations

import numpy as np

from .model import build_model, solve
from .parameters import Scenario
from .result import Result, SolverFailure
from .spin import spin_record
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
        (build and solve time, Newton iterations) and the spin-out record (``spun_out``,
        ``spin_time_s``, ``spin_sideslip_deg``; :mod:`exu_bicycle.spin`) in ``info``. A spin
        is a result, not an error: the run continues to the end time.

    Raises
    ------
    exu_bicycle.result.SolverFailure
        If the solver stops before the end time. Its ``result`` is the partial Result: every
        output sample up to the last completed step, with ``info["solver_failure"]`` the
        message (None when it has no sample at all).
    """
    model = build_model(scenario)
    try:
        histories, info = solve(model)
    except SolverFailure as failure:
        partial = None
        if failure.histories is not None and len(failure.histories["time"]):
            partial = _result(scenario, failure.histories,
                              {**failure.info, "solver_failure": str(failure)})
        raise SolverFailure(str(failure), failure.histories, failure.info, partial) from None
    return _result(scenario, histories, {**info, "solver_failure": None})


def _result(scenario: Scenario, histories: dict, info: dict) -> Result:
    gridded, resampled = on_output_grid(scenario, histories)
    columns = _columns(scenario, gridded)
    info = {**info, "resampled": resampled}
    spin = spin_record(columns["time_s"], np.radians(columns["sideslip_deg"]),
                       scenario.simulation.spin_sideslip)
    return Result(columns=columns, scenario=scenario, info={"source": "multibody", **info, **spin})


def on_output_grid(scenario: Scenario, histories: dict) -> tuple[dict, bool]:
    """The histories at the output samples 0, h, 2h, ... up to the last solver time.

    The solver writes a row per completed step. When it halves a step to converge, extra
    rows fall between output samples; they are dropped. If it then grows the step again off
    the grid (seen at coarse output steps and large steer), some samples have no row of
    their own: then every history is interpolated linearly between the solver's steps onto
    the grid, and the second return value is True (recorded as ``info["resampled"]``).
    """
    h = scenario.simulation.output_step
    times = np.asarray(histories["time"], dtype=float)
    tolerance = 1e-9 * max(1.0, scenario.simulation.end_time)
    count = min(int(np.floor(times[-1] / h + 1e-9)) + 1, scenario.simulation.sample_count)
    k = np.rint(times / h)
    exact = np.flatnonzero((np.abs(times - k * h) <= tolerance) & (k < count))
    _, first = np.unique(k[exact], return_index=True)
    rows = exact[first]
    if np.array_equal(k[rows], np.arange(count)):
        return {name: values[rows] for name, values in histories.items()}, False
    keep = np.concatenate([[True], np.diff(times) > tolerance])  # strictly increasing times
    grid = np.arange(count) * h
    resampled = {"time": grid}
    for name, values in histories.items():
        if name == "time":
            continue
        values = values[keep]
        if name == "body_rotation":
            values = np.unwrap(values, axis=0)
        resampled[name] = np.column_stack([np.interp(grid, times[keep], column) for column in values.T])
    return resampled, True


def columns_from_histories(scenario: Scenario, histories: dict[str, np.ndarray]) -> dict:
    """Output columns (SI inside, degrees at the edge) from the raw sensor histories.

    The histories may stop short of the end time (a solver failure): the columns then hold
    the output samples computed so far. Slip angles and lateral forces are recomputed from
    each block's sampled velocity with the same functions the loads use, so they are the
    forces applied at that state.
    """
    return _columns(scenario, on_output_grid(scenario, histories)[0])


def _columns(scenario: Scenario, histories: dict[str, np.ndarray]) -> dict:
    time = np.arange(len(histories["time"])) * scenario.simulation.output_step
    vehicle = scenario.vehicle
    steer = scenario.steer.steer_angle(time)
    heading = np.unwrap(histories["body_rotation"][:, -1])  # planar body: yaw only
    u, v = histories["body_velocity_local"][:, 0], histories["body_velocity_local"][:, 1]
    ax, ay = histories["body_acceleration"][:, 0], histories["body_acceleration"][:, 1]
    front, rear = histories["front_velocity_local"], histories["rear_velocity_local"]
    alpha_front = slip_angle(front[:, 0], front[:, 1])
    alpha_rear = slip_angle(rear[:, 0], rear[:, 1])
    return {
        "time_s": time,
        "steer_deg": np.degrees(steer),
        "steering_wheel_deg": np.degrees(steer) * vehicle.steering_ratio,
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
        "lateral_force_front_N": lateral_force(scenario.tyres, "front", alpha_front, vehicle=vehicle),
        "lateral_force_rear_N": lateral_force(scenario.tyres, "rear", alpha_rear, vehicle=vehicle),
    }
