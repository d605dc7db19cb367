"""The linear two-degree-of-freedom bicycle model ("the spreadsheet"), pure numpy.

Source: Milliken & Milliken, *Race Car Vehicle Dynamics* (1995), ch. 5, in the notation
of the study (DESIGN.md, "The linear reference model"), with its errata corrected. The
cornering stiffnesses enter with the study's SAE sign, C = -C_alpha < 0 [N/rad].

Body-frame equations at constant forward speed V, sideslip β and yaw rate r:

.. math::

    m V (\\dot\\beta + r) = Y_\\beta \\beta + Y_r r + Y_\\delta \\delta, \\qquad
    I_z \\dot r = N_\\beta \\beta + N_r r + N_\\delta \\delta

with :math:`Y_\\beta = C_f + C_r`, :math:`Y_r = (a C_f - b C_r)/V`, :math:`Y_\\delta = -C_f`,
:math:`N_\\beta = a C_f - b C_r`, :math:`N_r = (a^2 C_f + b^2 C_r)/V` (the study prints a
minus; the plus reproduces its own ζ column), :math:`N_\\delta = -a C_f`. Eliminating β
gives the yaw equation

.. math:: I_z \\ddot r + c \\dot r + k r = C_1 \\dot\\delta + C_2 \\delta

with c = -(N_r + I_z Y_β/(mV)) (the study prints its magnitude), k = N_β + (Y_β N_r -
N_β Y_r)/(mV), C_1 = N_δ, C_2 = (Y_δ N_β - N_δ Y_β)/(mV). For a step of δ at τ = 0 the
initial conditions are r(0⁺) = 0 and ṙ(0⁺) = N_δ δ / I_z (the δ' impulse; the study's
"initial yaw acceleration" C_f δ a / l is not one).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..parameters import GRAVITY, Scenario
from ..result import Result
from ..physics.tyres import axle_load, slope_at_zero



@dataclass(frozen=True)
class StabilityDerivatives:
    """Lateral-force and yaw-moment derivatives.

    Units: Y_beta, Y_delta [N/rad]; Y_r [N s/rad]; N_beta, N_delta [N m/rad];
    N_r [N m s/rad].
    """

    Y_beta: float
    Y_r: float
    Y_delta: float
    N_beta: float
    N_r: float
    N_delta: float


def cornering_stiffnesses(scenario: Scenario) -> tuple[float, float]:
    """Front and rear C_α [N/rad] of the linearised tyres: the slope at zero slip of the
    scenario's tyre model (the keys' values for ``linear`` and ``magic_formula``, 150 M for
    the study's function)."""
    return (slope_at_zero(scenario.tyres, "front", scenario.vehicle),
            slope_at_zero(scenario.tyres, "rear", scenario.vehicle))


def stability_derivatives(scenario: Scenario, speed: float | None = None) -> StabilityDerivatives:
    """Stability derivatives of the scenario's car at forward speed V [m/s].

    ``speed`` defaults to ``scenario.speed.initial`` (module docstring for the formulas).
    """
    v = scenario.speed.initial if speed is None else speed
    a, b = scenario.vehicle.cog_to_front_axle, scenario.vehicle.cog_to_rear_axle
    cf, cr = (-stiffness for stiffness in cornering_stiffnesses(scenario))
    return StabilityDerivatives(
        Y_beta=cf + cr, Y_r=(a * cf - b * cr) / v, Y_delta=-cf,
        N_beta=a * cf - b * cr, N_r=(a * a * cf + b * b * cr) / v, N_delta=-a * cf)


@dataclass(frozen=True)
class YawEquation:
    """Coefficients of I r'' + c r' + k r = C1 δ' + C2 δ (SI).

    Attributes
    ----------
    inertia : float
        I = I_z [kg m^2].
    damping : float
        c [N m s].
    stiffness : float
        k [N m]; k <= 0 means the car is unstable (past its critical speed).
    C1 : float
        N_δ [N m/rad], multiplies the steer rate δ' [rad/s].
    C2 : float
        [N m/rad], multiplies the steer angle δ.
    """

    inertia: float
    damping: float
    stiffness: float
    C1: float
    C2: float

    @property
    def stable(self) -> bool:
        """True if both roots have negative real parts (k > 0 and c > 0)."""
        return self.stiffness > 0.0 and self.damping > 0.0

    @property
    def natural_frequency(self) -> float:
        """ω_n = sqrt(k / I) [rad/s]; raises ValueError if k <= 0 (no oscillator)."""
        if self.stiffness <= 0.0:
            raise ValueError(f"k = {self.stiffness:.6g} N m <= 0: unstable, no natural frequency")
        return math.sqrt(self.stiffness / self.inertia)

    @property
    def damping_ratio(self) -> float:
        """ζ = c / c_c, c_c = 2 I ω_n."""
        return self.damping / (2.0 * self.inertia * self.natural_frequency)


