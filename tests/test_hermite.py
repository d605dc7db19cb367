"""exu_bicycle.hermite against scipy's CubicHermiteSpline (the library it stands in for on the
run path) and against exact polynomials."""
import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

from exu_bicycle.hermite import cubic_hermite


def _knots(rng, n):
    """Uneven steps as a schedule makes them (0.001 to 0.1 s), from t = 0."""
    return np.concatenate([[0.0], np.cumsum(rng.uniform(0.001, 0.1, n - 1))])


@pytest.mark.parametrize("seed", range(5))
def test_equals_scipy_to_the_last_bit(seed):
    """Same coefficients, same order of operations: the same doubles, values and derivatives,
    at points inside the intervals and at the knots (the output grid of a scheduled run)."""
    rng = np.random.default_rng(seed)
    t = _knots(rng, 200)
    values, slopes = rng.normal(size=(200, 10)), rng.normal(size=(200, 10)) * 30
    points = np.sort(np.concatenate([rng.uniform(0, t[-1], 700), t[::7], [t[-1]]]))
    spline = CubicHermiteSpline(t, values, slopes, axis=0)
    value, derivative = cubic_hermite(t, values, slopes, points)
    np.testing.assert_array_equal(value, spline(points))
    np.testing.assert_array_equal(derivative, spline(points, 1))


def test_exact_for_a_cubic():
    """A cubic and its derivative are reproduced to rounding (1e-12 of values of order 1e2)."""
    t = _knots(np.random.default_rng(9), 30)
    f = lambda x: 2.0 - 0.5 * x + 3.0 * x ** 2 - 1.25 * x ** 3  # noqa: E731
    df = lambda x: -0.5 + 6.0 * x - 3.75 * x ** 2  # noqa: E731
    points = np.linspace(0.0, t[-1], 333)
    value, derivative = cubic_hermite(t, f(t)[:, None], df(t)[:, None], points)
    np.testing.assert_allclose(value[:, 0], f(points), rtol=0, atol=1e-12 * np.abs(f(points)).max())
    np.testing.assert_allclose(derivative[:, 0], df(points), rtol=0,
                               atol=1e-12 * np.abs(df(points)).max())
