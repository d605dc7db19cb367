"""Tyre kinematics, slip and lateral force (pure, vectorised functions).

Sign convention (ISO 8855): a tyre frame has x along the wheel heading and y to its left.
The slip angle is the angle of the contact-point velocity in that frame and the lateral
force opposes it. Each function takes an ``ops`` math namespace
(:mod:`exu_bicycle.mathops`) so the same formula serves numpy, plain-Python and Exudyn
symbolic evaluation: the Exudyn loads, the result columns, the ``tyre-curve`` plot and
the theory helpers all call :func:`lateral_force`.

Tyre models (``[tyres] model``): ``linear`` (:func:`linear_force`), ``report`` (the study's
function as printed, :func:`report_force`), ``magic_formula`` (:func:`magic_formula`) and
``tir`` (a tyre property file per axle, :func:`exu_bicycle.physics.pacejka.axle_force`).
The nonlinear ones take the static axle load from the CoG position (:func:`axle_mass`,
:func:`axle_load`), as the study's F_R_RATIO / MF / MR functions did; there is no load
transfer (the bicycle has no height). The relaxation lengths (:func:`relaxation_lengths`) lag the
slip angle the force is taken at: the linear theory carries them
(:mod:`exu_bicycle.theory.bicycle`), the multibody model as one lag rotor per lagged axle
(:mod:`exu_bicycle.model.lag`); :func:`lateral_force` is then called with the lagged slip.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..mathops import NUMPY
from ..parameters import Tyres, Vehicle
from ..parameters.tyres import FROM_FILE
from ..schema import GRAVITY
from . import pacejka


def axle_velocity(forward_speed, lateral_speed, yaw_rate, axle_position, steer, ops=NUMPY):
    """Velocity of an axle point in its tyre frame [m/s].

    The point sits ``axle_position`` [m] ahead of the CoG on the body x axis (a for the
    front, -b for the rear); the tyre frame is turned by ``steer`` [rad] from the body:

    .. math:: v_x = u\\cos\\delta + (v + x r)\\sin\\delta,
              \\quad v_y = -u\\sin\\delta + (v + x r)\\cos\\delta

    Returns
    -------
    (v_x, v_y)
    """
    lateral = lateral_speed + axle_position * yaw_rate
    cos, sin = ops.cos(steer), ops.sin(steer)
    return forward_speed * cos + lateral * sin, -forward_speed * sin + lateral * cos


def slip_angle(longitudinal_velocity, lateral_velocity, ops=NUMPY):
    """Slip angle α = atan2(v_y, |v_x|) [rad] of a tyre moving with (v_x, v_y) in its frame.

    The absolute value keeps α in [-π/2, π/2] and its sign with the lateral velocity
    when the tyre rolls backwards; the lateral force opposes it (:func:`lateral_force`). Axes
    and signs are ISO 8855 (x along the wheel heading, y to its left, module docstring).
    """
    return ops.atan2(lateral_velocity, ops.abs(longitudinal_velocity))


def lateral_force(tyres: Tyres, axle: str, alpha, ops=NUMPY, vehicle: Vehicle | None = None):
    """Axle lateral force F_y [N] in the tyre frame for slip angle α [rad], by ``tyres.model``.

    - ``"linear"``: :func:`linear_force` with the axle's C_α;
    - ``"report"``: :func:`report_force` with the static axle mass of ``vehicle``;
    - ``"magic_formula"``: :func:`magic_formula` with D = μ F_z (F_z the static axle load of
      ``vehicle``), the scenario's C and E, and B = C_α / (C D);
    - ``"tir"``: :func:`exu_bicycle.physics.pacejka.axle_force` of the axle's file, at the
      static axle load of ``vehicle``, ``vehicle.tyres_per_axle`` tyres (left and mirrored
      right).

    The model is chosen here, in Python, once per call (so once when a symbolic user
    function is recorded); the formula itself only uses ``ops``. A relaxation lag is not
    applied here: the caller passes the lagged slip angle (:mod:`exu_bicycle.model.lag`).

    Parameters
    ----------
    tyres : Tyres
    axle : {"front", "rear"}
    alpha : float, numpy.ndarray or symbolic
        Slip angle [rad].
    ops : namespace, optional
        Math functions (:mod:`exu_bicycle.mathops`).
    vehicle : Vehicle
        The car, for the axle loads (required by the nonlinear models).
    """
    if tyres.model == "linear":
        return linear_force(alpha, cornering_stiffness(tyres, axle))
    if vehicle is None:
        raise ValueError(f"tyre model {tyres.model!r} needs the vehicle for its axle loads")
    if tyres.model == "tir":
        return pacejka.axle_force(tyres.tyre(axle), alpha, axle_load(vehicle, axle),
                                  vehicle.tyre_count, ops)
    stiffness = cornering_stiffness(tyres, axle)
    if tyres.model == "report":
        return report_force(alpha, axle_mass(vehicle, axle), ops)
    if tyres.model == "magic_formula":
        return magic_formula(alpha, stiffness, tyres.friction_coefficient * axle_load(vehicle, axle),
                             tyres.shape_factor, tyres.curvature_factor, ops)
    raise ValueError(f"unknown tyre model {tyres.model!r}")


def linear_force(alpha, stiffness: float):
    """Linear tyre :math:`F_y = -C_\\alpha\\,\\alpha` [N] (Milliken & Milliken 1995, ch. 5).

    Parameters
    ----------
    alpha : float or numpy.ndarray
        Slip angle [rad].
    stiffness : float
        Cornering stiffness magnitude C_α [N/rad].
    """
    return -stiffness * alpha


REPORT_STIFFNESS_PER_KG = 150.0
"""Slope at zero slip of the study's function per kg of axle mass, 15 * 10 [N/rad/kg]."""


