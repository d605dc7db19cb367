"""The pure-slip lateral force of a tyre property file, written by the tests from the published
equations (not from the package): Pacejka, *Tire and Vehicle Dynamics*, 2nd ed., sec. 4.3.2
(4.E19-4.E28, PAC2002 / MF 5.2) and the MF 6.1 set (Besselink, Schmeitz & Pacejka 2010;
Pacejka 3rd ed. (4.E25): p_Ky4, the pressure terms, the degressive friction scaling (4.E8));
below it the PAC2002 / MF 5.2 pure longitudinal force (4.E9)-(4.E18) and combined slip
(4.E50)-(4.E67) (``longitudinal_reference``, ``combined_longitudinal``,
``combined_reference``); at zero camber and
zero turn slip, in plain numpy; the coefficients read with its own regular expression (not
the package's reader). ISO signs: the file's own F_y(alpha) for a tyre on its
own side (``TYRESIDE``), the mirror image -F_y(-alpha) on the other.
"""
import re

import numpy as np


def coefficients(text: str) -> dict:
    """The test's own reading of a .tir file: every ``KEY = number`` line."""
    values = {}
    for line in text.splitlines():
        match = re.match(r"\s*([A-Z][A-Z0-9_]*)\s*=\s*([-+]?[0-9.]+(?:[eE][-+]?[0-9]+)?)", line)
        if match:
            values[match[1]] = float(match[2])
    return values


def reference(p: dict, alpha, fz, mf6: bool = False):
    """F_y [N] and its parts from the published equations (module docstring)."""
    lam = lambda key: p.get(key, 1.0)  # noqa: E731 - scaling factors default to 1
    fz0 = p["FNOMIN"] * lam("LFZO")                                     # (4.E1)
    dfz = (fz - fz0) / fz0                                              # (4.E2a)
    dpi = (p["INFLPRES"] - p["NOMPRES"]) / p["NOMPRES"] if mf6 and "INFLPRES" in p else 0.0
    shy = (p["PHY1"] + p["PHY2"] * dfz) * lam("LHY")                    # (4.E27), gamma = 0
    lmu = lam("LMUY")
    lmu_shift = 10 * lmu / (1 + 9 * lmu) if mf6 else lmu                # (4.E8) for MF 6.x
    svy = fz * (p["PVY1"] + p["PVY2"] * dfz) * lam("LVY") * lmu_shift   # (4.E29)
    alpha_y = alpha + shy                                               # (4.E20)
    cy = p["PCY1"] * lam("LCY")                                         # (4.E21)
    muy = (p["PDY1"] + p["PDY2"] * dfz) * lmu                           # (4.E23)
    if mf6:
        muy = muy * (1 + p.get("PPY3", 0) * dpi + p.get("PPY4", 0) * dpi ** 2)
    dy = muy * fz                                                       # (4.E22)
    ey = np.minimum((p["PEY1"] + p["PEY2"] * dfz) * (1 - p["PEY3"] * np.sign(alpha_y))
                    * lam("LEY"), 1.0)                                  # (4.E24)
    if mf6:
        ky = (p["PKY1"] * fz0 * (1 + p.get("PPY1", 0) * dpi)
              * np.sin(p["PKY4"] * np.arctan(fz / (p["PKY2"] * fz0 * (1 + p.get("PPY2", 0) * dpi))))
              * lam("LKY"))
    else:
        ky = p["PKY1"] * fz0 * np.sin(2 * np.arctan(fz / (p["PKY2"] * fz0))) * lam("LKY")  # (4.E25)
    by = ky / (cy * dy)                                                 # (4.E26)
    u = by * alpha_y
    fy = dy * np.sin(cy * np.arctan(u - ey * (u - np.arctan(u)))) + svy  # (4.E19)
    return fy, {"shy": shy, "svy": svy, "ky": ky, "dy": dy, "by": by, "cy": cy, "ey": ey}


def tyre_side(text: str) -> str:
    """The file's ``TYRESIDE`` ("left" unless it says RIGHT: LEFT, UNKNOWN or absent)."""
    match = re.search(r"^\s*TYRESIDE\s*=\s*'([A-Za-z]+)'", text, re.MULTILINE)
    return "right" if match and match[1].upper() == "RIGHT" else "left"


def axle_force(text: str, alpha: float, axle_load: float, tyres: int = 2) -> float:
    """Lateral force [N] of an axle of ``tyres`` tyres of the file ``text`` at slip angle alpha
    [rad], each at its share of the axle load [N]: the odd one on the left, the rest half on
    each side, the right ones the mirror image of a left file's tyre (and the other way)."""
    p, side = coefficients(text), tyre_side(text)
    fz = axle_load / tyres
    own = float(reference(p, alpha, fz)[0])
    mirrored = -float(reference(p, -alpha, fz)[0])
    left, right = (tyres + 1) // 2, tyres // 2
    return (left * own + right * mirrored) if side == "left" else (left * mirrored + right * own)


