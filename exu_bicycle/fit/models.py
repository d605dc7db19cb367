"""The model's prediction of a log's measured channels, driven by the logged steer.

Two models, one interface (``predict(scenario, log) -> {channel: values at the log's times}``,
SI units, channels of :data:`~exu_bicycle.export.log_file.MEASURED`):

- ``theory``: the linear bicycle (:func:`exu_bicycle.theory.bicycle.state_space`, with the tyre
  lag when the scenario has relaxation lengths) at the log's mean speed, solved exactly for the
  logged steer interpolated linearly between samples onto a uniform grid of at most
  :data:`~exu_bicycle.theory.forced.INPUT_STEP` (a first-order hold), and
  read at the log's own times by linear interpolation (:func:`hold_response`, the same
  solution as ``scipy.signal.lsim``, faster). It starts in the steady state of the first
  sample's steer (straight running for δ(0) = 0, a steady turn otherwise). 10-20 ms an
  evaluation: the model of the identifiability tests.
- ``multibody``: the Exudyn car (:func:`exu_bicycle.simulate`) with the logged steer as a
  ``table`` steer (a CSV written once per fit), its output read at the log's times. It starts
  straight. The speed is held at the log's mean (``speed.mode = constant``) when it varies by
  less than :data:`TABLE_SPREAD` of it; otherwise the controller follows the logged speed
  (``speed.mode = table``, the samples of :func:`corner_samples`).

The theory has one speed: a log whose speed varies by more than :data:`SPEED_SPREAD` of its
mean is refused for it (:func:`log_speed`).
"""
from __future__ import annotations

import math
import pathlib

import numpy as np

from ..errors import LogError
from ..theory.bicycle import state_space
from ..theory.forced import INPUT_STEP

SPEED_SPREAD = 0.05
"""Largest (max - min) / mean of the logged speed the theory accepts."""

TABLE_SPREAD = 0.01
"""(max - min) / mean of the logged speed above which the multibody car follows it."""

MULTIBODY_OUTPUT_STEP = 0.01
"""[s] the multibody run's output grid (read at the log's times by interpolation)."""


def log_speed(scenario, log) -> float:
    """The speed the models hold [m/s]: the log's mean forward speed, or ``speed.initial``
    for a log without a speed channel. LogError for a log whose speed varies too much."""
    if log.speed is None:
        return scenario.speed.initial
    mean = float(np.mean(log.speed))
    spread = float(np.ptp(log.speed)) / mean if mean > 0.0 else math.inf
    if spread > SPEED_SPREAD:
        raise LogError(f"the speed varies by {100 * spread:.1f} % of its mean; the theory has "
                       f"one speed (at most {100 * SPEED_SPREAD:g} %): fit with --model "
                       "multibody, which follows the logged speed", key="channel speed",
                       value=log.source)
    return mean


def hold_response(A, B, C, D, steer: np.ndarray, step: float) -> np.ndarray:
    """Outputs (samples × outputs) of dx/dt = A x + B δ, y = C x + D δ for δ sampled every
    ``step`` and linear between samples, from the steady state of δ[0].

    The same exact first-order-hold solution as ``scipy.signal.lsim`` (whose loop runs in
    Python): the system discretised with ``cont2discrete(method="foh")`` (the state shifted so
    that one input sample enters per step), each output's transfer function run by
    ``lfilter`` from the initial conditions of a held input, ``lfilter_zi`` · δ[0]
    (Oppenheim & Schafer, *Discrete-Time Signal Processing*, 3rd ed., §6.3).
    """
    from scipy.signal import cont2discrete, lfilter, lfilter_zi, ss2tf
    Ad, Bd, Cd, Dd, _ = cont2discrete((A, B, C, D), step, method="foh")
    out = np.empty((steer.size, C.shape[0]))
    for row in range(C.shape[0]):
        b, a = ss2tf(Ad, Bd, Cd[row:row + 1], Dd[row:row + 1])
        b = np.atleast_1d(np.squeeze(b))
        size = max(len(a), len(b))
        b, a = np.pad(b, (0, size - len(b))), np.pad(a, (0, size - len(a)))
        out[:, row] = lfilter(b, a, steer, zi=lfilter_zi(b, a) * steer[0])[0]
    return out


def theory_prediction(scenario, log, speed: float | None = None) -> dict:
    """The linear bicycle's channels at the log's times (module docstring;
    :func:`hold_response`)."""
    v = log_speed(scenario, log) if speed is None else speed
    A, B, C, D = state_space(scenario, v)
    count = max(2, math.ceil(log.time[-1] / INPUT_STEP - 1e-9) + 1)
    grid = np.linspace(0.0, log.time[-1], count)
    with np.errstate(over="ignore", invalid="ignore"):
        outputs = hold_response(A, B, C, D, np.interp(grid, log.time, log.steer), grid[1])
    names = ("sideslip", "yaw_rate", "lateral_acceleration")
    return {name: np.interp(log.time, grid, outputs[:, row]) for row, name in enumerate(names)
            if name in log.channels}


