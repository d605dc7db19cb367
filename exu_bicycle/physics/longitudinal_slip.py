"""Pure longitudinal slip force F_x0(κ, F_z) of a tyre property file (PAC2002 / MF 5.2), on an
``ops`` namespace like :mod:`.pacejka`'s lateral force.

At zero camber, no turn slip (ζ = 1) and constant speed (Pacejka, *Tire and Vehicle Dynamics*,
2nd ed., 2006, sec. 4.3.2, (4.E9)-(4.E18); MSC Adams PAC2002):

.. math::
    \\kappa_x = \\kappa + S_{Hx}, \\quad S_{Hx} = (p_{Hx1} + p_{Hx2} df_z)\\lambda_{Hx},
    \\quad S_{Vx} = F_z (p_{Vx1} + p_{Vx2} df_z)\\lambda_{Vx}\\lambda_{\\mu x}

    C_x = p_{Cx1}\\lambda_{Cx}, \\quad \\mu_x = (p_{Dx1} + p_{Dx2} df_z)\\lambda_{\\mu x},
    \\quad D_x = \\mu_x F_z

    E_x = (p_{Ex1} + p_{Ex2} df_z + p_{Ex3} df_z^2)(1 - p_{Ex4}\\,\\mathrm{sgn}\\,\\kappa_x)
          \\lambda_{Ex} \\le 1

    K_{x\\kappa} = F_z (p_{Kx1} + p_{Kx2} df_z) \\exp(p_{Kx3} df_z)\\lambda_{Kx},
    \\quad B_x = K_{x\\kappa} / (C_x D_x)

    F_{x0} = D_x \\sin(C_x \\arctan(B_x\\kappa_x - E_x(B_x\\kappa_x - \\arctan B_x\\kappa_x)))
             + S_{Vx}

with df_z of :func:`exu_bicycle.physics.pacejka.load_change`. κ > 0 drives (F_x > 0), κ < 0
brakes. The camber term p_Dx3 drops out (the planar car has none). MF 6.x files
(pressure terms, degressive λ'_μx) are not covered: :func:`has_longitudinal` is False for them.
"""
from __future__ import annotations

import math

from ..mathops import MATH, NUMPY
from ..tyre_files import MF52, TyreFile
from .pacejka import load_change

LONGITUDINAL_KEYS = ("PCX1", "PDX1", "PDX2", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2",
                     "PKX3", "PHX1", "PHX2", "PVX1", "PVX2")
"""Coefficients F_x0 needs (MF 5.2); the scaling factors λ are 1 when absent."""


def has_longitudinal(tyre: TyreFile) -> bool:
    """Whether the file has every :data:`LONGITUDINAL_KEYS` coefficient (MF 5.2 / PAC2002)."""
    return tyre.equations == MF52 and all(tyre.has(key) for key in LONGITUDINAL_KEYS)


def friction_coefficient_x(tyre: TyreFile, fz):
    """μ_x(F_z) = (p_Dx1 + p_Dx2 df_z) λ_μx [-]: the peak longitudinal force is μ_x F_z."""
    return ((tyre.number("PDX1") + tyre.number("PDX2") * load_change(tyre, fz))
            * tyre.scale("LMUX"))


def slip_stiffness(tyre: TyreFile, fz, ops=NUMPY):
    """K_xκ(F_z) = F_z (p_Kx1 + p_Kx2 df_z) exp(p_Kx3 df_z) λ_Kx = dF_x0/dκ_x at κ_x = 0 [N]."""
    dfz = load_change(tyre, fz)
    return (fz * (tyre.number("PKX1") + tyre.number("PKX2") * dfz)
            * ops.exp(tyre.number("PKX3") * dfz) * tyre.scale("LKX"))


def _curvature(tyre: TyreFile, fz):
    dfz = load_change(tyre, fz)
    return ((tyre.number("PEX1") + tyre.number("PEX2") * dfz + tyre.number("PEX3") * dfz ** 2)
            * tyre.scale("LEX"))


