"""The lateral force a tyre keeps while it also carries a longitudinal force F_x (pure functions
on ``ops``, :mod:`exu_bicycle.mathops`): a friction ellipse, or a tyre file's combined slip.

The planar car's axle is *given* F_x (the speed controller's drive or the brakes,
:mod:`.force_distribution`); what it needs is the lateral force left.

**Friction ellipse** (any tyre; :func:`ellipse_factor`, :func:`ellipse_force`):

.. math:: F_y = F_{y0}\\sqrt{1 - s^2}, \\qquad s = \\min(|F_x| / (\\mu_x F_z), 1)

and the tyre gives at most |F_x| <= μ_x F_z (:func:`bounded_force`). The square root has an
infinite slope at s = 1, which a Newton iteration meets as a near-singular Jacobian; it is
smoothed as

.. math:: \\sqrt{w} \\approx \\frac{\\sqrt{w + \\varepsilon^2} - \\varepsilon}
                                   {\\sqrt{1 + \\varepsilon^2} - \\varepsilon},
          \\qquad w = 1 - s^2, \\quad \\varepsilon = 0.05

which is exact at w = 1 (F_x = 0 gives F_y0) and at w = 0 (F_y = 0 at the limit), has the
finite slope 1 / (2 ε (√(1+ε²) - ε)) ≈ 10.5 at w = 0, and differs from √w by at most 0.05
(at w ≈ 0.0025, s ≈ 0.9987; 0.025 at s = 0.9, :data:`SMOOTHING`).

**The file's combined slip** (PAC2002 / MF 5.2, Pacejka, *Tire and Vehicle Dynamics*, 2nd ed.,
2006, sec. 4.3.2, (4.E50)-(4.E67); MSC Adams PAC2002), at zero camber, ζ = 1:

.. math::
    F_x = G_{x\\alpha} F_{x0}(\\kappa), \\quad
    G_{x\\alpha} = \\frac{\\cos(C_{x\\alpha}\\arctan(B_{x\\alpha}\\alpha_S
        - E_{x\\alpha}(B_{x\\alpha}\\alpha_S - \\arctan B_{x\\alpha}\\alpha_S)))}
        {\\cos(C_{x\\alpha}\\arctan(B_{x\\alpha}S_{Hx\\alpha}
        - E_{x\\alpha}(B_{x\\alpha}S_{Hx\\alpha} - \\arctan B_{x\\alpha}S_{Hx\\alpha})))}

    \\alpha_S = \\alpha + S_{Hx\\alpha}, \\; B_{x\\alpha} = r_{Bx1}\\cos(\\arctan(r_{Bx2}\\kappa))
        \\lambda_{x\\alpha}, \\; C_{x\\alpha} = r_{Cx1}, \\; E_{x\\alpha} = r_{Ex1} + r_{Ex2} df_z
        \\le 1, \\; S_{Hx\\alpha} = r_{Hx1}

    F_y = G_{y\\kappa} F_{y0}(\\alpha) + S_{Vy\\kappa}, \\quad G_{y\\kappa}
        \\text{ as } G_{x\\alpha} \\text{ with } \\kappa_S = \\kappa + S_{Hy\\kappa}

    B_{y\\kappa} = r_{By1}\\cos(\\arctan(r_{By2}(\\alpha - r_{By3})))\\lambda_{y\\kappa}, \\;
    C_{y\\kappa} = r_{Cy1}, \\; E_{y\\kappa} = r_{Ey1} + r_{Ey2} df_z \\le 1, \\;
    S_{Hy\\kappa} = r_{Hy1} + r_{Hy2} df_z

    S_{Vy\\kappa} = D_{Vy\\kappa}\\sin(r_{Vy5}\\arctan(r_{Vy6}\\kappa))\\lambda_{Vy\\kappa}, \\quad
    D_{Vy\\kappa} = \\mu_y F_z (r_{Vy1} + r_{Vy2} df_z)\\cos(\\arctan(r_{Vy4}\\alpha))

with F_x0 of :mod:`.longitudinal_slip`, F_y0 and μ_y of :mod:`.pacejka` (λ_xα = LXAL, λ_yκ =
LYKA, λ_Vyκ = LVYKA). A file "has combined slip" (:func:`has_combined_slip`) when it is MF 5.2
with the longitudinal coefficients and RBY1, RBY2, RCY1 with RBY1 RCY1 != 0 (the other r
coefficients are 0 when absent): Chrono's 185/80 R14 van tyre does; the sedan's file has no r
coefficients and the truck file has them all 0 (G_yκ = 1: no reduction, a fit without
combined-slip data), so both take the ellipse. The tyre's right-hand mirror is
F_y^R(α, κ) = -F_y^L(-α, κ), F_x^R(α, κ) = F_x^L(-α, κ).

**κ from F_x** (:func:`slip_ratio`): the slip ratio at which the combined F_x(α, κ) equals the
demand, by bisection on [κ_p-, κ_p+] (the pure-slip peaks, :func:`.longitudinal_slip.peak_slip`);
a demand beyond what the tyre gives there ends at the bracket's end: the tyre delivers its
most, F_x(α, κ_p). The bisection is a fixed count of ``ops.where`` steps (no Python ``if`` on a
state value), cheap on numpy and floats; recorded as an Exudyn symbolic expression it would be a
tree of that depth, so the model carries κ as a state instead: each tyre group's slip ratio is
a coordinate of the loaded model's node, its residual F_x(α, κ) - d̂ held at 0 by the solver
(:mod:`.file_combined_axles`, :mod:`exu_bicycle.model.loaded`); the bisection (on the axle's
bracket, ``bracket``) gives κ for the output columns and the start.
"""
from __future__ import annotations