def report_force(alpha, mass: float, ops=NUMPY):
    """The study's tyre function exactly as printed, signed to oppose the slip [N].

    .. math:: F_y = -\\left[M \\cdot 15 \\sin(10\\alpha)
              - 0.95\\,(10\\alpha - \\arctan(10\\alpha))\\right]

    with M the static axle *mass* [kg] (588.9 front, 317.1 rear for a = 0.89 m). Source: the
    study's "Tyre function" section (its Function 2, LAT_F_LEAD_TYRE / LAT_F_REAR_TYRE,
    "multiplied by -1"). It is a garbled Magic Formula (compare :func:`magic_formula`,
    D sin(C atan(Bα - E(Bα - atan Bα)))): the sine has no arctangent in it, and the curvature
    term (Bα - atan Bα), which belongs inside that arctangent, stands outside the sine. It
    adds at most 0.95 * (10α - atan 10α), about 12 N at 12°, and is not scaled by M;
    the force peaks at 15 M [N] (1.53 times the axle weight) near α = 9° and, because
    sin(10α) is periodic, it *reverses* beyond α = 18° (π/10) - the study looked at ±12°
    only. Its slope at zero is 150 M [N/rad], proportional to the axle load at both ends,
    so the car is neutral-steer in its linear range.

    Parameters
    ----------
    alpha : float or numpy.ndarray
        Slip angle [rad].
    mass : float
        Static axle mass M [kg] (:func:`axle_mass`).
    ops : namespace, optional
    """
    x = 10.0 * alpha
    return -(mass * 15.0 * ops.sin(x) - 0.95 * (x - ops.atan(x)))


def magic_formula(alpha, stiffness: float, peak: float, shape: float, curvature: float,
                  ops=NUMPY):
    """Pacejka's Magic Formula for the lateral force, signed to oppose the slip [N].

    .. math:: F_y = -D \\sin\\left(C \\arctan\\left(B\\alpha
              - E\\,(B\\alpha - \\arctan B\\alpha)\\right)\\right),
              \\qquad B = \\frac{C_\\alpha}{C D}

    so the slope at zero slip is -B C D = -C_α (the linear tyre's) and the peak is D
    (reached at a finite slip for C > 1). Source: Pacejka, *Tyre and Vehicle Dynamics*
    (2005), sec. 4.3.2, without the shifts S_H, S_V.

    Parameters
    ----------
    alpha : float or numpy.ndarray
        Slip angle [rad].
    stiffness : float
        Cornering stiffness magnitude C_α = B C D [N/rad].
    peak : float
        Peak factor D = μ F_z [N].
    shape, curvature : float
        Shape factor C and curvature factor E [-].
    ops : namespace, optional
    """
    b = stiffness / (shape * peak)
    x = b * alpha
    return -peak * ops.sin(shape * ops.atan(x - curvature * (x - ops.atan(x))))


def axle_mass(vehicle: Vehicle, axle: str) -> float:
    """Static axle mass [kg]: m b / l on the front axle, m a / l on the rear.

    The study's F_R_RATIO, MF and MR functions (its Functions 3-5): the mass splits by the
    CoG position, so moving the CoG moves the loads (588.9 / 317.1 kg for a = 0.89 m).
    """
    if axle == "front":
        lever = vehicle.cog_to_rear_axle
    elif axle == "rear":
        lever = vehicle.cog_to_front_axle
    else:
        raise ValueError(f"axle must be 'front' or 'rear', not {axle!r}")
    return vehicle.mass * lever / vehicle.wheelbase


def axle_load(vehicle: Vehicle, axle: str) -> float:
    """Static axle load F_z = g * :func:`axle_mass` [N] (g = :data:`~exu_bicycle.schema.GRAVITY`)."""
    return GRAVITY * axle_mass(vehicle, axle)


