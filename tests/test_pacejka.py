"""The pure-slip lateral force of a tyre property file (exu_bicycle.physics.pacejka) against an
implementation this test writes from the published equations, on public .tir files, plus
physical checks that need no implementation at all (the curve's origin, its slope there, its
peak, the mirror image of a right tyre).

The reference reads the coefficients with its own regular expression (not the package's
reader) and writes the equations of Pacejka, *Tire and Vehicle Dynamics*, 2nd ed., sec. 4.3.2
(4.E19-4.E28, PAC2002 / MF 5.2) and the MF 6.1 set (Besselink, Schmeitz & Pacejka 2010;
Pacejka 3rd ed. (4.E25): p_Ky4, the pressure terms, the degressive friction scaling (4.E8)),
at zero camber and zero turn slip, in plain numpy.
"""
import math
import pathlib
import re

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from exu_bicycle.mathops import MATH, NUMPY
from exu_bicycle.physics import pacejka
from exu_bicycle.tyre_files import TyreFileError, read_tir
from tests.references.pacejka_reference import coefficients, reference

DATA = pathlib.Path(__file__).resolve().parents[1] / "data" / "tyres"
PUBLIC = ["Sedan_Pac02Tire.tir", "mf_185_80R14.tir", "335_65R22_5_G275MSA_40psi.tir"]
ALPHA = np.radians(np.linspace(-15.0, 15.0, 121))  # 0.25 deg apart, 0 included
LOADS = np.linspace(0.3, 2.0, 18)  # x FNOMIN


def _public(name):
    path = DATA / name
    return read_tir(path), coefficients(path.read_text(encoding="latin-1"))


def _mf61_text(text: str, extra: str) -> str:
    """A public PAC2002 file turned into an MF 6.1 file (FITTYP 61 and ``extra`` keys)."""
    text = re.sub(r"PROPERTY_FILE_FORMAT\s*=\s*'PAC2002'", "PROPERTY_FILE_FORMAT = 'MF-TYRE'\n"
                  "FITTYP = 61", text)
    return text.replace("[LATERAL_COEFFICIENTS]", "[LATERAL_COEFFICIENTS]\n" + extra)


MF61_EXTRA = ("PKY4 = 1.75\nPPY1 = -0.6\nPPY2 = 0.45\nPPY3 = -0.1\nPPY4 = 0.25\n"
              "LATERAL_STIFFNESS = 170000\nPCFY1 = 0.2\nPCFY2 = -0.05\nPCFY3 = 0.3\n")
MF61_PRESSURE = "[OPERATING_CONDITIONS]\nINFLPRES = 260000\nNOMPRES = 220000\n"


@pytest.fixture(scope="module")
def mf61(tmp_path_factory):
    """An MF 6.1 file (Chrono has none): the sedan's coefficients, p_Ky4 = 1.75, pressure
    terms at 260 kPa against 220 kPa nominal, LMUY = 0.9 (so the shift's degressive scaling
    differs from LMUY)."""
    text = (DATA / "Sedan_Pac02Tire.tir").read_text(encoding="latin-1")
    text = _mf61_text(text, MF61_EXTRA).replace("[UNITS]", MF61_PRESSURE + "[UNITS]")
    text = re.sub(r"LMUY\s*=\s*1 ", "LMUY = 0.9 ", text)
    path = tmp_path_factory.mktemp("mf61") / "sedan_mf61.tir"
    path.write_text(text, encoding="latin-1")
    return read_tir(path), coefficients(text)


def _grid(p):
    alpha, load = np.meshgrid(ALPHA, LOADS * p["FNOMIN"])
    return alpha, load


@pytest.mark.parametrize("name", PUBLIC)
def test_lateral_force_matches_the_published_equations_on_public_files(name):
    tyre, p = _public(name)
    alpha, fz = _grid(p)
    expected, _ = reference(p, alpha, fz)
    got = pacejka.file_force(tyre, alpha, fz)
    # same equations, other order of operations: rounding only (~1e-15); 1e-9 is the brief's
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=0)
    assert np.ptp(got) > 0.5 * p["FNOMIN"]  # a real curve, not zeros


SCALES = {"LMUY": 0.9, "LKY": 1.1, "LCY": 0.95, "LEY": 1.2, "LHY": 1.5, "LVY": 0.8}


