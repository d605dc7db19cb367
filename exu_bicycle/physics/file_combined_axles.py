"""An axle whose tyre file has its own combined slip (:func:`.combined_slip.has_combined_slip`):
its tyres' slip ratios κ, the longitudinal force they give and the lateral force left at those
κ (pure functions on ``ops``, :mod:`exu_bicycle.mathops`). What the loaded model runs for such
an axle (:mod:`exu_bicycle.model.loaded`); every other axle takes the friction ellipse of
:mod:`.loaded_axles`.

**Tyre groups** (:func:`tyre_groups`): the axle's tyres on each side are at one load and one
slip, so each side is one group with one slip ratio κ_i: the left tyres (the odd one on the
left) at F_zL / n_L each, the right ones (the file mirrored, :mod:`.combined_slip`) at
F_zR / n_R; an axle of one tyre is one group at F_zL + F_zR.

**The share and its bound.** The axle is asked the longitudinal force D [N] (the speed
controller's drive on a driven axle, or its brakes, :mod:`.force_distribution`). Its tyres
share it in proportion to their loads (as the ellipse path does: each uses about the same
share of its friction): a tyre at F_z is asked d = D F_z / F_z,axle. The ask is clipped to
what the tyre gives on the rising branch of its F_x(κ),

.. math:: \\hat d = \\operatorname{clip}(d,\\; F_x(\\alpha, \\kappa_-, F_z),\\;
                                          F_x(\\alpha, \\kappa_+, F_z))

(F_x the file's combined F_x = G_xα F_x0, :func:`.combined_slip.combined_longitudinal_force`).
κ_± are constants of the axle (:func:`slip_bracket`, Python floats): the pure-slip peaks of
F_x0 (:func:`.longitudinal_slip.peak_slip`), the narrowest over the tyre loads
(0.25, 0.5, ..., 2) x the static tyre load (:data:`BRACKET_LOADS`). A file's κ_p moves with
the load (Chrono's 185/80 R14: κ_p+ = 0.185 at 200 N, 0.155 at 3800 N, 0.140 at 8550 N), so a
bracket at the static load alone would reach past the peak of a heavily loaded tyre, where a
demand has two roots. On [κ_-, κ_+] the pure F_x0 rises at every load of that range and G_xα
grows with |κ| (B_xα = r_Bx1 cos(arctan(r_Bx2 κ)) falls), so F_x rises in κ and d̂ has one
root there. The clip is the bound on what the controller gets: the tyre's own F_x at the
slip angle it runs (a sliding tyre gives G_xα of its drive: 0.5 at α = 10° on Chrono's
185/80 R14); it costs a tyre at most 1.2 % of its pure-slip peak (that file, a light wheel at
0.25 of scenarios/van_tir.toml's static load).

**The slip ratio.** κ_i is the root of F_x(α, κ_i, F_z) = d̂ on [κ_-, κ_+]. The model carries
each κ_i as a coordinate whose residual F_x(α, κ_i, F_z) - d̂ [N] the solver holds at 0
(:func:`axle_forces` with ``kappas``: no bisection in the recorded expression; outside the
bracket the residual goes on as F_x(α, κ_±) + K (κ - κ_±), K the slip stiffness at the static
load, so that a Newton iterate that leaves the bracket meets a rising residual, never the flat
top of F_x past its peak and a singular Jacobian); on numpy and
floats (``kappas=None``: the output columns, the initial κ) it is found by the bisection of
:func:`.combined_slip.slip_ratio` on the same bracket. The axle gives F_x = Σ n_i d̂_i (what
its tyres give at the root) and F_y = Σ n_i F_y(α, κ_i, F_z,i), the file's combined F_y
(:func:`.combined_slip.combined_lateral_force`).

**Lift-off** as the pure-slip axle (:mod:`.loaded_axles`): below f = 10⁻³ F'_z0 a tyre is
evaluated at f and its forces scaled by F_z / f, continuous to 0; its ask at f is D f / F_z,axle
(so the scaled force is still D F_z / F_z,axle) and its residual stays that of a tyre at f.
"""
from __future__ import annotations

from ..mathops import MATH, NUMPY
from ..parameters import Scenario
from . import pacejka
from .axle_characteristics import LIFT_FLOOR
from .combined_slip import (
    combined_lateral_force,
    combined_longitudinal_force,
    has_combined_slip,
    slip_ratio,
)
from .load_transfer import LOAD_FLOOR, static_axle_loads
from .longitudinal_slip import peak_slip, slip_stiffness

AXLES = ("front", "rear")

BRACKET_LOADS = tuple(0.25 * k for k in range(1, 9))
"""Tyre loads over which the slip bracket is the narrowest, x the static tyre load [-]."""


def file_combined_axles(scenario: Scenario) -> tuple[str, ...]:
    """The axles whose file has its own combined slip (``tyres.model = "tir"``)."""
    if scenario.tyres.model != "tir":
        return ()
    return tuple(axle for axle in AXLES if has_combined_slip(scenario.tyres.tyre(axle)))


