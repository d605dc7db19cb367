"""Quasi-static axle characteristics with lateral load transfer (exu_bicycle.physics.
axle_characteristics, Pacejka, *Tire and Vehicle Dynamics*, ch. 1): the limit lateral
acceleration of each axle against a calculation this test does on its own (its own transfer
arithmetic, scipy's root finder and maximiser on the tyre file's pure-slip force), the
characteristic's self-consistency, and the handling engineer's knob: more of the roll
stiffness in front lowers the front axle's limit, with load-sensitive tyres (the sedan's
PAC2002 file, and the Magic Formula with the documented load-sensitivity law).
"""
import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

import exu_bicycle
from exu_bicycle.physics import axle_characteristics as ac
from exu_bicycle.physics import pacejka
from tests.conftest import SCENARIOS

G = 9.81


def _sedan(share: float, height: float = 0.55):
    scenario = exu_bicycle.load_scenario(SCENARIOS / "tir_sedan.toml")
    vehicle = replace(scenario.vehicle, cog_height=height, roll_stiffness_front_share=share)
    return replace(scenario, vehicle=vehicle)


def _independent_limit(scenario, axle: str) -> float:
    """The test's own limit: per wheel the file's F_y (left, and the right mirrored), the
    transfer m a_y (h - 0) K_share / t (roll centres on the ground), no lift-off (checked)."""
    v, tyre = scenario.vehicle, scenario.tyres.tyre(axle)
    lever = v.cog_to_rear_axle if axle == "front" else v.cog_to_front_axle
    load = v.mass * G * lever / v.wheelbase
    share = v.roll_stiffness_front_share if axle == "front" else 1 - v.roll_stiffness_front_share
    track = v.track_front if axle == "front" else v.track_rear

    def peak(y):
        transfer = v.mass * y * G * v.cog_height * share / track

        def force(alpha):  # a left turn: alpha < 0, the left wheel inner
            return (pacejka.lateral_force(tyre, -alpha, load / 2 - transfer, side="left")
                    + pacejka.lateral_force(tyre, -alpha, load / 2 + transfer, side="right"))
        best = minimize_scalar(lambda a: -force(a), bounds=(0.0, math.radians(30)),
                               method="bounded", options={"xatol": 1e-10})
        return float(force(best.x))
    lift = load / 2 / (v.mass * G * v.cog_height * share / track)  # y where the inner lifts
    return brentq(lambda y: peak(y) - y * load, 0.3, 0.999 * lift, xtol=1e-12)


@pytest.mark.parametrize("share", [0.45, 0.6])
def test_the_limit_matches_an_independent_calculation(share):
    scenario = _sedan(share)
    for axle in ("front", "rear"):
        got = ac.limit_lateral_acceleration(scenario.vehicle, ac.axle_law(scenario, axle), axle)
        assert got == pytest.approx(_independent_limit(scenario, axle), abs=2e-5)


def test_more_front_roll_stiffness_lowers_the_front_limit_and_raises_the_rear():
    limits = {}
    for share in (0.4, 0.5, 0.6, 0.7):
        scenario = _sedan(share)
        limits[share] = [ac.limit_lateral_acceleration(scenario.vehicle,
                                                       ac.axle_law(scenario, axle), axle)
                         for axle in ("front", "rear")]
    front = [limits[s][0] for s in sorted(limits)]
    rear = [limits[s][1] for s in sorted(limits)]
    assert all(b < a for a, b in zip(front, front[1:]))
    assert all(b > a for a, b in zip(rear, rear[1:]))
    # the balance moves: front-limited (limit understeer) at 0.7, rear-limited at 0.4
    assert limits[0.7][0] < limits[0.7][1] and limits[0.4][0] > limits[0.4][1]


def test_the_magic_formula_law_shows_it_too_and_a_linear_tyre_cannot():
    base = exu_bicycle.load_scenario(SCENARIOS / "tyre_mf.toml")
    fronts = []
    for share in (0.4, 0.6):
        vehicle = replace(base.vehicle, cog_height=0.5, roll_stiffness_front_share=share)
        scenario = replace(base, vehicle=vehicle)
        fronts.append(ac.limit_lateral_acceleration(vehicle, ac.axle_law(scenario, "front"),
                                                    "front"))
    assert fronts[1] < fronts[0] < 1.0  # mu = 1: below 1 g once the load moves
    with pytest.raises(ValueError, match="no load sensitivity"):
        ac.axle_law(exu_bicycle.load_scenario(SCENARIOS / "critical.toml"), "front")


def test_without_transfer_the_magic_formula_axle_is_the_scenarios():
    base = exu_bicycle.load_scenario(SCENARIOS / "tyre_mf.toml")  # h = 0
    law = ac.axle_law(base, "rear")
    assert ac.limit_lateral_acceleration(base.vehicle, law, "rear") == pytest.approx(1.0, abs=1e-5)
    # slope at zero: the scenario's C_alpha
    small = 1e-6
    load = base.vehicle.mass * G * base.vehicle.cog_to_front_axle / base.vehicle.wheelbase
    slope = -float(law(small, load / 2, load / 2)) / small
    assert slope == pytest.approx(base.tyres.cornering_stiffness_rear, rel=1e-6)


def test_the_characteristic_is_self_consistent_and_peaks_at_the_limit():
    scenario = _sedan(0.6)
    vehicle, law = scenario.vehicle, ac.axle_law(scenario, "front")
    alpha = np.radians(np.linspace(0.0, 20.0, 401))
    ratio = ac.axle_characteristic(vehicle, law, "front", alpha)
    load = vehicle.mass * G * vehicle.cog_to_rear_axle / vehicle.wheelbase
    transfer = vehicle.mass * ratio * G * vehicle.cog_height * 0.6 / vehicle.track_front
    force = (pacejka.lateral_force(scenario.tyres.tyre("front"), -alpha, load / 2 - transfer)
             + pacejka.lateral_force(scenario.tyres.tyre("front"), -alpha, load / 2 + transfer,
                                     side="right"))
    np.testing.assert_allclose(ratio, force / load, rtol=1e-9, atol=1e-12)
    limit = ac.limit_lateral_acceleration(vehicle, law, "front")
    assert ratio.max() == pytest.approx(limit, abs=1e-4)
    # with transfer the axle holds less at every slip from 0.25 deg on than without it (below,
    # the file's load-dependent shifts of the inner and the mirrored outer tyre no longer
    # cancel: up to 3.4e-5 more)
    static = _sedan(0.6, height=0.0)
    without = ac.axle_characteristic(static.vehicle, ac.axle_law(static, "front"), "front", alpha)
    assert np.all(ratio[5:] < without[5:])
    assert np.max(ratio[:5] - without[:5]) < 1e-4