def longitudinal_reference(p, kappa, fz):
    """F_x0 [N], (4.E9)-(4.E18), gamma = 0, zeta = 1."""
    lam = lambda key: p.get(key, 1.0)  # noqa: E731
    fz0 = p["FNOMIN"] * lam("LFZO")
    dfz = (fz - fz0) / fz0
    shx = (p["PHX1"] + p["PHX2"] * dfz) * lam("LHX")                          # (4.E17)
    kx = kappa + shx                                                          # (4.E10)
    cx = p["PCX1"] * lam("LCX")                                               # (4.E11)
    mux = (p["PDX1"] + p["PDX2"] * dfz) * lam("LMUX")                         # (4.E13)
    dx = mux * fz                                                             # (4.E12)
    ex = np.minimum((p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz ** 2)
                    * (1 - p["PEX4"] * np.sign(kx)) * lam("LEX"), 1.0)        # (4.E14)
    kxk = fz * (p["PKX1"] + p["PKX2"] * dfz) * np.exp(p["PKX3"] * dfz) * lam("LKX")  # (4.E15)
    bx = kxk / (cx * dx)                                                      # (4.E16)
    svx = fz * (p["PVX1"] + p["PVX2"] * dfz) * lam("LVX") * lam("LMUX")       # (4.E18)
    return dx * np.sin(cx * np.arctan(bx * kx - ex * (bx * kx - np.arctan(bx * kx)))) + svx


def _weighting(b, c, e, x):
    """cos(C atan(B x - E (B x - atan(B x)))): the combined-slip weighting (4.E51, 4.E59)."""
    return np.cos(c * np.arctan(b * x - e * (b * x - np.arctan(b * x))))


def combined_longitudinal(p, alpha, kappa, fz):
    """F_x [N] with combined slip, (4.E50)-(4.E57), gamma = 0, zeta = 1."""
    lam = lambda key: p.get(key, 1.0)  # noqa: E731
    r = lambda key: p.get(key, 0.0)  # noqa: E731
    fz0 = p["FNOMIN"] * lam("LFZO")
    dfz = (fz - fz0) / fz0
    shxa = r("RHX1")                                                          # (4.E57)
    alpha_s = alpha + shxa                                                    # (4.E53)
    bxa = r("RBX1") * np.cos(np.arctan(r("RBX2") * kappa)) * lam("LXAL")      # (4.E54)
    cxa = r("RCX1")                                                           # (4.E55)
    exa = np.minimum(r("REX1") + r("REX2") * dfz, 1.0)                        # (4.E56)
    gxa = _weighting(bxa, cxa, exa, alpha_s) / _weighting(bxa, cxa, exa, shxa)  # (4.E51, 52)
    return gxa * longitudinal_reference(p, kappa, fz)                         # (4.E50)


def combined_reference(p, alpha, kappa, fz):
    """(F_x, F_y) [N] with combined slip, (4.E50)-(4.E67), gamma = 0, zeta = 1: F_x of
    :func:`combined_longitudinal`, F_y below."""
    lam = lambda key: p.get(key, 1.0)  # noqa: E731
    r = lambda key: p.get(key, 0.0)  # noqa: E731
    fz0 = p["FNOMIN"] * lam("LFZO")
    dfz = (fz - fz0) / fz0
    fx = combined_longitudinal(p, alpha, kappa, fz)
    g = _weighting
    shyk = r("RHY1") + r("RHY2") * dfz                                        # (4.E65)
    kappa_s = kappa + shyk                                                    # (4.E61)
    byk = r("RBY1") * np.cos(np.arctan(r("RBY2") * (alpha - r("RBY3")))) * lam("LYKA")  # (4.E62)
    cyk = r("RCY1")                                                           # (4.E63)
    eyk = np.minimum(r("REY1") + r("REY2") * dfz, 1.0)                        # (4.E64)
    gyk = g(byk, cyk, eyk, kappa_s) / g(byk, cyk, eyk, shyk)                  # (4.E59, 60)
    fy0, parts = reference(p, alpha, fz)
    muy = parts["dy"] / fz
    dvyk = (muy * fz * (r("RVY1") + r("RVY2") * dfz)
            * np.cos(np.arctan(r("RVY4") * alpha)))                           # (4.E67)
    svyk = dvyk * np.sin(r("RVY5") * np.arctan(r("RVY6") * kappa)) * lam("LVYKA")          # (4.E66)
    return fx, gyk * fy0 + svyk                                               # (4.E58)