@pytest.mark.parametrize("name", PUBLIC[:2])
def test_every_scaling_factor_acts_as_published(tmp_path, name):
    """The public files have their factors at 1 (but LFZO): the same files with every factor
    of the lateral force changed, against the reference."""
    text = (DATA / name).read_text(encoding="latin-1")
    for key, value in SCALES.items():
        text, count = re.subn(rf"(?m)^{key}(\s*=\s*)\S+", rf"{key}\g<1>{value}", text)
        assert count == 1
    path = tmp_path / name
    path.write_text(text, encoding="latin-1")
    p = coefficients(text)
    alpha, fz = _grid(p)
    expected, _ = reference(p, alpha, fz)
    np.testing.assert_allclose(pacejka.file_force(read_tir(path), alpha, fz), expected,
                               rtol=1e-9, atol=0)
    unscaled, _ = reference(coefficients((DATA / name).read_text(encoding="latin-1")), alpha, fz)
    assert np.max(np.abs(expected - unscaled)) > 0.05 * p["FNOMIN"]


def test_lateral_force_matches_the_mf61_equations(mf61):
    tyre, p = mf61
    assert tyre.version == "MF 6.1" and tyre.equations == "MF 6.x"
    alpha, fz = _grid(p)
    expected, parts = reference(p, alpha, fz, mf6=True)
    np.testing.assert_allclose(pacejka.file_force(tyre, alpha, fz), expected, rtol=1e-9, atol=0)
    pac2002, _ = reference(p, alpha, fz, mf6=False)
    assert np.max(np.abs(expected - pac2002)) > 0.01 * p["FNOMIN"]  # the 6.1 terms do act


def test_mf61_with_the_pac2002_stiffness_law_at_nominal_pressure_is_the_pac2002_tyre(tmp_path):
    text = (DATA / "Sedan_Pac02Tire.tir").read_text(encoding="latin-1")
    path = tmp_path / "same.tir"
    path.write_text(_mf61_text(text, "PKY4 = 2\n"), encoding="latin-1")
    alpha, fz = _grid(coefficients(text))
    np.testing.assert_allclose(pacejka.file_force(read_tir(path), alpha, fz),
                               pacejka.file_force(read_tir(DATA / PUBLIC[0]), alpha, fz),
                               rtol=1e-12, atol=0)


def _files(mf61):
    return [(*_public(name), False) for name in PUBLIC] + [(*mf61, True)]


def _third_order(parts, u):
    """Relative size of the cubic term of D sin(C atan(u - E(u - atan u))) at u:
    sin(C atan u) = C u - (C/3 + C^3/6) u^3 + ..., and E (u - atan u) = E u^3/3 + ..."""
    c, e = parts["cy"], np.max(np.abs(parts["ey"]))
    return (1 / 3 + c ** 2 / 6 + e / 3) * u ** 2


@pytest.mark.parametrize("load", [0.3, 1.0, 2.0])
def test_curve_origin_slope_and_peak(mf61, load):
    for tyre, p, mf6 in _files(mf61):
        fz = load * p["FNOMIN"]
        _, parts = reference(p, np.array([-1.0, 1.0]), fz, mf6)
        shy, svy, ky, dy, by = (parts[k] for k in ("shy", "svy", "ky", "dy", "by"))
        force = lambda a, tyre=tyre, fz=fz: pacejka.file_force(tyre, a, fz, MATH)  # noqa: E731
        # the curve's origin: F_y(-S_Hy) = S_Vy (rounding of D sin(C atan(~1e-19)): 1e-9 N)
        assert abs(force(-shy) - svy) < 1e-9 * abs(dy)
        # F_y(0) = S_Vy + K_y S_Hy to first order; the rest is the cubic term
        cubic = abs(ky * shy) * _third_order(parts, by * shy)
        assert abs(force(0.0) - svy - ky * shy) <= 1.1 * cubic
        # slope at alpha_y = 0: central difference, truncation (cubic term) k (B h)^2 relative,
        # rounding eps |F| / h ~ 1e-12 relative; h = 1e-5 rad
        h = 1e-5
        slope = (force(-shy + h) - force(-shy - h)) / (2 * h)
        assert slope == pytest.approx(ky, rel=1.1 * _third_order(parts, by * h) + 1e-10)
        assert slope == pytest.approx(float(pacejka.cornering_stiffness(tyre, fz)), rel=1e-6)
        # the slope at alpha = 0 is that of alpha_y = S_Hy: K_y (1 - 3 k (B S_Hy)^2)
        slope0 = (force(h) - force(-h)) / (2 * h)
        assert abs(slope0 / ky - 1) <= 3.3 * _third_order(parts, by * shy) + 1e-6
        # the peak on either side is |D_y| = |mu_y| F_z from the vertical shift (C_y > 1 and
        # E_y < 1 on these files, so it is reached, inside +-70 deg)
        for sign in (1.0, -1.0):
            best = minimize_scalar(lambda a, sign=sign, force=force, svy=svy:
                                   -sign * (force(a) - svy),
                                   bounds=(-1.2, 1.2), method="bounded", options={"xatol": 1e-10})
            assert abs(best.x) < 1.19
            assert -best.fun == pytest.approx(abs(dy), rel=1e-9)
        mu = float(pacejka.friction_coefficient(tyre, fz))
        assert abs(mu) * fz == pytest.approx(abs(dy), rel=1e-12)


