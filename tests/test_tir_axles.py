"""A car on tyre property files (``tyres.model = "tir"``): the scenario keys, the axle force
against a hand calculation from the file's coefficients, the multibody run through the CLI on
both user-function paths, and ``tyre-curve``/``linear`` for such a car (issue 21)."""
import csv
import math
import pathlib
import shutil

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle import load_scenario
from exu_bicycle.physics.tyres import axle_load, lateral_force, relaxation_lengths, slope_at_zero
from exu_bicycle.tyre_files import read_tir
from tests.conftest import ROOT, SCENARIOS
from tests.test_cli import _assert_clean_failure

TYRES = ROOT / "data" / "tyres"
SEDAN = TYRES / "Sedan_Pac02Tire.tir"
VAN = TYRES / "mf_185_80R14.tir"


def _scenario(tmp_path, tyres="", vehicle="", name="car"):
    """A tir scenario file in tmp_path with the sedan and van tyres copied beside it."""
    (tmp_path / "tyres").mkdir(exist_ok=True)
    for source in (SEDAN, VAN):
        shutil.copyfile(source, tmp_path / "tyres" / source.name)
    path = tmp_path / f"{name}.toml"
    path.write_text(f'[vehicle]\n{vehicle}\n[tyres]\nmodel = "tir"\n'
                    f'front_file = "tyres/{SEDAN.name}"\nrear_file = "tyres/{VAN.name}"\n{tyres}\n'
                    '[steer]\nangle_deg = 0.5\n[simulation]\nend_time = 3.0\n')
    return path


def _hand_tyre(path, alpha, fz):
    """PAC2002 pure-slip F_y of one left tyre at zero camber, written out by hand from the
    file's coefficients (Pacejka, Tire and Vehicle Dynamics, 2nd ed., (4.E19)-(4.E30); the
    scaling factors these files leave out are 1)."""
    values = {}
    for line in pathlib.Path(path).read_text(encoding="latin-1").splitlines():
        key, sep, rest = line.partition("=")
        if sep and key.strip().isupper() and not line.lstrip().startswith(("$", "!")):
            text = rest.split("$")[0].strip().strip("'")
            try:
                values[key.strip()] = float(text)
            except ValueError:
                pass
    c = lambda key, default=None: values.get(key, default)  # noqa: E731
    fz0 = c("FNOMIN") * c("LFZO", 1.0)
    dfz = (fz - fz0) / fz0
    shy = (c("PHY1") + c("PHY2") * dfz) * c("LHY", 1.0)
    svy = fz * (c("PVY1") + c("PVY2") * dfz) * c("LVY", 1.0) * c("LMUY", 1.0)
    ay = alpha + shy
    cy = c("PCY1") * c("LCY", 1.0)
    mu = (c("PDY1") + c("PDY2") * dfz) * c("LMUY", 1.0)
    dy = mu * fz
    ey = (c("PEY1") + c("PEY2") * dfz) * (1.0 - c("PEY3") * np.sign(ay)) * c("LEY", 1.0)
    ey = np.minimum(ey, 1.0)
    ky = c("PKY1") * fz0 * math.sin(2.0 * math.atan(fz / (c("PKY2") * fz0))) * c("LKY", 1.0)
    by = ky / (cy * dy)
    return dy * np.sin(cy * np.arctan(by * ay - ey * (by * ay - np.arctan(by * ay)))) + svy, ky


def test_relative_tyre_files_are_read_once_from_beside_the_scenario(tmp_path):
    scenario = load_scenario(_scenario(tmp_path))
    assert scenario.tyres.front_tyre.path == str(tmp_path / "tyres" / SEDAN.name)
    assert scenario.tyres.rear_tyre.version == "PAC2002"
    assert scenario.vehicle.tyre_count == 2
    # the same objects after an override (the reader keeps an unchanged file)
    again = scenario.updated({"steer.angle_deg": 1.0})
    assert again.tyres.front_tyre is scenario.tyres.front_tyre
    assert again == scenario.updated({"steer.angle_deg": 1.0})