def yaw_equation(scenario: Scenario, speed: float | None = None) -> YawEquation:
    """The yaw equation of the linear bicycle at forward speed V [m/s] (module docstring)."""
    v = scenario.speed.initial if speed is None else speed
    d = stability_derivatives(scenario, v)
    mv = scenario.vehicle.mass * v
    inertia = scenario.vehicle.yaw_inertia
    return YawEquation(
        inertia=inertia,
        damping=-(d.N_r + inertia * d.Y_beta / mv),
        stiffness=d.N_beta + (d.Y_beta * d.N_r - d.N_beta * d.Y_r) / mv,
        C1=d.N_delta,
        C2=(d.Y_delta * d.N_beta - d.N_delta * d.Y_beta) / mv)


CRITICAL_TOLERANCE = 1e-9
"""|ζ - 1| up to which a car counts as critically damped (branch constants and class)."""


# --- steady state ---------------------------------------------------------------------------

def axle_loads(scenario: Scenario) -> tuple[float, float]:
    """Static axle loads W_f = m g b / l, W_r = m g a / l [N]."""
    return axle_load(scenario.vehicle, "front"), axle_load(scenario.vehicle, "rear")


def understeer_gradient(scenario: Scenario) -> float:
    """Understeer gradient K = W_f/C_αf - W_r/C_αr [rad/g] (Milliken & Milliken, ch. 5).

    Positive: understeer; negative: oversteer. K / g is the gradient in rad/(m/s^2).
    """
    front, rear = axle_loads(scenario)
    stiffness_front, stiffness_rear = cornering_stiffnesses(scenario)
    return front / stiffness_front - rear / stiffness_rear


def characteristic_speed(scenario: Scenario) -> tuple[str, float]:
    """("characteristic_speed", sqrt(l g / K)) for K > 0, ("critical_speed", sqrt(-l g / K))
    for K < 0, ("neutral_steer", inf) for K = 0 [m/s].

    The characteristic speed is where the steady yaw gain is half the neutral-steer gain;
    above the critical speed the car is unstable.
    """
    k, lg = understeer_gradient(scenario), scenario.vehicle.wheelbase * GRAVITY
    if k > 0.0:
        return "characteristic_speed", math.sqrt(lg / k)
    if k < 0.0:
        return "critical_speed", math.sqrt(-lg / k)
    return "neutral_steer", math.inf


def steady_yaw_gain(scenario: Scenario, speed: float | None = None) -> float:
    """Steady yaw gain r/δ = (V/l) / (1 + K V² / (g l)) [1/s] (Milliken & Milliken, ch. 5).

    Infinite at the critical speed, negative past it (no steady state there).
    """
    v = scenario.speed.initial if speed is None else speed
    wheelbase = scenario.vehicle.wheelbase
    denominator = 1.0 + understeer_gradient(scenario) * v * v / (GRAVITY * wheelbase)
    return math.inf if denominator == 0.0 else (v / wheelbase) / denominator


# --- step response ---------------------------------------------------------------------------

def _state_matrices(scenario: Scenario, speed: float):
    """ẋ = A x + b δ for x = (β, r)."""
    d = stability_derivatives(scenario, speed)
    mv, iz = scenario.vehicle.mass * speed, scenario.vehicle.yaw_inertia
    A = np.array([[d.Y_beta / mv, d.Y_r / mv - 1.0], [d.N_beta / iz, d.N_r / iz]])
    b = np.array([d.Y_delta / mv, d.N_delta / iz])
    return A, b


