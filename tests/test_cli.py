"""The ``exu-bicycle`` command: outputs, summary lines and exit codes."""
import csv
import pathlib
import shutil
import subprocess
import sys

import pytest

from conftest import BAD_SCENARIOS, CLI_CASES, ROOT, SCENARIOS

SHORT = ["--set", "simulation.end_time=2.5"]  # steer at 2.0 s; keeps the CLI tests quick


def run(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "exu_bicycle", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def test_run_writes_csv_and_adams_file_per_scenario(tmp_path):
    files = [SCENARIOS / "critical.toml", SCENARIOS / "under.toml"]
    p = run("run", *files, "--out", tmp_path, *SHORT)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.strip().splitlines()
    assert [line.split(":")[0] for line in lines] == ["critical", "under"]
    for line in lines:
        for word in ("yaw rate", "NOT SETTLED", "final speed", "spin", "solve"):  # 2.5 s: not settled
            assert word in line
    assert sorted(x.name for x in tmp_path.iterdir()) == [
        "critical.csv", "critical.tab", "under.csv", "under.tab"]
    with open(tmp_path / "critical.csv") as stream:
        rows = list(csv.DictReader(line for line in stream if not line.startswith("#")))
    assert len(rows) == 251
    assert float(rows[-1]["time_s"]) == 2.5 and float(rows[-1]["steer_deg"]) == pytest.approx(5.0)


def test_default_output_directory_is_output(tmp_path):
    shutil.copy(SCENARIOS / "over.toml", tmp_path / "over.toml")
    p = run("run", "over.toml", *SHORT, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "output" / "over.csv").exists() and (tmp_path / "output" / "over.tab").exists()


def test_console_script_is_installed():
    script = pathlib.Path(sys.executable).with_name("exu-bicycle")
    exe = str(script) if script.exists() else shutil.which("exu-bicycle")
    assert exe, "exu-bicycle console script not found"
    p = subprocess.run([exe, "run", "--help"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "--set" in p.stdout




def _assert_clean_failure(p, *named):
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert "Traceback" not in p.stderr
    message = p.stderr.strip().splitlines()
    assert len(message) == 1, p.stderr
    for word in named:
        assert word in message[0]


@pytest.mark.parametrize("case", CLI_CASES)
def test_bad_file_exits_2_and_writes_nothing(tmp_path, case):
    text, key = BAD_SCENARIOS[case]
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    out = tmp_path / "out"
    # a good file before the bad one: nothing may be written for either
    p = run("run", SCENARIOS / "critical.toml", bad, "--out", out)
    _assert_clean_failure(p, key, str(bad))
    assert not out.exists() or not any(out.iterdir())


def test_missing_file_exits_2(tmp_path):
    p = run("run", tmp_path / "missing.toml", "--out", tmp_path / "out")
    _assert_clean_failure(p, "missing.toml")


@pytest.mark.parametrize("override, named", [
    ("steer.angle_dg=0.5", "steer.angle_dg"), ("vehicle.mass=heavy", "vehicle.mass"),
    ("speed.mode=cruise", "speed.mode"), ("steer", "steer"),
])
def test_bad_set_exits_2(tmp_path, override, named):
    p = run("run", SCENARIOS / "critical.toml", "--set", override, "--out", tmp_path / "out")
    _assert_clean_failure(p, named)
    assert not (tmp_path / "out").exists()


def test_existing_results_survive_a_bad_run(tmp_path):
    p = run("run", SCENARIOS / "critical.toml", "--out", tmp_path, *SHORT)
    assert p.returncode == 0
    before = (tmp_path / "critical.csv").read_bytes()
    p = run("run", SCENARIOS / "critical.toml", "--out", tmp_path, "--set", "vehicle.mass=-1")
    assert p.returncode == 2
    assert (tmp_path / "critical.csv").read_bytes() == before


def test_no_command_is_a_usage_error():
    p = run()
    assert p.returncode == 2 and "usage" in p.stderr
