"""Wheel loads with load transfer (exu_bicycle.physics.load_transfer) against a hand calculation
typed in from Milliken & Milliken, *Race Car Vehicle Dynamics* (1995), ch. 18, and physical
checks (the loads carry the car, the longitudinal transfer balances the moment about the CoG,
the geometric and elastic parts add up to m a_y h / t); the new vehicle keys: their defaults
change nothing, their bad values are one-line errors naming the key.
"""
from dataclasses import replace

import numpy as np
import pytest

from exu_bicycle.errors import ScenarioError
from exu_bicycle.mathops import MATH, NUMPY
from exu_bicycle.parameters import Vehicle, scenario_from_mapping
from exu_bicycle.physics import force_distribution, load_transfer
from exu_bicycle.physics.tyres import axle_load

G = 9.81
#: the stated car: the study's hatchback (m 906 kg, l 2.54 m, a 1.22 m) with h 0.5 m, tracks
#: 1.40 / 1.38 m, roll centres 0.05 / 0.12 m, 60 % of the roll stiffness in front
CAR = Vehicle(cog_height=0.5, track_front=1.40, track_rear=1.38, roll_centre_height_front=0.05,
              roll_centre_height_rear=0.12, roll_stiffness_front_share=0.6)


def test_hand_calculation_of_the_stated_car():
    # static: 906 * 9.81 = 8887.86 N; front b/l = 1.32/2.54, rear a/l = 1.22/2.54
    front0, rear0 = load_transfer.static_axle_loads(CAR)
    assert front0 == pytest.approx(8887.86 * 1.32 / 2.54, rel=1e-12)   # 4618.91 N
    assert rear0 == pytest.approx(8887.86 * 1.22 / 2.54, rel=1e-12)    # 4268.95 N
    # longitudinal, a_x = 3 m/s^2: 906 * 3 * 0.5 / 2.54 = 535.04 N off the front
    assert load_transfer.longitudinal_transfer(CAR, 3.0) == pytest.approx(535.0393700787, 1e-12)
    # roll axis under the CoG: 0.05 + 0.07 * 1.22 / 2.54 = 0.0836220 m
    assert load_transfer.roll_axis_height(CAR) == pytest.approx(0.0836220472, rel=1e-9)
    # a_y = 5 m/s^2: m a_y = 4530 N, h - h_r = 0.4163779528 m;
    # front: 4530/1.40 = 3235.714286 N/m; geometric x 0.05 x 1.32/2.54 (0.0259842520) = 84.0776,
    #        elastic x 0.4163779528 x 0.6 (0.2498267717) = 808.3681
    # rear:  4530/1.38 = 3282.608696 N/m; geometric x 0.12 x 1.22/2.54 (0.0576377953) = 189.2023,
    #        elastic x 0.4163779528 x 0.4 (0.1665511811) = 546.7224
    parts = load_transfer.lateral_transfer_parts(CAR, 5.0)
    assert parts == pytest.approx((84.0776, 808.3681, 189.2023, 546.7224), abs=1e-4)
    # the four loads at a_x = 3, a_y = 5 (ISO: a_y > 0 loads the right wheels)
    front, rear = front0 - 535.0393700787, rear0 + 535.0393700787
    expected = (front / 2 - 892.4457, front / 2 + 892.4457,
                rear / 2 - 735.9247, rear / 2 + 735.9247)
    assert load_transfer.wheel_loads(CAR, 3.0, 5.0) == pytest.approx(expected, abs=1e-4)


@pytest.mark.parametrize("ax, ay", [(0.0, 0.0), (3.0, -4.0), (-8.0, 6.0), (-30.0, 0.0),
                                    (0.0, 12.0)])
def test_the_loads_carry_the_car_and_none_is_negative(ax, ay):
    loads = load_transfer.wheel_loads(CAR, ax, ay, MATH)
    assert sum(loads) == pytest.approx(906.0 * G, rel=1e-12)
    assert min(loads) >= 0.0


def test_the_longitudinal_transfer_balances_the_moment_about_the_cog():
    # the tyres' longitudinal force m a_x acts at the ground, h below the CoG; the vertical
    # loads must balance its moment about the CoG: F_zr b - F_zf a = m a_x h
    for ax in (-6.0, -1.0, 2.5, 5.0):
        front, rear = load_transfer.axle_loads(CAR, ax)
        moment = rear * CAR.cog_to_rear_axle - front * CAR.cog_to_front_axle
        assert moment == pytest.approx(906.0 * ax * 0.5, rel=1e-12, abs=1e-9)


def test_geometric_and_elastic_parts_add_up_to_m_ay_h_over_t_for_equal_tracks():
    car = replace(CAR, track_rear=CAR.track_front)
    for ay in (1.0, 4.0, -7.5):
        front, rear = load_transfer.lateral_transfer(car, ay)
        assert front + rear == pytest.approx(906.0 * ay * 0.5 / 1.40, rel=1e-12)