@pytest.mark.parametrize("name", PUBLIC[:2])
def test_cornering_stiffness_load_law_peaks_at_pky2(name):
    """PAC2002: K_y = p_Ky1 F'_z0 sin(2 atan(F_z / (p_Ky2 F'_z0))) is largest, p_Ky1 F'_z0 λ_Ky,
    at F_z = p_Ky2 F'_z0, and 4/5 of that at half or twice that load (sin(2 atan 2) = 0.8)."""
    tyre, p = _public(name)
    knee = p["PKY2"] * p["FNOMIN"] * p.get("LFZO", 1.0)
    top = p["PKY1"] * p["FNOMIN"] * p.get("LFZO", 1.0) * p.get("LKY", 1.0)
    assert pacejka.cornering_stiffness(tyre, knee, MATH) == pytest.approx(top, rel=1e-12)
    for fz in (0.5 * knee, 2.0 * knee):
        assert pacejka.cornering_stiffness(tyre, fz, MATH) == pytest.approx(0.8 * top, rel=1e-12)
    loads = np.linspace(0.1, 4.0, 400) * knee
    largest = loads[np.argmin(pacejka.cornering_stiffness(tyre, loads))]
    assert abs(largest - knee) <= loads[1] - loads[0]


def test_the_curvature_factor_is_at_most_one(tmp_path):
    """E_y <= 1 (4.E24): a file whose E_y would be 2 gives the force with E_y = 1."""
    text = (DATA / "Sedan_Pac02Tire.tir").read_text(encoding="latin-1")
    text = re.sub(r"PEY1\s*=\s*\S+", "PEY1 = 2.0", text)
    text = re.sub(r"PEY2\s*=\s*\S+", "PEY2 = 0.0", text)
    text = re.sub(r"PEY3\s*=\s*\S+", "PEY3 = 0.0", text)
    path = tmp_path / "curved.tir"
    path.write_text(text, encoding="latin-1")
    p = coefficients(text)
    alpha, fz = _grid(p)
    _, parts = reference(p, alpha, fz)
    assert np.all(parts["ey"] == 1.0)
    u = parts["by"] * (alpha + parts["shy"])
    expected = parts["dy"] * np.sin(parts["cy"] * np.arctan(np.arctan(u))) + parts["svy"]
    np.testing.assert_allclose(pacejka.file_force(read_tir(path), alpha, fz), expected, rtol=1e-12)


def test_the_large_slip_variant_uses_tan_alpha():
    tyre, p = _public(PUBLIC[0])
    alpha, fz = _grid(p)
    expected, _ = reference(p, np.tan(alpha), fz)
    np.testing.assert_allclose(pacejka.file_force(tyre, alpha, fz, slip="tangent"), expected,
                               rtol=1e-9)
    with pytest.raises(ValueError, match="slip"):
        pacejka.file_force(tyre, alpha, fz, slip="degrees")


def _right_file(tmp_path, name):
    """The file of the same tyre measured on the right: the asymmetric coefficients (the
    shifts, PEY3) change sign, TYRESIDE = 'RIGHT'. Then F_R(alpha) = -F_L(-alpha)."""
    text = (DATA / name).read_text(encoding="latin-1")
    for key in ("PHY1", "PHY2", "PVY1", "PVY2", "PEY3"):
        text = re.sub(rf"({key}\s*=\s*)(\S+)", lambda m: m[1] + repr(-float(m[2])), text)
    text = re.sub(r"TYRESIDE\s*=\s*'\w+'", "TYRESIDE = 'RIGHT'", text)
    path = tmp_path / f"right_{name}"
    path.write_text(text, encoding="latin-1")
    return read_tir(path)