def _propagator_terms(A: np.ndarray, tau: np.ndarray):
    """e^{Aτ} of a 2x2 matrix as E_c(τ) I + E_s(τ) (A - m I) (Putzer / Cayley-Hamilton).

    m = tr(A)/2, q² = m² - det(A). For q² > 0 (overdamped): E_c = e^{mτ} cosh(qτ),
    E_s = e^{mτ} sinh(qτ)/q, evaluated from e^{(m ± q)τ} so that a long run does not
    overflow; for q² < 0 (underdamped): E_c = e^{mτ} cos(ωτ), E_s = e^{mτ} sin(ωτ)/ω,
    ω² = -q². The sinc-type factors are exact at q = 0 (critical damping): nothing divides
    by zero as ζ -> 1. Returns (E_c, E_s, m).
    """
    m = 0.5 * np.trace(A)
    q2 = m * m - np.linalg.det(A)
    q = math.sqrt(abs(q2))
    x = q * tau
    if q2 >= 0.0:
        fast, slow = np.exp((m + q) * tau), np.exp((m - q) * tau)
        small = x < 1e-4
        e_c = 0.5 * (fast + slow)
        e_s = np.where(small, np.exp(m * tau) * tau * (1.0 + x * x / 6.0),
                       (fast - slow) / (2.0 * q if q > 0.0 else 1.0))
    else:
        growth = np.exp(m * tau)
        e_c = growth * np.cos(x)
        e_s = growth * tau * np.sinc(x / np.pi)
    return e_c, e_s, m


def step_response(scenario: Scenario, time, speed: float | None = None) -> dict[str, np.ndarray]:
    """Sideslip β [rad], yaw rate r [rad/s] and lateral acceleration a_y [m/s^2] for an
    ideal step steer, in closed form.

    The step of ``scenario.steer.angle`` is applied at t0 = ``steer.start + duration/2``,
    the instant the real (ramped) steer reaches 50 % of its final value; before t0 all are 0.
    With x = (β, r), ẋ = A x + b δ, x(t0) = 0 and τ = t - t0:

    .. math:: x(τ) = x_∞ - e^{Aτ} x_∞, \\quad x_∞ = -A^{-1} b δ,
              \\quad a_y = V(\\dot β + r) = (Y_β β + Y_r r + Y_δ δ)/m

    with e^{Aτ} in the closed form of :func:`_propagator_terms`. Its second row is the
    solution of the yaw equation with r(0⁺) = 0, ṙ(0⁺) = N_δ δ / I_z, the same function as
    the study's three branch formulas (:func:`derivation`) but without their 0/0 at ζ = 1.

    Raises
    ------
    ValueError
        If k = 0 exactly (neutral stability: no steady state to expand about).
    """
    v = scenario.speed.initial if speed is None else speed
    A, b = _state_matrices(scenario, v)
    if np.linalg.det(A) == 0.0:
        raise ValueError("k = 0: the car is exactly at its stability limit; no steady state")
    delta = scenario.steer.angle
    x_inf = -np.linalg.solve(A, b * delta)
    tau = np.asarray(time, dtype=float) - scenario.steer.reference_time
    after = tau >= 0.0
    tau = np.where(after, tau, 0.0)
    with np.errstate(over="ignore", invalid="ignore"):  # an unstable car overflows: see simulate_linear
        e_c, e_s, m = _propagator_terms(A, tau)
        shifted = (A - m * np.eye(2)) @ x_inf
        beta = np.where(after, x_inf[0] - (e_c * x_inf[0] + e_s * shifted[0]), 0.0)
        r = np.where(after, x_inf[1] - (e_c * x_inf[1] + e_s * shifted[1]), 0.0)
    d = stability_derivatives(scenario, v)
    steer = np.where(after, delta, 0.0)
    with np.errstate(over="ignore", invalid="ignore"):
        lateral = (d.Y_beta * beta + d.Y_r * r + d.Y_delta * steer) / scenario.vehicle.mass
    return {"sideslip": beta, "yaw_rate": r, "lateral_acceleration": lateral, "steer": steer}


def yaw_rate_step_response(scenario: Scenario, time, speed: float | None = None) -> np.ndarray:
    """Yaw rate r(t) [rad/s] of the ideal step (see :func:`step_response`)."""
    return step_response(scenario, time, speed)["yaw_rate"]


def simulate_linear(scenario: Scenario, speed: float | None = None) -> Result:
    """The linear theory of an ideal step as a :class:`Result` on the scenario's output grid.

    Columns as the multibody Result where theory has them. β, r, a_y and the slip angles
    are closed form; the step is ideal, at t0 = start + duration/2 (``steer_deg`` shows it).
    Forward speed is V throughout and v = V β (small angles). Heading and position are
    integrated from the closed-form r and β with the trapezoidal rule on the output grid.
    ``info`` holds the exact steady state (``steady_yaw_rate_deg_s``,
    ``steady_lateral_acceleration_m_s2``), which the step metrics use instead of an
    end-of-run mean. ``info["stable"]`` is False past the critical speed: the response then
    grows without bound, and ``info["warning"]`` says so.
    """
    v = scenario.speed.initial if speed is None else speed
    simulation = scenario.simulation
    time = np.arange(simulation.sample_count) * simulation.output_step
    result = finish_linear(scenario, v, time, step_response(scenario, time, v),
                           "linear 2-DOF bicycle, closed form (Milliken ch. 5)")
    result.info["step_time_s"] = scenario.steer.reference_time
    eq = yaw_equation(scenario, v)
    if eq.stable:  # the exact steady state, r_inf = C2 delta / k and a_y = V r_inf
        r_inf = eq.C2 * scenario.steer.angle / eq.stiffness
        result.info.update(steady_yaw_rate_deg_s=math.degrees(r_inf),
                           steady_lateral_acceleration_m_s2=v * r_inf)
    return result


