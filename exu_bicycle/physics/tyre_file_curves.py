"""What ``tyre-curve`` and ``linear`` show of a car on tyre property files (``tyres.model =
"tir"``): each axle's file at several loads and its load laws, and the axles' cornering
stiffness and relaxation length at the static loads (pure numpy, from
:mod:`exu_bicycle.physics.pacejka`).
"""
from __future__ import annotations

import math
import os

import numpy as np

from ..tyre_files import TyreFileError
from . import pacejka
from .tyres import TYRE_CURVE_RANGE_DEG, axle_load, relaxation_lengths, slope_at_zero

LOAD_FACTORS = (0.5, 1.0, 1.5)
"""The loads of the Fy(α) curves, as multiples of the file's scaled nominal load F'_z0."""

LOAD_RANGE = (0.1, 2.0)
"""The load laws' range, as multiples of F'_z0."""

AXLES = ("front", "rear")


def slip_table(tyres, points: int = 241) -> dict[str, np.ndarray]:
    """F_y(α) [N] of each axle's file, one left tyre (its ``TYRESIDE`` mirrored when the file is
    a right one) at each of :data:`LOAD_FACTORS` × F'_z0, over ±:data:`TYRE_CURVE_RANGE_DEG`.

    Columns ``slip_angle_deg`` and ``<axle>_Fy_at_<factor>_Fz0_N``."""
    slip_deg = np.linspace(-TYRE_CURVE_RANGE_DEG, TYRE_CURVE_RANGE_DEG, points)
    columns = {"slip_angle_deg": slip_deg}
    for axle in AXLES:
        tyre = tyres.tyre(axle)
        nominal = pacejka.nominal_load(tyre)
        for factor in LOAD_FACTORS:
            columns[f"{axle}_Fy_at_{factor:g}_Fz0_N"] = np.asarray(
                pacejka.lateral_force(tyre, np.radians(slip_deg), factor * nominal), dtype=float)
    return columns


def load_table(tyres, points: int = 96) -> dict[str, np.ndarray]:
    """The load laws of each axle's file over :data:`LOAD_RANGE` × F'_z0 of the front file:
    ``vertical_load_N`` and ``<axle>_Ky_N_per_deg`` (|K_yα|), ``<axle>_mu_y`` (|μ_y|) and
    ``<axle>_sigma_m`` (σ_α, 0 where the file has no relaxation data, NaN where it lacks
    the coefficients)."""
    low, high = LOAD_RANGE
    loads = np.linspace(low, high, points) * pacejka.nominal_load(tyres.tyre("front"))
    columns = {"vertical_load_N": loads}
    for axle in AXLES:
        tyre = tyres.tyre(axle)
        columns[f"{axle}_Ky_N_per_deg"] = np.abs(pacejka.cornering_stiffness(tyre, loads)) \
            * math.pi / 180.0
        columns[f"{axle}_mu_y"] = np.abs(pacejka.friction_coefficient(tyre, loads))
        try:
            sigma = np.asarray(pacejka.relaxation_length(tyre, loads), dtype=float)
        except TyreFileError:
            sigma = np.full_like(loads, np.nan)
        columns[f"{axle}_sigma_m"] = sigma + 0.0 * loads
    return columns


def axle_lines(scenario) -> list[str]:
    """One line per axle: its tyres (file, count, load each), C_α = the axle's K_y at the static
    load, and the relaxation length; ``[]`` for a car neither on tyre files nor lagged."""
    tyres, vehicle = scenario.tyres, scenario.vehicle
    lengths = relaxation_lengths(tyres, vehicle)
    if tyres.model != "tir" and not any(lengths):
        return []
    lines = []
    for axle, sigma in zip(AXLES, lengths):
        stiffness = slope_at_zero(tyres, axle, vehicle)
        what = f"{tyres.model} tyres"
        if tyres.model == "tir":
            count = vehicle.tyre_count
            what = (f"{count} x {os.path.basename(tyres.tyre(axle).path)} at "
                    f"{axle_load(vehicle, axle) / count:.0f} N each")
        source = " (file)" if getattr(tyres, f"relaxation_length_{axle}") == "file" else ""
        lines.append(f"{axle} axle: {what}, cornering stiffness {stiffness * math.pi / 180:.1f} "
                     f"N/deg ({stiffness:.6g} N/rad), relaxation length {sigma:.4g} m{source}")
    return lines


__all__ = ["LOAD_FACTORS", "LOAD_RANGE", "axle_lines", "load_table", "slip_table"]
