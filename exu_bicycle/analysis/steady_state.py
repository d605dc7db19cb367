"""Steady-state circular driving (ISO 4138): quasi-steady samples, the understeer gradient, the limit.

ISO 4138 (Passenger cars — Steady-state circular driving behaviour — Open-loop test methods)
measures the handling diagram three ways; here each is one slow, continuous run:

==================  ==========================================================================
method              the run (``exu-bicycle steady-state``, :mod:`exu_bicycle.cli.steady_state`)
==================  ==========================================================================
constant-radius     the path-following driver holds a circle of radius R (``steer.shape =
                    "path"``) while the speed ramps up (``speed.mode = "ramp"``)
constant-steer      a held road-wheel angle δ while the speed ramps up (``speed.mode = "ramp"``)
constant-speed      the slowly increasing steer (``steer.shape = "ramp"``) at constant u
==================  ==========================================================================

From the run, every method gives the same quantities (ISO 4138's, in road-wheel terms):

.. math::

    R = u / r, \\qquad δ_{Ack} = l / R = l\\,r / u, \\qquad U = δ - l/R, \\qquad
    K = \\frac{dU}{da_y}

(u forward speed, r yaw rate, l wheelbase, a_y lateral acceleration;
:func:`exu_bicycle.analysis.input_metrics.understeer_curve`). For the linear bicycle at steady state
U = K a_y exactly, with K = W_f/C_αf − W_r/C_αr (Milliken & Milliken, *Race Car Vehicle
Dynamics*, 1995, ch. 5; :func:`exu_bicycle.theory.bicycle.understeer_gradient`).

- **Quasi-steady samples** (:func:`quasi_steady_samples`): the output samples from the start of
  the method's slow input (``speed.ramp_start``, or the steer ramp's ``start``) to the end of the
  run, the spin or the instant the speed controller first needed more than its bound μ m g
  (:func:`data_end`; from there it no longer holds the method's speed), thinned to one each
  time |a_y| has moved by :data:`SAMPLE_STEP_M_S2` (a tenth of
  the 0.5 m/s² that ISO 4138:2021, 8.3, allows at most between data points) or
  :data:`SAMPLE_MAX_INTERVAL_S` has passed. They are quasi-steady because the input is slow; the
  error that is left is the lag of the response behind it (docs/steady_state.md gives the
  measured size against the ramp rate).
- **Understeer gradient** (:func:`understeer_gradient_fit`): the least-squares slope of U against
  |a_y| over :data:`FIT_M_S2` (0.5–3 m/s², the ramp manoeuvre's
  :data:`~exu_bicycle.analysis.input_metrics.GRADIENT_FIT_M_S2`: the linear range of a passenger car),
  in degrees per g (g = 9.81 m/s²); NaN if the samples do not reach 95 % of its top.
- **The limit** (:func:`limit_of`): the largest |a_y| of the samples. It is *reached* if the run
  went on after it (the input kept rising: u, or |δ| at constant speed) without |a_y| rising
  above it; otherwise the run ended first (``"not reached"``). A reached limit is

  - ``"spin"`` if the car spun out (|β| past ``simulation.spin_sideslip``),
  - ``"limit understeer"`` if U rises against a_y over the last :data:`LIMIT_BAND` of a_y before
    the limit (the gradient near the limit > 0: the front axle saturates first, the car runs
    wide),
  - ``"limit oversteer"`` if U falls there (gradient < 0: the rear saturates first; the car loses
    its steady state — with Magic Formula tyres whose force falls only slowly past the peak it
    settles into a yaw oscillation at large sideslip rather than a spin).

Pure functions of Results and arrays: no files, no printing.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..manoeuvres import Path, Ramp
from ..schema import GRAVITY
from ..theory.bicycle import understeer_gradient
from .input_metrics import GRADIENT_FIT_M_S2, understeer_curve
from .signals import before_spin, slope

METHODS = ("constant-radius", "constant-steer", "constant-speed")
"""The ISO 4138 methods, as the ``--method`` words."""
FIT_M_S2 = GRADIENT_FIT_M_S2
"""|a_y| range [m/s^2] of the understeer-gradient fit (0.5-3 m/s^2)."""
SAMPLE_STEP_M_S2 = 0.05
"""A quasi-steady sample is kept each time |a_y| has moved by this much [m/s^2] ..."""
SAMPLE_MAX_INTERVAL_S = 1.0
"""... or this much time [s] has passed since the last one."""
LIMIT_BAND = 0.1
"""The near-limit gradient is fitted over |a_y| from (1 - LIMIT_BAND) a_max to a_max [-]."""
LIMIT_INPUT_RISE = 0.02
"""The limit counts as reached if the input rose by this fraction past the instant of a_max [-]."""
LIMITS = ("limit understeer", "limit oversteer", "spin", "not reached")

#: The columns of ``<name>_steady_state.csv``: name -> (unit, meaning).
COLUMNS: dict[str, tuple[str, str]] = {
    "time_s": ("s", "time of the sample"),
    "lateral_acceleration_m_s2": ("m/s^2", "lateral acceleration a_y of the CoG"),
    "steer_deg": ("deg", "road-wheel steer angle δ"),
    "ackermann_steer_deg": ("deg", "Ackermann angle l/R = l r/u"),
    "understeer_deg": ("deg", "understeer δ - l/R"),
    "sideslip_deg": ("deg", "body sideslip angle β"),
    "speed_m_s": ("m/s", "forward speed u"),
    "radius_m": ("m", "path radius R = u/r"),
    "yaw_rate_deg_s": ("deg/s", "yaw rate r"),
    "slip_angle_front_deg": ("deg", "front tyre slip angle"),
    "slip_angle_rear_deg": ("deg", "rear tyre slip angle"),
}


INPUT_METHODS = {("ramp", Path): "constant-radius", ("constant", Ramp): "constant-speed"}
"""(speed.mode, manoeuvre class) -> the ISO 4138 method it runs; any other held steer under a
speed ramp runs constant steer. The class itself, not a subclass: a lane change is not driven
on a circle."""


def method_of(scenario) -> str | None:
    """The ISO 4138 method a scenario runs, or None: a speed ramp under the path driver is
    constant radius, under any other held steer constant steer; the ramp steer at constant speed
    is constant speed (:data:`INPUT_METHODS`, by the manoeuvre's own class)."""
    speed = scenario.speed.mode
    method = INPUT_METHODS.get((speed, type(scenario.steer)))
    return method or ("constant-steer" if speed == "ramp" else None)


def input_start(scenario) -> float:
    """When the method's slow input begins [s]: the speed ramp's start, or the steer ramp's."""
    if scenario.speed.mode == "ramp":
        return scenario.speed.ramp_start
    return scenario.steer.start


def quasi_steady_samples(result) -> dict[str, np.ndarray]:
    """The quasi-steady samples of a steady-state run (module docstring), as :data:`COLUMNS`
    in their units, from :func:`input_start` to the spin or the end of the run."""
    scenario = result.scenario
    start, end = input_start(scenario), data_end(result)
    ay, delta, understeer = understeer_curve(result, start, end)
    time = result.time
    window = (time >= start) & (time <= end)
    u = result["forward_speed_m_s"][window]
    r = np.radians(result["yaw_rate_deg_s"][window])
    with np.errstate(divide="ignore", invalid="ignore"):
        radius = u / r
    columns = {
        "time_s": time[window], "lateral_acceleration_m_s2": ay, "steer_deg": np.degrees(delta),
        "ackermann_steer_deg": np.degrees(delta - understeer), "understeer_deg": np.degrees(understeer),
        "sideslip_deg": result["sideslip_deg"][window], "speed_m_s": u, "radius_m": radius,
        "yaw_rate_deg_s": result["yaw_rate_deg_s"][window],
        "slip_angle_front_deg": result["slip_angle_front_deg"][window],
        "slip_angle_rear_deg": result["slip_angle_rear_deg"][window],
    }
    keep = thin(columns["time_s"], ay)
    return {name: values[keep] for name, values in columns.items()}


def data_end(result) -> float:
    """The last instant [s] whose samples the methods use: the spin, or the first instant the
    speed controller asked for more than μ m g (from then on it no longer holds the method's
    speed), or the end of the run."""
    end = before_spin(result)
    limited = result.info.get("speed_force_limit_time_s")
    return end if limited is None else min(end, float(limited))


def thin(time: np.ndarray, ay: np.ndarray, step: float = SAMPLE_STEP_M_S2,
         interval: float = SAMPLE_MAX_INTERVAL_S) -> np.ndarray:
    """Indices of the samples kept: the first, then each one whose |a_y| differs from the last
    kept by >= ``step`` [m/s^2] or that comes >= ``interval`` [s] after it, and the last.

    >>> thin(np.arange(6.0), np.array([0.0, 0.01, 0.06, 0.07, 0.2, 0.2]), interval=10.0).tolist()
    [0, 2, 4, 5]
    """
    if len(time) == 0:
        return np.arange(0)
    keep, last = [0], 0
    magnitude = np.abs(ay)
    for i in range(1, len(time)):
        if abs(magnitude[i] - magnitude[last]) >= step or time[i] - time[last] >= interval:
            keep.append(i)
            last = i
    if keep[-1] != len(time) - 1:
        keep.append(len(time) - 1)
    return np.asarray(keep)


def direction(samples: dict[str, np.ndarray]) -> float:
    """+1 for a left turn (a_y > 0 on the whole), -1 for a right turn."""
    return -1.0 if np.nansum(samples["lateral_acceleration_m_s2"]) < 0.0 else 1.0


def understeer_gradient_fit(ay, understeer_deg, fit: tuple[float, float] = FIT_M_S2) -> float:
    """K [deg/g]: the least-squares slope of U [deg] against |a_y| [m/s^2] over ``fit`` (U taken
    with the turn's sign, so a right turn gives the same K), times g; NaN if the samples do not
    reach 95 % of the range's top or hold fewer than two points in it."""
    ay, understeer_deg = np.asarray(ay, dtype=float), np.asarray(understeer_deg, dtype=float)
    sign = -1.0 if np.nansum(ay) < 0.0 else 1.0
    magnitude = np.abs(ay)
    inside = (magnitude >= fit[0]) & (magnitude <= fit[1]) & np.isfinite(understeer_deg)
    if magnitude[inside].max(initial=0.0) < 0.95 * fit[1]:
        return math.nan
    gradient, _ = slope(magnitude[inside], sign * understeer_deg[inside])
    return gradient * GRAVITY


@dataclass(frozen=True)
class Limit:
    """The end of the handling diagram (:func:`limit_of`).

    Attributes
    ----------
    kind : str
        One of :data:`LIMITS`.
    lateral_acceleration : float
        The largest |a_y| of the quasi-steady samples [m/s^2].
    time : float
        When it was reached [s].
    gradient_deg_g : float
        dU/d|a_y| over the last :data:`LIMIT_BAND` before the limit [deg/g].
    slip_angle_front_deg, slip_angle_rear_deg : float
        |α_f| and |α_r| at the limit [deg]: the saturated axle slips more.
    sideslip_after_deg : float
        The largest |β| from the limit to the end of the samples [deg]: how far the car slides
        once past it (a spin is |β| beyond ``simulation.spin_sideslip``).
    """

    kind: str
    lateral_acceleration: float
    time: float
    gradient_deg_g: float
    slip_angle_front_deg: float
    slip_angle_rear_deg: float
    sideslip_after_deg: float = math.nan


def limit_of(samples: dict[str, np.ndarray], spun_out: bool, method: str) -> Limit:
    """Where and how the handling diagram ends (module docstring).

    Parameters
    ----------
    samples : dict
        :func:`quasi_steady_samples` (before any spin).
    spun_out : bool
        Whether the run spun out (``Result.info["spun_out"]``).
    method : str
        One of :data:`METHODS`: which input must have kept rising (u, or |δ| at constant speed).
    """
    ay = np.abs(samples["lateral_acceleration_m_s2"])
    if ay.size == 0:
        return Limit("not reached", math.nan, math.nan, math.nan, math.nan, math.nan)
    peak = int(np.nanargmax(ay))
    sign = direction(samples)
    band = np.flatnonzero(ay[:peak + 1] >= (1.0 - LIMIT_BAND) * ay[peak])
    gradient, _ = slope(ay[band], sign * samples["understeer_deg"][band])
    rising = (np.abs(samples["steer_deg"]) if method == "constant-speed" else samples["speed_m_s"])
    reached = rising[-1] >= (1.0 + LIMIT_INPUT_RISE) * rising[peak] and peak < ay.size - 1
    if spun_out:
        kind = "spin"
    elif not reached:
        kind = "not reached"
    else:
        kind = "limit understeer" if gradient > 0.0 else "limit oversteer"
    return Limit(kind, float(ay[peak]), float(samples["time_s"][peak]), gradient * GRAVITY,
                 float(abs(samples["slip_angle_front_deg"][peak])),
                 float(abs(samples["slip_angle_rear_deg"][peak])),
                 float(np.nanmax(np.abs(samples["sideslip_deg"][peak:]))))


@dataclass(frozen=True)
class SteadyState:
    """One method's handling diagram of one car (:func:`steady_state`).

    Attributes
    ----------
    method : str
    samples : dict of str -> numpy.ndarray
        The quasi-steady samples (:data:`COLUMNS`).
    understeer_gradient_deg_g : float
        K of the fit over :data:`FIT_M_S2` [deg/g] (NaN if the run does not cover it).
    theory_gradient_deg_g : float
        The linear theory's K = W_f/C_αf − W_r/C_αr of the car's linearised tyres [deg/g].
    limit : Limit
    info : dict
        The run's spin record (``spun_out``, ``spin_time_s``), solver status
        (``solver_failure``), ``solve_time_s`` and the simulated ``end_time_s`` [s].
    """

    method: str
    samples: dict[str, np.ndarray]
    understeer_gradient_deg_g: float
    theory_gradient_deg_g: float
    limit: Limit
    info: dict[str, Any] = field(default_factory=dict)

    def metrics(self) -> dict[str, Any]:
        """The method's metrics, keyed as :data:`METRICS`."""
        return {"understeer_gradient_deg_g": self.understeer_gradient_deg_g,
                "limit_lateral_acceleration_m_s2": self.limit.lateral_acceleration,
                "limit": self.limit.kind,
                "limit_understeer_gradient_deg_g": self.limit.gradient_deg_g,
                "limit_slip_angle_front_deg": self.limit.slip_angle_front_deg,
                "limit_slip_angle_rear_deg": self.limit.slip_angle_rear_deg,
                "sideslip_after_limit_deg": self.limit.sideslip_after_deg}


#: The steady-state metrics: name -> unit.
METRICS: dict[str, str] = {
    "understeer_gradient_deg_g": "deg/g",
    "limit_lateral_acceleration_m_s2": "m/s^2",
    "limit": "-",
    "limit_understeer_gradient_deg_g": "deg/g",
    "limit_slip_angle_front_deg": "deg",
    "limit_slip_angle_rear_deg": "deg",
    "sideslip_after_limit_deg": "deg",
}


def steady_state(result, method: str | None = None) -> SteadyState:
    """The handling diagram of a steady-state run (a Result of one of :data:`METHODS`; the
    method is read from the scenario unless given)."""
    scenario = result.scenario
    method = method or method_of(scenario)
    if method not in METHODS:
        raise ValueError(f"{scenario.name}: not a steady-state run (speed.mode = "
                         f"{scenario.speed.mode!r}, steer.shape = {scenario.steer.SHAPE!r})")
    samples = quasi_steady_samples(result)
    gradient = understeer_gradient_fit(samples["lateral_acceleration_m_s2"], samples["understeer_deg"])
    spun = bool(result.info.get("spun_out"))
    return SteadyState(method=method, samples=samples, understeer_gradient_deg_g=gradient,
                       theory_gradient_deg_g=math.degrees(understeer_gradient(scenario)),
                       limit=limit_of(samples, spun, method),
                       info={"spun_out": spun, "spin_time_s": result.info.get("spin_time_s"),
                             "solver_failure": result.info.get("solver_failure"),
                             "solve_time_s": result.info.get("solve_time_s"),
                             "end_time_s": float(result.time[-1]) if len(result) else 0.0})


def describe(run, method: str) -> str:
    """The run in words, for file comments and the summary line."""
    speed = run.speed
    if method == "constant-speed":
        return (f"constant speed {speed.initial:g} m/s, steer ramp {math.degrees(run.steer.rate):.3g} "
                f"deg/s to {math.degrees(run.steer.angle):.3g} deg")
    ramp = f"speed ramp {speed.initial:g} -> {speed.ramp_end_speed:g} m/s at {speed.ramp_rate:g} m/s^2"
    if method == "constant-radius":
        return f"constant radius {run.steer.radius:g} m, {ramp}"
    return f"constant steer {math.degrees(run.steer.angle):.3g} deg, {ramp}"


__all__ = ["COLUMNS", "FIT_M_S2", "LIMITS", "METHODS", "METRICS", "Limit", "SteadyState",
           "data_end", "describe", "direction", "input_start", "limit_of", "method_of",
           "quasi_steady_samples", "steady_state", "thin", "understeer_gradient_fit"]
