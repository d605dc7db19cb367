"""The proof that the manoeuvre seam holds: a manoeuvre defined here, in the test (one class
plus the registration of its metrics), runs through the loader, ``run``, ``compare``,
``report`` and ``sweep`` with no change anywhere else."""
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle.analysis.manoeuvre_metrics import METRIC_SETS
from exu_bicycle.analysis.manoeuvre_metrics import register as register_metrics
from exu_bicycle.analysis.signals import extremum
from exu_bicycle.cli import main
from exu_bicycle.manoeuvres import OpenLoop, register, unregister
from exu_bicycle.mathops import NUMPY
from exu_bicycle.schema import DEG, key_field, keys_from_fields
from tests.conftest import csv_rows as _rows
from tests.conftest import not_rendered
from tests.references.bicycle_ode import solve_reference


@keys_from_fields
@dataclass(frozen=True)
class Doublet(OpenLoop):
    """A square-cornered doublet made of two linear ramps: up to +A, down through to -A over
    ``width``, back to 0 (a trapezoid-free 'lane change' of three straight segments)."""

    # start (2 s) is inherited; each key is written once, on its field, default in file units
    width: float = key_field(1.0, "s", "length of the doublet", minimum=0.0, open_minimum=True)
    angle: float = key_field(1.0, "deg", "amplitude", name="angle_deg", scale=DEG,
                             minimum=-45.0, maximum=45.0)

    SHAPE: ClassVar[str] = "doublet_test"

    def steer_angle(self, t, ops=NUMPY):
        quarter = 0.25 * self.width
        tau = ops.minimum(ops.maximum(t - self.start, 0.0), self.width)
        up = ops.minimum(tau, quarter)
        down = ops.minimum(ops.maximum(tau - quarter, 0.0), 2.0 * quarter)
        back = ops.maximum(tau - 3.0 * quarter, 0.0)
        return self.angle / quarter * (up - down + back)

    def breakpoints(self):
        q = 0.25 * self.width
        return (self.start, self.start + q, self.start + 3 * q, self.start + self.width)



def _largest_yaw_rate(steer, result):
    return {"largest_yaw_rate_deg_s": extremum(result.time, result["yaw_rate_deg_s"], steer.start)[1]}


@pytest.fixture
def doublet():
    register(Doublet)
    # its metrics, registered in the analysis layer (theory: the forced response by default;
    # sweep panels and headline: its first metrics by default)
    register_metrics(Doublet, {"largest_yaw_rate_deg_s": "deg/s"})(_largest_yaw_rate)
    yield Doublet
    unregister(Doublet.SHAPE)
    METRIC_SETS.unregister(Doublet)


SCENARIO = ('[steer]\nshape = "doublet_test"\nstart = 1.0\nwidth = 1.2\nangle_deg = 1.5\n'
            '[simulation]\nend_time = 5.0\n')


def test_a_new_manoeuvre_is_checked_and_simulated_like_the_others(doublet, tmp_path):
    scenario = exu_bicycle.Scenario(name="d").updated({"steer.shape": "doublet_test",
                                                       "steer.width": 1.2, "steer.start": 1.0,
                                                       "simulation.end_time": 5.0})
    assert isinstance(scenario.steer, Doublet)
    # its [steer] keys come from its fields, the inherited start first
    assert [key.name for key in Doublet.KEYS] == ["start", "width", "angle_deg"]
    assert Doublet.from_file_values({}) == Doublet(start=2.0, width=1.0, angle=math.radians(1.0))
    with pytest.raises(exu_bicycle.ScenarioError, match="steer.duration.*doublet_test"):
        scenario.updated({"steer.duration": 0.1})
    result = exu_bicycle.simulate(scenario)
    reference = solve_reference(scenario)
    assert np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"]).max() < 0.05
    assert math.degrees(np.abs(np.radians(result["steer_deg"])).max()) == pytest.approx(1.0)


def test_a_new_manoeuvre_runs_through_run_linear_compare_report_and_sweep(doublet, tmp_path,
                                                                        monkeypatch):
    """Each command on a manoeuvre registered from outside the package. ``compare`` renders
    its figures; ``report`` builds the same ones again without rendering them."""
    path = tmp_path / "doublet.toml"
    path.write_text(SCENARIO)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 0
    assert (out / "doublet.csv").exists() and (out / "doublet.tab").exists()
    assert main(["linear", str(path), "--out", str(out)]) == 0
    assert (out / "doublet_linear.csv").exists()
    assert main(["compare", str(path), "--out", str(out)]) == 0
    metrics = {row["metric"]: row for row in _rows(out / "doublet_metrics.csv")}
    mb = float(metrics["largest_yaw_rate_deg_s"]["multibody"])
    th = float(metrics["largest_yaw_rate_deg_s"]["theory"])
    assert mb == pytest.approx(th, rel=0.02)  # 1.5 deg: still close to linear
    assert main(["sweep", str(path), "--vary", "steer.angle_deg=0.5,1.0", "--workers", "1",
                 "--out", str(out), "--quiet"]) == 0
    rows = _rows(out / "doublet_sweep.csv")
    assert [row["status"] for row in rows] == ["ok", "ok"]
    gains = [float(r["largest_yaw_rate_deg_s"]) / float(r["steer.angle_deg"]) for r in rows]
    assert gains[0] == pytest.approx(gains[1], rel=0.01)  # linear at these angles
    assert float(rows[1]["theory_largest_yaw_rate_deg_s"]) == pytest.approx(
        float(rows[1]["largest_yaw_rate_deg_s"]), rel=0.01)
    with monkeypatch.context() as patch:
        not_rendered(patch)
        assert main(["report", str(path), "--out", str(out / "report")]) == 0
    assert "largest_yaw_rate_deg_s" in (out / "report" / "report.md").read_text()


@pytest.mark.parametrize("shape", ["ramp", "sine", "pulse", "swept_sine", "sine_with_dwell", "table",
                                   "fishhook", "braking_in_turn", "lift_off_in_turn",
                                   "straight_stop"])
def test_linear_writes_the_theory_of_every_shipped_manoeuvre(shape, tmp_path):
    from tests.conftest import SCENARIOS
    assert main(["linear", str(SCENARIOS / f"{shape}.toml"), "--out", str(tmp_path)]) == 0
    theory = exu_bicycle.read_csv(tmp_path / f"{shape}_linear.csv")
    scenario = exu_bicycle.load_scenario(SCENARIOS / f"{shape}.toml")
    np.testing.assert_allclose(theory["steer_deg"], np.degrees(scenario.steer.steer_angle(theory.time)),
                               atol=1e-12)
