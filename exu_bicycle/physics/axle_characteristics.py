"""Quasi-static axle characteristics with lateral load transfer, and each axle's limit lateral
acceleration (pure numpy: post-processing, not a model force).

Pacejka, *Tire and Vehicle Dynamics*, 2nd ed., 2006, ch. 1 (sec. 1.3, the handling diagram):
in a steady turn each axle's lateral force is its share of m a_y, so F_yi / F_zi = a_y / g
for both axles (F_zi the static axle load, no a_x). The *axle characteristic* is F_yi / F_zi
against the axle's slip angle α_i, with the two tyres of the axle at the loads the lateral
transfer of that a_y gives them (:mod:`.load_transfer`): for each α the value y solves

.. math:: y = F_{yi}(\\alpha;\\; F_{zi}/2 - \\Delta F_{zi}(y g),\\; F_{zi}/2
              + \\Delta F_{zi}(y g)) / F_{zi}

(found by bisection: with load-sensitive tyres the right side falls as y grows). The axle's
limit is the largest y it can hold,

.. math:: y_i^{lim} = \\max\\{y : \\max_\\alpha F_{yi}(\\alpha; y) \\ge y\\,F_{zi}\\}

With load-sensitive tyres (the friction coefficient falls with the load) the transfer lowers
the sum of the inner and outer tyres' peaks, so the axle taking the larger share of the roll
stiffness (and so of the transfer) reaches its limit at a lower a_y: more front roll stiffness
means earlier limit understeer. A linear tyre has no load sensitivity and shows nothing.

The slip is taken as a left turn (a_y > 0, the left tyres inner), α_i = -|α| in ISO signs, the
characteristic reported positive. Tyre models (:func:`axle_law`):

- ``tir``: the axle's tyre property file, a left and a mirrored right tyre at their own loads
  (:func:`file_axle_force`);
- ``magic_formula``: per wheel the scenario's Magic Formula with the load-sensitivity law
  (:func:`magic_formula_axle_force`) D_w = μ (1 + k df_z) F_z, C_αw = (C_α / 2)(1 + k df_z)
  F_z / F_z0, df_z = (F_z - F_z0) / F_z0, F_z0 the static wheel load, k =
  :data:`LOAD_SENSITIVITY` (so B = C_α / (2 F_z0 μ C) keeps the curve's shape, and at no
  transfer the axle is the scenario's: slope C_α, peak μ F_zi).
"""
from __future__ import annotations

import numpy as np

from ..parameters import Scenario, Vehicle
from ..schema import GRAVITY
from . import pacejka
from .load_transfer import lateral_transfer, side_loads, static_axle_loads, transfer_on
from .tyres import magic_formula

LOAD_SENSITIVITY = -0.15
"""k of the Magic Formula's load-sensitivity law, dμ/μ per df_z [-]: of the order of the public
PAC2002 files' p_Dy2 / p_Dy1 (-0.19 for Chrono's 185/80 R14, -0.17 for its sedan tyre)."""

LIMIT_SLIP_DEG = 30.0
"""The slip range searched for an axle's peak force, 0 to this [deg]."""

AXLES = ("front", "rear")


def file_axle_force(tyre, alpha, left_load, right_load, tyres_per_axle: int = 2):
    """Axle lateral force [N] of a tyre file's tyres: the left side's tyres at ``left_load``
    shared, the right side's (mirrored) at ``right_load`` (one tyre: both loads on it)."""
    if tyres_per_axle == 1:
        return _lifted(tyre, alpha, left_load + right_load, "left")
    left, right = (tyres_per_axle + 1) // 2, tyres_per_axle // 2
    return (left * _lifted(tyre, alpha, left_load / left, "left")
            + right * _lifted(tyre, alpha, right_load / right, "right"))


LIFT_FLOOR = 1e-3
"""Below this share of F'_z0 a file tyre's force is scaled down linearly to 0 at F_z = 0 (a
lifted wheel; the Magic Formula's B = K / (C D) has no value at D = 0)."""


