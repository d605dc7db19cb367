"""Run a scenario through the Exudyn model and turn the sensor histories into a Result.

Exudyn is imported by :mod:`exu_bicycle.model` when the first model is built, not when this
module is: ``import exu_bicycle`` stays light.
"""
from __future__ import annotations

import numpy as np

from .hermite import cubic_hermite
from .parameters import Scenario
from .physics.loaded_axles import car_forces, node_layout
from .physics.speed_control import force_limit_record
from .physics.spin import spin_record
from .physics.tyres import axle_velocity, lateral_force, slip_angle
from .result import LOADED_COLUMNS, Result, SolverFailure


def simulate(scenario: Scenario, built=None) -> Result:
    """Solve the three-block multibody bicycle for a scenario.

    Parameters
    ----------
    scenario : Scenario
    built : exu_bicycle.model.build.Model, optional
        The scenario's assembled model (:func:`exu_bicycle.model.build.build_model`), not yet
        solved, e.g. one linearised first; default: built here.

    Returns
    -------
    Result
        Columns of :data:`exu_bicycle.result.COLUMNS` at every output step, with solver info
        (solver and output step, build and solve time, Newton iterations), the spin-out
        record (``spun_out``, ``spin_time_s``, ``spin_sideslip_deg``; :mod:`exu_bicycle.physics.spin`)
        and the speed controller's force-limit record (``speed_force_limited``,
        ``speed_force_limit_time_s``, ``speed_force_limit_N``;
        :func:`exu_bicycle.physics.speed_control.force_limit_record`) in ``info``. A spin is a
        result, not an error: the run continues to the end time.

    Notes
    -----
    With the step schedule (``simulation.step_schedule = "manoeuvre"``, :mod:`exu_bicycle.schedule`)
    the sensors write every solver step and the histories are interpolated onto the output
    grid with cubic Hermite splines (:func:`kinematics_on_grid`; ``info["sensor_rows"]`` is
    "every solver step (schedule)", ``info["resampled"]`` True). With the fixed schedule the
    sensors write every output step. If the solver halved steps to converge and regrew
    them off the output grid, some samples have no row; the model is then solved again
    writing every solver step, and the histories are interpolated onto the grid
    (:func:`on_output_grid`; ``info["sensor_rows"]``, ``info["resampled"]``).

    Raises
    ------
    exu_bicycle.result.SolverFailure
        If the solver stops before the end time. Its ``result`` is the partial Result: every
        output sample up to the last completed step, with ``info["solver_failure"]`` the
        message (None when it has no sample at all).
    """
    from . import model  # Exudyn: imported where the model is built
    built = model.build_model(scenario) if built is None else built
    try:
        histories, info = _solve_on_grid(built, model.solve)
    except SolverFailure as failure:
        partial = None
        if failure.histories is not None and len(failure.histories["time"]):
            partial = _result(scenario, failure.histories,
                              {**failure.info, "solver_failure": str(failure)})
        raise SolverFailure(str(failure), failure.histories, failure.info, partial) from None
    return _result(scenario, histories, {**info, "solver_failure": None})


def _solve_on_grid(model, solve) -> tuple[dict, dict]:
    """Solve (``solve``: :func:`exu_bicycle.model.run.solve`) writing the sensors every output step;
    if the rows miss output samples, solve again writing every solver step (a failure of either
    solve propagates; ``solve_time_s`` of a second solve includes the first)."""
    scenario = model.scenario
    if getattr(model, "scheduled", False):  # rows every solver step, gridded by interpolation
        return solve(model)
    try:
        histories, info = solve(model)
    except SolverFailure as failure:
        if failure.histories is None or grid_rows(scenario, failure.histories["time"]) is not None:
            raise
        first = failure.info["solve_time_s"]
    else:
        if grid_rows(scenario, histories["time"]) is not None:
            return histories, info
        first = info["solve_time_s"]
    try:
        histories, info = solve(model, every_solver_step=True)
    except SolverFailure as failure:
        failure.info["solve_time_s"] += first
        raise
    return histories, {**info, "solve_time_s": info["solve_time_s"] + first}


