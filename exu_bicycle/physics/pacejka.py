"""Pure-slip lateral force of a tyre property file: Magic Formula with load dependence.

The laws of a :class:`~exu_bicycle.tyre_files.TyreFile`, written once against an ``ops`` math
namespace (:mod:`exu_bicycle.mathops`) like every force law, so they run on numpy arrays,
plain floats and Exudyn symbolic expressions. The coefficients are read in Python when a
formula is built (once, when a symbolic user function is recorded); only the slip angle (and
the load, when it moves) goes through ``ops``.

Equations, at zero camber (the planar bicycle has none: every camber term, PDY3, PEY4, PKY3,
PKY5, PKY6, PHY3, PVY3, PVY4, drops out), no turn slip (the ζ factors are 1) and pure side
slip (no longitudinal slip, no combined-slip weighting):

.. math::
    F'_{z0} = F_{z0}\\lambda_{Fz0}, \\quad df_z = (F_z - F'_{z0}) / F'_{z0},
    \\quad \\alpha_y = \\alpha + S_{Hy}

    S_{Hy} = (p_{Hy1} + p_{Hy2} df_z)\\lambda_{Hy},
    \\quad S_{Vy} = F_z (p_{Vy1} + p_{Vy2} df_z)\\lambda_{Vy}\\lambda'_{\\mu y}

    C_y = p_{Cy1}\\lambda_{Cy},
    \\quad \\mu_y = (p_{Dy1} + p_{Dy2} df_z)\\,\\Pi_\\mu\\,\\lambda_{\\mu y},
    \\quad D_y = \\mu_y F_z

    E_y = (p_{Ey1} + p_{Ey2} df_z)(1 - p_{Ey3}\\,\\mathrm{sgn}\\,\\alpha_y)\\lambda_{Ey} \\le 1,
    \\quad B_y = K_{y\\alpha} / (C_y D_y)

    F_y = D_y \\sin(C_y \\arctan(B_y\\alpha_y - E_y(B_y\\alpha_y - \\arctan B_y\\alpha_y))) + S_{Vy}

with the cornering stiffness (:func:`cornering_stiffness`)

- PAC2002 / MF 5.2 (Pacejka, *Tire and Vehicle Dynamics*, 2nd ed., sec. 4.3.2, (4.E19-28)):
  :math:`K_{y\\alpha} = p_{Ky1} F'_{z0} \\sin(2\\arctan(F_z / (p_{Ky2} F'_{z0})))\\lambda_{Ky}`,
  :math:`\\Pi_\\mu = 1`, :math:`\\lambda'_{\\mu y} = \\lambda_{\\mu y}` (as MSC Adams' PAC2002);
- MF 6.1 / 6.2 (Besselink, Schmeitz, Pacejka 2010; Pacejka 3rd ed. (4.E25)):
  :math:`K_{y\\alpha} = p_{Ky1} F'_{z0} (1 + p_{py1} dp_i)
  \\sin(p_{Ky4}\\arctan(F_z / (p_{Ky2} F'_{z0} (1 + p_{py2} dp_i))))\\lambda_{Ky}`,
  :math:`\\Pi_\\mu = 1 + p_{py3} dp_i + p_{py4} dp_i^2` with the file's INFLPRES against NOMPRES,
  and the degressive :math:`\\lambda'_{\\mu y} = 10\\lambda_{\\mu y} / (1 + 9\\lambda_{\\mu y})`
  in the vertical shift ((4.E8), A_μ = 10). MF 6.2 has the same pure-slip lateral force.

The slip is the angle α itself, as MF-Tyre, Adams and Chrono evaluate it; the book's large-slip
variant α* = tan α (4.E3) is ``slip="tangent"``. Signs are ISO (W-axis, as .tir files are
written): α > 0 is a contact point sliding to the left and the force is negative there
(K_yα < 0). ``TYRESIDE`` names the side the file describes; a tyre on the other side of the
car is its mirror image, :math:`F_y^R(\\alpha) = -F_y^L(-\\alpha)` (:func:`lateral_force`), so an
axle of a left and a right tyre (:func:`axle_force`) has no force at zero slip, whatever the
file's shifts (conicity, ply steer).
"""
from __future__ import annotations

from ..mathops import MATH, NUMPY
from ..tyre_files import MF6, TyreFile, TyreFileError, pressure_change

SIDES = ("left", "right")
"""Sides of the car a tyre can be on."""

DEGRESSIVE_FRICTION = 10.0
"""A_μ of MF 6.x's degressive friction scaling in the shifts, (4.E8) [-]."""


def nominal_load(tyre: TyreFile) -> float:
    """Scaled nominal load F'_z0 = FNOMIN LFZO [N]."""
    return tyre.number("FNOMIN") * tyre.scale("LFZO")


def load_change(tyre: TyreFile, fz):
    """Normalised load change df_z = (F_z - F'_z0) / F'_z0 [-] at the load ``fz`` [N]."""
    nominal = nominal_load(tyre)
    return (fz - nominal) / nominal


