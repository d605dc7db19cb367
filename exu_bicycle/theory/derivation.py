"""The study's derivation table: every quantity of the linear bicycle's yaw equation and of its
step response's closed forms, by symbol, as the study's spreadsheet listed them (corrected).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..parameters import Scenario
from ..schema import GRAVITY
from .bicycle import (
    characteristic_speed,
    stability_derivatives,
    steady_yaw_gain,
    understeer_gradient,
    yaw_equation,
)

CRITICAL_TOLERANCE = 1e-9
"""|ζ - 1| up to which a car counts as critically damped (branch constants and class)."""


@dataclass(frozen=True)
class Derivation:
    """One row of the derivation table: a quantity, its ASCII symbol, value (SI) and unit.

    ``value`` is None where the symbol does not apply (e.g. ω_d for ζ >= 1), and
    ``note`` says why.
    """

    quantity: str
    symbol: str
    value: float | None
    unit: str
    note: str = ""


def derivation(scenario: Scenario, speed: float | None = None) -> list[Derivation]:
    """The study's derivation table, corrected, in SI.

    The rows are the quantities of :mod:`exu_bicycle.theory.bicycle` (stability derivatives,
    the yaw equation's I, c, k, C1, C2, the initial yaw acceleration and r∞), then the branch
    constants below, the understeer gradient, the characteristic or critical speed and the
    steady yaw gain. The study's report prints some of its formulas wrongly; the table has
    them right:

    - N_r = +(a² C_f + b² C_r)/V: the report prints a minus, but the plus reproduces its own
      ζ column (with the minus the study's cars come out unstable or with other ζ;
      :func:`printed_nr_stiffness`);
    - c = -(N_r + I_z Y_β/(mV)): the report prints it without the leading minus (its
      magnitude);
    - the initial yaw acceleration is ṙ0 = N_δ δ / I_z; the report's C_f δ a / l is not
      dimensionally a yaw acceleration;
    - the underdamped Φ and X, and the overdamped A, include that ṙ0 (below).

    Branch constants, with σ = ζ ω_n, r∞ = C2 δ / k and ṙ0 = N_δ δ / I:

    - ζ < 1: ω_d = ω_n sqrt(1 - ζ²), r(τ) = r∞ - X e^{-στ} sin(ω_d τ + Φ) with
      Φ = atan2(r∞ ω_d, σ r∞ - ṙ0) and X = r∞ / sin Φ. (The study's Φ = atan(ω_d / σ),
      X = C2 δ / (k sin Φ) are these with ṙ0 = 0: its underdamped curve omits the
      steer-rate impulse.)
    - ζ > 1: f, g = (ζ ∓ sqrt(ζ² - 1)) ω_n, h = f / g, r(τ) = r∞ - B e^{-fτ} + A e^{-gτ}
      with A = (f r∞ - ṙ0) / (g - f), B = r∞ + A. (The study's A = (ṙ0 + r∞ f)/(g - f) is
      this with its ṙ0 = C_f δ a / l < 0, which has the wrong units.)
    - ζ = 1 (to :data:`CRITICAL_TOLERANCE`): r(τ) = r∞ + e^{-ω_n τ} (-r∞ + (ṙ0 - ω_n r∞) τ).

    Past the critical speed (k <= 0) ω_n, ζ and the branch constants do not exist: their
    rows have no value and a note saying the car is unstable.
    """
    v = scenario.speed.initial if speed is None else speed
    d = stability_derivatives(scenario, v)
    eq = yaw_equation(scenario, v)
    delta = scenario.steer.final_angle  # the held angle (0 for inputs that return)
    rows = [
        Derivation("lateral force / sideslip", "Y_beta", d.Y_beta, "N/rad"),
        Derivation("lateral force / yaw rate", "Y_r", d.Y_r, "N s/rad"),
        Derivation("lateral force / steer", "Y_delta", d.Y_delta, "N/rad"),
        Derivation("yaw moment / sideslip", "N_beta", d.N_beta, "N m/rad"),
        Derivation("yaw moment / yaw rate", "N_r", d.N_r, "N m s/rad"),
        Derivation("yaw moment / steer", "N_delta", d.N_delta, "N m/rad"),
        Derivation("inertia of system", "I", eq.inertia, "kg m^2"),
        Derivation("damping of system", "c", eq.damping, "N m s"),
        Derivation("stiffness of system", "k", eq.stiffness, "N m"),
        Derivation("coefficient of steer rate", "C1", eq.C1, "N m/rad"),
        Derivation("coefficient of steer angle", "C2", eq.C2, "N m/rad"),
        Derivation("initial yaw acceleration N_delta*delta/I", "rdot_0", eq.C1 * delta / eq.inertia,
                   "rad/s^2"),
        Derivation("steady-state yaw rate", "r_inf",
                   eq.C2 * delta / eq.stiffness if eq.stiffness != 0.0 else None, "rad/s",
                   "" if eq.stable else "unstable: no steady state"),
    ]
    unstable = "" if eq.stiffness > 0.0 else "unstable (k <= 0): does not exist"
    names = [("natural frequency", "omega_n", "rad/s"), ("critical damping", "c_c", "N m s"),
             ("damping ratio", "zeta", "-"), ("damped natural frequency", "omega_d", "rad/s"),
             ("phase angle", "Phi", "rad"), ("yaw constant", "X", "rad/s"),
             ("response coefficient", "f", "1/s"), ("response coefficient", "g", "1/s"),
             ("overdamped response ratio f/g", "h", "-"),
             ("yaw constant", "A", "rad/s"), ("yaw constant", "B", "rad/s")]
    values: dict[str, float | None] = {symbol: None for _, symbol, _ in names}
    notes: dict[str, str] = {symbol: unstable for _, symbol, _ in names}
    if eq.stiffness > 0.0:
        wn = eq.natural_frequency
        zeta = eq.damping_ratio
        r_inf, rdot0, sigma = eq.C2 * delta / eq.stiffness, eq.C1 * delta / eq.inertia, zeta * wn
        values.update(omega_n=wn, c_c=2.0 * eq.inertia * wn, zeta=zeta)
        notes.update(omega_n="", c_c="", zeta="")
        if zeta < 1.0 - CRITICAL_TOLERANCE:
            wd = wn * math.sqrt(1.0 - zeta * zeta)
            phi = math.atan2(r_inf * wd, sigma * r_inf - rdot0)
            values.update(omega_d=wd, Phi=phi, X=r_inf / math.sin(phi) if r_inf else 0.0)
            notes.update({s: "applies to zeta > 1 only" for s in "f g h A B".split()})
            notes.update(omega_d="", Phi="", X="")
        elif zeta > 1.0 + CRITICAL_TOLERANCE:
            root = math.sqrt(zeta * zeta - 1.0)
            f, g = (zeta - root) * wn, (zeta + root) * wn
            big_a = (f * r_inf - rdot0) / (g - f)
            values.update(f=f, g=g, h=f / g, A=big_a, B=r_inf + big_a)
            notes.update({s: "applies to zeta < 1 only" for s in ("omega_d", "Phi", "X")})
            notes.update(f="", g="", h="", A="", B="")
        else:
            notes.update({s: "zeta = 1: critically damped form" for s in
                          ("omega_d", "Phi", "X", "f", "g", "h", "A", "B")})
    rows += [Derivation(q, s, values[s], u, notes[s]) for q, s, u in names]
    gradient = understeer_gradient(scenario)
    label, speed_value = characteristic_speed(scenario)
    rows += [
        Derivation("understeer gradient", "understeer_gradient", gradient / GRAVITY, "rad/(m/s^2)"),
        Derivation("understeer gradient", "understeer_gradient_deg_g", math.degrees(gradient), "deg/g"),
        Derivation(label.replace("_", " "), label if label != "neutral_steer" else "characteristic_speed",
                   speed_value if math.isfinite(speed_value) else None, "m/s",
                   "neutral steer: none" if label == "neutral_steer" else ""),
        Derivation("steady yaw gain r/delta", "yaw_gain", steady_yaw_gain(scenario, v), "1/s"),
    ]
    return rows


def values_of(rows: list[Derivation]) -> dict[str, float | None]:
    """Derivation rows as {symbol: value} (SI; None where a symbol does not apply)."""
    return {row.symbol: row.value for row in rows}


def derivation_values(scenario: Scenario, speed: float | None = None) -> dict[str, float | None]:
    """The derivation table of a scenario as {symbol: value} (:func:`values_of`)."""
    return values_of(derivation(scenario, speed))


def branch_yaw_rate(rows: list[Derivation], tau) -> np.ndarray:
    """Yaw rate [rad/s] at τ = t - t0 from the derivation table's branch constants.

    The study's presentation (see :func:`derivation`);
    :func:`exu_bicycle.theory.step.step_response` evaluates the same function without the
    branch split. Raises ValueError for an unstable car.
    """
    value = values_of(rows)
    tau = np.asarray(tau, dtype=float)
    if value["zeta"] is None:
        raise ValueError("unstable car: no branch form")
    r_inf, zeta, wn = value["r_inf"], value["zeta"], value["omega_n"]
    if value["X"] is not None:
        return r_inf - value["X"] * np.exp(-zeta * wn * tau) * np.sin(value["omega_d"] * tau + value["Phi"])
    if value["A"] is not None:
        return r_inf - value["B"] * np.exp(-value["f"] * tau) + value["A"] * np.exp(-value["g"] * tau)
    return r_inf + np.exp(-wn * tau) * (-r_inf + (value["rdot_0"] - wn * r_inf) * tau)


def damping_class(zeta: float | None) -> str:
    """"underdamped" (ζ < 1), "critically damped" (|ζ - 1| <= :data:`CRITICAL_TOLERANCE`),
    "overdamped" (ζ > 1),
    with "near critical" added within 5 % of ζ = 1; "unstable" for None."""
    if zeta is None:
        return "unstable"
    if abs(zeta - 1.0) <= CRITICAL_TOLERANCE:
        return "critically damped"
    kind = "underdamped" if zeta < 1.0 else "overdamped"
    return kind + (", near critical" if abs(zeta - 1.0) < 0.05 else "")


def printed_nr_stiffness(scenario: Scenario) -> float:
    """The yaw stiffness k [N m] with the report's printed sign of N_r, -(a² C_f + b² C_r)/V
    (an erratum, see :func:`derivation`): k = N_β + (Y_β N_r' - N_β Y_r)/(mV) with N_r' = -N_r
    of :func:`exu_bicycle.theory.bicycle.yaw_equation`. k <= 0 means that with the printed
    sign the car would be unstable."""
    d = stability_derivatives(scenario)
    mv = scenario.vehicle.mass * scenario.speed.initial
    return d.N_beta + (d.Y_beta * -d.N_r - d.N_beta * d.Y_r) / mv