def _lifted(tyre, alpha, load, side: str):
    """The file tyre's F_y at ``load``, continuous down to 0 at lift-off: F_y(max(F_z, f)) ·
    min(F_z / f, 1), f = :data:`LIFT_FLOOR` F'_z0."""
    floor = LIFT_FLOOR * pacejka.nominal_load(tyre)
    load = np.asarray(load, dtype=float)
    return (pacejka.lateral_force(tyre, alpha, np.maximum(load, floor), side=side)
            * np.minimum(load / floor, 1.0))


def magic_formula_axle_force(alpha, left_load, right_load, static_load, stiffness, mu, shape,
                             curvature, load_sensitivity: float = LOAD_SENSITIVITY):
    """Axle lateral force [N] of two Magic Formula wheels with the load-sensitivity law of the
    module docstring, at wheel loads ``left_load``, ``right_load`` [N] (axle ``static_load``,
    ``stiffness`` C_α [N/rad], μ, C, E the scenario's)."""
    nominal = 0.5 * static_load
    force = 0.0
    for load in (left_load, right_load):
        change = (load - nominal) / nominal
        factor = (1.0 + load_sensitivity * change) * load / nominal
        # a wheel is the axle's curve at half its stiffness and peak, times the factor
        force = force + factor * magic_formula(alpha, 0.5 * stiffness, mu * nominal, shape,
                                               curvature)
    return force


LOAD_SENSITIVE_MODELS = ("tir", "magic_formula")
"""The tyre models whose axle force depends on the two wheel loads (:func:`axle_law`)."""


def has_axle_characteristics(scenario: Scenario) -> bool:
    """Whether the car has axle characteristics with load transfer: a CoG height
    (:func:`.load_transfer.transfer_on`) and load-sensitive tyres (:data:`LOAD_SENSITIVE_MODELS`)."""
    return transfer_on(scenario.vehicle) and scenario.tyres.model in LOAD_SENSITIVE_MODELS


def axle_law(scenario: Scenario, axle: str):
    """``law(alpha, left_load, right_load)`` -> the axle's lateral force [N], by the scenario's
    tyre model (module docstring); a ValueError for the models without load sensitivity."""
    tyres, vehicle = scenario.tyres, scenario.vehicle
    if tyres.model == "tir":
        tyre, count = tyres.tyre(axle), vehicle.tyre_count
        return lambda alpha, left, right: file_axle_force(tyre, alpha, left, right, count)
    if tyres.model == "magic_formula":
        load = static_axle_loads(vehicle)[AXLES.index(axle)]
        stiffness = getattr(tyres, f"cornering_stiffness_{axle}")
        return lambda alpha, left, right: magic_formula_axle_force(
            alpha, left, right, load, stiffness, tyres.friction_coefficient,
            tyres.shape_factor, tyres.curvature_factor)
    raise ValueError(f"tyre model {tyres.model!r} has no load sensitivity: the axle "
                     "characteristics need \"tir\" or \"magic_formula\"")


def _loads(vehicle: Vehicle, axle: str, ratio):
    """(left, right) wheel loads of ``axle`` at a_y = ratio g (a left turn)."""
    load = static_axle_loads(vehicle)[AXLES.index(axle)]
    transfer = lateral_transfer(vehicle, np.asarray(ratio, dtype=float) * GRAVITY)
    return side_loads(load, transfer[AXLES.index(axle)])


def _bisect(rising, low: float, high: float, shape, steps: int = 60):
    """Largest y in [low, high] with rising(y) <= 0 (elementwise over ``shape``)."""
    low, high = np.full(shape, low), np.full(shape, high)
    for _ in range(steps):
        middle = 0.5 * (low + high)
        below = rising(middle) <= 0.0
        low, high = np.where(below, middle, low), np.where(below, high, middle)
    return 0.5 * (low + high)


def axle_characteristic(vehicle: Vehicle, law, axle: str, alpha, ceiling: float = 3.0):
    """F_yi / F_zi [-] of ``axle`` at the slip-angle magnitudes ``alpha`` [rad], with the lateral
    transfer of a_y = (F_yi / F_zi) g (module docstring; ``law`` from :func:`axle_law`).

    ``ceiling`` bounds the bisection [-] (no road tyre holds 3 g)."""
    alpha = np.asarray(alpha, dtype=float)
    load = static_axle_loads(vehicle)[AXLES.index(axle)]

    def excess(ratio):
        left, right = _loads(vehicle, axle, ratio)
        return ratio - law(-alpha, left, right) / load
    return _bisect(excess, 0.0, ceiling, alpha.shape)