def cornering_stiffness(tyre: TyreFile, fz, ops=NUMPY):
    """Cornering stiffness K_yα(F_z) = dF_y/dα_y at α_y = 0 [N/rad] (negative: ISO signs).

    PAC2002 / MF 5.2: p_Ky1 F'_z0 sin(2 atan(F_z / (p_Ky2 F'_z0))) λ_Ky, largest (p_Ky1
    F'_z0 λ_Ky) at F_z = p_Ky2 F'_z0. MF 6.x: p_Ky4 in place of the 2 and the pressure terms
    (module docstring).

    Parameters
    ----------
    tyre : TyreFile
    fz : float, numpy.ndarray or symbolic
        Vertical load [N] (positive).
    ops : namespace, optional
    """
    nominal = nominal_load(tyre)
    if tyre.equations == MF6:
        dpi = pressure_change(tyre)
        peak = tyre.number("PKY1") * nominal * (1.0 + _pressure(tyre, "PPY1") * dpi)
        knee = tyre.number("PKY2") * nominal * (1.0 + _pressure(tyre, "PPY2") * dpi)
        curvature = tyre.number("PKY4")
    else:
        peak = tyre.number("PKY1") * nominal
        knee = tyre.number("PKY2") * nominal
        curvature = 2.0
    return peak * ops.sin(curvature * ops.atan(fz / knee)) * tyre.scale("LKY")


def friction_coefficient(tyre: TyreFile, fz):
    """Peak friction coefficient μ_y(F_z) = (p_Dy1 + p_Dy2 df_z) Π_μ λ_μy [-] (the peak force
    is μ_y F_z; a file with p_Dy1 < 0 (old MF 5.0 fits) has a negative μ_y and the same curve)."""
    mu = (tyre.number("PDY1") + tyre.number("PDY2") * load_change(tyre, fz)) * tyre.scale("LMUY")
    if tyre.equations == MF6:
        dpi = pressure_change(tyre)
        mu = mu * (1.0 + _pressure(tyre, "PPY3") * dpi + _pressure(tyre, "PPY4") * dpi ** 2)
    return mu


def horizontal_shift(tyre: TyreFile, fz):
    """S_Hy(F_z) = (p_Hy1 + p_Hy2 df_z) λ_Hy [rad]."""
    return (tyre.number("PHY1") + tyre.number("PHY2") * load_change(tyre, fz)) * tyre.scale("LHY")


def vertical_shift(tyre: TyreFile, fz):
    """S_Vy(F_z) = F_z (p_Vy1 + p_Vy2 df_z) λ_Vy λ'_μy [N] (λ'_μy module docstring)."""
    scale = tyre.scale("LMUY")
    if tyre.equations == MF6:
        scale = DEGRESSIVE_FRICTION * scale / (1.0 + (DEGRESSIVE_FRICTION - 1.0) * scale)
    return (fz * (tyre.number("PVY1") + tyre.number("PVY2") * load_change(tyre, fz))
            * tyre.scale("LVY") * scale)


def file_force(tyre: TyreFile, alpha, fz, ops=NUMPY, slip: str = "angle"):
    """F_y [N] of the tyre as the file describes it (its own ``TYRESIDE``), ISO signs.

    Parameters
    ----------
    tyre : TyreFile
    alpha : float, numpy.ndarray or symbolic
        Slip angle [rad].
    fz : float, numpy.ndarray or symbolic
        Vertical load [N] (positive; arrays broadcast with ``alpha``).
    ops : namespace, optional
    slip : {"angle", "tangent"}
        The Magic Formula's slip quantity: α (MF-Tyre, Adams, Chrono) or the book's tan α.
    """
    if slip == "tangent":
        alpha = ops.sin(alpha) / ops.cos(alpha)
    elif slip != "angle":
        raise ValueError(f"slip must be 'angle' or 'tangent', not {slip!r}")
    # a load given as a number keeps the load terms numbers (not symbolic constants)
    load_ops = MATH if isinstance(fz, (int, float)) else ops
    dfz = load_change(tyre, fz)
    alpha_y = alpha + horizontal_shift(tyre, fz)
    shape = tyre.number("PCY1") * tyre.scale("LCY")
    peak = friction_coefficient(tyre, fz) * fz
    # E_y on either side of alpha_y = 0 (the sgn term), each at most 1; sgn(0) does not
    # matter: E_y multiplies B alpha_y - atan(B alpha_y) = 0 there
    curvature = (tyre.number("PEY1") + tyre.number("PEY2") * dfz) * tyre.scale("LEY")
    positive = load_ops.minimum(curvature * (1.0 - tyre.number("PEY3")), 1.0)
    negative = load_ops.minimum(curvature * (1.0 + tyre.number("PEY3")), 1.0)
    zero = 0.0 * alpha_y  # where() takes expressions of the slip on every namespace
    curvature = ops.where(alpha_y < 0.0, zero + negative, zero + positive)
    x = cornering_stiffness(tyre, fz, load_ops) / (shape * peak) * alpha_y
    return (peak * ops.sin(shape * ops.atan(x - curvature * (x - ops.atan(x))))
            + vertical_shift(tyre, fz))