from ..mathops import MATH, NUMPY
from ..tyre_files import TyreFile
from . import pacejka
from .longitudinal_slip import (
    friction_coefficient_x,
    has_longitudinal,
    longitudinal_force,
    peak_slip,
)

SMOOTHING = 0.05
"""ε of the smoothed square root of the friction ellipse [-] (module docstring)."""

COMBINED_KEYS = ("RBY1", "RBY2", "RCY1")
"""The r coefficients a file must have (RBY1 RCY1 != 0) for its own combined slip."""

BISECTION_STEPS = 60
"""Bisections of :func:`slip_ratio` (the bracket, ~0.3 wide, shrinks to ~3e-19)."""


def smooth_root(w, ops=NUMPY, epsilon: float = SMOOTHING):
    """(√(w + ε²) - ε) / (√(1 + ε²) - ε) for w in [0, 1]: √w with a finite slope at 0,
    exact at 0 and 1 (module docstring)."""
    root = (1.0 + epsilon ** 2) ** 0.5 - epsilon
    return (ops.sqrt(w + epsilon ** 2) - epsilon) / root


def ellipse_factor(fx, fz, mu_x, ops=NUMPY):
    """F_y / F_y0 of the friction ellipse at F_x [N], F_z [N], μ_x [-]:
    smoothed √(1 - s²), s = min(|F_x| / (μ_x F_z), 1) (:func:`smooth_root`); 1 at F_x = 0,
    0 at and beyond the limit. F_z must be > 0 (a lifted wheel: call with its force 0)."""
    share = ops.minimum(ops.abs(fx) / (mu_x * fz), 1.0)
    return smooth_root(1.0 - share * share, ops)


def ellipse_force(fy0, fx, fz, mu_x, ops=NUMPY):
    """F_y = F_y0 · :func:`ellipse_factor` [N]."""
    return fy0 * ellipse_factor(fx, fz, mu_x, ops)


def bounded_force(fx, fz, mu_x, ops=NUMPY):
    """The longitudinal force the tyre gives for the demand F_x: clipped to ±μ_x F_z [N]."""
    limit = mu_x * fz
    return ops.minimum(ops.maximum(fx, -limit), limit)