@pytest.mark.parametrize("per_axle", [1, 2])
def test_the_axle_force_is_the_hand_calculation(tmp_path, per_axle):
    """n tyres at F_z = axle load / n: the left ones as the file, the right ones mirrored,
    F_R(α) = -F_L(-α). Tolerance 1e-12 relative (the same formula, evaluated in another order)."""
    scenario = load_scenario(_scenario(tmp_path, vehicle=f"tyres_per_axle = {per_axle}"))
    alpha = np.radians(np.linspace(-15.0, 15.0, 301))
    for axle, path in (("front", SEDAN), ("rear", VAN)):
        fz = axle_load(scenario.vehicle, axle) / per_axle
        left, ky = _hand_tyre(path, alpha, fz)
        right = -_hand_tyre(path, -alpha, fz)[0]
        expected = left + right if per_axle == 2 else left
        got = lateral_force(scenario.tyres, axle, alpha, vehicle=scenario.vehicle)
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-9)
        assert slope_at_zero(scenario.tyres, axle, scenario.vehicle) == \
            pytest.approx(-per_axle * ky, rel=1e-12)
    # the mirrored pair has no force at zero slip, whatever the shifts; one tyre has its shifts
    front = axle_load(scenario.vehicle, "front") / per_axle
    assert lateral_force(scenario.tyres, "front", 0.0, vehicle=scenario.vehicle) == \
        (0.0 if per_axle == 2 else pytest.approx(float(_hand_tyre(SEDAN, 0.0, front)[0]),
                                                  rel=1e-12))


def test_the_theory_uses_the_files_axle_stiffness(tmp_path):
    from exu_bicycle.theory.bicycle import cornering_stiffnesses
    scenario = load_scenario(_scenario(tmp_path))
    front = _hand_tyre(SEDAN, 0.0, axle_load(scenario.vehicle, "front") / 2)[1]
    rear = _hand_tyre(VAN, 0.0, axle_load(scenario.vehicle, "rear") / 2)[1]
    assert cornering_stiffnesses(scenario) == pytest.approx((-2 * front, -2 * rear), rel=1e-12)


def test_relaxation_length_from_the_file(tmp_path):
    """σ_α = PTY1 sin(2 atan(F_z / (PTY2 F'_z0))) R0 LFZO LSGAL (Pacejka 2nd ed. sec. 7.2) at
    the static tyre load, by hand; the number keys are taken as given."""
    scenario = load_scenario(_scenario(tmp_path, 'relaxation_length_front = "file"\n'
                                                 'relaxation_length_rear = 0.3'))
    tyre = read_tir(SEDAN)
    fz0 = tyre.number("FNOMIN") * tyre.number("LFZO")
    fz = axle_load(scenario.vehicle, "front") / 2
    sigma = (tyre.number("PTY1") * math.sin(2 * math.atan(fz / (tyre.number("PTY2") * fz0)))
             * tyre.number("UNLOADED_RADIUS") * tyre.number("LFZO"))
    assert relaxation_lengths(scenario.tyres, scenario.vehicle) == \
        pytest.approx((sigma, 0.3), rel=1e-12)
    assert 0.3 < sigma < 0.6  # a car tyre's


