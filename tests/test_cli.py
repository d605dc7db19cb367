"""The ``exu-bicycle`` command: outputs, summary lines and exit codes; in this process (the ``cli``
fixture: ``main``, its exit code and output) but for the console script, a closed pipe, a real
Ctrl-C and an endless file, which need a process of their own."""
import csv
import pathlib
import shutil
import subprocess
import sys

import pytest

from tests.conftest import BAD_SCENARIOS, CLI_CASES, ROOT, SCENARIOS, run_command

SHORT = ["--set", "simulation.end_time=2.5"]  # steer at 2.0 s; keeps the CLI tests quick


def test_run_writes_csv_and_adams_file_per_scenario(tmp_path, cli):
    files = [SCENARIOS / "critical.toml", SCENARIOS / "under.toml"]
    p = cli("run", *files, "--out", tmp_path, *SHORT)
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


def test_default_output_directory_is_output(tmp_path, cli):
    shutil.copy(SCENARIOS / "over.toml", tmp_path / "over.toml")
    p = cli("run", "over.toml", *SHORT, cwd=tmp_path)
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
def test_bad_file_exits_2_and_writes_nothing(tmp_path, case, cli):
    text, key = BAD_SCENARIOS[case]
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    out = tmp_path / "out"
    # a good file before the bad one: nothing may be written for either
    p = cli("run", SCENARIOS / "critical.toml", bad, "--out", out)
    _assert_clean_failure(p, key, str(bad))
    assert not out.exists() or not any(out.iterdir())


def test_missing_file_exits_2(tmp_path, cli):
    p = cli("run", tmp_path / "missing.toml", "--out", tmp_path / "out")
    _assert_clean_failure(p, "missing.toml")


@pytest.mark.parametrize("override, named", [
    ("steer.angle_dg=0.5", "steer.angle_dg"), ("vehicle.mass=heavy", "vehicle.mass"),
    ("speed.mode=cruise", "speed.mode"), ("steer", "steer"),
])
def test_bad_set_exits_2(tmp_path, override, named, cli):
    p = cli("run", SCENARIOS / "critical.toml", "--set", override, "--out", tmp_path / "out")
    _assert_clean_failure(p, named)
    assert not (tmp_path / "out").exists()


def test_existing_results_survive_a_bad_run(tmp_path, cli):
    p = cli("run", SCENARIOS / "critical.toml", "--out", tmp_path, *SHORT)
    assert p.returncode == 0
    before = (tmp_path / "critical.csv").read_bytes()
    p = cli("run", SCENARIOS / "critical.toml", "--out", tmp_path, "--set", "vehicle.mass=-1")
    assert p.returncode == 2
    assert (tmp_path / "critical.csv").read_bytes() == before


def test_no_command_is_a_usage_error(cli):
    p = cli()
    assert p.returncode == 2 and "usage" in p.stderr


# --- a spun run's summary -------------------------------------------------------------------------