def test_a_lifted_wheel_saturates_its_axle_and_keeps_the_axle_load():
    # a high CoG with 90 % of the roll stiffness in front: at 8 m/s^2 the front inner wheel
    # would carry 2309.5 - 3938 N < 0, the rear's 2134.5 - 731 N > 0
    car = replace(CAR, cog_height=0.9, roll_stiffness_front_share=0.9)
    front, rear = load_transfer.axle_loads(car, 0.0)
    transfer_front, transfer_rear = load_transfer.lateral_transfer(car, 8.0)
    assert transfer_front > front / 2 and transfer_rear < rear / 2
    loads = load_transfer.wheel_loads(car, 0.0, 8.0)
    assert loads[0] == 0.0 and loads[1] == pytest.approx(front, rel=1e-12)
    assert loads[2] == pytest.approx(rear / 2 - transfer_rear, rel=1e-12)
    # a huge deceleration lifts the rear axle: the front carries the car
    assert load_transfer.axle_loads(CAR, -40.0) == pytest.approx((906.0 * G, 0.0))


def test_no_cog_height_means_no_transfer_whatever_the_other_keys():
    car = replace(CAR, cog_height=0.0)  # roll centres 0.05 / 0.12 m stay
    assert not load_transfer.transfer_on(car)
    ay = np.linspace(-9.0, 9.0, 7)
    loads = load_transfer.wheel_loads(car, 2.0 * ay, ay)
    static = (axle_load(car, "front") / 2,) * 2 + (axle_load(car, "rear") / 2,) * 2
    for load, expected in zip(loads, static):
        np.testing.assert_allclose(load, expected, rtol=1e-14)


def test_the_functions_run_on_numpy_and_plain_floats_alike():
    ax, ay = np.array([-3.0, 0.5, 4.0]), np.array([6.0, -2.0, 9.5])
    vector = load_transfer.wheel_loads(CAR, ax, ay, NUMPY)
    for i in range(3):
        scalar = load_transfer.wheel_loads(CAR, float(ax[i]), float(ay[i]), MATH)
        assert [v[i] for v in vector] == pytest.approx(scalar, rel=1e-14)


def test_force_distribution_drive_and_brakes():
    split = force_distribution.axle_longitudinal_forces
    assert split(Vehicle(), 1500.0) == (1500.0, 0.0, 0.0)  # the study: on the body
    rear_driven = Vehicle(driven_axle="rear", brake_front_share=0.7)
    assert split(rear_driven, 1500.0) == pytest.approx((0.0, 0.0, 1500.0))
    assert split(rear_driven, -1000.0) == pytest.approx((0.0, -700.0, -300.0))
    all_driven = Vehicle(driven_axle="all")
    assert split(all_driven, 900.0, 4000.0, 2000.0) == pytest.approx((0.0, 600.0, 300.0))
    forces = split(Vehicle(driven_axle="front"), np.array([-100.0, 200.0]))
    np.testing.assert_allclose(forces[1], [-70.0, 200.0])
    np.testing.assert_allclose(forces[2], [-30.0, 0.0])


def test_the_defaults_leave_every_scenario_as_it_was():
    vehicle = Vehicle()
    assert vehicle.cog_height == 0.0 and vehicle.driven_axle == "body"
    assert not load_transfer.transfer_on(vehicle)


BAD = {
    "negative CoG height": ({"cog_height": -0.1}, "vehicle.cog_height"),
    "track too narrow": ({"track_front": 0.2}, "vehicle.track_front"),
    "roll stiffness share above 1": ({"roll_stiffness_front_share": 1.2},
                                     "vehicle.roll_stiffness_front_share"),
    "roll centre above the CoG": ({"cog_height": 0.4, "roll_centre_height_rear": 0.5},
                                  "vehicle.roll_centre_height_rear"),
    "unknown driven axle": ({"driven_axle": "middle"}, "vehicle.driven_axle"),
    "brake share below 0": ({"brake_front_share": -0.1}, "vehicle.brake_front_share"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_values_name_the_key(case):
    values, key = BAD[case]
    with pytest.raises(ScenarioError) as caught:
        scenario_from_mapping({"vehicle": values})
    assert key in str(caught.value) and "\n" not in str(caught.value)


def test_a_bad_value_exits_2_on_one_line(tmp_path, cli):
    bad = tmp_path / "bad.toml"
    bad.write_text("[vehicle]\ncog_height = 0.4\nroll_centre_height_front = 0.6\n")
    process = cli("run", bad, "--out", tmp_path / "out")
    assert process.returncode == 2
    lines = process.stderr.strip().splitlines()
    assert len(lines) == 1 and "vehicle.roll_centre_height_front = 0.6" in lines[0]
    assert "Traceback" not in process.stderr
