"""The limit's pure functions (load transfer, the friction ellipse, the file's combined F_y at
a given κ) run as Exudyn symbolic expressions and give numpy's values: written on ``ops``,
with no Python ``if`` on a state value, they can be recorded once the model is wired. The
symbolic namespace is the model's (exu_bicycle.model.forces.SYMBOLIC), which has Exudyn's sqrt
since the wiring (docs/limit.md)."""
from types import SimpleNamespace

import pytest

from exu_bicycle.mathops import NUMPY
from exu_bicycle.parameters import Vehicle
from exu_bicycle.physics import combined_slip, load_transfer
from tests.test_pacejka import _public

CAR = Vehicle(cog_height=0.9, track_front=1.40, track_rear=1.38, roll_centre_height_front=0.05,
              roll_centre_height_rear=0.12, roll_stiffness_front_share=0.9)


@pytest.fixture(scope="module")
def symbolic():
    from exu_bicycle.model.engine import exu
    from exu_bicycle.model.forces import SYMBOLIC
    assert SYMBOLIC.sqrt is exu.symbolic.sqrt  # the wiring added it (model/forces.py)
    ops = SimpleNamespace(**vars(SYMBOLIC))
    return ops, exu.symbolic


def test_wheel_loads_symbolic(symbolic):
    ops, esym = symbolic
    ax, ay = esym.Real("limit_test_ax", 0.0), esym.Real("limit_test_ay", 0.0)
    loads = load_transfer.wheel_loads(CAR, ax, ay, ops)
    # the last pair lifts the front inner wheel (clipped at 0)
    for x, y in [(0.0, 0.0), (3.0, 5.0), (-6.0, -4.0), (0.0, 8.0), (-40.0, 0.0)]:
        ax.SetValue(x)
        ay.SetValue(y)
        expected = load_transfer.wheel_loads(CAR, x, y, NUMPY)
        got = [load.Evaluate() for load in loads]
        assert got == pytest.approx([float(e) for e in expected], rel=1e-13, abs=1e-9)


def test_ellipse_and_combined_force_symbolic(symbolic):
    ops, esym = symbolic
    tyre, _ = _public("mf_185_80R14.tir")
    alpha, kappa = esym.Real("limit_test_alpha", 0.0), esym.Real("limit_test_kappa", 0.0)
    fx, fz = esym.Real("limit_test_fx", 0.0), esym.Real("limit_test_fz", 1.0)
    ellipse = combined_slip.ellipse_factor(fx, fz, 1.1, ops)
    lateral = combined_slip.combined_lateral_force(tyre, alpha, kappa, fz, ops, side="right")
    for a, k, f, load in [(-0.07, 0.05, 1500.0, 3000.0), (0.1, -0.2, -5000.0, 4500.0),
                          (0.0, 0.0, 0.0, 3800.0)]:
        for variable, value in ((alpha, a), (kappa, k), (fx, f), (fz, load)):
            variable.SetValue(value)
        assert ellipse.Evaluate() == pytest.approx(
            float(combined_slip.ellipse_factor(f, load, 1.1)), rel=1e-13, abs=1e-15)
        assert lateral.Evaluate() == pytest.approx(float(combined_slip.combined_lateral_force(
            tyre, a, k, load, side="right")), rel=1e-12, abs=1e-9)