STEER_TOLERANCE = 0.002
"""The multibody model's steer table leaves out a logged sample that a straight line between the
kept ones passes within this fraction of the largest |δ| (:func:`corner_samples`)."""


def corner_samples(time, values, tolerance: float) -> np.ndarray:
    """Indices of the samples that keep the polyline within ``tolerance`` of every sample
    (Ramer 1972, Douglas & Peucker 1973: split each span at its farthest sample until none is
    farther than the tolerance from the chord). The first and last are always kept."""
    keep = {0, len(time) - 1}
    spans = [(0, len(time) - 1)]
    while spans:
        lo, hi = spans.pop()
        if hi - lo < 2:
            continue
        inner = np.arange(lo + 1, hi)
        chord = values[lo] + (values[hi] - values[lo]) * (time[inner] - time[lo]) / (time[hi] - time[lo])
        distance = np.abs(values[inner] - chord)
        k = int(np.argmax(distance))
        if distance[k] > tolerance:
            keep.add(int(inner[k]))
            spans += [(lo, int(inner[k])), (int(inner[k]), hi)]
    return np.array(sorted(keep))


def write_steer_table(log, path: pathlib.Path) -> pathlib.Path:
    """The log's steer as a steer table (``time_s, steer_deg``) for the multibody model: the
    samples of :func:`corner_samples` at :data:`STEER_TOLERANCE` (each row is a breakpoint the
    solver's schedule stops at, ~1 ms each; a sine of 1000 samples keeps about 100)."""
    scale = float(np.abs(log.steer).max()) or 1.0
    rows = corner_samples(log.time, log.steer, STEER_TOLERANCE * scale)
    lines = ["time_s,steer_deg"] + [f"{float(log.time[i])!r},{math.degrees(log.steer[i])!r}"
                                    for i in rows]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _speed_keys(scenario, log, table: pathlib.Path) -> dict:
    """The speed keys of the driven scenario: constant at the mean, or a speed table."""
    if log.speed is None:
        return {"speed.mode": "constant", "speed.initial": scenario.speed.initial}
    mean = float(np.mean(log.speed))
    if float(np.ptp(log.speed)) <= TABLE_SPREAD * mean:
        return {"speed.mode": "constant", "speed.initial": mean}
    rows = corner_samples(log.time, log.speed, STEER_TOLERANCE * mean)
    path = table.with_name(table.stem + "_speed.csv")
    lines = ["time_s,speed_m_s"] + [f"{float(log.time[i])!r},{float(log.speed[i])!r}" for i in rows]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return {"speed.mode": "table", "speed.file": str(path), "speed.initial": float(log.speed[0])}


def driven_scenario(scenario, log, table: pathlib.Path):
    """The base scenario driven by the log: the steer table ``table``, the log's speed
    (constant, or a speed table beside ``table``), an end time that covers the log, and the
    fixed step schedule at the output step (a logged steer has a corner at every kept sample:
    the manoeuvre schedule would restart the solver at each, 2-3 times slower here; the fixed
    0.01 s step is within ~0.013 deg/s of a tight ODE, a fifteenth of a yaw-rate gyro's
    noise)."""
    h = min(MULTIBODY_OUTPUT_STEP, scenario.simulation.output_step)
    end = math.ceil(log.time[-1] / h - 1e-9) * h
    return scenario.updated({"steer.shape": "table", "steer.file": str(table), "steer.start": 0.0,
                             **_speed_keys(scenario, log, table),
                             "simulation.output_step": h, "simulation.end_time": end,
                             "simulation.step_schedule": "fixed", "simulation.max_solver_step": h})


def multibody_prediction(driven, log) -> dict:
    """The multibody car's channels at the log's times; ``driven`` from :func:`driven_scenario`
    (with the parameters to try set)."""
    from ..simulate import simulate
    result = simulate(driven)
    columns = {"yaw_rate": np.radians(result["yaw_rate_deg_s"]),
               "lateral_acceleration": result["lateral_acceleration_m_s2"],
               "sideslip": np.radians(result["sideslip_deg"])}
    return {name: np.interp(log.time, result.time, columns[name]) for name in log.channels}


__all__ = ["SPEED_SPREAD", "driven_scenario", "log_speed", "multibody_prediction",
           "theory_prediction", "write_steer_table"]