def slope_at_zero(tyres: Tyres, axle: str, vehicle: Vehicle) -> float:
    """Cornering stiffness magnitude -dF_y/dα at α = 0 [N/rad] of the chosen model.

    C_α for ``linear`` and ``magic_formula`` (B C D = C_α by construction), 150 M for the
    study's function (the curvature term has zero slope at zero), the file's axle K_y for
    ``tir`` (:func:`cornering_stiffness`).
    """
    if tyres.model == "report":
        return REPORT_STIFFNESS_PER_KG * axle_mass(vehicle, axle)
    return cornering_stiffness(tyres, axle, vehicle)


def force_curves(tyres: Tyres, vehicle: Vehicle, alpha) -> dict[str, dict[str, np.ndarray]]:
    """Front and rear lateral force [N] of every tyre model at the slip angles ``alpha`` [rad].

    Each model keeps the other settings of ``tyres`` (cornering stiffness, μ, C, E), so the
    curves compare like with like. Returns ``{model: {"front": F_yf, "rear": F_yr}}`` in the
    order of :attr:`Tyres.MODELS`; ``tir`` only when the scenario's tyres are files (the other
    models need none).
    """
    alpha = np.asarray(alpha, dtype=float)
    models = [model for model in Tyres.MODELS if model != "tir" or tyres.model == "tir"]
    # the steady curves have no lag: "file" lengths would not be allowed on the other models
    steady = {"relaxation_length_front": 0.0, "relaxation_length_rear": 0.0}
    return {model: {axle: np.asarray(lateral_force(replace(tyres, model=model, **steady), axle,
                                                   alpha, vehicle=vehicle), dtype=float)
                    for axle in ("front", "rear")}
            for model in models}


TYRE_CURVE_RANGE_DEG = 12.0
"""Slip-angle range of the study's tyre plot, ±12° (±π/15 rad) [deg]."""


def tyre_curve_table(scenario, points: int = 241) -> dict[str, np.ndarray]:
    """The ``tyre-curve`` table: slip angle [deg] and each model's axle forces [N].

    Columns ``slip_angle_deg`` (``points`` values over ±:data:`TYRE_CURVE_RANGE_DEG`, 0.1°
    apart by default) and ``<model>_front_N``, ``<model>_rear_N`` for every model of
    :func:`force_curves`, from the scenario's vehicle and tyre settings.
    """
    slip_deg = np.linspace(-TYRE_CURVE_RANGE_DEG, TYRE_CURVE_RANGE_DEG, points)
    columns = {"slip_angle_deg": slip_deg}
    for model, axles in force_curves(scenario.tyres, scenario.vehicle, np.radians(slip_deg)).items():
        for axle, force in axles.items():
            columns[f"{model}_{axle}_N"] = force
    return columns


def cornering_stiffness(tyres: Tyres, axle: str, vehicle: Vehicle | None = None) -> float:
    """Cornering stiffness magnitude C_α [N/rad] of the front or rear axle: the scenario keys,
    or for ``tir`` the file's axle K_y at the static axle load F_z of ``vehicle``,

    .. math:: C_α = n\\,|K_{yα}(F_z / n)|

    (n = ``vehicle.tyres_per_axle``; :func:`exu_bicycle.physics.pacejka.axle_cornering_stiffness`).
    """
    if axle not in ("front", "rear"):
        raise ValueError(f"axle must be 'front' or 'rear', not {axle!r}")
    if tyres.model == "tir":
        if vehicle is None:
            raise ValueError("tyre model 'tir' needs the vehicle for its axle loads")
        return float(pacejka.axle_cornering_stiffness(tyres.tyre(axle), axle_load(vehicle, axle),
                                                      vehicle.tyre_count))
    if axle == "front":
        return tyres.cornering_stiffness_front
    return tyres.cornering_stiffness_rear


def relaxation_lengths(tyres: Tyres, vehicle: Vehicle) -> tuple[float, float]:
    """Front and rear relaxation lengths σ [m] of the slip lag σ/u dα'/dt + α' = α.

    The keys' lengths, or for ``"file"`` the file's σ_α at the static tyre load F_z / n
    (:func:`exu_bicycle.physics.pacejka.relaxation_length`; PAC2002 / MF 5.2: p_Ty1 sin(2
    atan(F_z / (p_Ty2 F'_z0))) R_0 λ_Fz0 λ_σα, Pacejka 2nd ed. sec. 7.2). 0 is no lag.
    """
    lengths = []
    for axle in ("front", "rear"):
        value = getattr(tyres, f"relaxation_length_{axle}")
        if value == FROM_FILE:
            load = axle_load(vehicle, axle) / vehicle.tyre_count
            value = float(pacejka.relaxation_length(tyres.tyre(axle), load))
        lengths.append(float(value))
    return lengths[0], lengths[1]
