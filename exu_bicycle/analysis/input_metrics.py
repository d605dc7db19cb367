"""The metrics of the open-loop inputs: step, ramp, sine, pulse, swept sine, steer table
(registered with :func:`exu_bicycle.analysis.manoeuvre_metrics.register`; the sine with dwell's
are in :mod:`.dwell_metrics`).

- step (ISO 7401 step input): the step set of :func:`exu_bicycle.analysis.metrics.step_metrics`
  and whether the yaw rate settled; times from t0, the steer at 50 %;
- ramp (ISO 4138 constant speed, FMVSS 126 S7.6):

  - ``understeer_gradient_deg_g`` — ISO 4138's understeer gradient U = d(δ - l/R)/d a_y with
    R = u/r, i.e. the slope of δ - l·r/u against a_y, fitted by least squares over
    :data:`GRADIENT_FIT_M_S2` (0.5 ≤ |a_y| ≤ 3 m/s², the linear range of a passenger car), in
    degrees of road-wheel angle per g (g = 9.81 m/s²). For linear tyres it is the theory's
    K = W_f/C_αf - W_r/C_αr, up to the lag of the transient behind the ramp (the response
    trails a ramp of rate δ' by about δ'·T_lag, which shifts the line, not its slope, once
    the transient has died out);
  - ``steer_at_0_3g_deg`` — the road-wheel angle at |a_y| = 0.3 g from a straight line fitted
    to δ against a_y over :data:`REFERENCE_FIT_G` (0.1-0.375 g). FMVSS 126 (49 CFR 571.126,
    S7.6.1) defines its reference angle A as the steering-wheel angle that produces 0.3 g in
    the slowly increasing steer test, found by linear regression; the standard does not fix
    the fit range in S7.6.1 — 0.1-0.375 g is this project's choice, bracketing 0.3 g inside
    the car's linear range. Multiply by ``vehicle.steering_ratio`` for steering-wheel degrees;
  - ``max_lateral_acceleration_m_s2`` — the largest |a_y| before any spin;

  quasi-steady, so the car must be driven at constant speed for them to mean what they say;
- sine and pulse: the peak-response set of :mod:`.transient`, the sine's first steer peak at
  t_s + 1/(4f) with the answering lobe looked for up to one period later, the pulse's at its
  peak with the lobe looked for to the end of the run;
- swept sine: the peak yaw rate and lateral acceleration;
- steer table: the peak yaw rate, lateral acceleration and sideslip from the first row.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..manoeuvres import Pulse, Ramp, Sine, Step, SweptSine, Table
from ..schema import GRAVITY
from .manoeuvre_metrics import register
from .metrics import StepMetrics, step_metrics
from .signals import before_spin, extremum, slope
from .transient import PEAK_METRICS, peak_response

GRADIENT_FIT_M_S2 = (0.5, 3.0)
"""|a_y| range [m/s^2] of the ramp's understeer-gradient fit."""
REFERENCE_FIT_G = (0.1, 0.375)
"""|a_y| range [g] of the fit that gives the ramp's steer angle at 0.3 g."""
REFERENCE_G = 0.3


# --- step ---------------------------------------------------------------------------------

def _step_summary(steer, metrics: dict[str, Any]) -> str:
    steady = metrics["steady_yaw_rate_deg_s"]
    if math.isnan(steady):  # spun out (or an unstable theory): no steady state
        return "no steady yaw rate or peak" + (" (spun out)" if metrics.get("spun_out") else "")
    text = (f"steady yaw rate {steady:.3f} deg/s" if metrics["settled"] else
            f"yaw rate {steady:.3f} deg/s over the last 0.5 s (NOT SETTLED)")
    peak_time = metrics["peak_response_time_s"]
    return text + (f", peak {metrics['peak_yaw_rate_deg_s']:.3f} deg/s {peak_time:.2f} s after t0"
                   if not math.isnan(peak_time) else ", no peak")


def _step_notes(steer, metrics: dict[str, Any], kind: str) -> list[str]:
    if math.isnan(metrics["steady_yaw_rate_deg_s"]):
        return []  # a spin or an unstable theory: said by the caller
    lines = []
    if not metrics["settled"]:
        lines.append(f"the {kind} yaw rate has not settled by the end of the run")
    if math.isnan(metrics["peak_response_time_s"]):
        lines.append(f"no {kind} peak (-): the yaw rate does not come back down from its "
                     "largest value, overshoot 0")
    if math.isnan(metrics["response_time_s"]) or math.isnan(
            metrics["lateral_acceleration_response_time_s"]):
        lines.append(f"a {kind} response time is - : that response never reaches 90 % of its "
                     "steady value")
    return lines


@register(Step, StepMetrics.UNITS, reference=lambda steer: "times from t0 = steer at 50 % (ISO 7401)",
          summary=_step_summary, notes=_step_notes)