@pytest.mark.parametrize("name", PUBLIC)
def test_a_left_and_a_right_file_give_the_same_axle(tmp_path, name):
    left, p = _public(name)
    right = _right_file(tmp_path, name)
    assert (left.side, right.side) == ("left", "right")
    alpha, fz = _grid(p)
    # the right file describes the right tyre: the mirror image of the left one
    np.testing.assert_allclose(pacejka.file_force(right, alpha, fz),
                               -reference(p, -alpha, fz)[0], rtol=1e-9)
    np.testing.assert_allclose(pacejka.lateral_force(right, alpha, fz, side="left"),
                               reference(p, alpha, fz)[0], rtol=1e-9)
    for n in (1, 2, 3, 4):
        np.testing.assert_allclose(pacejka.axle_force(right, alpha, n * fz, n),
                                   pacejka.axle_force(left, alpha, n * fz, n), rtol=1e-9)
    # an axle of a left and a mirrored right tyre has no force at zero slip, whatever the
    # shifts (one tyre alone has S_Vy + K_y S_Hy)
    axle = pacejka.axle_force(left, 0.0 * fz[:, 0], 2 * fz[:, 0], 2)
    assert np.max(np.abs(axle)) < 1e-9 * p["FNOMIN"]
    assert np.min(np.abs(pacejka.file_force(left, 0.0, fz[:, 0]))) > 1.0


def test_axle_cornering_stiffness_is_n_tyres_at_their_share(tmp_path):
    tyre, p = _public(PUBLIC[1])
    axle_load = 2 * 0.9 * p["FNOMIN"]
    _, parts = reference(p, 0.0, axle_load / 2)
    assert pacejka.axle_cornering_stiffness(tyre, axle_load, 2, MATH) == \
        pytest.approx(-2 * parts["ky"], rel=1e-12)
    _, one = reference(p, 0.0, axle_load)
    assert pacejka.axle_cornering_stiffness(tyre, axle_load, 1, MATH) == \
        pytest.approx(-one["ky"], rel=1e-12)
    # load sensitivity: two tyres at half the load each are stiffer than one at the whole
    assert -2 * parts["ky"] > -one["ky"]
    # the axle's slope at zero slip, by central difference, is 2 K_y(F_z/2) up to the shifts'
    # cubic term (slope at alpha_y = S_Hy, test above) and the difference's truncation
    h = 1e-5
    slope = -(pacejka.axle_force(tyre, h, axle_load, 2, MATH)
              - pacejka.axle_force(tyre, -h, axle_load, 2, MATH)) / (2 * h)
    bound = 3.3 * _third_order(parts, parts["by"] * parts["shy"]) + 1e-6
    assert slope == pytest.approx(pacejka.axle_cornering_stiffness(tyre, axle_load, 2), rel=bound)
    with pytest.raises(ValueError, match="tyres_per_axle"):
        pacejka.axle_force(tyre, 0.0, axle_load, 0)


def test_relaxation_length_pac2002_and_mf61(mf61):
    tyre, p = _public(PUBLIC[1])
    fz = np.linspace(0.3, 2.0, 8) * p["FNOMIN"]
    fz0 = p["FNOMIN"] * p.get("LFZO", 1.0)
    expected = (p["PTY1"] * np.sin(2 * np.arctan(fz / (p["PTY2"] * fz0))) * p["UNLOADED_RADIUS"]
                * p.get("LFZO", 1.0) * p.get("LSGAL", 1.0))
    np.testing.assert_allclose(pacejka.relaxation_length(tyre, fz), expected, rtol=1e-12)
    at_nominal = pacejka.relaxation_length(tyre, p["FNOMIN"], MATH)
    assert 0.3 < at_nominal < 0.7  # a car tyre's 0.3-0.5 m (Pacejka sec. 7.2), van tyre near
    # the MF 6.x form: |K_y| over the lateral carcass stiffness
    tyre6, p6 = mf61
    fz = np.linspace(0.3, 2.0, 8) * p6["FNOMIN"]
    _, parts = reference(p6, 0.0, fz, mf6=True)
    dfz = (fz - p6["FNOMIN"] * p6["LFZO"]) / (p6["FNOMIN"] * p6["LFZO"])
    dpi = (p6["INFLPRES"] - p6["NOMPRES"]) / p6["NOMPRES"]
    stiffness = (p6["LATERAL_STIFFNESS"] * (1 + p6["PCFY1"] * dfz + p6["PCFY2"] * dfz ** 2)
                 * (1 + p6["PCFY3"] * dpi))
    np.testing.assert_allclose(pacejka.relaxation_length(tyre6, fz),
                               np.abs(parts["ky"]) / stiffness, rtol=1e-12)
    # a file without relaxation data (PTY1 = 0) has none
    truck, _ = _public(PUBLIC[2])
    assert pacejka.relaxation_length(truck, 20000.0, MATH) == 0.0


