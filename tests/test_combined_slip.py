"""Combined slip (exu_bicycle.physics.combined_slip, .longitudinal_slip) against an
implementation this test writes from the published equations of Pacejka, *Tire and Vehicle
Dynamics*, 2nd ed., sec. 4.3.2 ((4.E9)-(4.E18) pure longitudinal, (4.E50)-(4.E67) combined
slip, PAC2002 / MF 5.2 at zero camber) on Chrono's public 185/80 R14 file, with the test's
own reading of the file (tests.test_pacejka's, with its independent pure-slip F_y0); and
physical checks: F_y(α, κ = 0) is the pure-slip F_y, |F_y| falls as |κ| grows, the ellipse
at F_x = 0 is F_y0 and 0 at the limit, the slip ratio found gives back the force asked for.
"""
import math
import pathlib

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle.mathops import MATH, NUMPY
from exu_bicycle.physics import combined_slip, file_combined_axles, longitudinal_slip, pacejka
from tests.references import combined_axle
from tests.references.pacejka_reference import combined_reference as reference_combined
from tests.references.pacejka_reference import longitudinal_reference as reference_fx0
from tests.test_pacejka import _public

ROOT = pathlib.Path(__file__).resolve().parents[1]
VAN = "mf_185_80R14.tir"  # the public file with combined-slip coefficients
ALPHA = np.radians(np.linspace(-12.0, 12.0, 25))
KAPPA = np.linspace(-0.3, 0.3, 25)
LOADS = np.array([0.4, 0.8, 1.0, 1.3, 1.8])  # x FNOMIN


@pytest.fixture(scope="module")
def van():
    tyre, p = _public(VAN)
    assert combined_slip.has_combined_slip(tyre)
    return tyre, p


def _grid(p):
    a, k, f = np.meshgrid(ALPHA, KAPPA, LOADS * p["FNOMIN"], indexing="ij")
    return a.ravel(), k.ravel(), f.ravel()


def test_pure_longitudinal_force_matches_the_published_equations(van):
    tyre, p = van
    _, kappa, fz = _grid(p)
    got = longitudinal_slip.longitudinal_force(tyre, kappa, fz)
    expected = reference_fx0(p, kappa, fz)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9 * p["FNOMIN"])


def test_combined_forces_match_the_published_equations_over_a_grid(van):
    tyre, p = van
    alpha, kappa, fz = _grid(p)
    fx, fy = reference_combined(p, alpha, kappa, fz)
    got_fx = combined_slip.file_longitudinal_force(tyre, alpha, kappa, fz)
    got_fy = combined_slip.file_lateral_force(tyre, alpha, kappa, fz)
    # relative 1e-9 of each value, or of FNOMIN where the force crosses zero
    np.testing.assert_allclose(got_fx, fx, rtol=1e-9, atol=1e-9 * p["FNOMIN"])
    np.testing.assert_allclose(got_fy, fy, rtol=1e-9, atol=1e-9 * p["FNOMIN"])


def test_plain_floats_give_the_numpy_values(van):
    tyre, p = van
    for alpha, kappa, fz in [(0.05, 0.08, 3000.0), (-0.12, -0.2, 5200.0), (0.0, 0.01, 3800.0)]:
        assert combined_slip.file_lateral_force(tyre, alpha, kappa, fz, MATH) == pytest.approx(
            float(combined_slip.file_lateral_force(tyre, alpha, kappa, fz, NUMPY)), rel=1e-13)


def test_at_zero_slip_ratio_the_lateral_force_is_the_pure_slip_one(van):
    tyre, p = van
    fz = np.repeat(LOADS * p["FNOMIN"], ALPHA.size)
    alpha = np.tile(ALPHA, LOADS.size)
    np.testing.assert_allclose(combined_slip.file_lateral_force(tyre, alpha, 0.0 * alpha, fz),
                               pacejka.file_force(tyre, alpha, fz), rtol=1e-12, atol=1e-9)


def test_the_lateral_force_falls_as_the_slip_ratio_grows(van):
    tyre, p = van
    kappa = np.linspace(0.0, 0.5, 51)
    for alpha_deg in (-8.0, -3.0, 2.0, 6.0):
        for factor in (0.6, 1.0, 1.5):
            for sign in (1.0, -1.0):
                fy = np.abs(combined_slip.file_lateral_force(
                    tyre, math.radians(alpha_deg), sign * kappa, factor * p["FNOMIN"]))
                assert np.all(np.diff(fy) < 0.0), (alpha_deg, factor, sign)


