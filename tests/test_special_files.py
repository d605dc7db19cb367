"""A FIFO (or any file that is not a regular file) given as a scenario, a steer table or a path
file is refused at once: one line naming the file, exit 2, nothing written. Before, opening a
FIFO without a writer blocked every command forever; the timeout here is what catches that."""
import os

import pytest

from tests.conftest import SCENARIOS, run_command

pytestmark = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs os.mkfifo (POSIX)")
TIMEOUT_S = 60  # the refusal itself takes the interpreter's start-up (~2 s on a loaded machine)


def _refused(tmp_path, scenario, where):
    out = tmp_path / "out"
    p = run_command("run", scenario, "--out", out, timeout=TIMEOUT_S)
    assert p.returncode == 2, p.stderr
    assert p.stderr.splitlines() == [p.stderr.strip()] and where in p.stderr, p.stderr
    assert "FIFO" in p.stderr and "Traceback" not in p.stderr
    assert not out.exists() or os.listdir(out) == []


def test_a_fifo_as_the_scenario_file_is_refused(tmp_path):
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    _refused(tmp_path, fifo, f"exu-bicycle: error: {fifo}: not a scenario file: it is a FIFO")


@pytest.mark.parametrize("shape", ["table", "path"])
def test_a_fifo_as_a_steer_table_or_path_file_is_refused(tmp_path, shape):
    fifo = tmp_path / f"{shape}.csv"
    os.mkfifo(fifo)
    scenario = tmp_path / "car.toml"
    scenario.write_text(f'[steer]\nshape = "{shape}"\nfile = "{fifo.name}"\n')
    _refused(tmp_path, scenario, f"steer.file = '{fifo}'")


def test_a_directory_as_the_scenario_file_is_refused(tmp_path):
    _refused_text = run_command("run", SCENARIOS, "--out", tmp_path / "out", timeout=TIMEOUT_S)
    assert _refused_text.returncode == 2
    assert "is a directory, not a regular file" in _refused_text.stderr


def _refused_by(tmp_path, argv, where):
    p = run_command(*argv, "--out", tmp_path / "out", timeout=TIMEOUT_S)
    assert p.returncode == 2, p.stderr
    assert p.stderr.splitlines() == [p.stderr.strip()] and where in p.stderr, p.stderr
    assert "FIFO" in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "out").exists() or os.listdir(tmp_path / "out") == []


def test_a_fifo_as_the_reports_sweep_definition_is_refused(tmp_path):
    fifo = tmp_path / "cog.toml"
    os.mkfifo(fifo)
    _refused_by(tmp_path, ["report", SCENARIOS / "critical.toml", "--sweep", fifo, "--quiet"],
                f"{fifo}: not a sweep file: it is a FIFO")


def test_a_fifo_as_the_result_csv_to_animate_is_refused(tmp_path):
    fifo = tmp_path / "critical.csv"
    os.mkfifo(fifo)
    _refused_by(tmp_path, ["animate", fifo], f"{fifo}: not a result CSV: it is a FIFO")