def peak_axle_force(vehicle: Vehicle, law, axle: str, ratio, points: int = 3001):
    """max over 0 <= |α| <= :data:`LIMIT_SLIP_DEG` of the axle force [N] at the wheel loads of
    a_y = ratio g (a grid of ``points`` slips, 0.01° apart by default: the peak is flat, so
    the grid costs ~1e-6 of it)."""
    left, right = _loads(vehicle, axle, ratio)
    slips = np.radians(np.linspace(0.0, LIMIT_SLIP_DEG, points))
    return float(np.max(law(-slips, left, right)))


def limit_lateral_acceleration(vehicle: Vehicle, law, axle: str, ceiling: float = 3.0) -> float:
    """The axle's limit a_y / g [-]: the largest y whose transfer leaves the axle a peak force of
    at least y F_zi (module docstring), by bisection on y."""
    load = static_axle_loads(vehicle)[AXLES.index(axle)]

    def excess(ratio):  # one value at a time: the peak is a search over the slip
        return np.array([ratio.item() * load - peak_axle_force(vehicle, law, axle, ratio.item())])
    return float(_bisect(excess, 0.0, ceiling, (1,), steps=50)[0])


CURVE_ACCELERATIONS_G = (0.0, 0.3, 0.6, 0.9)
"""The lateral accelerations a_y / g [-] whose load transfer the axle-curve table draws."""
CURVE_RANGE_DEG = 15.0
"""The axle-curve table's slip range, 0 to this [deg] (past every shipped tyre's peak)."""


def axle_curve_table(scenario: Scenario, accelerations=CURVE_ACCELERATIONS_G,
                     range_deg: float = CURVE_RANGE_DEG, points: int = 301) -> dict:
    """The axle characteristics as columns: ``slip_angle_deg`` |α| [deg], then per axle
    ``<axle>_Fy_per_Fz_at_<y>g`` (F_yi / F_zi [-] with the two tyres at the loads of the fixed
    a_y = y g, for each of ``accelerations``) and ``<axle>_characteristic_Fy_per_Fz`` (the
    handling diagram's curve, the transfer of a_y = (F_yi / F_zi) g: :func:`axle_characteristic`).

    Raises ValueError for tyres without load sensitivity (:func:`axle_law`)."""
    vehicle = scenario.vehicle
    alpha = np.radians(np.linspace(0.0, range_deg, points))
    columns = {"slip_angle_deg": np.degrees(alpha)}
    for axle in AXLES:
        law, load = axle_law(scenario, axle), static_axle_loads(vehicle)[AXLES.index(axle)]
        for ratio in accelerations:
            left, right = _loads(vehicle, axle, ratio)
            columns[f"{axle}_Fy_per_Fz_at_{ratio:g}g"] = law(-alpha, left, right) / load
        columns[f"{axle}_characteristic_Fy_per_Fz"] = axle_characteristic(vehicle, law, axle, alpha)
    return columns


def axle_limits(scenario: Scenario) -> dict[str, float]:
    """Each axle's limit a_y / g [-] (:func:`limit_lateral_acceleration`), ``{"front": ...,
    "rear": ...}``; ValueError for tyres without load sensitivity."""
    return {axle: limit_lateral_acceleration(scenario.vehicle, axle_law(scenario, axle), axle)
            for axle in AXLES}


__all__ = ["CURVE_ACCELERATIONS_G", "CURVE_RANGE_DEG", "LIFT_FLOOR", "LIMIT_SLIP_DEG",
           "LOAD_SENSITIVE_MODELS", "LOAD_SENSITIVITY", "axle_characteristic", "axle_curve_table",
           "axle_law", "axle_limits", "file_axle_force", "has_axle_characteristics",
           "limit_lateral_acceleration", "magic_formula_axle_force", "peak_axle_force"]