def has_combined_slip(tyre: TyreFile) -> bool:
    """Whether the file's own combined slip is used (module docstring); else the ellipse."""
    if not (has_longitudinal(tyre) and all(tyre.has(key) for key in COMBINED_KEYS)):
        return False
    return tyre.number("RBY1") * tyre.number("RCY1") != 0.0


def _capped(curvature, fz, ops):
    """min(E, 1); a load given as a number keeps it a number (as :mod:`.pacejka` does)."""
    return (MATH if isinstance(fz, (int, float)) else ops).minimum(curvature, 1.0)


def _weight(b, c, e, slip, shift, ops):
    """cos(C arctan(B x - E (B x - arctan B x))) at x = slip + shift, over its value at
    x = shift (the G functions of (4.E51), (4.E59))."""
    def g(x):
        return ops.cos(c * ops.atan(b * x - e * (b * x - ops.atan(b * x))))
    return g(slip + shift) / g(0.0 * slip + shift)


def longitudinal_weight(tyre: TyreFile, alpha, kappa, fz, ops=NUMPY):
    """G_xα(α, κ, F_z) [-] of the file's side (module docstring)."""
    dfz = pacejka.load_change(tyre, fz)
    slope = (tyre.number("RBX1", 0.0) * ops.cos(ops.atan(tyre.number("RBX2", 0.0) * kappa))
             * tyre.scale("LXAL"))
    curvature = _capped(tyre.number("REX1", 0.0) + tyre.number("REX2", 0.0) * dfz, fz, ops)
    return _weight(slope, tyre.number("RCX1", 0.0), curvature, alpha,
                   tyre.number("RHX1", 0.0) + 0.0 * alpha, ops)


def lateral_weight(tyre: TyreFile, alpha, kappa, fz, ops=NUMPY):
    """G_yκ(α, κ, F_z) [-] of the file's side (module docstring)."""
    dfz = pacejka.load_change(tyre, fz)
    slope = (tyre.number("RBY1") * ops.cos(ops.atan(tyre.number("RBY2")
                                                     * (alpha - tyre.number("RBY3", 0.0))))
             * tyre.scale("LYKA"))
    curvature = _capped(tyre.number("REY1", 0.0) + tyre.number("REY2", 0.0) * dfz, fz, ops)
    shift = tyre.number("RHY1", 0.0) + tyre.number("RHY2", 0.0) * dfz
    return _weight(slope, tyre.number("RCY1"), curvature, kappa, shift + 0.0 * kappa, ops)


def kappa_lateral_shift(tyre: TyreFile, alpha, kappa, fz, ops=NUMPY):
    """S_Vyκ [N]: the side force the slip ratio induces (module docstring)."""
    dfz = pacejka.load_change(tyre, fz)
    peak = (pacejka.friction_coefficient(tyre, fz) * fz
            * (tyre.number("RVY1", 0.0) + tyre.number("RVY2", 0.0) * dfz)
            * ops.cos(ops.atan(tyre.number("RVY4", 0.0) * alpha)))
    return (peak * ops.sin(tyre.number("RVY5", 0.0) * ops.atan(tyre.number("RVY6", 0.0) * kappa))
            * tyre.scale("LVYKA"))


def file_longitudinal_force(tyre: TyreFile, alpha, kappa, fz, ops=NUMPY):
    """Combined F_x = G_xα F_x0(κ) [N] of the file's side (module docstring)."""
    return longitudinal_weight(tyre, alpha, kappa, fz, ops) * longitudinal_force(tyre, kappa,
                                                                                 fz, ops)


def file_lateral_force(tyre: TyreFile, alpha, kappa, fz, ops=NUMPY):
    """Combined F_y = G_yκ F_y0(α) + S_Vyκ [N] of the file's side (module docstring)."""
    return (lateral_weight(tyre, alpha, kappa, fz, ops) * pacejka.file_force(tyre, alpha, fz, ops)
            + kappa_lateral_shift(tyre, alpha, kappa, fz, ops))


