"""Scenario files and overrides: defaults, the study's files, and every kind of bad input."""
import math
import pathlib
import string

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import exu_bicycle
from exu_bicycle import Scenario, ScenarioError, load_scenario
from exu_bicycle.parameters import keys_table
from exu_bicycle.scenario import parse_override
from exu_bicycle.schema import DEG
from tests.conftest import BAD_SCENARIOS, SCENARIOS, STUDY


def test_defaults_are_the_documented_ones():
    s = Scenario()
    assert (s.vehicle.mass, s.vehicle.yaw_inertia, s.vehicle.wheelbase) == (906.0, 1556.0, 2.54)
    assert s.vehicle.cog_to_front_axle == 1.22 and s.vehicle.tyre_block_mass == 0.0
    assert s.tyres.model == "linear"
    assert s.tyres.cornering_stiffness_front == pytest.approx(1068.0 * 180.0 / math.pi)
    assert s.tyres.cornering_stiffness_rear == pytest.approx(890.0 * 180.0 / math.pi)
    assert (s.speed.mode, s.speed.initial, s.speed.drive_force, s.speed.drag_coefficient) == (
        "drive", 33.3, 60000.0, 53.0)
    assert (s.steer.shape, s.steer.start, s.steer.duration) == ("step", 2.0, 0.01)
    assert s.steer.angle == pytest.approx(5.0 * DEG)
    assert (s.simulation.end_time, s.simulation.output_step) == (7.0, 0.01)
    assert s.simulation.sample_count == 701
    # every table, the manoeuvres too, collects its Keys from its fields, each default written
    # once: tests/test_schema.py checks the generated tables against the dataclasses


@pytest.mark.parametrize("stem", sorted(STUDY))
def test_study_files_set_the_cog(stem):
    s = load_scenario(SCENARIOS / f"{stem}.toml")
    assert s.name == stem
    assert s.vehicle.cog_to_front_axle == STUDY[stem]
    assert s.vehicle.cog_to_rear_axle == pytest.approx(2.54 - STUDY[stem])


def test_baseline_file_states_every_default():
    assert load_scenario(SCENARIOS / "baseline.toml") == Scenario(
        name="baseline", description=load_scenario(SCENARIOS / "baseline.toml").description)


def test_overrides_go_through_validation():
    s = load_scenario(SCENARIOS / "critical.toml",
                      ["speed.mode=constant", "steer.angle_deg=0.5", "name=quick"])
    assert (s.speed.mode, s.name) == ("constant", "quick")
    assert s.steer.angle == pytest.approx(0.5 * DEG)
    assert s.updated({"vehicle.cog_to_front_axle": 1.0}).vehicle.cog_to_front_axle == 1.0
    with pytest.raises(ScenarioError, match="vehicle.cog_to_front_axle"):
        s.updated({"vehicle.cog_to_front_axle": 3.0})


@pytest.mark.parametrize("text, value", [
    ("speed.mode=constant", "constant"), ("steer.angle_deg=0.5", 0.5), ("vehicle.mass=900", 900),
    ('name="a b"', "a b"), ("steer.angle_deg=-2", -2), ("speed.initial=nan", None),
])
def test_set_values_are_toml_or_bare_words(text, value):
    key, parsed = parse_override(text)
    assert key == text.split("=")[0]
    if value is None:
        assert math.isnan(parsed)
    else:
        assert parsed == value and type(parsed) is type(value)




@pytest.mark.parametrize("case", sorted(BAD_SCENARIOS))
def test_bad_scenarios_raise_naming_the_key(tmp_path, case):
    text, named = BAD_SCENARIOS[case]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    message = str(caught.value)
    assert named in message and str(path) in message
    assert "\n" not in message


def test_missing_file_is_a_scenario_error(tmp_path):
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario(tmp_path / "nope.toml")


def test_bad_override_names_key_and_value():
    with pytest.raises(ScenarioError, match=r"steer\.angle_dg = 0\.5"):
        load_scenario(SCENARIOS / "critical.toml", ["steer.angle_dg=0.5"])
    with pytest.raises(ScenarioError, match=r"steer\.angle_deg = 'big'"):
        load_scenario(SCENARIOS / "critical.toml", ["steer.angle_deg=big"])
    with pytest.raises(ScenarioError, match="table.key=value"):
        load_scenario(SCENARIOS / "critical.toml", ["steer"])


