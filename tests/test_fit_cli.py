"""``exu-bicycle fit`` on the command line: a logger's own column names and units, what a real
log has (uneven sampling, a trailing partial row, NaNs), the files, and bad logs (one line,
exit code 2)."""
import math

import numpy as np
import pytest

from exu_bicycle.cli import main
from exu_bicycle.export.log_file import read_log
from tests.references.synthetic_log import clean_log, logger_times, noisy, write_log
from tests.test_fit import GUESS, ROOT, TRUE, sine_car

SCENARIO = ROOT / "scenarios" / "sine.toml"
CAR = ["--set", "steer.cycles=3", "--set", "steer.angle_deg=2", "--set", "simulation.end_time=10"]


@pytest.fixture(scope="module")
def columns():
    return noisy(clean_log(sine_car(), logger_times(10.0, seed=7)), 7)


def _guess():
    return [item for key, value in GUESS.items() for item in ("--set", f"{key}={value}")]


def test_a_logger_file_with_its_own_names_and_units_needs_no_editing(tmp_path, columns, capsys):
    logger = {"t_ms": columns["time_s"] * 1000.0,
              "hand_wheel": columns["steer_deg"] * 16.0,  # the default steering_ratio
              "v_kmh": columns["forward_speed_m_s"] * 3.6,
              "gyro_z": np.radians(columns["yaw_rate_deg_s"]),
              "acc_y_g": columns["lateral_acceleration_m_s2"] / 9.81}
    write_log(tmp_path / "logger.csv", logger)
    own = write_log(tmp_path / "own.csv", columns)
    mapping = ["--column", "time=t_ms:ms", "--column", "steering_wheel=hand_wheel:deg",
               "--column", "speed=v_kmh:km/h", "--column", "yaw_rate=gyro_z:rad/s",
               "--column", "lateral_acceleration=acc_y_g:g"]
    assert main(["fit", str(tmp_path / "logger.csv"), "--scenario", str(SCENARIO), *CAR,
                 *_guess(), *mapping, "--out", str(tmp_path / "a")]) == 0
    assert main(["fit", str(own), "--scenario", str(SCENARIO), *CAR, *_guess(),
                 "--out", str(tmp_path / "b")]) == 0
    a = (tmp_path / "a" / "logger_fit.csv").read_text().splitlines()[-3:]
    b = (tmp_path / "b" / "own_fit.csv").read_text().splitlines()[-3:]
    for row_a, row_b in zip(a, b):
        va, vb = float(row_a.split(",")[2]), float(row_b.split(",")[2])
        assert va == pytest.approx(vb, rel=1e-6)
    printed = capsys.readouterr().out
    assert "tyres.cornering_stiffness_front_N_per_deg" in printed and "NRMSE fit" in printed
    names = sorted(p.name for p in (tmp_path / "b").iterdir())
    assert names == ["own_fit.csv", "own_fit.png", "own_fit_correlation.csv",
                     "own_fit_traces.csv", "own_fitted.toml"]


def test_the_fitted_scenario_runs_and_holds_the_fitted_values(tmp_path, columns):
    from exu_bicycle import load_scenario
    log = write_log(tmp_path / "log.csv", columns)
    assert main(["fit", str(log), "--scenario", str(SCENARIO), *CAR, *_guess(),
                 "--out", str(tmp_path)]) == 0
    fitted = load_scenario(tmp_path / "log_fitted.toml")
    assert math.radians(fitted.tyres.cornering_stiffness_front) == pytest.approx(  # N/deg
        TRUE["tyres.cornering_stiffness_front_N_per_deg"], rel=0.01)
    assert fitted.vehicle.yaw_inertia == pytest.approx(TRUE["vehicle.yaw_inertia"], rel=0.02)
    assert main(["run", str(tmp_path / "log_fitted.toml"), "--out", str(tmp_path / "run")]) == 0


def test_a_real_logs_flaws_are_handled(tmp_path, columns):
    flawed = {k: v.copy() for k, v in columns.items()}
    flawed["yaw_rate_deg_s"][100:110] = np.nan
    flawed["steer_deg"][200] = np.nan
    path = write_log(tmp_path / "flawed.csv", flawed)
    text = path.read_text().replace("nan", "", 5)  # empty cells as well as NaN
    path.write_text(text + "9.99,0.1,22")  # a trailing partial row
    log = read_log(path)
    assert log.time.size == columns["time_s"].size
    assert np.isnan(log.channels["yaw_rate"][100:110]).all()
    assert np.isfinite(log.steer).all()
    assert any("partial row" in note for note in log.notes)
    assert any("interpolated" in note for note in log.notes)


def _bad(tmp_path, capsys, text=None, extra=()):
    path = tmp_path / "bad.csv"
    if text is not None:
        path.write_text(text)
    code = main(["fit", str(path), "--scenario", str(SCENARIO), *extra, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    return code, err


GOOD_ROWS = "\n".join(f"{0.01 * i},{0.5},{1.0 + 0.01 * i},{0.1}" for i in range(200))


@pytest.mark.parametrize("case,text,extra,says", [
    ("no time column", "t,steer_deg,yaw_rate_deg_s,lateral_acceleration_m_s2\n" + GOOD_ROWS,
     (), "no time column 'time_s'"),
    ("non-monotonic time", "time_s,steer_deg,yaw_rate_deg_s,lateral_acceleration_m_s2\n"
     + GOOD_ROWS.replace("\n0.5,", "\n0.4,", 1), (), "time does not increase at row"),
    ("a text channel", "time_s,steer_deg,yaw_rate_deg_s,lateral_acceleration_m_s2\n"
     + GOOD_ROWS.replace(",1.5,", ",high,", 1), (), "'high' is not a number"),
    ("too short", "time_s,steer_deg,yaw_rate_deg_s,lateral_acceleration_m_s2\n"
     + "\n".join(GOOD_ROWS.splitlines()[:10]), (), "too short to fit"),
    ("unknown unit", "time_s,steer_deg,gyro,lateral_acceleration_m_s2\n" + GOOD_ROWS,
     ("--column", "yaw_rate=gyro:furlong/s"), "unknown unit for yaw_rate"),
    ("no file", None, (), "cannot read the log"),
    ("a key that is not the scenario's",
     "time_s,steer_deg,yaw_rate_deg_s,lateral_acceleration_m_s2\n" + GOOD_ROWS,
     ("--params", "vehicle.colour"), "--params = 'vehicle.colour': not a key"),
])
def test_a_bad_log_is_one_line_and_exit_code_2(tmp_path, capsys, case, text, extra, says):
    code, err = _bad(tmp_path, capsys, text, extra)
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and says in err, err
    assert "Traceback" not in err
    assert not any(tmp_path.glob("bad_*")), "nothing is written"