def lateral_force(tyre: TyreFile, alpha, fz, ops=NUMPY, side: str = "left", slip: str = "angle"):
    """F_y [N] of the tyre mounted on ``side`` of the car: the file's force on its own side,
    the mirror image -F_y(-α) on the other (:func:`file_force` for the arguments)."""
    if side not in SIDES:
        raise ValueError(f"side must be 'left' or 'right', not {side!r}")
    if side == tyre.side:
        return file_force(tyre, alpha, fz, ops, slip)
    return -file_force(tyre, -alpha, fz, ops, slip)


def axle_force(tyre: TyreFile, alpha, axle_load, tyres_per_axle: int = 2, ops=NUMPY,
               slip: str = "angle"):
    """Lateral force of an axle [N]: ``tyres_per_axle`` tyres, each at its share of the axle
    load, half of them (the odd one on the left) on each side.

    Parameters
    ----------
    tyre : TyreFile
    alpha : float, numpy.ndarray or symbolic
        The axle's slip angle [rad] (every tyre of the planar axle has the same).
    axle_load : float, numpy.ndarray or symbolic
        Vertical load of the whole axle [N].
    tyres_per_axle : int, optional
        1 or more (2 for a car).
    ops : namespace, optional
    slip : {"angle", "tangent"}, optional
    """
    left, right = _split(tyres_per_axle)
    fz = axle_load / tyres_per_axle
    force = left * lateral_force(tyre, alpha, fz, ops, "left", slip)
    if right:
        force = force + right * lateral_force(tyre, alpha, fz, ops, "right", slip)
    return force


def axle_cornering_stiffness(tyre: TyreFile, axle_load, tyres_per_axle: int = 2, ops=NUMPY):
    """Cornering stiffness magnitude of an axle, n |K_yα(F_z / n)| [N/rad] (the scenario's
    C_α convention: positive). The mirrored tyre has the same K_yα; the axle's slope at α = 0
    differs from it by the shifts (S_Hy moves each tyre's origin off α = 0)."""
    _split(tyres_per_axle)
    return -tyres_per_axle * cornering_stiffness(tyre, axle_load / tyres_per_axle, ops)


def relaxation_length(tyre: TyreFile, fz, ops=NUMPY):
    """Lateral relaxation length σ_α(F_z) [m] at zero camber.

    - PAC2002 / MF 5.2 (Pacejka 2nd ed. sec. 7.2; Adams PAC2002):
      σ_α = p_Ty1 sin(2 atan(F_z / (p_Ty2 F'_z0))) R_0 λ_Fz0 λ_σα, R_0 = UNLOADED_RADIUS
      (0 when p_Ty1 = 0: the file has no relaxation data);
    - MF 6.1 / 6.2 (MF-Tyre/MF-Swift 6.x, (A3.10)): σ_α = |K_yα| / C_y with the lateral
      carcass stiffness C_y = LATERAL_STIFFNESS (1 + p_cfy1 df_z + p_cfy2 df_z²)(1 + p_cfy3 dp_i).

    Raises
    ------
    TyreFileError
        A coefficient it needs is missing (one line naming the file and key).
    """
    if tyre.equations == MF6:
        tyre.require(("LATERAL_STIFFNESS", "PCFY1", "PCFY2", "PCFY3"), "the relaxation length")
        dfz = load_change(tyre, fz)
        stiffness = (tyre.number("LATERAL_STIFFNESS")
                     * (1.0 + tyre.number("PCFY1") * dfz + tyre.number("PCFY2") * dfz ** 2)
                     * (1.0 + tyre.number("PCFY3") * pressure_change(tyre)))
        return ops.abs(cornering_stiffness(tyre, fz, ops)) / stiffness
    tyre.require(("PTY1", "PTY2", "UNLOADED_RADIUS"), "the relaxation length")
    peak = tyre.number("PTY1")
    if peak == 0.0:
        return 0.0 * fz
    if tyre.number("PTY2") <= 0.0:
        raise TyreFileError(f"PTY2 = {tyre.number('PTY2'):g}: must be positive when PTY1 is "
                            f"not 0", source=tyre.path)
    return (peak * ops.sin(2.0 * ops.atan(fz / (tyre.number("PTY2") * nominal_load(tyre))))
            * tyre.number("UNLOADED_RADIUS") * tyre.scale("LFZO") * tyre.scale("LSGAL"))


def _pressure(tyre: TyreFile, key: str) -> float:
    """A pressure coefficient; absent means 0 (the reader requires them when dp_i != 0)."""
    return tyre.number(key, 0.0)


def _split(tyres_per_axle) -> tuple[int, int]:
    if isinstance(tyres_per_axle, bool) or not isinstance(tyres_per_axle, int) \
            or tyres_per_axle < 1:
        raise ValueError(f"tyres_per_axle must be a whole number >= 1, not {tyres_per_axle!r}")
    return (tyres_per_axle + 1) // 2, tyres_per_axle // 2


__all__ = ["DEGRESSIVE_FRICTION", "SIDES", "axle_cornering_stiffness", "axle_force",
           "cornering_stiffness", "file_force", "friction_coefficient", "horizontal_shift",
           "lateral_force", "load_change", "nominal_load", "relaxation_length", "vertical_shift"]