def state_space(scenario: Scenario, speed: float):
    """(A, B, C, D) of the linear bicycle: x = (β, r), input δ, outputs (β, r, a_y).

    .. math:: \\dot x = A x + B δ, \\quad y = C x + D δ, \\quad
              a_y = (Y_β β + Y_r r + Y_δ δ)/m
    """
    A, b = _state_matrices(scenario, speed)
    d = stability_derivatives(scenario, speed)
    m = scenario.vehicle.mass
    C = np.array([[1.0, 0.0], [0.0, 1.0], [d.Y_beta / m, d.Y_r / m]])
    D = np.array([[0.0], [0.0], [d.Y_delta / m]])
    return A, b.reshape(2, 1), C, D


def finish_linear(scenario: Scenario, v: float, time: np.ndarray, response: dict,
                  model: str) -> Result:
    """A theory Result from β, r, a_y and δ histories: the other columns, the stability record,
    and NaN from the first sample where an unstable car's response leaves the float range."""
    with np.errstate(over="ignore", invalid="ignore"):  # unstable cars overflow: NaN'd below
        columns = _linear_columns(scenario, v, time, response)
    eq = yaw_equation(scenario, v)
    info = {"source": "linear", "model": model, "speed_m_s": v, "stable": eq.stable}
    if not eq.stable:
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


def _linear_columns(scenario: Scenario, v: float, time: np.ndarray, response: dict) -> dict:
    beta, r, steer = response["sideslip"], response["yaw_rate"], response["steer"]
    a, b = scenario.vehicle.cog_to_front_axle, scenario.vehicle.cog_to_rear_axle
    heading = _cumulative_trapezoid(r, time)
    course = heading + beta
    alpha_front, alpha_rear = beta + a * r / v - steer, beta - b * r / v
    stiffness_front, stiffness_rear = cornering_stiffnesses(scenario)
    return {
        "time_s": time.copy(),
        "steer_deg": np.degrees(steer),
        "yaw_rate_deg_s": np.degrees(r),
        "speed_m_s": np.full_like(time, v),
        "forward_speed_m_s": np.full_like(time, v),
        "lateral_speed_m_s": v * beta,
        "lateral_acceleration_m_s2": response["lateral_acceleration"],
        "sideslip_deg": np.degrees(beta),
        "x_m": _cumulative_trapezoid(v * np.cos(course), time),
        "y_m": _cumulative_trapezoid(v * np.sin(course), time),
        "heading_deg": np.degrees(heading),
        "slip_angle_front_deg": np.degrees(alpha_front),
        "slip_angle_rear_deg": np.degrees(alpha_rear),
        "lateral_force_front_N": -stiffness_front * alpha_front,
        "lateral_force_rear_N": -stiffness_rear * alpha_rear,
        "steering_wheel_deg": np.degrees(steer) * scenario.vehicle.steering_ratio,
    }


def _cumulative_trapezoid(values: np.ndarray, time: np.ndarray) -> np.ndarray:
    out = np.zeros_like(values)
    out[1:] = np.cumsum(0.5 * (values[1:] + values[:-1]) * np.diff(time))
    return out


# --- the study's derivation table ---------------------------------------------------------------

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
    """The study's derivation table, corrected (DESIGN.md errata), in SI.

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


def derivation_values(scenario: Scenario, speed: float | None = None) -> dict[str, float | None]:
    """The derivation table as {symbol: value} (SI; None where a symbol does not apply)."""
    return {row.symbol: row.value for row in derivation(scenario, speed)}


def branch_yaw_rate(rows: list[Derivation], tau) -> np.ndarray:
    """Yaw rate [rad/s] at τ = t - t0 from the derivation table's branch constants.

    The study's presentation (see :func:`derivation`); :func:`step_response` evaluates the
    same function without the branch split. Raises ValueError for an unstable car.
    """
    value = {row.symbol: row.value for row in rows}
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