def _result(scenario: Scenario, histories: dict, info: dict) -> Result:
    if info.get("sensor_rows") == "every solver step (schedule)":
        gridded, resampled = kinematics_on_grid(scenario, histories), True
    else:
        gridded, resampled = on_output_grid(scenario, histories,
                                            info.get("sensor_rows") == "every solver step")
    columns = _columns(scenario, gridded)
    info = {**info, "resampled": resampled}
    spin = spin_record(columns["time_s"], np.radians(columns["sideslip_deg"]),
                       scenario.simulation.spin_sideslip)
    force = force_limit_record(scenario, columns)
    return Result(columns=columns, scenario=scenario,
                  info={"source": "multibody", **info, **spin, **force})


def _time_tolerance(scenario: Scenario) -> float:
    """[s] how far a row's time may sit from its output sample: 1e-9 of the end time (at
    least 1e-9 s). Exudyn's clock, a running sum of the steps, drifts 3e-8 s in 3600 s at
    h = 0.01 s; a row one solver step late is >= 100x further off (at most 1e7 steps)."""
    return 1e-9 * max(1.0, scenario.simulation.end_time)


def grid_rows(scenario: Scenario, times) -> np.ndarray | None:
    """Row indices at the output samples 0, h, 2h, ... up to the last row's time.

    Parameters
    ----------
    scenario : Scenario
    times : numpy.ndarray
        The solver's row times [s], increasing.

    Returns
    -------
    numpy.ndarray or None
        One row per sample (the first within :func:`_time_tolerance` of it), or None if
        some sample has no row of its own.
    """
    h = scenario.simulation.output_step
    times = np.asarray(times, dtype=float)
    if times.size == 0:
        return np.arange(0)
    tolerance = _time_tolerance(scenario)
    count = min(int(np.floor((times[-1] + tolerance) / h)) + 1, scenario.simulation.sample_count)
    k = np.rint(times / h)
    exact = np.flatnonzero((np.abs(times - k * h) <= tolerance) & (k < count))
    _, first = np.unique(k[exact], return_index=True)
    rows = exact[first]
    return rows if np.array_equal(k[rows], np.arange(count)) else None


def on_output_grid(scenario: Scenario, histories: dict,
                   every_solver_step: bool = False) -> tuple[dict, bool]:
    """The histories at the output samples 0, h, 2h, ... up to the last solver time.

    Rows at the samples (:func:`grid_rows`) are taken as they are; rows between samples
    (every solver step, halved steps) are dropped. If the solver regrew halved steps off
    the grid, some samples have no row of their own: then, if the rows are every solver
    step (``every_solver_step``), every history is interpolated linearly between the
    solver's steps onto the grid, and the second return value is True (recorded as
    ``info["resampled"]``).

    Raises
    ------
    ValueError
        If samples have no row and the rows are not every solver step (the sensors wrote
        every output step): interpolating across output steps would not be the solver's
        answer.
    """
    h = scenario.simulation.output_step
    times = np.asarray(histories["time"], dtype=float)
    rows = grid_rows(scenario, times)
    if rows is not None:
        return {name: values[rows] for name, values in histories.items()}, False
    if not every_solver_step:
        raise ValueError(f"{scenario.name}: the sensor rows miss output samples; they can be "
                         "interpolated only from rows every solver step (solve(model, "
                         "every_solver_step=True))")
    tolerance = _time_tolerance(scenario)
    count = min(int(np.floor((times[-1] + tolerance) / h)) + 1, scenario.simulation.sample_count)
    keep = np.concatenate([[True], np.diff(times) > tolerance])  # strictly increasing times
    grid = np.arange(count) * h
    resampled = {"time": grid}
    for name, values in histories.items():
        if name == "time":
            continue
        values = values[keep]
        if name.endswith("_rotation"):  # the body's and the lag rotors' yaw
            values = np.unwrap(values, axis=0)
        resampled[name] = np.column_stack([np.interp(grid, times[keep], column) for column in values.T])
    return resampled, True