def test_the_slip_ratio_found_gives_back_the_force_asked_for(van):
    tyre, p = van
    fz = 3000.0
    for side in ("left", "right"):
        for alpha_deg in (-6.0, 0.0, 4.0):
            alpha = math.radians(alpha_deg)
            peak = combined_slip.combined_longitudinal_force(
                tyre, alpha, longitudinal_slip.peak_slip(tyre, fz), fz, side=side)
            demand = np.linspace(-0.9, 0.9, 19) * peak
            kappa = combined_slip.slip_ratio(tyre, demand, alpha, fz, side=side)
            got = combined_slip.combined_longitudinal_force(tyre, alpha, kappa, fz, side=side)
            np.testing.assert_allclose(got, demand, rtol=1e-9, atol=1e-9 * fz)
            # more than the tyre gives: it gives its most, at the peak slip
            beyond = combined_slip.slip_ratio(tyre, 2.0 * peak, alpha, fz, side=side)
            assert beyond == pytest.approx(longitudinal_slip.peak_slip(tyre, fz), rel=1e-9)


def test_the_peak_slip_is_where_the_pure_force_peaks(van):
    tyre, p = van
    for fz in (2000.0, 3800.0, 6000.0):
        for sign in (1.0, -1.0):
            kp = longitudinal_slip.peak_slip(tyre, fz, sign)
            dense = np.linspace(kp - 0.02, kp + 0.02, 4001)
            force = sign * reference_fx0(p, dense, fz)
            assert dense[np.argmax(force)] == pytest.approx(kp, abs=2e-5)


def test_the_right_tyre_is_the_mirror_image(van):
    tyre, _ = van
    alpha, kappa, fz = 0.07, 0.05, 3500.0
    left = combined_slip.combined_lateral_force(tyre, alpha, kappa, fz, side="left")
    right = combined_slip.combined_lateral_force(tyre, -alpha, kappa, fz, side="right")
    assert right == pytest.approx(-left, rel=1e-14)


def test_the_ellipse():
    fy0, fz, mu = 3000.0, 4000.0, 1.1
    assert combined_slip.ellipse_force(fy0, 0.0, fz, mu) == pytest.approx(fy0, rel=1e-14)
    for fx in (mu * fz, -mu * fz, 2.0 * mu * fz):
        assert combined_slip.ellipse_force(fy0, fx, fz, mu) == pytest.approx(0.0, abs=1e-12)
    share = np.linspace(0.0, 1.0, 2001)
    factor = combined_slip.ellipse_factor(share * mu * fz, fz, mu)
    exact = np.sqrt(1.0 - share ** 2)
    assert np.max(np.abs(factor - exact)) <= 0.05  # the smoothing's stated deviation
    assert np.all(np.diff(factor) < 0.0)
    # the slope at the limit is finite (Newton): d factor / d share at share -> 1
    slope = (factor[-1] - factor[-2]) / (share[-1] - share[-2])
    assert -25.0 < slope < 0.0
    assert combined_slip.bounded_force(np.array([-9e3, 1e3, 9e3]), fz, mu) == pytest.approx(
        [-mu * fz, 1e3, mu * fz])


def test_files_without_combined_coefficients_take_the_ellipse():
    sedan, _ = _public("Sedan_Pac02Tire.tir")
    truck, _ = _public("335_65R22_5_G275MSA_40psi.tir")
    assert not combined_slip.has_combined_slip(sedan)
    assert not combined_slip.has_combined_slip(truck)  # RBY1 = RCY1 = 0: no fit
    alpha, fz = math.radians(-4.0), 4000.0
    pure = pacejka.lateral_force(sedan, alpha, fz)
    mu_x = sedan.number("PDX1") + sedan.number("PDX2") * (fz - 4850 * 0.81) / (4850 * 0.81)
    for fx in (0.0, 1500.0, -3000.0):
        expected = pure * combined_slip.ellipse_factor(fx, fz, mu_x)
        assert combined_slip.lateral_force_at(sedan, fx, alpha, fz) == pytest.approx(expected)
    assert combined_slip.lateral_force_at(sedan, 0.0, alpha, fz) == pytest.approx(pure)


def test_the_planar_question_on_the_van_file(van):
    tyre, _ = van
    alpha, fz = math.radians(-4.0), 3800.0
    forces = [combined_slip.lateral_force_at(tyre, fx, alpha, fz, MATH)
              for fx in (0.0, 1000.0, 2000.0, 3000.0)]
    assert forces[0] == pytest.approx(float(pacejka.lateral_force(tyre, alpha, fz)), rel=1e-3)
    assert all(b < a for a, b in zip(forces, forces[1:]))