def test_error_reports_the_value_in_file_units():
    with pytest.raises(ScenarioError, match=r"steer\.angle_deg = 60\.0: expected .*<= 45"):
        Scenario().updated({"steer.angle_deg": 60.0})


# --- property: loading returns a Scenario or raises ScenarioError, nothing else --------------

_KNOWN = [(t, k.name) for t, k in keys_table()]
_scalars = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
                     st.booleans(), st.text(max_size=8),
                     st.sampled_from(["drive", "constant", "linear", "step"]),
                     st.lists(st.integers(), max_size=3))
_tables = st.dictionaries(
    st.one_of(st.sampled_from([k for _, k in _KNOWN]), st.text(string.ascii_lowercase, min_size=1,
                                                                 max_size=6)),
    _scalars, max_size=5)
_documents = st.dictionaries(
    st.one_of(st.sampled_from(["vehicle", "tyres", "speed", "steer", "simulation", "name",
                               "description"]), st.text(string.ascii_lowercase, min_size=1,
                                                        max_size=6)),
    st.one_of(_tables, _scalars), max_size=6)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(document=_documents)
def test_loading_returns_scenario_or_scenario_error(tmp_path, document):
    path = tmp_path / "any.toml"
    path.write_text(tomli_w.dumps(document))
    try:
        scenario = load_scenario(path)
    except ScenarioError as error:
        assert str(error).startswith(str(path)) and "\n" not in str(error)
    else:
        assert isinstance(scenario, exu_bicycle.Scenario)
        assert 0 < scenario.vehicle.cog_to_front_axle < scenario.vehicle.wheelbase


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=st.text(max_size=80))
def test_arbitrary_text_never_escapes_as_another_error(tmp_path, text):
    path = tmp_path / "any.toml"
    path.write_bytes(text.encode("utf-8", "surrogatepass"))
    try:
        load_scenario(path)
    except ScenarioError:
        pass


# --- what a file may look like: BOM, size, names ------------------------------------------------

def test_utf8_bom_is_accepted(tmp_path):
    # Windows editors save UTF-8 with a byte-order mark
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf[vehicle]\ncog_to_front_axle = 1.1\n")
    assert load_scenario(path).vehicle.cog_to_front_axle == 1.1
    path.write_bytes("\ufeffname = \"bom\"\ndescription = \"é\"\n".encode("utf-8"))
    assert (load_scenario(path).name, load_scenario(path).description) == ("bom", "é")


@pytest.mark.parametrize("stem", ["2025_test", "7", "0.5deg-run"])
def test_names_may_start_with_a_digit(tmp_path, stem):
    path = tmp_path / f"{stem}.toml"
    path.write_text("[steer]\nangle_deg = 1.0\n")
    assert load_scenario(path).name == stem
    assert Scenario(name=stem).name == stem


@pytest.mark.parametrize("name", ["../etc", "a/b", "a\\b", ".hidden", "-rf", "a b", "", "x" * 65, "é"])
def test_names_that_would_misname_files_are_refused(name):
    with pytest.raises(ScenarioError, match="starting with a letter or digit") as caught:
        Scenario(name=name)
    assert "\n" not in str(caught.value)


def test_files_over_1_mib_are_refused(tmp_path):
    path = tmp_path / "big.toml"
    path.write_bytes(b"# padding\n" * (2 * 1024 * 1024 // 10))
    with pytest.raises(ScenarioError, match="larger than 1 MiB") as caught:
        load_scenario(path)
    assert str(path) in str(caught.value) and "\n" not in str(caught.value)
    just = tmp_path / "just.toml"  # a comment-padded file of exactly 1 MiB still loads
    just.write_bytes(b'name = "just"\n' + b"#" * (1024 * 1024 - 15) + b"\n")
    assert just.stat().st_size == 1024 * 1024 and load_scenario(just).name == "just"


@pytest.mark.skipif(not pathlib.Path("/dev/zero").exists(), reason="no /dev/zero (Windows)")
def test_endless_file_is_refused_after_1_mib():
    with pytest.raises(ScenarioError, match="is a character device, not a regular file"):
        load_scenario("/dev/zero")  # refused before reading (a regular file is read to 1 MiB + 1)
