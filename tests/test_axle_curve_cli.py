"""``tyre-curve``'s axle characteristics with load transfer and ``steady-state --roll-share``'s
files and refusals (the physics: tests/test_axle_characteristics.py and
tests/test_roll_share_balance.py)."""
import csv
import json

import numpy as np
import pytest

from tests.conftest import SCENARIOS
from tests.test_cli import _assert_clean_failure

SEDAN = SCENARIOS / "tir_sedan.toml"
HIGH = ["--set", "vehicle.cog_height=0.55", "--set", "vehicle.roll_stiffness_front_share=0.7"]


def _read(path):
    lines = path.read_text().splitlines()
    meta = {line[2:].split(": ", 1)[0]: json.loads(line[2:].split(": ", 1)[1])
            for line in lines[1:] if line.startswith("# ")}
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    return meta, {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def test_tyre_curve_draws_the_axle_characteristics_with_load_transfer(tmp_path, cli):
    p = cli("tyre-curve", SEDAN, "--out", tmp_path, *HIGH)
    assert p.returncode == 0, p.stderr
    assert "limit a_y with load transfer: front 0.877 g, rear 1.019 g" in p.stdout
    assert (tmp_path / "tir_sedan_axle_curve.png").read_bytes()[:4] == b"\x89PNG"
    meta, table = _read(tmp_path / "tir_sedan_axle_curve.csv")
    # the limits of docs/limit.md's table (checked there against scipy), at share 0.7
    assert meta["limit_ay_g"]["front"] == pytest.approx(0.877, abs=5e-4)
    assert meta["limit_ay_g"]["rear"] == pytest.approx(1.019, abs=5e-4)
    for axle in ("front", "rear"):
        curve = table[f"{axle}_characteristic_Fy_per_Fz"]
        # the characteristic's top is the limit (two computations: bisection per slip against
        # the peak search), within the 0.05 deg grid's flatness
        assert curve.max() == pytest.approx(meta["limit_ay_g"][axle], abs=2e-3)
        # more transfer, less axle force at every slip past the linear range
        fixed = [table[f"{axle}_Fy_per_Fz_at_{y}g"] for y in ("0", "0.3", "0.6", "0.9")]
        past = table["slip_angle_deg"] > 5.0
        assert all(np.all(b[past] < a[past]) for a, b in zip(fixed, fixed[1:]))


def test_no_axle_curve_without_height_or_load_sensitivity(tmp_path, cli):
    for scenario, extra in ((SEDAN, []), (SCENARIOS / "under.toml", HIGH[:2])):
        out = tmp_path / scenario.stem
        assert cli("tyre-curve", scenario, "--out", out, *extra).returncode == 0
        assert not list(out.glob("*axle_curve*"))


@pytest.mark.parametrize("arguments, named", [
    (["--roll-share", "0.4,x"], ("--roll-share", "0.4,x")),
    (["--roll-share", "0.4,1.2"], ("--roll-share", "0.4,1.2")),
    (["--roll-share", "0.5", "--set", "vehicle.roll_stiffness_front_share=0.6"],
     ("--set", "vehicle.roll_stiffness_front_share")),
])
def test_roll_share_refuses_bad_input(tmp_path, cli, arguments, named):
    p = cli("steady-state", SEDAN, "--method", "constant-speed", "--out", tmp_path / "out",
            "--set", "vehicle.cog_height=0.55", *arguments)
    _assert_clean_failure(p, *named)
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())


def test_roll_share_needs_a_height_and_load_sensitive_tyres(tmp_path, cli):
    for scenario, extra in ((SEDAN, []), (SCENARIOS / "under.toml", ["--set", "vehicle.cog_height=0.5"])):
        p = cli("steady-state", scenario, "--method", "constant-speed", "--out", tmp_path,
                "--roll-share", "0.5", *extra)
        _assert_clean_failure(p, "--roll-share", "cog_height")
    assert not list(tmp_path.iterdir())
