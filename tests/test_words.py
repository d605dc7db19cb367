"""The commands' words: counts in the singular when there is one, no claim of a file that was
not written, help texts that say what the options do (and what the docs say they do)."""
import pytest

from exu_bicycle import load_scenario
from exu_bicycle.analysis.manoeuvre_metrics import summary_text
from exu_bicycle.cli import main
from exu_bicycle.errors import InputError
from exu_bicycle.sweeps.grid import parse_vary
from tests.conftest import ROOT, SCENARIOS


def test_one_cone_hit_is_singular():
    steer = load_scenario(SCENARIOS / "double_lane_change.toml").steer
    one = summary_text(steer, {"passed": False, "completed": True, "cones_hit": 1,
                              "peak_lateral_acceleration_m_s2": 7.0})
    three = summary_text(steer, {"passed": False, "completed": True, "cones_hit": 3,
                                "peak_lateral_acceleration_m_s2": 7.0})
    assert "1 cone hit," in one and "3 cones hit," in three


def test_a_bisection_of_one_run_is_singular(tmp_path, monkeypatch, capsys):
    import exu_bicycle.study.lane_change as study
    monkeypatch.setattr(study, "find_limit", lambda base: (None, [{"speed.initial": 5.0}]))
    code = main(["lane-change", str(SCENARIOS / "double_lane_change.toml"), "--speed", "80km/h",
                 "--find-limit", "--out", str(tmp_path)])
    assert code == 0
    last = capsys.readouterr().out.splitlines()[-1]
    assert "fails already at 18.0 km/h; bisection of 1 run through the sweep engine" in last


def _interrupted_sweep(tmp_path, monkeypatch, capsys, finish_first: bool):
    """A one-point sweep interrupted (Ctrl-C) before or after its point finished."""
    import exu_bicycle.sweeps.run as sweeps_run
    real = sweeps_run.run_sweep

    def interrupted(*args, **kwargs):
        if finish_first:
            real(*args, **kwargs)
        raise KeyboardInterrupt
    monkeypatch.setattr(sweeps_run, "run_sweep", interrupted)
    code = main(["sweep", str(SCENARIOS / "baseline.toml"), "--vary", "vehicle.mass=900",
                 "--workers", "1", "--quiet", "--out", str(tmp_path)])
    assert code == 130
    return capsys.readouterr().err.splitlines(), tmp_path / "baseline_sweep.csv"


def test_an_interrupted_sweep_claims_no_file_it_did_not_write(tmp_path, monkeypatch, capsys):
    err, path = _interrupted_sweep(tmp_path, monkeypatch, capsys, finish_first=False)
    assert not path.exists()
    assert err == [f"exu-bicycle: interrupted; no point had finished, nothing written to {path}"]


def test_an_interrupted_sweep_counts_one_point_in_the_singular(tmp_path, monkeypatch, capsys):
    err, path = _interrupted_sweep(tmp_path, monkeypatch, capsys, finish_first=True)
    assert path.is_file()
    assert err == [f"exu-bicycle: interrupted; 1 finished point kept in {path} "
                   "(the same command resumes)"]


def test_a_count_in_exponent_form_is_not_told_it_is_below_one():
    with pytest.raises(InputError) as caught:
        parse_vary("speed.initial=10:50:1e9")
    message = str(caught.value)
    assert "--vary" in message and "1e9" in message and "whole number" in message


def _help(capsys, command):
    with pytest.raises(SystemExit) as leaving:
        main([command, "--help"])
    assert leaving.value.code == 0
    return " ".join(capsys.readouterr().out.split())  # argparse's line breaks undone


@pytest.mark.parametrize("command", ["sweep", "modes", "frequency", "lane-change",
                                     "steady-state", "sine-with-dwell", "tyre-curve", "replay"])
def test_single_scenario_commands_ask_for_one_file(capsys, command):
    text = _help(capsys, command)
    assert "SCENARIO.toml scenario file " in text and "file(s)" not in text


def test_many_scenario_commands_ask_for_files(capsys):
    assert "SCENARIO.toml scenario files " in _help(capsys, "run")


def test_sweep_timeout_help_says_what_the_docs_say(capsys):
    text = _help(capsys, "sweep")
    docs = " ".join((ROOT / "docs" / "sweeps.md").read_text(encoding="utf-8").split())
    assert "gives up when no chunk has finished for `--timeout` seconds (default 600" in docs
    assert "--timeout SECONDS give up when no chunk of points has finished for this long" in text
    assert "default 600" in text


def test_the_drive_note_is_not_repeated_for_every_study_file(tmp_path, capsys):
    """The study's files leave the drive at its defaults (33.3 m/s settles at 33.65 m/s, which
    docs/cli.md says once): no note for them; a speed.initial of the user's still gets it."""
    files = [str(SCENARIOS / f"{name}.toml") for name in ("critical", "under", "over")]
    assert main(["run", *files, "--out", str(tmp_path)]) == 0
    assert "note" not in capsys.readouterr().err
    assert main(["run", str(SCENARIOS / "baseline.toml"), "--set", "speed.initial=20",
                 "--out", str(tmp_path)]) == 0
    assert capsys.readouterr().err.startswith("exu-bicycle: note: baseline: in drive mode")


def test_a_timed_out_sweep_claims_no_file_it_did_not_write(tmp_path, monkeypatch, capsys):
    """A sweep that times out (Dask, MPI: ``--timeout``) before any point finished says so,
    instead of "the finished points are in FILE" for a file that does not exist."""
    import exu_bicycle.sweeps.run as sweeps_run

    def timed_out(*args, **kwargs):
        raise TimeoutError("no point finished within --timeout = 1 s")
    monkeypatch.setattr(sweeps_run, "run_sweep", timed_out)
    code = main(["sweep", str(SCENARIOS / "baseline.toml"), "--vary", "vehicle.mass=900",
                 "--workers", "1", "--quiet", "--out", str(tmp_path)])
    path = tmp_path / "baseline_sweep.csv"
    assert code == 1 and not path.exists()
    assert capsys.readouterr().err.splitlines() == [
        "exu-bicycle: error: no point finished within --timeout = 1 s; "
        f"no point had finished, nothing written to {path}"]
