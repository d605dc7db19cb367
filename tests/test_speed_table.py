"""``speed.mode = "table"``: the speed controller follows a table of (time, speed), checked
against the independent ODE (tests/references/bicycle_ode.py), whose controller follows the
same reference written from docs/scenarios.md."""
import numpy as np
import pytest

from exu_bicycle import load_scenario, simulate
from exu_bicycle.errors import ScenarioError
from tests.references.bicycle_ode import solve_reference
from tests.test_fit import ROOT

TABLE = "time_s,speed_m_s\n0,20\n2,20\n6,24\n7,23\n10,23\n"


@pytest.mark.parametrize("formulation", ["three_block", "one_body"])
def test_the_car_follows_a_speed_table_as_the_ode_does(tmp_path, formulation):
    (tmp_path / "speed.csv").write_text(TABLE)
    car = load_scenario(ROOT / "scenarios" / "critical.toml").updated(
        {"speed.mode": "table", "speed.file": str(tmp_path / "speed.csv"), "speed.initial": 20.0,
         "steer.angle_deg": 1.0, "steer.start": 1.0, "simulation.end_time": 10.0,
         "simulation.formulation": formulation})
    run, reference = simulate(car), solve_reference(car)
    # measured 0.0026 m/s and 0.0013 deg/s: the model leaves the front tyre's pull to the
    # feedback in this mode (physics/speed_control.py), the ODE feeds it forward
    assert np.abs(run["forward_speed_m_s"] - reference["forward_speed_m_s"]).max() < 0.01
    assert np.abs(run["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"]).max() < 0.01
    assert run["forward_speed_m_s"][-1] == pytest.approx(23.0, abs=0.01)


def test_a_relative_speed_table_is_relative_to_the_scenario_file(tmp_path):
    (tmp_path / "speed.csv").write_text(TABLE)
    (tmp_path / "car.toml").write_text('[speed]\nmode = "table"\ninitial = 20.0\n'
                                       'file = "speed.csv"\n')
    car = load_scenario(tmp_path / "car.toml")
    assert car.speed.times == (0.0, 2.0, 6.0, 7.0, 10.0) and car.speed.speeds[-1] == 23.0


@pytest.mark.parametrize("text,says", [
    ("time_s,speed_m_s\n0,20\n0,21\n", "does not increase"),
    ("time_s,speed_m_s\n0,20\n1,200\n", "outside 1 ... 150"),
    ("time,speed\n0,20\n1,21\n", "speed_m_s"),
])
def test_a_bad_speed_table_names_speed_file(tmp_path, text, says):
    (tmp_path / "speed.csv").write_text(text)
    with pytest.raises(ScenarioError) as error:
        load_scenario(ROOT / "scenarios" / "critical.toml").updated(
            {"speed.mode": "table", "speed.file": str(tmp_path / "speed.csv")})
    assert error.value.key == "speed.file" and says in str(error.value)


def test_a_table_mode_without_a_file_is_refused():
    with pytest.raises(ScenarioError, match="needs a speed table file"):
        load_scenario(ROOT / "scenarios" / "critical.toml").updated({"speed.mode": "table"})


def test_other_modes_write_no_file_key():
    """The scenario in every result's metadata is what it was before the table existed."""
    assert "file" not in load_scenario(ROOT / "scenarios" / "critical.toml").speed.file_values()