def kinematics_on_grid(scenario: Scenario, histories: dict) -> dict:
    """The sensor histories of :data:`exu_bicycle.model.build.SENSORS` at the output samples 0, h,
    2h, ... up to the last solver time, from a scheduled solve's rows every solver step
    (:data:`exu_bicycle.model.build.KINEMATICS`: the body's motion).

    Each quantity is interpolated with a cubic Hermite spline through its values and time
    derivatives at the solver steps: position from velocity, velocity from acceleration, heading from yaw
    rate, yaw rate from yaw acceleration (:func:`exu_bicycle.hermite.cubic_hermite`, numpy: the
    numbers of ``scipy.interpolate.CubicHermiteSpline`` without its second of import). A cubic
    Hermite interpolant is exact for cubics and off by at most h^4/384 max|f''''| over a step h
    (Burden & Faires, *Numerical Analysis*, sec. 3.4); measured on the study's cars in
    tests/test_schedule.py. The acceleration is
    the velocity spline's derivative: the solver's acceleration at every step, O(h^3) between.
    The body's local velocity is its global velocity in the body frame,
    (u, v) = R(ψ)ᵀ (ẋ, ẏ); the tyre blocks' velocities in their own frames follow from it
    through the joints (the revolute joints at the axles, the rear block's yaw locked to the
    body's, the front one's turned by δ(t)): :func:`exu_bicycle.physics.tyres.axle_velocity`
    at x = a with δ(t) and at x = -b with 0. At a sample that is a solver step every value is
    the solver's own.
    """
    h = scenario.simulation.output_step
    times = np.asarray(histories["time"], dtype=float)
    tolerance = _time_tolerance(scenario)
    count = 0 if times.size == 0 else min(int(np.floor((times[-1] + tolerance) / h)) + 1,
                                          scenario.simulation.sample_count)
    keep = np.concatenate([[True], np.diff(times) > tolerance])[:times.size]  # increasing times
    t = times[keep]
    sample = np.arange(count) * h
    grid = np.minimum(sample, t[-1]) if t.size else sample  # the last may sit a clock drift past
    # one spline through every coordinate: (x, y, z, ψ, ẋ, ẏ, ż, ω_x, ω_y, r) and their rates
    rows = {name: histories[name][keep] for name in (
        "body_position", "body_velocity", "body_acceleration", "body_rotation",
        "body_angular_velocity", "body_angular_acceleration")}
    values = np.column_stack([rows["body_position"], rows["body_rotation"][:, -1:],
                              rows["body_velocity"], rows["body_angular_velocity"]])
    slopes = np.column_stack([rows["body_velocity"], rows["body_angular_velocity"][:, 2:],
                              rows["body_acceleration"], rows["body_angular_acceleration"]])
    if t.size < 2:  # at most the row at t = 0
        on_grid, rates = values[:count], slopes[:count]
    else:
        on_grid, rates = cubic_hermite(t, values, slopes, grid)
        nearest = np.clip(np.searchsorted(t, grid), 1, t.size - 1)
        nearest = np.where(np.abs(t[nearest - 1] - grid) < np.abs(t[nearest] - grid), nearest - 1, nearest)
        on_step = np.abs(t[nearest] - grid) <= tolerance  # samples that are solver steps
        on_grid[on_step], rates[on_step] = values[nearest[on_step]], slopes[nearest[on_step]]
    heading, velocity = on_grid[:, 3], on_grid[:, 4:7]
    acceleration, angular = rates[:, 4:7], on_grid[:, 7:10]
    c, s = np.cos(heading), np.sin(heading)
    u, v = c * velocity[:, 0] + s * velocity[:, 1], -s * velocity[:, 0] + c * velocity[:, 1]
    r, zero = angular[:, 2], np.zeros(count)
    vehicle = scenario.vehicle
    applied = {}
    if "steer" in histories:  # a driver's (held over each step): at the samples, which are steps
        applied["steer"] = np.interp(grid, t, histories["steer"][keep][:, 0]).reshape(-1, 1)
    steer = applied["steer"][:, 0] if applied else scenario.steer.steer_angle(sample)
    front = axle_velocity(u, v, r, vehicle.cog_to_front_axle, steer)
    rear = axle_velocity(u, v, r, -vehicle.cog_to_rear_axle, 0.0)
    lags = {}  # the lag rotors' yaw (model.lag), by the same spline through its rate
    for axle in ("front", "rear"):
        if f"lag_{axle}_rotation" in histories:
            yaw = histories[f"lag_{axle}_rotation"][keep][:, -1:]
            rate = histories[f"lag_{axle}_angular_velocity"][keep][:, 2:]
            lags[f"lag_{axle}_rotation"] = (cubic_hermite(t, yaw, rate, grid)[0] if t.size >= 2
                                            else yaw[:count])
    if "loaded_accelerations" in histories:  # the lagged accelerations (model.loaded)
        lagged = histories["loaded_accelerations"][keep]
        lags["loaded_accelerations"] = (
            cubic_hermite(t, lagged, histories["loaded_accelerations_t"][keep], grid)[0]
            if t.size >= 2 else lagged[:count])
    return {**lags, "time": sample, **applied,
            "body_position": on_grid[:, 0:3],
            "body_rotation": heading.reshape(-1, 1),
            "body_velocity_local": np.column_stack([u, v, zero]),
            "body_angular_velocity": angular,
            "body_acceleration": acceleration,
            "front_velocity_local": np.column_stack([*front, zero]),
            "rear_velocity_local": np.column_stack([*rear, zero])}