def _shifts(tyre: TyreFile, fz):
    dfz = load_change(tyre, fz)
    horizontal = (tyre.number("PHX1") + tyre.number("PHX2") * dfz) * tyre.scale("LHX")
    vertical = (fz * (tyre.number("PVX1") + tyre.number("PVX2") * dfz)
                * tyre.scale("LVX") * tyre.scale("LMUX"))
    return horizontal, vertical


def longitudinal_force(tyre: TyreFile, kappa, fz, ops=NUMPY):
    """F_x0(κ, F_z) [N], pure longitudinal slip (module docstring).

    Parameters
    ----------
    tyre : TyreFile
        An MF 5.2 / PAC2002 file with :data:`LONGITUDINAL_KEYS`.
    kappa : float, numpy.ndarray or symbolic
        Slip ratio κ [-] (> 0 driving).
    fz : float, numpy.ndarray or symbolic
        Vertical load [N] (> 0).
    ops : namespace, optional
    """
    load_ops = MATH if isinstance(fz, (int, float)) else ops
    horizontal, vertical = _shifts(tyre, fz)
    kappa_x = kappa + horizontal
    shape = tyre.number("PCX1") * tyre.scale("LCX")
    peak = friction_coefficient_x(tyre, fz) * fz
    curvature = _curvature(tyre, fz)
    positive = load_ops.minimum(curvature * (1.0 - tyre.number("PEX4")), 1.0)
    negative = load_ops.minimum(curvature * (1.0 + tyre.number("PEX4")), 1.0)
    zero = 0.0 * kappa_x
    curvature = ops.where(kappa_x < 0.0, zero + negative, zero + positive)
    x = slip_stiffness(tyre, fz, load_ops) / (shape * peak) * kappa_x
    return peak * ops.sin(shape * ops.atan(x - curvature * (x - ops.atan(x)))) + vertical


def peak_slip(tyre: TyreFile, fz, sign: float = 1.0, ops=NUMPY, steps: int = 60):
    """The slip ratio κ_p of the peak of F_x0 on the side ``sign`` (+1 driving, -1 braking).

    The peak is where C_x arctan(φ) = π/2, φ = B_x κ_x - E_x(B_x κ_x - arctan B_x κ_x), i.e.
    φ = tan(π / (2 C_x)) (C_x > 1). φ(u) = (1 - E_x) u + E_x arctan u is monotone in u = B_x κ_x
    for E_x < 1 (its slope 1 - E_x u²/(1 + u²) > 0), so u is found by ``steps`` bisections on
    [0, U], U = 1e3 (ops only: the same count on every value); κ_p = sign u / B_x - S_Hx. A
    file with C_x <= 1 has no peak: F_x0 rises to D_x as κ -> ∞; then κ_p = sign (100 % slip).
    """
    shape = tyre.number("PCX1") * tyre.scale("LCX")
    if shape <= 1.0:
        return sign + 0.0 * fz
    target = math.tan(math.pi / (2.0 * shape))
    curvature = _curvature(tyre, fz)
    curvature = ops.minimum(curvature * (1.0 - sign * tyre.number("PEX4")), 1.0)
    low, high = 0.0 * fz, 0.0 * fz + 1e3
    for _ in range(steps):
        middle = 0.5 * (low + high)
        phi = (1.0 - curvature) * middle + curvature * ops.atan(middle)
        below = phi < target
        low, high = ops.where(below, middle, low), ops.where(below, high, middle)
    stiffness = slip_stiffness(tyre, fz, ops) / (shape * friction_coefficient_x(tyre, fz) * fz)
    horizontal, _ = _shifts(tyre, fz)
    return sign * 0.5 * (low + high) / stiffness - horizontal


__all__ = ["LONGITUDINAL_KEYS", "friction_coefficient_x", "has_longitudinal",
           "longitudinal_force", "peak_slip", "slip_stiffness"]
