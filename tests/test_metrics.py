"""ISO 7401 step metrics on textbook second-order responses with known answers."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from exu_bicycle.metrics import crossing_time, has_settled, peak_value, response_metrics

DT = 0.01  # the model's output step


def second_order(zeta, wn, t):
    """Unit step of 1/(s^2/wn^2 + 2 zeta s/wn + 1), y(0) = y'(0) = 0 (textbook)."""
    wd = wn * math.sqrt(1 - zeta ** 2)
    return 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * t))


@pytest.mark.parametrize("zeta, wn", [(0.3, 5.0), (0.65, 5.65), (0.9, 3.0)])
def test_underdamped_textbook_response(zeta, wn):
    t0, gain_deg = 2.005, 26.4
    time = np.arange(0, 12.0 + DT / 2, DT)
    tau = np.clip(time - t0, 0, None)
    y = gain_deg * second_order(zeta, wn, tau)
    m = response_metrics(time, y, 0.5 * y, t0, math.radians(1.0))
    wd = wn * math.sqrt(1 - zeta ** 2)
    overshoot = 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2))  # textbook
    peak_time = math.pi / wd
    rise90 = brentq(lambda s: second_order(zeta, wn, s) - 0.9, 1e-6, peak_time)
    assert m.settled
    assert m.steady_yaw_rate_deg_s == pytest.approx(gain_deg, rel=1e-6)
    # peak refined by a parabola through three samples: O(dt^3) -> well under 1 ms here
    assert m.peak_response_time_s == pytest.approx(peak_time, abs=1e-3)
    assert m.overshoot_percent == pytest.approx(overshoot, abs=0.01)
    # linear interpolation of the 90 % crossing: error O(dt^2 * curvature)
    assert m.response_time_s == pytest.approx(rise90, abs=2e-4)
    assert m.lateral_acceleration_response_time_s == pytest.approx(rise90, abs=2e-4)
    assert m.yaw_gain_1_s == pytest.approx(gain_deg, rel=1e-6)  # 1 deg of steer


def test_first_order_lag_has_no_peak_and_known_rise():
    t0, tc = 1.0, 0.4
    time = np.arange(0, 8.0 + DT / 2, DT)
    y = 10 * (1 - np.exp(-np.clip(time - t0, 0, None) / tc))
    m = response_metrics(time, y, y, t0, math.radians(2.0))
    assert m.overshoot_percent == 0.0 and math.isnan(m.peak_response_time_s)
    assert m.response_time_s == pytest.approx(tc * math.log(10), abs=2e-4)


def test_unsettled_run_is_flagged():
    time = np.arange(0, 5.0 + DT / 2, DT)
    y = 10 * (1 - np.exp(-time / 3.0))  # still rising ~1.7 %/0.5 s at the end
    assert not has_settled(time, y)
    m = response_metrics(time, y, y, 0.0, 0.1)
    assert not m.settled


def test_negative_steer_metrics_are_signed():
    t0 = 2.0
    time = np.arange(0, 10 + DT / 2, DT)
    y = -20 * second_order(0.5, 4.0, np.clip(time - t0, 0, None))
    m = response_metrics(time, y, y, t0, math.radians(-2.0))
    assert m.steady_yaw_rate_deg_s < 0 and m.peak_yaw_rate_deg_s < m.steady_yaw_rate_deg_s
    assert m.overshoot_percent == pytest.approx(100 * math.exp(-math.pi * 0.5 / math.sqrt(0.75)), abs=0.01)
    assert m.yaw_gain_1_s > 0


def test_helpers():
    time = np.array([0.0, 1.0, 2.0, 3.0])
    assert crossing_time(time, np.array([0.0, 1.0, 2.0, 3.0]), 1.5) == 1.5
    assert math.isnan(crossing_time(time, np.zeros(4), 1.0))
    t, v = peak_value(np.arange(5.0), -(np.arange(5.0) - 2.3) ** 2 + 4)
    assert t == pytest.approx(2.3) and v == pytest.approx(4.0)