def step_input_metrics(steer: Step, result) -> dict[str, Any]:
    """The ISO 7401 step set of a Result and its ``settled`` flag."""
    measured = step_metrics(result)
    return {**measured.table(), "settled": measured.settled}


# --- ramp ---------------------------------------------------------------------------------

def understeer_curve(result, start: float, end: float | None = None):
    """(a_y [m/s^2], δ [rad], δ − l r/u [rad]) of a Result's samples from ``start`` to ``end``
    [s] (default: the end of the run): ISO 4138's understeer δ − l/R with the path radius
    R = u/r (u forward speed, r yaw rate, l wheelbase), whatever input produced the run (the
    steady-state methods of :mod:`exu_bicycle.analysis.steady_state` use it too)."""
    time = result.time
    keep = (time >= start) & (time <= (time[-1] if end is None else end))
    delta = np.radians(result["steer_deg"][keep])
    r = np.radians(result["yaw_rate_deg_s"][keep])
    with np.errstate(divide="ignore", invalid="ignore"):
        understeer = delta - result.scenario.vehicle.wheelbase * r / result["forward_speed_m_s"][keep]
    return result["lateral_acceleration_m_s2"][keep], delta, understeer


@register(Ramp, {"understeer_gradient_deg_g": "deg/g", "steer_at_0_3g_deg": "deg",
                 "max_lateral_acceleration_m_s2": "m/s^2"})
def ramp_metrics(steer: Ramp, result) -> dict[str, Any]:
    """The ramp's quasi-steady metrics (module docstring)."""
    ay, delta, understeer = understeer_curve(result, steer.start, before_spin(result))
    fit = (np.abs(ay) >= GRADIENT_FIT_M_S2[0]) & (np.abs(ay) <= GRADIENT_FIT_M_S2[1])
    gradient, _ = slope(np.abs(ay[fit]), np.sign(steer.angle) * understeer[fit])
    reference = ((np.abs(ay) >= REFERENCE_FIT_G[0] * GRAVITY)
                 & (np.abs(ay) <= REFERENCE_FIT_G[1] * GRAVITY))
    steer_slope, steer_offset = slope(np.abs(ay[reference]), np.abs(delta[reference]))
    covered = reference.any() and np.abs(ay[reference]).max() >= 0.95 * REFERENCE_FIT_G[1] * GRAVITY
    at_03g = steer_offset + steer_slope * REFERENCE_G * GRAVITY if covered else math.nan
    return {"understeer_gradient_deg_g": math.degrees(gradient * GRAVITY)
            if np.abs(ay[fit]).max(initial=0.0) >= 0.95 * GRADIENT_FIT_M_S2[1] else math.nan,
            "steer_at_0_3g_deg": math.degrees(at_03g) * (1.0 if steer.angle >= 0 else -1.0),
            "max_lateral_acceleration_m_s2": float(np.abs(ay).max()) if ay.size else math.nan}


# --- sine, pulse, swept sine, table --------------------------------------------------------

@register(Sine, PEAK_METRICS)
def sine_metrics(steer: Sine, result) -> dict[str, Any]:
    """:func:`.transient.peak_response` from the first steer peak, t_s + 1/(4f)."""
    period = 1.0 / steer.frequency
    peak_time = steer.start + 0.25 * period
    return peak_response(result, peak_time, steer.angle, peak_time + period)


@register(Pulse, PEAK_METRICS)
def pulse_metrics(steer: Pulse, result) -> dict[str, Any]:
    """:func:`.transient.peak_response` from the pulse's peak."""
    return peak_response(result, steer.reference_time, steer.angle, float(result.time[-1]))


@register(SweptSine, {"peak_yaw_rate_deg_s": "deg/s", "peak_lateral_acceleration_m_s2": "m/s^2"})
def swept_sine_metrics(steer: SweptSine, result) -> dict[str, Any]:
    """Peak yaw rate and lateral acceleration from the start of the sweep."""
    end = before_spin(result)
    return {"peak_yaw_rate_deg_s": extremum(result.time, result["yaw_rate_deg_s"], steer.start, end)[1],
            "peak_lateral_acceleration_m_s2":
                extremum(result.time, result["lateral_acceleration_m_s2"], steer.start, end)[1]}


@register(Table, {"peak_yaw_rate_deg_s": "deg/s", "peak_lateral_acceleration_m_s2": "m/s^2",
                  "peak_sideslip_deg": "deg"})
def table_metrics(steer: Table, result) -> dict[str, Any]:
    """Peak yaw rate, lateral acceleration and sideslip from the table's first row."""
    end = before_spin(result)
    start = steer.reference_time
    return {name: extremum(result.time, result[column], start, end)[1]
            for name, column in (("peak_yaw_rate_deg_s", "yaw_rate_deg_s"),
                                 ("peak_lateral_acceleration_m_s2", "lateral_acceleration_m_s2"),
                                 ("peak_sideslip_deg", "sideslip_deg"))}