def _side_alpha(tyre: TyreFile, alpha, side: str):
    if side not in pacejka.SIDES:
        raise ValueError(f"side must be 'left' or 'right', not {side!r}")
    return (alpha, 1.0) if side == tyre.side else (-alpha, -1.0)


def combined_lateral_force(tyre: TyreFile, alpha, kappa, fz, ops=NUMPY, side: str = "left"):
    """Combined F_y(α, κ, F_z) [N] of the tyre mounted on ``side`` (mirror: -F_y(-α, κ))."""
    slip, sign = _side_alpha(tyre, alpha, side)
    return sign * file_lateral_force(tyre, slip, kappa, fz, ops)


def combined_longitudinal_force(tyre: TyreFile, alpha, kappa, fz, ops=NUMPY, side: str = "left"):
    """Combined F_x(α, κ, F_z) [N] of the tyre mounted on ``side`` (mirror: F_x(-α, κ))."""
    slip, _ = _side_alpha(tyre, alpha, side)
    return file_longitudinal_force(tyre, slip, kappa, fz, ops)


def slip_ratio(tyre: TyreFile, fx, alpha, fz, ops=NUMPY, side: str = "left",
               steps: int = BISECTION_STEPS, bracket: tuple[float, float] | None = None):
    """The slip ratio κ at which the combined F_x(α, κ, F_z) is the demand F_x [N], on the
    rising branch [κ_p-, κ_p+] (module docstring), or on ``bracket`` = (κ_-, κ_+) if given;
    the bracket's end where the demand is more than the tyre gives there."""
    if bracket is None:
        bracket = (peak_slip(tyre, fz, -1.0, ops), peak_slip(tyre, fz, 1.0, ops))
    low = bracket[0] + 0.0 * fx + 0.0 * alpha + 0.0 * fz
    high = bracket[1] + 0.0 * fx + 0.0 * alpha + 0.0 * fz
    for _ in range(steps):
        middle = 0.5 * (low + high)
        below = combined_longitudinal_force(tyre, alpha, middle, fz, ops, side) < fx
        low, high = ops.where(below, middle, low), ops.where(below, high, middle)
    return 0.5 * (low + high)


def lateral_force_at(tyre: TyreFile, fx, alpha, fz, ops=NUMPY, side: str = "left",
                     mu_x: float | None = None):
    """What the planar model asks: the lateral force [N] of the tyre on ``side`` at slip angle
    α carrying the longitudinal force F_x [N] at load F_z [N].

    The file's combined slip at κ = :func:`slip_ratio` where :func:`has_combined_slip`, else
    the friction ellipse on the file's pure-slip F_y0 with μ_x = ``mu_x`` (default: the file's
    |μ_x(F_z)| if it has the longitudinal coefficients, else its |μ_y(F_z)|).
    """
    if has_combined_slip(tyre):
        kappa = slip_ratio(tyre, fx, alpha, fz, ops, side)
        return combined_lateral_force(tyre, alpha, kappa, fz, ops, side)
    if mu_x is None:
        mu_x = ops.abs(friction_coefficient_x(tyre, fz) if has_longitudinal(tyre)
                       else pacejka.friction_coefficient(tyre, fz))
    return ellipse_force(pacejka.lateral_force(tyre, alpha, fz, ops, side), fx, fz, mu_x, ops)


__all__ = ["BISECTION_STEPS", "COMBINED_KEYS", "SMOOTHING", "bounded_force",
           "combined_lateral_force", "combined_longitudinal_force", "ellipse_factor",
           "ellipse_force", "file_lateral_force", "file_longitudinal_force", "has_combined_slip",
           "kappa_lateral_shift", "lateral_force_at", "lateral_weight", "longitudinal_weight",
           "slip_ratio", "smooth_root"]