def columns_from_histories(scenario: Scenario, histories: dict[str, np.ndarray],
                           every_solver_step: bool = False) -> dict:
    """Output columns (SI inside, degrees at the edge) from the raw sensor histories
    (``every_solver_step`` as for :func:`on_output_grid`; a scheduled solve's histories
    through :func:`kinematics_on_grid`).

    The histories may stop short of the end time (a solver failure): the columns then hold
    the output samples computed so far. Slip angles and lateral forces are recomputed from
    each block's sampled velocity with the same functions the loads use, so they are the
    forces applied at that state; with a tyre lag the force is the tyre model at the lagged
    slip angle, from the axle's lag rotor (:func:`lagged_slip`), as the model applies it.
    """
    if "body_angular_acceleration" in histories:  # a scheduled solve's rows (model.KINEMATICS)
        return _columns(scenario, kinematics_on_grid(scenario, histories))
    return _columns(scenario, on_output_grid(scenario, histories, every_solver_step)[0])


def _columns(scenario: Scenario, histories: dict[str, np.ndarray]) -> dict:
    time = np.arange(len(histories["time"])) * scenario.simulation.output_step
    vehicle = scenario.vehicle
    if "steer" in histories:  # closed loop: the steer the run applied (a sensor)
        steer = histories["steer"][:, 0]
    else:
        steer = scenario.steer.steer_angle(time)
    heading = np.unwrap(histories["body_rotation"][:, -1])  # planar body: yaw only
    u, v = histories["body_velocity_local"][:, 0], histories["body_velocity_local"][:, 1]
    ax, ay = histories["body_acceleration"][:, 0], histories["body_acceleration"][:, 1]
    front, rear = histories["front_velocity_local"], histories["rear_velocity_local"]
    alpha_front = slip_angle(front[:, 0], front[:, 1])
    alpha_rear = slip_angle(rear[:, 0], rear[:, 1])
    applied = {"front": alpha_front, "rear": alpha_rear}
    for axle, block in (("front", heading + steer), ("rear", heading)):
        if f"lag_{axle}_rotation" in histories:  # the force follows the lagged slip angle
            applied[axle] = lagged_slip(histories[f"lag_{axle}_rotation"][:, -1], block)
    forces = {axle: lateral_force(scenario.tyres, axle, applied[axle], vehicle=vehicle)
              for axle in ("front", "rear")}
    if "loaded_accelerations" in histories:  # the loaded model's forces (model.loaded)
        node = dict(zip(node_layout(scenario), histories["loaded_accelerations"].T))
        slips = {axle: node[f"slip_{axle}"] for axle in ("front", "rear")
                 if f"slip_{axle}" in node}
        car = car_forces(scenario, u, v, histories["body_angular_velocity"][:, 2], steer,
                         node["accel_x"], node["accel_y"], time, slips=slips)
        forces = {"front": car["front"][1], "rear": car["rear"][1]}
    columns = {
        "time_s": time,
        "steer_deg": np.degrees(steer),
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
        "lateral_force_front_N": forces["front"],
        "lateral_force_rear_N": forces["rear"],
        "steering_wheel_deg": np.degrees(steer) * vehicle.steering_ratio,
    }
    if "loaded_accelerations" in histories:  # result.LOADED_COLUMNS
        values = (*car["loads"], car["front"][0], car["rear"][0])
        columns.update((name, np.zeros_like(time) + value)  # a constant load (h = 0) too
                       for name, value in zip(LOADED_COLUMNS, values))
    return columns


def lagged_slip(rotor_yaw, block_yaw):
    """The lagged slip angle α' [rad] of an axle: its lag rotor's yaw less its tyre block's
    (:mod:`exu_bicycle.model.lag`), wrapped to [−π, π)."""
    return np.mod(np.asarray(rotor_yaw) - block_yaw + np.pi, 2.0 * np.pi) - np.pi