def tyre_groups(scenario: Scenario, axle: str) -> tuple[tuple[int, str, str], ...]:
    """The axle's groups (tyre count n_i, side, load: ``"left"``, ``"right"`` or ``"both"``)
    (module docstring): one slip ratio each."""
    count = scenario.vehicle.tyre_count
    if count == 1:
        return ((1, "left", "both"),)
    return (((count + 1) // 2, "left", "left"), (count // 2, "right", "right"))


def static_tyre_load(scenario: Scenario, axle: str) -> float:
    """The static load of one of the axle's tyres [N]."""
    return static_axle_loads(scenario.vehicle)[AXLES.index(axle)] / scenario.vehicle.tyre_count


def axle_constants(scenario: Scenario, axle: str) -> tuple[float, float, float]:
    """(κ_-, κ_+, K) of the axle, Python floats (module docstring): the largest braking and the
    smallest driving pure-slip peak over :data:`BRACKET_LOADS` x the static tyre load, and the
    slope K [N] of the residual outside that bracket: the slip stiffness K_xκ at the static
    tyre load (:func:`.longitudinal_slip.slip_stiffness`). The loaded model's force function
    computes them once (:func:`.loaded_axles.car_constants`)."""
    tyre, static = scenario.tyres.tyre(axle), static_tyre_load(scenario, axle)
    loads = [share * static for share in BRACKET_LOADS]
    return (max(float(peak_slip(tyre, load, -1.0, MATH)) for load in loads),
            min(float(peak_slip(tyre, load, 1.0, MATH)) for load in loads),
            float(slip_stiffness(tyre, static, MATH)))


def slip_bracket(scenario: Scenario, axle: str) -> tuple[float, float]:
    """(κ_-, κ_+) [-] of the axle (:func:`axle_constants`)."""
    return axle_constants(scenario, axle)[:2]


def _tyre(tyre, side: str, alpha, load, share, constants, kappa, ops):
    """(F_x, F_y, κ, residual) of one tyre of a group at ``load`` [N] asked ``share`` x the
    axle's demand at its evaluated load (module docstring); ``kappa`` None: the bisection."""
    low_slip, high_slip, outside = constants
    floor = LIFT_FLOOR * pacejka.nominal_load(tyre)
    evaluated, scale = ops.maximum(load, floor), ops.minimum(load / floor, 1.0)
    low = combined_longitudinal_force(tyre, alpha, low_slip, evaluated, ops, side)
    high = combined_longitudinal_force(tyre, alpha, high_slip, evaluated, ops, side)
    ask = ops.minimum(ops.maximum(share * evaluated, low), high)
    if kappa is None:
        kappa = slip_ratio(tyre, ask, alpha, evaluated, ops, side,
                           bracket=(low_slip, high_slip))
    inside = ops.minimum(ops.maximum(kappa, low_slip), high_slip)
    residual = (combined_longitudinal_force(tyre, alpha, inside, evaluated, ops, side)
                + outside * (kappa - inside) - ask)
    lateral = combined_lateral_force(tyre, alpha, kappa, evaluated, ops, side)
    return scale * ask, scale * lateral, kappa, residual


def axle_forces(scenario: Scenario, axle: str, alpha, demand, left_load, right_load,
                kappas=None, ops=NUMPY, constants: tuple | None = None) -> dict:
    """The axle's forces with the file's combined slip (module docstring).

    Parameters
    ----------
    alpha : slip angle [rad]; demand : the longitudinal force asked of the axle D [N];
    left_load, right_load : its wheel loads [N];
    kappas : sequence or None
        κ_i of each :func:`tyre_groups` group (the model's coordinates), or None: found by
        bisection (numpy and floats only: too deep for a symbolic expression).
    constants : tuple, optional
        :func:`axle_constants` of the axle, if the caller has them.

    Returns
    -------
    dict
        ``force``: (F_x, F_y) of the axle in its tyre frame [N]; ``kappas``: κ_i;
        ``residuals``: F_x(α, κ_i, F_z) - d̂_i [N] (0 with ``kappas=None``, to the bisection's
        accuracy).
    """
    tyre = scenario.tyres.tyre(axle)
    constants = axle_constants(scenario, axle) if constants is None else constants
    share = demand / ops.maximum(left_load + right_load, LOAD_FLOOR)
    loads = {"left": left_load, "right": right_load, "both": left_load + right_load}
    fx = fy = 0.0
    found, residuals = [], []
    for k, (count, side, which) in enumerate(tyre_groups(scenario, axle)):
        tyre_fx, tyre_fy, kappa, residual = _tyre(
            tyre, side, alpha, loads[which] / count, share, constants,
            None if kappas is None else kappas[k], ops)
        fx, fy = fx + count * tyre_fx, fy + count * tyre_fy
        found.append(kappa)
        residuals.append(residual)
    return {"force": (fx, fy), "kappas": found, "residuals": residuals}


__all__ = ["BRACKET_LOADS", "LOAD_FLOOR", "axle_constants", "axle_forces", "file_combined_axles",
           "slip_bracket", "static_tyre_load", "tyre_groups"]
