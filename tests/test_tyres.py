"""Tyre laws as pure functions: the Magic Formula's defining properties, the study's printed
function, static axle loads from the CoG, and the key validation of the new tyre settings."""
import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from exu_bicycle import Scenario, ScenarioError
from exu_bicycle.mathops import MATH
from exu_bicycle.physics.tyres import (
    axle_load,
    axle_mass,
    force_curves,
    lateral_force,
    magic_formula,
    report_force,
    slope_at_zero,
)
from exu_bicycle.schema import DEG

# the study's BICYCLE_TYRE car, a = 0.89 m
TYRE_CAR = Scenario(name="t").updated({"vehicle.cog_to_front_axle": 0.89})
MF_SETTINGS = [  # (mu, C, E): the defaults, a low-grip road, a sharper and a flatter curve
    (1.0, 1.3, -1.0), (0.4, 1.3, -1.0), (1.2, 1.9, 0.5), (0.9, 1.05, -3.0)]


def _mf(scenario, mu, shape, curvature):
    return scenario.updated({"tyres.model": "magic_formula", "tyres.friction_coefficient": mu,
                             "tyres.shape_factor": shape, "tyres.curvature_factor": curvature})


def test_axle_loads_follow_the_cog():
    # hand values: m g b / l and m g a / l; the study rounds a = 0.89 m to 65/35 = 588.9/317.1 kg
    v = TYRE_CAR.vehicle
    assert axle_mass(v, "front") == pytest.approx(906.0 * 1.65 / 2.54, rel=1e-12)
    assert axle_mass(v, "rear") == pytest.approx(906.0 * 0.89 / 2.54, rel=1e-12)
    assert axle_mass(v, "front") == pytest.approx(588.9, abs=0.5)
    assert axle_mass(v, "rear") == pytest.approx(317.1, abs=0.5)
    assert axle_load(v, "front") == pytest.approx(9.81 * 906.0 * 1.65 / 2.54, rel=1e-12)
    moved = Scenario().updated({"vehicle.cog_to_front_axle": 1.27}).vehicle
    assert axle_mass(moved, "front") == pytest.approx(axle_mass(moved, "rear")) == pytest.approx(453.0)


@pytest.mark.parametrize("mu, shape, curvature", MF_SETTINGS)
@pytest.mark.parametrize("axle", ["front", "rear"])
def test_magic_formula_slope_peak_and_symmetry(axle, mu, shape, curvature):
    scenario = _mf(TYRE_CAR, mu, shape, curvature)

    def force(alpha):
        return lateral_force(scenario.tyres, axle, alpha, vehicle=scenario.vehicle)

    stiffness = (1068.0 if axle == "front" else 890.0) / DEG
    # slope at zero by the complex step (exact to rounding, no finite-difference error)
    h = 1e-20
    slope = np.imag(force(np.array(1j * h))) / h
    assert -slope == pytest.approx(stiffness, rel=1e-6)
    assert slope_at_zero(scenario.tyres, axle, scenario.vehicle) == pytest.approx(stiffness, rel=1e-12)
    # the peak is mu * F_z, F_z = m g (b or a) / l written out here
    lever = 1.65 if axle == "front" else 0.89
    peak_expected = mu * 906.0 * 9.81 * lever / 2.54
    best = minimize_scalar(lambda a: force(a), bounds=(0.0, 1.2), method="bounded",
                           options={"xatol": 1e-12})
    assert -best.fun == pytest.approx(peak_expected, rel=1e-9)
    # and no sample of the curve exceeds it
    alpha = np.linspace(-math.pi / 2, math.pi / 2, 20001)
    assert np.abs(force(alpha)).max() <= peak_expected * (1 + 1e-12)
    # odd symmetry, opposing the slip
    np.testing.assert_allclose(force(-alpha), -force(alpha), rtol=0, atol=1e-9)
    assert np.all(force(alpha[alpha > 0]) < 0)


@pytest.mark.parametrize("mass", [588.9, 317.1, 453.0, 1200.0])
@pytest.mark.parametrize("alpha_deg", [-12.0, -5.0, -0.3, 0.0, 0.7, 3.0, 9.0, 12.0])
def test_report_function_is_the_printed_formula(mass, alpha_deg):
    alpha = math.radians(alpha_deg)
    # the study: F = N * 15 * sin(10 alpha) - 0.95 * (10 alpha - atan(10 alpha)) + 0, times -1
    printed = mass * 15 * math.sin(10 * alpha) - 0.95 * (10 * alpha - math.atan(10 * alpha)) + 0
    assert report_force(alpha, mass) == pytest.approx(-printed, rel=1e-14, abs=1e-12)
    assert report_force(alpha, mass, MATH) == pytest.approx(-printed, rel=1e-14, abs=1e-12)


def test_report_tyre_uses_the_static_axle_mass():
    scenario = TYRE_CAR.updated({"tyres.model": "report"})
    alpha = np.radians([-12.0, -4.0, 2.0, 8.0])
    for axle in ("front", "rear"):
        mass = axle_mass(scenario.vehicle, axle)
        expected = -(mass * 15 * np.sin(10 * alpha) - 0.95 * (10 * alpha - np.arctan(10 * alpha)))
        np.testing.assert_allclose(lateral_force(scenario.tyres, axle, alpha, vehicle=scenario.vehicle),
                                   expected, rtol=1e-14)
        slope = np.imag(lateral_force(scenario.tyres, axle, np.array(1e-20j),
                                      vehicle=scenario.vehicle)) / 1e-20
        assert -slope == pytest.approx(slope_at_zero(scenario.tyres, axle, scenario.vehicle), rel=1e-12)


def test_linear_model_ignores_the_vehicle_and_nonlinear_ones_need_it():
    tyres = TYRE_CAR.tyres
    assert lateral_force(tyres, "rear", 0.01) == pytest.approx(-890.0 / DEG * 0.01)
    for model in ("report", "magic_formula"):
        with pytest.raises(ValueError, match="vehicle"):
            lateral_force(TYRE_CAR.updated({"tyres.model": model}).tyres, "front", 0.01)


def test_force_curves_cover_every_model():
    alpha = np.radians(np.linspace(-12, 12, 7))
    curves = force_curves(TYRE_CAR.tyres, TYRE_CAR.vehicle, alpha)
    assert list(curves) == ["linear", "report", "magic_formula"]
    np.testing.assert_allclose(curves["magic_formula"]["rear"],
                               magic_formula(alpha, 890.0 / DEG, 9.81 * 906.0 * 0.89 / 2.54, 1.3, -1.0))
    np.testing.assert_allclose(curves["report"]["front"], report_force(alpha, 906.0 * 1.65 / 2.54))


@pytest.mark.parametrize("key, value", [
    ("tyres.friction_coefficient", 0.0), ("tyres.friction_coefficient", -0.5),
    ("tyres.friction_coefficient", 5.0), ("tyres.shape_factor", 1.0), ("tyres.shape_factor", 2.5),
    ("tyres.curvature_factor", 1.5), ("tyres.curvature_factor", float("nan")),
    ("tyres.model", "pacejka"), ("simulation.spin_sideslip_deg", 0.0),
    ("simulation.spin_sideslip_deg", 120.0)])
def test_new_keys_are_validated(key, value):
    with pytest.raises(ScenarioError) as error:
        Scenario().updated({key: value})
    assert error.value.key == key