def test_relaxation_length_needs_its_coefficients(tmp_path):
    text = (DATA / "Sedan_Pac02Tire.tir").read_text(encoding="latin-1")
    path = tmp_path / "no_pty.tir"
    path.write_text(re.sub(r"\n\s*PTY2\s*=[^\n]*", "", text), encoding="latin-1")
    tyre = read_tir(path)  # the lateral force does not need PTY2
    with pytest.raises(TyreFileError) as caught:
        pacejka.relaxation_length(tyre, 4000.0)
    assert str(caught.value) == f"{path}: PTY2 is missing (the relaxation length needs it)"


def _symbolic():
    """Exudyn's symbolic functions in the mathops layout, as exu_bicycle.model.forces builds them."""
    import types

    # through the package's engine, as the model imports it: an ``import exudyn`` here, first
    # in the process, would load Exudyn's regular module instead of the fast one the package
    # chooses, and every later model run of this process would differ in its last bits
    from exu_bicycle.model.engine import exu
    s = exu.symbolic
    return s, types.SimpleNamespace(sin=s.sin, cos=s.cos, atan=s.atan, atan2=s.atan2, abs=s.abs,
                                    exp=s.exp, minimum=s.min, maximum=s.max, where=s.IfThenElse)


@pytest.mark.parametrize("name", PUBLIC)
def test_the_same_formula_on_every_namespace(tmp_path, name):
    """numpy arrays, math floats and an Exudyn symbolic expression recorded once on a symbolic
    slip angle and evaluated at many: the same force (the symbolic one is evaluated in C++ in
    double precision too; 1e-12 relative)."""
    left, p = _public(name)
    right = _right_file(tmp_path, name)
    symbolic, ops = _symbolic()
    fz = 0.8 * p["FNOMIN"]
    slip = symbolic.Real("exu_bicycle_test_alpha", 0.0)
    for tyre in (left, right):
        for side in ("left", "right"):
            recorded = pacejka.lateral_force(tyre, slip, fz, ops, side)
            axle = pacejka.axle_force(tyre, slip, 2 * fz, 2, ops)
            arrays = pacejka.lateral_force(tyre, ALPHA, fz, NUMPY, side)
            for i, a in enumerate(ALPHA[::6]):
                slip.SetValue(float(a))
                scalar = pacejka.lateral_force(tyre, float(a), fz, MATH, side)
                assert scalar == pytest.approx(arrays[6 * i], rel=1e-12, abs=1e-9)
                assert recorded.Evaluate() == pytest.approx(scalar, rel=1e-12, abs=1e-9)
                assert axle.Evaluate() == pytest.approx(
                    pacejka.axle_force(tyre, float(a), 2 * fz, 2, MATH), rel=1e-12, abs=1e-9)
    # the load may be symbolic too (for load transfer): stiffness and relaxation length
    load = symbolic.Real("exu_bicycle_test_fz", fz)
    stiffness = pacejka.cornering_stiffness(left, load, ops)
    sigma = pacejka.relaxation_length(left, load, ops) if name != PUBLIC[2] else None
    for value in (0.4 * fz, fz, 1.7 * fz):
        load.SetValue(value)
        assert stiffness.Evaluate() == pytest.approx(pacejka.cornering_stiffness(left, value, MATH),
                                                     rel=1e-12)
        if sigma is not None:
            assert sigma.Evaluate() == pytest.approx(
                pacejka.relaxation_length(left, value, MATH), rel=1e-12)


def test_side_must_be_left_or_right():
    tyre, _ = _public(PUBLIC[0])
    with pytest.raises(ValueError, match="side"):
        pacejka.lateral_force(tyre, 0.0, 4000.0, side="middle")
    assert math.isfinite(pacejka.lateral_force(tyre, 0.1, 4000.0, MATH, "right"))
