"""Top view of the ISO 3888-1 double lane change: cones, lane limits, centre line, the CoG's
track and the body's outline at intervals."""
from __future__ import annotations

import numpy as np

from ..analysis.path_metrics import cones_touched
from ..manoeuvres.lane_change import cones
from . import new_figure

OUTLINE_INTERVAL_S = 0.25
"""[s] the body's outline is drawn every 0.25 s while the car is on the course."""


def body_corners(vehicle, x, y, heading) -> np.ndarray:
    """(n, 4, 2) corners [m] of the body's rectangle at CoG positions and yaw angles [rad]:
    front left, front right, rear right, rear left."""
    front = vehicle.cog_to_front_axle + vehicle.front_overhang
    rear = -(vehicle.cog_to_rear_axle + vehicle.rear_overhang)
    half = 0.5 * vehicle.width
    local = np.array([(front, half), (front, -half), (rear, -half), (rear, half)])
    c, s = np.cos(heading)[:, None], np.sin(heading)[:, None]
    gx = np.asarray(x, dtype=float)[:, None] + c * local[:, 0] - s * local[:, 1]
    gy = np.asarray(y, dtype=float)[:, None] + s * local[:, 0] + c * local[:, 1]
    return np.stack([gx, gy], axis=-1)


def lane_change_figure(result, metrics: dict):
    """Top view [m] of a lane-change run (``metrics``: the manoeuvre's metrics of ``result``):
    cones (touched ones red), the lane limits of the gates, the centre line the driver follows
    (dashed), the CoG's track and the body's outline every :data:`OUTLINE_INTERVAL_S`. The y axis
    is stretched (the course is 125 m long and a few metres wide)."""
    scenario = result.scenario
    steer, vehicle = scenario.steer, scenario.vehicle
    gates = steer.gates(vehicle)
    cone_xy = cones(gates)
    x, y = result["x_m"], result["y_m"]
    heading = np.radians(result["heading_deg"])
    finite = np.isfinite(x) & np.isfinite(y) & np.isfinite(heading)
    touched = cones_touched(vehicle, x[finite], y[finite], heading[finite], cone_xy)
    figure, axes = new_figure(3.6)
    for gate in gates:
        for limit in (gate.right, gate.left):
            axes.plot([gate.x_start, gate.x_end], [limit, limit], color="0.55", linewidth=0.8)
    path = steer.reference_path(scenario).points()
    axes.plot(path[:, 0], path[:, 1], "--", color="0.4", linewidth=0.8, label="centre line (driver)")
    axes.plot(x[finite], y[finite], color="C0", linewidth=1.0, label="CoG")
    start, stop = gates[0].x_start - 10.0, gates[-1].x_end + 10.0
    on_course = finite & (x >= start) & (x <= stop)
    step = max(1, int(round(OUTLINE_INTERVAL_S / scenario.simulation.output_step)))
    picks = np.flatnonzero(on_course)[::step]
    corners = body_corners(vehicle, x[picks], y[picks], heading[picks])
    for k, outline in enumerate(corners):
        closed = np.vstack([outline, outline[:1]])
        axes.plot(closed[:, 0], closed[:, 1], color="C0", linewidth=0.6, alpha=0.7,
                  label=f"body every {OUTLINE_INTERVAL_S:g} s" if k == 0 else None)
    axes.plot(cone_xy[~touched, 0], cone_xy[~touched, 1], "^", color="C1", markersize=4,
              linestyle="none", label="cone")
    if touched.any():
        axes.plot(cone_xy[touched, 0], cone_xy[touched, 1], "^", color="red", markersize=6,
                  linestyle="none", label="cone touched")
    drawn_x = np.concatenate([corners[..., 0].ravel(), [start, stop]])
    axes.set_xlim(drawn_x.min() - 1.0, drawn_x.max() + 1.0)  # every outline whole
    axes.set_xlabel("x [m]")
    axes.set_ylabel("y [m]")
    verdict = "passed" if metrics.get("passed") else "FAILED"
    axes.set_title(f"{scenario.name}: ISO 3888-1 double lane change at "
                   f"{scenario.speed.initial * 3.6:.1f} km/h\n{verdict}: "
                   f"{_cones(int(metrics.get('cones_hit', 0)))} touched (y stretched)")
    figure.legend(loc="outside lower center", fontsize=7, ncols=5)
    return figure


def _cones(count: int) -> str:
    return f"{count} cone{'' if count == 1 else 's'}"
