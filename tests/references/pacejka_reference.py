"""The pure-slip lateral force of a tyre property file, written by the tests from the published
equations (not from the package): Pacejka, *Tire and Vehicle Dynamics*, 2nd ed., sec. 4.3.2
(4.E19-4.E28, PAC2002 / MF 5.2) and the MF 6.1 set (Besselink, Schmeitz & Pacejka 2010;
Pacejka 3rd ed. (4.E25): p_Ky4, the pressure terms, the degressive friction scaling (4.E8)),
at zero camber and zero turn slip, in plain numpy; the coefficients read with its own regular
expression (not the package's reader). ISO signs: the file's own F_y(alpha) for a tyre on its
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