def test_spun_run_summary_has_no_steady_numbers(tmp_path, cli):
    p = cli("run", SCENARIOS / "tyre_mf.toml", "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    (line,) = p.stdout.strip().splitlines()
    assert line.startswith("tyre_mf: no steady yaw rate or peak (spun out), final speed ")
    assert "SPUN OUT at 5.02 s (|sideslip| > 30 deg)" in line
    assert "steady yaw rate 3" not in line and "nan" not in line and "peak 3" not in line


# --- outputs that cannot be written, input that cannot be read -----------------------------------

def _one_line_error(p, code, *named):
    assert p.returncode == code, (p.returncode, p.stdout, p.stderr)
    assert "Traceback" not in p.stderr
    message = p.stderr.strip().splitlines()
    assert len(message) == 1, p.stderr
    for word in named:
        assert word in message[0], message[0]
    return message[0]


def test_run_with_an_output_in_the_way_writes_neither_file(tmp_path, cli):
    (tmp_path / "critical.tab").mkdir()
    p = cli("run", SCENARIOS / "critical.toml", "--out", tmp_path, *SHORT)
    _one_line_error(p, 2, f"cannot write {tmp_path / 'critical.tab'}: Is a directory")
    assert sorted(x.name for x in tmp_path.iterdir()) == ["critical.tab"]
    assert not any((tmp_path / "critical.tab").iterdir())


def test_run_that_cannot_write_leaves_the_old_pair(tmp_path, disk_full_at_tab, capsys):
    # the disk fills up between the CSV and the .tab: the old pair stays, one line, exit 2
    from exu_bicycle.cli import main
    args = ["run", str(SCENARIOS / "critical.toml"), "--out", str(tmp_path), *SHORT]
    assert main(args) == 0
    before = {x.name: x.read_bytes() for x in tmp_path.iterdir()}
    disk_full_at_tab(True)
    capsys.readouterr()
    assert main(args) == 2
    out, err = capsys.readouterr()
    assert out == "" and err == (f"exu-bicycle: error: cannot write {tmp_path / 'critical.tab'}: "
                                 "No space left on device\n")
    assert {x.name: x.read_bytes() for x in tmp_path.iterdir()} == before


@pytest.mark.skipif(not pathlib.Path("/dev/zero").exists(), reason="no /dev/zero (Windows)")
def test_endless_scenario_file_exits_2(tmp_path):
    # in a process of its own: a reading of /dev/zero would never end (the timeout ends it)
    p = run_command("run", "/dev/zero", "--out", tmp_path / "out")  # a device: refused before reading
    _one_line_error(p, 2, "/dev/zero", "is a character device, not a regular file")
    assert not (tmp_path / "out").exists()


def test_large_scenario_file_exits_2(tmp_path, cli):
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * (2 * 1024 * 1024) + b"\n")
    p = cli("run", big, "--out", tmp_path / "out")
    _one_line_error(p, 2, str(big), "larger than 1 MiB")


def test_bom_file_and_digit_name_run(tmp_path, cli):
    scenario = tmp_path / "2025_test.toml"
    scenario.write_bytes("\ufeff[steer]\nangle_deg = 1.0\n".encode("utf-8"))
    p = cli("run", scenario, "--out", tmp_path / "out", *SHORT)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("2025_test: ")
    assert sorted(x.name for x in (tmp_path / "out").iterdir()) == ["2025_test.csv", "2025_test.tab"]


# --- exit codes (the table in docs/cli.md): 0, 1, 2 above and in test_tyre_cli; 130; 141 --------------------

def test_exit_code_table_lists_every_code():
    import exu_bicycle.cli as cli
    readme = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    codes = {value for name, value in vars(cli).items() if name.startswith("EXIT_")}
    assert {0, 1, 2, 130, 141} <= codes
    for code in codes | {143}:  # 143: SIGTERM (a sweep stopped by a batch system)
        assert f"| **{code}** |" in readme, code


def test_closed_pipe_exits_141_quietly(tmp_path):
    # the reader of the output goes away (| head -1): no traceback, no "Exception ignored"
    process = subprocess.Popen(
        [sys.executable, "-m", "exu_bicycle", "linear", *(SCENARIOS / f"{n}.toml" for n in
                                                         ("critical", "under", "over")),
         "--out", str(tmp_path)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.close()  # nobody reads: the first write gets EPIPE
    err = process.stderr.read().decode()
    assert process.wait(timeout=120) == 141, err
    assert err == ""


def test_ctrl_c_during_a_run_exits_130(tmp_path):
    import signal
    import time
    # a long run (700 s of simulated time, ~3 s of solving) interrupted once it is solving
    process = subprocess.Popen(
        [sys.executable, "-m", "exu_bicycle", "run", str(SCENARIOS / "critical.toml"), "--set",
         "simulation.end_time=700", "--out", str(tmp_path)], cwd=ROOT, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True)
    # interrupt once Exudyn's compiled module is loaded (the imports are done; a fresh clone
    # compiles its bytecode first, so a fixed sleep is not enough) and the solver has started
    maps = pathlib.Path(f"/proc/{process.pid}/maps")
    if not maps.exists():
        process.kill()
        pytest.skip("needs /proc to see when the solver runs")
    deadline = time.monotonic() + 60
    while "exudyn" not in maps.read_text(errors="replace"):
        assert process.poll() is None and time.monotonic() < deadline, process.communicate()
        time.sleep(0.05)
    time.sleep(0.5)
    assert process.poll() is None, process.communicate()
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    assert process.returncode == 130, (out, err)
    assert err.strip() == "exu-bicycle: interrupted" and out == ""
    assert list(tmp_path.iterdir()) == []
