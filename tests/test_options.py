"""Options behave alike in every command, and an error names the option that derived a value
(not the scenario file, which did not give it): one line, exit 2, nothing written."""
import pytest

from exu_bicycle.cli import main
from exu_bicycle.cli.common import parse_speed
from exu_bicycle.errors import OptionError
from tests.conftest import SCENARIOS


@pytest.mark.parametrize("args, named", [
    # two --vary: argparse kept the last one silently (sweep refuses "varied twice")
    (["modes", "over.toml", "--vary", "speed.initial=10,20", "--vary", "speed.initial=30,40"],
     "--vary = 'speed.initial=30,40': varied twice"),
    (["modes", "over.toml", "--settle-time", "20"], "--settle-time = 20.0: only with --steady-steer"),
    # keys the command sets itself: were overridden (steady-state) or ignored (lane-change)
    (["steady-state", "critical.toml", "--method", "constant-radius", "--set", "speed.ramp_rate=1"],
     "--set = 'speed.ramp_rate=1': speed.ramp_rate = 1 is set by steady-state --method "
     "constant-radius itself (--speed-rate)"),
    (["lane-change", "critical.toml", "--speed", "80km/h", "--set", "speed.mode=drive"],
     "--set = 'speed.mode=drive'"),
    # values an option derived: the scenario file was blamed
    (["steady-state", "critical.toml", "--method", "constant-radius", "--radius", "1e6"],
     "--radius = 1000000.0: gives speed.ramp_end_speed = 3431.0"),
    (["steady-state", "critical.toml", "--method", "constant-radius", "--speed-rate", "1e-6"],
     "--speed-rate = 1e-06: gives simulation.end_time"),
    (["frequency", "swept_sine.toml", "--method", "stepped", "--frequencies", "1e-9"],
     "--frequencies = '1e-9': gives simulation.end_time"),
    (["sine-with-dwell", "critical.toml", "--speed-kmh", "1000"],
     "--speed-kmh = '1000': gives speed.initial = 277.777777778"),
    # one speed syntax: a unit everywhere, a bad one named by its option (was argparse's error)
    (["sine-with-dwell", "critical.toml", "--speed-kmh", "1000km/h"], "--speed-kmh = '1000km/h'"),
    (["steady-state", "critical.toml", "--method", "constant-speed", "--speed", "80 mph"],
     "--speed = '80 mph': expected a speed"),
])
def test_an_option_error_is_one_line_naming_the_option(tmp_path, capsys, args, named):
    command, scenario, *rest = args
    out = tmp_path / "out"
    code = main([command, str(SCENARIOS / scenario), *rest, "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1 and named in err and "Traceback" not in err, err
    assert str(SCENARIOS) not in err  # the file did not give the value
    assert not out.exists()


@pytest.mark.parametrize("text, option, bare, expected", [
    ("80km/h", "--speed", "m/s", 80 / 3.6), ("80 kmh", "--speed", "m/s", 80 / 3.6),
    ("22.2m/s", "--speed", "m/s", 22.2), ("22.2", "--speed", "m/s", 22.2),
    ("80", "--speed-kmh", "km/h", 80 / 3.6),
])
def test_one_speed_syntax(text, option, bare, expected):
    assert parse_speed(text, option, bare) == pytest.approx(expected, rel=1e-15)


def test_a_bare_km_h_speed_is_not_converted_twice():
    assert parse_speed("80", "--speed-kmh", "km/h", to="km/h") == 80.0  # exactly: same runs as before


@pytest.mark.parametrize("text", ["fast", "-3m/s", "0", "nan", "80 mph"])
def test_a_bad_speed_names_its_option(text):
    with pytest.raises(OptionError, match="--speed-from"):
        parse_speed(text, "--speed-from")


def test_steady_state_takes_a_speed_with_its_unit(tmp_path, capsys):
    base = ["steady-state", str(SCENARIOS / "critical.toml"), "--method", "constant-speed",
            "--steer-deg", "0.2", "--steer-rate", "0.1"]
    assert main([*base, "--speed", "80km/h", "--out", str(tmp_path / "a")]) == 0
    assert main([*base, "--speed", "22.2222222222222222", "--out", str(tmp_path / "b")]) == 0
    capsys.readouterr()
    assert ((tmp_path / "a" / "critical_steady_state_metrics.csv").read_text()
            == (tmp_path / "b" / "critical_steady_state_metrics.csv").read_text())


def test_lane_change_takes_the_lane_change_keys_on_any_scenario(tmp_path, capsys):
    """``--set steer.lateral_offset=0`` on a step scenario was refused (the key was checked
    against the step's keys before the scenario became a lane change); a bare number is m/s."""
    code = main(["lane-change", str(SCENARIOS / "critical.toml"), "--speed", "22.2",
                 "--set", "steer.lateral_offset=0", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0 and "(22.20 m/s): PASSED: 0 cones hit" in out, out