def _van_car(count: int = 2):
    """scenarios/van_tir.toml (both axles on the van file) with ``count`` tyres an axle."""
    return exu_bicycle.load_scenario(ROOT / "scenarios" / "van_tir.toml",
                                     {"vehicle.tyres_per_axle": count})


@pytest.mark.parametrize("count", [1, 2, 4])
def test_an_axle_with_the_files_combined_slip_is_the_reference(van, count):
    """The model's axle (physics/file_combined_axles: the demand shared by load, clipped to the
    tyre's F_x at the bracket's ends, κ by 60 bisections) against the test's
    (tests/references/combined_axle: its own PAC2002 equations, its own peak slips, κ by
    brentq): (F_x, F_y) within 1e-7 N over slip angles, demands from -15 to +15 kN (past what
    the tyres give, both ways), even and uneven loads and a lifted wheel (measured 1.7e-11 N:
    rounding). α = 0 is left out where the demand is past the tyre: the root then sits on the
    flat top of F_x0, where two root finders part by ~1e-4 in κ and 0.3 N in a 40 N side force
    (an ill-conditioned root, not a different model)."""
    _, p = van
    scenario = _van_car(count)
    for axle in ("front", "rear"):
        static = file_combined_axles.static_tyre_load(scenario, axle)
        for alpha in np.radians([-12.0, -4.0, -1.0, 0.0, 3.0, 9.0]):
            for demand in (-15000.0, -4000.0, 0.0, 1500.0, 6000.0, 15000.0):
                if alpha == 0.0 and abs(demand) > 6000.0:
                    continue
                for left, right in ((4000.0, 4000.0), (1500.0, 6500.0), (0.5, 8000.0)):
                    got = file_combined_axles.axle_forces(scenario, axle, alpha, demand, left,
                                                          right, ops=MATH)["force"]
                    expected = combined_axle.axle(p, "left", alpha, demand, left, right, count,
                                                  static)
                    np.testing.assert_allclose(got, expected, rtol=0.0, atol=1e-7)


def test_the_slip_bracket_is_the_narrowest_pure_slip_peak(van):
    """κ_± of each axle (file_combined_axles.slip_bracket) are the reference's (its own peak
    condition C_x arctan φ = π/2 solved by brentq over the same loads) within 1e-12. On this
    file κ_p falls with the load to ~8500 N and rises again (PEX3 df_z²): the front bracket is
    that of 1.75 x the static tyre load (±0.140, against 0.149 / -0.146 at the static load)."""
    _, p = van
    scenario = _van_car()
    for axle in ("front", "rear"):
        static = file_combined_axles.static_tyre_load(scenario, axle)
        expected = combined_axle.bracket(tuple(sorted(p.items())), static)
        got = file_combined_axles.slip_bracket(scenario, axle)
        assert got == pytest.approx(expected, abs=1e-12)
        at_static = (combined_axle.peak_slip(p, static, -1.0), combined_axle.peak_slip(p, static, 1.0))
        assert at_static[0] < got[0] - 0.005 and got[1] + 0.005 < at_static[1]


def test_the_residual_rises_across_the_bracket_and_past_it(van):
    """What the model's Newton iteration solves, F_x(α, κ) - d̂ (file_combined_axles), rises
    strictly in κ from 0.2 below the bracket to 0.2 above it, at slip angles to ±15° and tyre
    loads 0.25-2 x the static one: one root, and an iterate that overshoots meets no flat top
    (a singular Jacobian: the run that stopped with "matrix is not factorized" before the
    residual went on with the slip stiffness outside)."""
    scenario = _van_car()
    low, high = file_combined_axles.slip_bracket(scenario, "front")
    kappa = np.linspace(low - 0.2, high + 0.2, 2001)
    static = file_combined_axles.static_tyre_load(scenario, "front")
    for alpha in np.radians([-15.0, -5.0, 0.0, 2.0, 10.0]):
        for share in (0.25, 1.0, 2.0):
            load = share * static  # one tyre on each side at this load
            residuals = file_combined_axles.axle_forces(  # the whole grid at once in numpy
                scenario, "front", alpha, 0.0, load, load, [kappa, kappa], ops=NUMPY)["residuals"]
            for side in (0, 1):
                assert np.all(np.diff(residuals[side]) > 0.0), (alpha, share, side)
            for i in (0, 700, 1000, 1300, 2000):  # the same numbers as the model's scalar path
                scalar = file_combined_axles.axle_forces(
                    scenario, "front", alpha, 0.0, load, load, [kappa[i]] * 2, ops=MATH)["residuals"]
                assert [float(r[i]) for r in residuals] == [float(r) for r in scalar]
