"""An axle of tyres with a file's own combined slip, for the loaded bicycle ODE
(``bicycle_ode.loaded_right_hand_side``), written by the tests from the equations and the
model's stated rules (docs/limit.md), not from the package's code.

A file "has combined slip" when it is PAC2002 / MF 5.2 (no FITTYP 61/62), has the pure
longitudinal coefficients and RBY1, RBY2, RCY1 with RBY1 RCY1 != 0. Its tyre forces are
``pacejka_reference.combined_reference`` (Pacejka, *Tire and Vehicle Dynamics*, 2nd ed.,
(4.E50)-(4.E67)); a tyre mounted on the other side than the file's is the mirror image,
F_x(alpha, kappa) = F_x^file(-alpha, kappa), F_y = -F_y^file(-alpha, kappa).

The axle is asked a longitudinal force D (the driven axle's share of the speed controller's
force, or its brakes). Its tyres share D in proportion to their loads: a tyre at load F_z is
asked D F_z / F_axle (F_axle = max(F_zL + F_zR, 1 N)). Below f = 1e-3 F_z0' (a wheel lifting
off) the tyre is evaluated at f with its forces scaled by F_z / f, as the pure-slip axle is;
its ask at f is then D f / F_axle. The ask is clipped to [F_x(alpha, k_-), F_x(alpha, k_+)]:
k_+ the smallest and k_- the largest slip ratio of the pure-slip peak of F_x0 over the tyre
loads (0.25, 0.5, ..., 2) x the static tyre load (a bracket on which F_x rises at every such
load, so the ask has one root in it). The peak is where C_x arctan(phi) = pi / 2 in (4.E9),
found here by brentq in kappa. Then kappa is the root of F_x(alpha, kappa, F_z) = ask in
[k_-, k_+] (brentq), and the tyre's forces are (ask, F_y(alpha, kappa, F_z)).
"""
import functools
import math

import numpy as np
from scipy.optimize import brentq

from .pacejka_reference import combined_longitudinal, combined_reference

LIFT = 1e-3  # the lift-off floor, x F_z0'
LOAD_GRID = np.arange(1, 9) * 0.25  # x the static tyre load: where the peak bracket is taken
REQUIRED = ("PCX1", "PDX1", "PDX2", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3",
            "PHX1", "PHX2", "PVX1", "PVX2", "RBY1", "RBY2", "RCY1")


def has_combined(p: dict) -> bool:
    """Whether the coefficients ``p`` have their own combined slip (module docstring)."""
    if p.get("FITTYP", 0.0) in (61.0, 62.0) or not all(key in p for key in REQUIRED):
        return False
    return p["RBY1"] * p["RCY1"] != 0.0


def peak_slip(p: dict, fz: float, sign: float) -> float:
    """The slip ratio of the peak of the pure F_x0 (4.E9) on the side ``sign``: where the
    argument of the sine is pi / 2, C_x arctan(B_x k_x - E_x (B_x k_x - arctan B_x k_x))
    = pi / 2, k_x = kappa + S_Hx (C_x > 1); +-inf if F_x0 has no peak within 100 % slip (E_x
    capped at 1 at a heavy load: the curve rises to its asymptote)."""
    lam = lambda key: p.get(key, 1.0)  # noqa: E731
    fz0 = p["FNOMIN"] * lam("LFZO")
    dfz = (fz - fz0) / fz0
    shx = (p["PHX1"] + p["PHX2"] * dfz) * lam("LHX")
    cx = p["PCX1"] * lam("LCX")
    dx = (p["PDX1"] + p["PDX2"] * dfz) * lam("LMUX") * fz
    ex = min((p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz ** 2) * (1 - p["PEX4"] * sign)
             * lam("LEX"), 1.0)
    bx = fz * (p["PKX1"] + p["PKX2"] * dfz) * math.exp(p["PKX3"] * dfz) * lam("LKX") / (cx * dx)

    def angle(kappa):
        x = bx * (kappa + shx)
        return cx * math.atan(x - ex * (x - math.atan(x))) - sign * math.pi / 2
    ends = sorted((-shx + sign * 1e-9, -shx + sign * 1.0))
    if angle(ends[0]) * angle(ends[1]) > 0.0:  # E_x capped at 1 (a heavy load): no peak
        return math.copysign(math.inf, sign)
    return brentq(angle, *ends, xtol=1e-15, rtol=1e-15)


@functools.cache
def bracket(p_items: tuple, static_load: float) -> tuple[float, float]:
    """(k_-, k_+) of the module docstring for the static tyre load [N]."""
    p = dict(p_items)
    loads = LOAD_GRID * static_load
    return (max(peak_slip(p, f, -1.0) for f in loads), min(peak_slip(p, f, 1.0) for f in loads))


def _file_side(p, alpha, kappa, fz, own):
    """(F_x, F_y) of the tyre: the file's on its own side, the mirror image on the other."""
    if own:
        fx, fy = combined_reference(p, alpha, kappa, fz)
        return float(fx), float(fy)
    fx, fy = combined_reference(p, -alpha, kappa, fz)
    return float(fx), -float(fy)


def tyre(p, alpha, demand_share, fz, own, ends):
    """(F_x, F_y, kappa) of one tyre at load ``fz`` [N] asked the longitudinal force
    ``demand_share`` [N] at its evaluated load (module docstring), ``ends`` = (k_-, k_+).
    The root search reads F_x alone (the same F_x as :func:`_file_side`'s)."""
    side_alpha = alpha if own else -alpha
    fx_of = lambda kappa: float(combined_longitudinal(p, side_alpha, kappa, fz))  # noqa: E731
    ask = min(max(demand_share, fx_of(ends[0])), fx_of(ends[1]))
    kappa = brentq(lambda k: fx_of(k) - ask, *ends, xtol=1e-15, rtol=1e-15)
    return ask, _file_side(p, alpha, kappa, fz, own)[1], kappa


def axle(p, side, alpha, demand, left, right, count, static_load):
    """(F_x, F_y) [N] of an axle of ``count`` tyres of the file ``p`` (its ``side``) at slip
    angle alpha [rad] with wheel loads ``left``, ``right`` [N] asked the longitudinal force
    ``demand`` [N] (module docstring); ``static_load`` the static tyre load [N]. The odd tyre
    is on the left; each side's tyres share that side's load."""
    floor = LIFT * p["FNOMIN"] * p.get("LFZO", 1.0)
    ends = bracket(tuple(sorted(p.items())), static_load)
    axle_load = max(left + right, 1.0)
    groups = ([(1, left + right, side == "left")] if count == 1 else
              [((count + 1) // 2, left, side == "left"), (count // 2, right, side == "right")])
    fx = fy = 0.0
    for n, load, own in groups:
        fz = load / n
        evaluated = max(fz, floor)
        scale = min(fz / floor, 1.0)
        f_x, f_y, _ = tyre(p, alpha, demand * evaluated / axle_load, evaluated, own, ends)
        fx += n * scale * f_x
        fy += n * scale * f_y
    return fx, fy
