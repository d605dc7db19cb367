"""Issue 22's steady-state must-show: moving the roll-stiffness share to the front makes the
limit understeer come earlier (the front axle's limit a_y falls), in the direction and roughly
the amount the quasi-static axle-characteristic calculation predicts.

The multibody side is ``steady-state --method constant-speed --roll-share`` (its study function,
:func:`exu_bicycle.study.roll_share.roll_share_table`): the sedan of tir_sedan.toml (PAC2002
tyre) with h = 0.55 m, roll centres on the ground, rear-driven, steered at 0.5 °/s at
22.22 m/s; the limit is the largest quasi-steady a_y of the run. (0.5 °/s against 0.2 °/s moves
it by 0.0000 m/s² at share 0.7 and 0.02 m/s² at 0.4, where the car spins: quasi-static.)

The quasi-static side is written here from the formulas, not taken from the package: wheel loads
from Milliken's lateral transfer (``tests/references/bicycle_ode.wheel_loads``), the tyres'
F_y(α, F_z) from the test's own PAC2002 reader (``loaded_axle_force``), the axle's maximum over
α by scipy's bounded maximiser, and the limit a_y where that maximum equals the axle's share
F_zi a_y / g of m a_y (scipy's brentq).

Tolerances. Each run's limit lies within 4 % of the quasi-static car limit (the lower axle's):
the quasi-static calculation leaves out the front force's cos δ (δ ≈ 10° at the limit: 1.5 %),
the rear drive that balances the front's drag F_yf sin δ and takes rear grip by the friction
ellipse (≈ 2 %), the body's sideslip and, where the car spins, the overshoot of the spin's
onset (measured: -2.7 % at 0.55 and -2.3 % at 0.7, where the front saturates; +0.8 % at 0.4,
where the rear does).
The amount: between two front-limited shares (0.55 and 0.7) the multibody limit falls by
0.7-1.3 times the quasi-static front limit's fall (the biases above are nearly the same at both
shares and cancel in the difference; measured 0.89). The package's quasi-static columns
agree with the calculation here to 1e-7 m/s² (asserted to 1e-4).
"""
import math

import pytest
from scipy.optimize import brentq, minimize_scalar

import exu_bicycle
from exu_bicycle.study.roll_share import roll_share_table
from exu_bicycle.study.steady_state import MethodOptions
from tests.conftest import SCENARIOS
from tests.references.bicycle_ode import G, loaded_axle_force, wheel_loads

#: one pytest-xdist worker computes the module's balance runs once for every test that reads them
pytestmark = pytest.mark.xdist_group("roll_share")

SHARES = (0.4, 0.55, 0.7)
CAR = {"vehicle.cog_height": 0.55, "vehicle.driven_axle": "rear",
       "vehicle.roll_centre_height_front": 0.0, "vehicle.roll_centre_height_rear": 0.0,
       "simulation.user_functions": "python"}


def _quasi_static_limit(scenario, front: bool) -> float:
    """The axle's limit a_y [m/s^2]: the y with max_α F_yi(α; loads at y g) = y F_zi."""
    veh = scenario.vehicle
    loads = wheel_loads(veh, 0.0, 0.0)
    static = sum(loads[:2]) if front else sum(loads[2:])

    def axle(y):  # (inner, outer) wheel loads at a_y = y g
        fl, fr, rl, rr = wheel_loads(veh, 0.0, y * G)
        return (fl, fr) if front else (rl, rr)

    def peak(y):
        left, right = axle(y)

        def force(slip):  # a left turn: alpha = -|alpha|, F_y > 0, the left tyres inner
            return loaded_axle_force(scenario, front, -slip, left, right)
        grid = [math.radians(0.5 * i) for i in range(61)]
        start = max(grid, key=force)
        best = minimize_scalar(lambda s: -force(s), method="bounded", options={"xatol": 1e-9},
                               bounds=(max(start - math.radians(0.5), 0.0),
                                       start + math.radians(0.5)))
        return force(best.x)
    lift = brentq(lambda y: axle(y)[0] - 1.0, 0.0, 3.0)  # the inner wheel's lift-off
    return G * brentq(lambda y: peak(y) - y * static, 0.5, min(1.2, lift), xtol=1e-9)


@pytest.fixture(scope="module")
def balance():
    scenario = exu_bicycle.load_scenario(SCENARIOS / "tir_sedan.toml")
    columns, kinds = roll_share_table(scenario, "constant-speed",
                                      MethodOptions(steer_rate=0.5, steer_deg=12.0), SHARES, CAR)
    expected = {}
    for share in SHARES:
        car = scenario.updated({**CAR, "vehicle.roll_stiffness_front_share": share})
        expected[share] = (_quasi_static_limit(car, True), _quasi_static_limit(car, False))
    return columns, kinds, expected


def test_the_quasi_static_columns_are_the_independent_calculation(balance):
    columns, _, expected = balance
    for i, share in enumerate(SHARES):
        front, rear = expected[share]
        assert columns["front_limit_ay_m_s2"][i] == pytest.approx(front, abs=1e-4)
        assert columns["rear_limit_ay_m_s2"][i] == pytest.approx(rear, abs=1e-4)


def test_more_front_roll_stiffness_brings_the_limit_understeer_earlier(balance):
    columns, kinds, expected = balance
    got = dict(zip(SHARES, columns["multibody_limit_ay_m_s2"]))
    # the balance the calculation predicts: rear first at 0.4, front first at 0.55 and 0.7
    assert expected[0.4][1] < expected[0.4][0]
    assert all(expected[s][0] < expected[s][1] for s in (0.55, 0.7))
    assert kinds[0] in ("spin", "limit oversteer") and kinds[1:] == ["limit understeer"] * 2
    # each limit near the quasi-static car limit (module docstring: 4 %)
    for share in SHARES:
        car_limit = min(expected[share])
        assert got[share] == pytest.approx(car_limit, rel=0.04), (share, got[share], car_limit)
    # the direction: earlier limit as the share moves forward
    assert got[0.7] < got[0.55] < got[0.4]
    # the amount between the front-limited shares
    ratio = (got[0.55] - got[0.7]) / (expected[0.55][0] - expected[0.7][0])
    assert 0.7 < ratio < 1.3, ratio