BAD = {
    "missing file": ('front_file = "tyres/nowhere.tir"', "tyres.front_file", "nowhere.tir"),
    "no file": ('rear_file = ""', "tyres.rear_file", "needs a .tir file"),
    "not a path": ("front_file = 3", "tyres.front_file", "3"),
    "file for another model": ('model = "linear"\nrelaxation_length_front = "file"',
                               "tyres.relaxation_length_front", "file"),
    "negative length": ("relaxation_length_rear = -0.1", "tyres.relaxation_length_rear", "-0.1"),
    "word length": ('relaxation_length_rear = "long"', "tyres.relaxation_length_rear", "long"),
    "huge length": ("relaxation_length_rear = 50", "tyres.relaxation_length_rear", "50"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_tyre_keys_are_one_line_and_exit_2(tmp_path, cli, case):
    text, key, word = BAD[case]
    path = _scenario(tmp_path)
    source = path.read_text()
    for line in text.splitlines():  # replace the key if the file has it, else add it
        name = line.split("=")[0].strip()
        lines = [x for x in source.splitlines() if x.split("=")[0].strip() != name]
        source = "\n".join(lines).replace('[tyres]\n', f'[tyres]\n{line}\n', 1) + "\n"
    path.write_text(source)
    p = cli("linear", path, "--out", tmp_path / "out")
    _assert_clean_failure(p, key, word, str(path))
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("value", ["1.5", "0", "5"])
def test_tyres_per_axle_is_a_whole_number_1_to_4(tmp_path, cli, value):
    p = cli("linear", _scenario(tmp_path, vehicle=f"tyres_per_axle = {value}"), "--out",
            tmp_path / "out")
    _assert_clean_failure(p, "vehicle.tyres_per_axle", value)


def test_a_broken_tyre_file_names_the_key_and_the_file(tmp_path, cli):
    path = _scenario(tmp_path)
    broken = tmp_path / "tyres" / SEDAN.name
    broken.write_text(broken.read_text(encoding="latin-1").replace("PCY1", "PCYX"))
    p = cli("run", path, "--out", tmp_path / "out")
    _assert_clean_failure(p, "tyres.front_file", str(broken), "PCY1")
    assert not (tmp_path / "out").exists()


def _damaged(text: str, kind: str) -> bytes:
    """The sedan file damaged as the issue lists (kind -> the file's bytes)."""
    if kind == "truncated":
        return text[:text.index("PKY2")].encode("latin-1")
    if kind == "not a number":
        return text.replace("= 1.0489", "= 1.0x489").encode("latin-1")
    if kind == "missing lateral coefficient":
        return "\n".join(line for line in text.splitlines()
                         if not line.startswith("PKY1")).encode("latin-1")
    if kind == "unsupported FITTYP":
        return text.replace("='PAC2002'", "='PAC2002'\nFITTYP = 22").encode("latin-1")
    if kind == "not SI":
        return text.replace("LENGTH                   ='meter'",
                            "LENGTH = 'mm'").encode("latin-1")
    if kind == "binary":
        return text.encode("latin-1").replace(b"PKY1", b"PK\x00Y1")
    raise ValueError(kind)


DAMAGE = {"truncated": "PKY2", "not a number": "PDY1", "missing lateral coefficient": "PKY1",
          "unsupported FITTYP": "FITTYP = 22", "not SI": "LENGTH", "binary": "not a text file"}


@pytest.mark.parametrize("kind", sorted(DAMAGE) + ["100 MB"])
def test_every_kind_of_bad_tyre_file_is_one_line_through_the_command(tmp_path, cli, kind):
    """The bad files of the reader's tests, met through ``run``: exit 2, one line naming the
    key and the file and what is wrong, no traceback, nothing written."""
    path = _scenario(tmp_path)
    broken = tmp_path / "tyres" / SEDAN.name
    if kind == "100 MB":
        with open(broken, "wb") as stream:  # sparse: no 100 MB written to disk
            stream.truncate(100 * 1024 * 1024)
        words = ["larger than"]
    else:
        broken.write_bytes(_damaged(SEDAN.read_text(encoding="latin-1"), kind))
        words = [DAMAGE[kind]]
    p = cli("run", path, "--out", tmp_path / "out")
    _assert_clean_failure(p, "tyres.front_file", str(broken), *words)
    assert not (tmp_path / "out").exists()


def test_the_multibody_runs_the_file_relaxation_length(tmp_path, cli):
    """``relaxation_length_front = "file"`` on the shipped car: the run carries the lag and
    writes its table."""
    p = cli("run", SCENARIOS / "tir_sedan.toml", "--out", tmp_path, "--set",
            'tyres.relaxation_length_front="file"', "--set", "tyres.relaxation_length_rear=0.4")
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "tir_sedan.csv").exists()


def test_the_shipped_tir_car_runs_stably_on_both_paths(tmp_path, cli):
    """``exu-bicycle run`` on the shipped car: the symbolic (C++) and plain-Python user functions
    give the same run (rtol 1e-9, as for the Magic Formula car), no spin, and the steady yaw rate
    at a small steer is the linear theory's on the file's axle stiffnesses (1e-4 relative: the
    axle's slope at 0 differs from n |K_y| by the shifts only)."""
    p = cli("run", SCENARIOS / "tir_sedan.toml", "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    assert "no spin" in p.stdout
    scenario = load_scenario(SCENARIOS / "tir_sedan.toml")
    symbolic = exu_bicycle.simulate(scenario)
    python = exu_bicycle.simulate(scenario.updated({"simulation.user_functions": "python"}))
    for column in ("yaw_rate_deg_s", "sideslip_deg", "lateral_force_front_N",
                   "lateral_force_rear_N", "y_m"):
        np.testing.assert_allclose(symbolic[column], python[column], rtol=1e-9, atol=1e-8)
    small = scenario.updated({"steer.angle_deg": 0.05})
    run, theory = exu_bicycle.simulate(small), exu_bicycle.linear_theory(small)
    assert run["yaw_rate_deg_s"][-1] == pytest.approx(theory["yaw_rate_deg_s"][-1], rel=1e-4)
    # the result's axle force is the file's at the run's slip angles
    alpha = np.radians(symbolic["slip_angle_front_deg"])
    np.testing.assert_allclose(symbolic["lateral_force_front_N"],
                               lateral_force(scenario.tyres, "front", alpha,
                                             vehicle=scenario.vehicle), rtol=1e-6, atol=1e-3)


def _rows(path):
    lines = [x for x in path.read_text().splitlines() if not x.startswith("#")]
    return list(csv.DictReader(lines))


def test_tyre_curve_draws_the_files(tmp_path, cli):
    p = cli("tyre-curve", SCENARIOS / "tir_sedan.toml", "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == [
        "tir_sedan_tyre_curve.csv", "tir_sedan_tyre_curve.png", "tir_sedan_tyre_file.png",
        "tir_sedan_tyre_file_load.csv", "tir_sedan_tyre_file_slip.csv"]
    scenario = load_scenario(SCENARIOS / "tir_sedan.toml")
    stiffness = [slope_at_zero(scenario.tyres, axle, scenario.vehicle) for axle in ("front", "rear")]
    assert f"cornering stiffness {math.radians(stiffness[0]):.1f} N/deg" in p.stdout
    assert "rear axle: 2 x Sedan_Pac02Tire.tir" in p.stdout
    curve = _rows(tmp_path / "tir_sedan_tyre_curve.csv")
    assert "tir_front_N" in curve[0]
    slip = _rows(tmp_path / "tir_sedan_tyre_file_slip.csv")
    assert list(slip[0]) == ["slip_angle_deg"] + [f"{axle}_Fy_at_{f}_Fz0_N" for axle in
                                                  ("front", "rear") for f in ("0.5", "1", "1.5")]
    fz0 = 4850 * 0.81
    for row in slip[::40]:
        alpha = math.radians(float(row["slip_angle_deg"]))
        assert float(row["front_Fy_at_1.5_Fz0_N"]) == pytest.approx(
            float(_hand_tyre(SEDAN, alpha, 1.5 * fz0)[0]), rel=1e-12, abs=1e-9)
    loads = _rows(tmp_path / "tir_sedan_tyre_file_load.csv")
    assert list(loads[0]) == ["vertical_load_N"] + [f"{axle}_{q}" for axle in ("front", "rear")
                                                    for q in ("Ky_N_per_deg", "mu_y", "sigma_m")]
    for row in loads[::20]:
        fz = float(row["vertical_load_N"])
        assert float(row["front_Ky_N_per_deg"]) == pytest.approx(
            -math.radians(_hand_tyre(SEDAN, 0.0, fz)[1]), rel=1e-12)
        assert float(row["front_mu_y"]) == pytest.approx(1.0489 - 0.18033 * (fz - fz0) / fz0,
                                                         rel=1e-12)


def test_linear_prints_the_axle_stiffness(tmp_path, cli):
    p = cli("linear", SCENARIOS / "tir_sedan.toml", "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    assert "front axle: 2 x Sedan_Pac02Tire.tir at 4088 N each, cornering stiffness 2460.5 N/deg" \
        in p.stdout
    # a car on the axle models prints what it printed before: no axle lines
    p = cli("linear", SCENARIOS / "under.toml", "--out", tmp_path)
    assert "axle:" not in p.stdout
