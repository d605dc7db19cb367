"""Result of a run: time histories keyed by column name, the scenario and solver info.

The multibody solve (:func:`exu_bicycle.simulate`) returns one; the linear theory
(:mod:`exu_bicycle.theory`) returns the same type, so export, metrics and plots treat both
alike. The file writers are :mod:`exu_bicycle.export`'s, which builds on this module; the
:meth:`Result.to_csv` and :meth:`Result.to_adams` shortcuts import it when called.
"""
from __future__ import annotations

import pathlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .parameters import Scenario


class SolverFailure(RuntimeError):
    """The Exudyn solver stopped before the end time.

    Attributes
    ----------
    histories : dict or None
        The sensor histories up to the last completed step (as
        :func:`exu_bicycle.model.run.solve` returns them).
    info : dict or None
        Solver statistics of the failed run.
    result : Result or None
        The partial Result, set by :func:`exu_bicycle.simulate`.
    """

    def __init__(self, message: str, histories: dict | None = None, info: dict | None = None,
                 result: Any = None):
        super().__init__(message)
        self.histories, self.info, self.result = histories, info, result


#: Output columns: name -> (unit, meaning). Vehicle-frame quantities use ISO 8855 axes.
COLUMNS: dict[str, tuple[str, str]] = {
    "time_s": ("s", "time"),
    "steer_deg": ("deg", "road-wheel steer angle, + turns left"),
    "yaw_rate_deg_s": ("deg/s", "yaw rate r, + counter-clockwise seen from above"),
    "speed_m_s": ("m/s", "CoG speed, magnitude of the velocity"),
    "forward_speed_m_s": ("m/s", "CoG velocity along the body x axis, u"),
    "lateral_speed_m_s": ("m/s", "CoG velocity along the body y axis (left), v"),
    "lateral_acceleration_m_s2": ("m/s^2", "CoG acceleration along the body y axis"),
    "sideslip_deg": ("deg", "body sideslip angle beta = atan2(v, u)"),
    "x_m": ("m", "CoG position, ground x (initial heading)"),
    "y_m": ("m", "CoG position, ground y (left of the initial heading)"),
    "heading_deg": ("deg", "body yaw angle psi, unwrapped"),
    "slip_angle_front_deg": ("deg", "front tyre slip angle alpha_f"),
    "slip_angle_rear_deg": ("deg", "rear tyre slip angle alpha_r"),
    "lateral_force_front_N": ("N", "front axle lateral force in the tyre frame, + left"),
    "lateral_force_rear_N": ("N", "rear axle lateral force in the tyre frame, + left"),
    "steering_wheel_deg": ("deg", "steering-wheel angle = steer_deg * vehicle.steering_ratio"),
}

#: Columns a run of the loaded model adds after :data:`COLUMNS` (load transfer or a driven
#: axle, :mod:`exu_bicycle.model.loaded`): name -> (unit, meaning).
LOADED_COLUMNS: dict[str, tuple[str, str]] = {
    "wheel_load_front_left_N": ("N", "vertical load of the front left tyre(s), with load transfer"),
    "wheel_load_front_right_N": ("N", "vertical load of the front right tyre(s)"),
    "wheel_load_rear_left_N": ("N", "vertical load of the rear left tyre(s)"),
    "wheel_load_rear_right_N": ("N", "vertical load of the rear right tyre(s)"),
    "longitudinal_force_front_N": ("N", "front axle longitudinal force in the tyre frame, "
                                        "+ forward (drive), - braking"),
    "longitudinal_force_rear_N": ("N", "rear axle longitudinal force, + forward, - braking"),
}

#: Every column a result may hold: :data:`COLUMNS` and :data:`LOADED_COLUMNS`.
ALL_COLUMNS: dict[str, tuple[str, str]] = {**COLUMNS, **LOADED_COLUMNS}


@dataclass(frozen=True)
class Result:
    """Time histories of one run.

    Attributes
    ----------
    columns : dict of str -> numpy.ndarray
        Equal-length arrays keyed by column name (see :data:`COLUMNS`), sampled every
        ``scenario.simulation.output_step`` from 0 to ``end_time``.
    scenario : Scenario
        The validated scenario that produced it.
    info : dict
        How it was computed: ``source`` ("multibody" or "linear"), solver, times [s], ...
    """

    columns: dict[str, np.ndarray]
    scenario: Scenario
    info: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __len__(self) -> int:
        return len(self.columns["time_s"])

    @property
    def time(self) -> np.ndarray:
        """Sample times [s]."""
        return self.columns["time_s"]

    def summary(self) -> dict[str, Any]:
        """Headline numbers: the manoeuvre's metrics
        (:func:`exu_bicycle.analysis.manoeuvre_metrics.measure`; NaN where
        they do not exist: no peak, or a spin), whether and when it spun out (``spun_out``,
        ``spin_time_s`` [s] or NaN), final speed [m/s] and solve time [s]."""
        from .analysis.manoeuvre_metrics import measure  # a facade: the metrics are downstream
        spin = self.info.get("spin_time_s")
        return {**measure(self.scenario.steer, self), "spun_out": bool(self.info.get("spun_out")),
                "spin_time_s": float("nan") if spin is None else float(spin),
                "final_speed_m_s": float(self["speed_m_s"][-1]),
                "solve_time_s": float(self.info.get("solve_time_s", float("nan")))}

    def to_csv(self, path: str | pathlib.Path) -> pathlib.Path:
        """Write the columns as CSV (``#`` metadata lines, a header, one row per sample)."""
        from .export.tables import write_csv
        return write_csv(self, path)

    def to_adams(self, path: str | pathlib.Path) -> pathlib.Path:
        """Write an ADAMS PostProcessor-style spreadsheet (tab-separated ``%.6e``)."""
        from .export.adams import write_adams
        return write_adams(self, path)
