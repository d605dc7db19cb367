"""Parameter studies: grid, validation, resume, failures, and local/MPI/Dask == serial."""
import csv
import json
import math
import os
import pathlib
import shutil
import socket
import subprocess
import sys
import tempfile
import time

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle import ScenarioError
from exu_bicycle.cli import main
from exu_bicycle.errors import SweepDefinitionError, SweepFileError
from exu_bicycle.sweeps import run as sweep_run
from exu_bicycle.sweeps import store as sweep_store
from exu_bicycle.sweeps.executors import open_engine
from exu_bicycle.sweeps.grid import grid, load_sweep, parse_vary, prepare
from exu_bicycle.sweeps.run import run_sweep
from exu_bicycle.sweeps.store import SweepFile, header, identity, read_sweep
from tests.conftest import ROOT, SCENARIOS, mpiexec

SHORT = {"simulation.end_time": 3.0}  # the steer is at 2 s; keeps each point ~6 ms
VARY = {"vehicle.cog_to_front_axle": [0.9, 1.0, 1.1, 1.2, 1.3, 1.4]}


@pytest.fixture(scope="module")
def base():
    return exu_bicycle.load_scenario(SCENARIOS / "baseline.toml", SHORT)


@pytest.fixture(scope="module")
def serial(base):
    return run_sweep(base, VARY)


def test_vary_syntax_and_grid():
    assert parse_vary("vehicle.cog_to_front_axle=1.0:1.2:3") == (
        "vehicle.cog_to_front_axle", [1.0, 1.1, 1.2])
    assert parse_vary("speed.initial=20,25.5,30") == ("speed.initial", [20, 25.5, 30])
    assert parse_vary("speed.mode=drive,constant")[1] == ["drive", "constant"]
    points = grid({"a.x": [1, 2], "b.y": ["p", "q", "r"]})
    assert points == [{"a.x": 1, "b.y": "p"}, {"a.x": 1, "b.y": "q"}, {"a.x": 1, "b.y": "r"},
                      {"a.x": 2, "b.y": "p"}, {"a.x": 2, "b.y": "q"}, {"a.x": 2, "b.y": "r"}]
    for bad in ("vehicle.mass", "vehicle.mass=1:2", "vehicle.mass=1:2:0", "vehicle.mass=a:b:3", "=1,2"):
        with pytest.raises(SweepDefinitionError, match="--vary"):
            parse_vary(bad)


def test_every_point_is_validated_before_any_run(base, monkeypatch):
    calls = []
    monkeypatch.setattr(sweep_run, "evaluate_chunk", lambda *a: calls.append(a) or [])
    with pytest.raises(ScenarioError, match=r"vehicle\.cog_to_front_axle = 2\.6.*sweep point 2"):
        run_sweep(base, {"vehicle.cog_to_front_axle": [1.0, 1.2, 2.6]})
    with pytest.raises(ScenarioError, match=r"vehicle\.mas"):
        prepare(base, {"vehicle.mas": [1.0]})
    assert calls == []


def test_rows_hold_theory_and_multibody(serial):
    assert [row["point"] for row in serial] == list(range(6))
    assert [row["vehicle.cog_to_front_axle"] for row in serial] == VARY["vehicle.cog_to_front_axle"]
    under, over = serial[0], serial[-1]
    assert under["status"] == "ok" and under["stable"] and under["zeta"] < 1
    assert under["characteristic_speed_m_s"] > 0 and under["critical_speed_m_s"] is None
    assert over["stable"] is False and over["zeta"] is None and over["critical_speed_m_s"] < 33.3
    assert over["spun_out"] is True and under["spun_out"] is False
    # a spun point has no steady state: its steady metrics are empty (the hardening issue)
    assert over["theory_yaw_gain_1_s"] is None and over["steady_yaw_rate_deg_s"] is None
    for row in serial:
        assert set(header(VARY)) <= set(row)


def test_resume_runs_every_point_exactly_once(base, tmp_path, monkeypatch, serial):
    path = tmp_path / "baseline_sweep.csv"
    original = sweep_run.evaluate_chunk
    seen = []

    def interrupt_after_two(base_mapping, points):
        if len(seen) == 2:
            raise KeyboardInterrupt
        seen.extend(p["point"] for p in points)
        return original(base_mapping, points)
    monkeypatch.setattr(sweep_run, "evaluate_chunk", interrupt_after_two)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(base, VARY, path=path, chunk_size=1)
    assert sorted(int(r["point"]) for r in read_sweep(path)) == [0, 1]
    seen.clear()

    def counting(base_mapping, points):
        seen.extend(p["point"] for p in points)
        return original(base_mapping, points)
    monkeypatch.setattr(sweep_run, "evaluate_chunk", counting)
    rows = run_sweep(base, VARY, path=path, chunk_size=1)
    assert sorted(seen) == [2, 3, 4, 5]  # none recomputed
    on_disk = read_sweep(path)
    assert [r["point"] for r in on_disk] == list(range(6))  # each exactly once
    assert rows == serial and on_disk == serial
    seen.clear()
    assert run_sweep(base, VARY, path=path) == serial and seen == []


def test_a_truncated_last_row_is_dropped_and_recomputed(base, tmp_path):
    path = tmp_path / "s.csv"
    run_sweep(base, {"vehicle.cog_to_front_axle": [0.9, 1.0]}, path=path, chunk_size=1)
    text = path.read_text()
    path.write_text(text[: len(text) - 20])  # killed while writing the last row
    keys = ["vehicle.cog_to_front_axle"]
    points = prepare(base, {"vehicle.cog_to_front_axle": [0.9, 1.0]})
    with pytest.warns(sweep_store.SweepWarning, match=r"s\.csv line 4: .*no end of line"):
        assert len(SweepFile(path, header(keys), identity(base, keys, points)).done) == 1
    with pytest.warns(sweep_store.SweepWarning, match="line 4: .*no end of line"):
        rows = run_sweep(base, {"vehicle.cog_to_front_axle": [0.9, 1.0]}, path=path)
    assert len(read_sweep(path)) == 2 and len(rows) == 2
    assert path.read_text().startswith(text[:text.index("\n", text.index("\n") + 1)])


@pytest.mark.parametrize("at", ["fsync", "replace"])
def test_a_signal_while_a_new_file_is_written_leaves_no_temporary(base, tmp_path, monkeypatch, at):
    """A new sweep file is written to a temporary and renamed (it appears whole): a signal
    (raised as KeyboardInterrupt) in the write or at the rename leaves neither the file nor
    the temporary (seen once in the signal-at-any-moment test: a SIGTERM at 1.7 s left
    '.baseline_sweep.csv.<pid>.tmp'), and the interrupt goes on up."""
    keys = ["vehicle.cog_to_front_axle"]
    points = prepare(base, {keys[0]: [0.9]})
    store = SweepFile(tmp_path / "s.csv", header(keys), identity(base, keys, points))

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep_store.os, at, interrupted)
    with pytest.raises(KeyboardInterrupt):
        store.append([{"status": "ok", "input_hash": "x"}])
    assert list(tmp_path.iterdir()) == []


def test_another_sweeps_file_is_refused_not_overwritten(base, tmp_path):
    path = tmp_path / "s.csv"
    run_sweep(base, {"vehicle.cog_to_front_axle": [0.9]}, path=path)
    before = path.read_text()
    with pytest.raises(SweepFileError, match="another sweep"):
        run_sweep(base, {"speed.initial": [30.0]}, path=path)  # other key
    with pytest.raises(SweepFileError, match="another sweep"):  # same key, other base car
        run_sweep(base.updated({"steer.angle_deg": 0.5}), {"vehicle.cog_to_front_axle": [0.9]}, path=path)
    assert path.read_text() == before


def test_another_grid_of_the_same_key_is_refused_not_mixed(base, tmp_path):
    path = tmp_path / "s.csv"
    run_sweep(base, {"vehicle.cog_to_front_axle": [0.9, 1.0, 1.1]}, path=path)
    before = path.read_text()
    for other in ([0.9, 1.0], [0.9, 1.0, 1.2], [1.1, 1.0, 0.9]):  # fewer, one other value, order
        with pytest.raises(SweepFileError, match="other values of vehicle.cog_to_front_axle.*"
                                                "use another --out or --name to keep both"):
            run_sweep(base, {"vehicle.cog_to_front_axle": other}, path=path)
    assert path.read_text() == before


def test_another_grid_is_refused_by_the_command_and_name_keeps_both(tmp_path, cli):
    p = cli("sweep", *CLI_ARGS, "--workers", "1", "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    path = tmp_path / "baseline_sweep.csv"
    before = path.read_text()
    coarse = [CLI_ARGS[0], "--vary", "vehicle.cog_to_front_axle=0.9:1.4:3", *CLI_ARGS[3:]]
    p = cli("sweep", *coarse, "--workers", "1", "--out", tmp_path)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    assert "another sweep" in p.stderr and "use another --out or --name to keep both" in p.stderr
    assert "remove" not in p.stderr and path.read_text() == before
    p = cli("sweep", *coarse, "--workers", "1", "--name", "coarse", "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "coarse_sweep.png").exists()
    fine, coarse_rows = _rows(path), _rows(tmp_path / "coarse_sweep.csv")
    assert [float(r["vehicle.cog_to_front_axle"]) for r in fine] == [0.9, 1.0, 1.1, 1.2, 1.3, 1.4]
    assert [float(r["vehicle.cog_to_front_axle"]) for r in coarse_rows] == [0.9, 1.15, 1.4]
    p = cli("sweep", *coarse, "--name", "../coarse", "--out", tmp_path)
    assert p.returncode == 2 and "--name = '../coarse'" in p.stderr and "Traceback" not in p.stderr


def test_a_row_that_does_not_parse_is_dropped_with_a_warning_and_its_point_runs_again(
        base, tmp_path, monkeypatch):
    path = tmp_path / "baseline_sweep.csv"
    vary = {"vehicle.cog_to_front_axle": [0.9, 1.0, 1.1]}
    good = run_sweep(base, vary, path=path, chunk_size=1)
    lines = path.read_text().splitlines(keepends=True)  # marker, header, points 0, 1, 2
    lines[3] = lines[3].replace(",ok,", ",OK?,")  # point 1's row damaged
    lines.insert(3, "garbage,row\n")  # as `sed -i '3a garbage,row'`: now line 4
    path.write_text("".join(lines))
    with pytest.warns(sweep_store.SweepWarning) as caught:
        rows = read_sweep(path)
    messages = sorted(str(w.message) for w in caught)
    assert len(messages) == 2
    assert messages[0].startswith(f"{path} line 4: dropped a row that does not parse (2 fields")
    assert messages[1].startswith(f"{path} line 5: dropped a row that does not parse (status = 'OK?'")
    assert rows == [good[0], good[2]]
    original, seen = sweep_run.evaluate_chunk, []
    monkeypatch.setattr(sweep_run, "evaluate_chunk",
                        lambda b, points: seen.extend(p["point"] for p in points) or original(b, points))
    with pytest.warns(sweep_store.SweepWarning) as caught:
        assert run_sweep(base, vary, path=path) == good
    assert sorted({str(w.message) for w in caught}) == messages
    assert seen == [1]  # only the point whose row was dropped


def test_a_row_that_does_not_parse_is_one_warning_line_in_the_command(tmp_path, serial_csv, cli):
    p = cli("sweep", *CLI_ARGS, "--workers", "1", "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    path = tmp_path / "baseline_sweep.csv"
    lines = path.read_text().splitlines(keepends=True)
    lines.insert(3, "garbage,row\n")
    path.write_text("".join(lines))
    p = cli("sweep", *CLI_ARGS, "--workers", "1", "--out", tmp_path)
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    assert p.stderr.splitlines() == [
        f"exu-bicycle: warning: {path} line 4: dropped a row that does not parse (2 fields, the "
        f"header has {len(header(['vehicle.cog_to_front_axle']))}); a point it held runs again on resume"]
    assert "(6 already in the file), 0 run" in p.stdout
    assert path.read_text() == "".join(lines)  # the file is left as it was


def test_the_report_sweep_replaces_its_own_table_after_a_scenario_edit(tmp_path):
    from exu_bicycle.study.report_sweep import load_report_sweep, run_sweep_section
    car = tmp_path / "car.toml"
    shutil.copy(SCENARIOS / "baseline.toml", car)
    definition = tmp_path / "cog.toml"
    definition.write_text('scenario = "car.toml"\n[set]\n"simulation.end_time" = 3.0\n'
                          '[vary]\n"vehicle.cog_to_front_axle" = [0.9, 1.0, 1.1]\n')
    out = tmp_path / "out"
    first = run_sweep_section(definition, out, workers=1)
    assert [r["status"] for r in first.rows] == ["ok"] * 3
    assert run_sweep_section(definition, out, workers=1).rows == first.rows  # resumed
    car.write_text(car.read_text().replace("angle_deg = 5.0", "angle_deg = 2.0"))
    edited = run_sweep_section(definition, out, workers=1)  # used to be refused: another sweep
    assert edited.table == out / "cog_sweep.csv"
    fresh = run_sweep(*load_report_sweep(definition)[:2])  # the edited car, no file
    assert edited.rows == fresh and read_sweep(edited.table) == fresh  # only the new sweep's rows
    assert fresh != first.rows
    assert run_sweep_section(definition, out, workers=1).rows == fresh  # and it resumes again
    assert sorted(os.listdir(out)) == ["cog_sweep.csv", "cog_sweep.png"]


def test_the_report_never_replaces_a_sweep_commands_file(base, tmp_path):
    from exu_bicycle.study.report_sweep import run_sweep_section
    out = tmp_path / "out"
    users = out / "cog_sweep.csv"  # e.g. exu-bicycle sweep ... --name cog --out out
    run_sweep(base, {"vehicle.cog_to_front_axle": [0.9]}, path=users)
    before = users.read_text()
    with pytest.raises(SweepFileError, match="exu-bicycle sweep, which a report never replaces"):
        run_sweep_section(SCENARIOS / "sweeps" / "cog.toml", out, workers=1)
    assert users.read_text() == before


def test_a_report_table_of_the_earlier_format_is_replaced(tmp_path):
    from exu_bicycle.study.report_sweep import run_sweep_section
    definition = tmp_path / "cog.toml"
    definition.write_text(f'scenario = "{(SCENARIOS / "baseline.toml").as_posix()}"\n[set]\n'
                          '"simulation.end_time" = 3.0\n[vary]\n"vehicle.cog_to_front_axle" = [0.9, 1.0]\n')
    out = tmp_path / "out"
    section = run_sweep_section(definition, out, workers=1)
    text = section.table.read_text().splitlines(keepends=True)
    sweep = json.loads(text[0][len("# sweep: "):])
    text[0] = "# sweep: " + json.dumps({"base": sweep["base"], "keys": sweep["keys"]}) + "\n"
    section.table.write_text("".join(text[:3]))  # the earlier format, one row
    assert run_sweep_section(definition, out, workers=1).rows == section.rows
    assert section.table.read_text().startswith("# sweep: " + json.dumps(sweep))
    assert sweep["report"] == "cog" and sweep["points"] == 2 and len(sweep["grid"]) == 16


def test_the_lock_is_the_operating_systems_and_ends_with_its_holder(base, tmp_path):
    path = tmp_path / "s.csv"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom exu_bicycle.sweeps.store import SweepFile\n"
         "with SweepFile(sys.argv[1], [], {}).locked():\n    print('locked', flush=True)\n"
         "    time.sleep(600)\n", str(path)], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline() == "locked\n"
        with pytest.raises(SweepFileError, match="being written by another run"):
            run_sweep(base, {"vehicle.cog_to_front_axle": [0.9]}, path=path)
    finally:
        holder.kill()
        holder.wait(timeout=60)
    assert len(run_sweep(base, {"vehicle.cog_to_front_axle": [0.9]}, path=path)) == 1  # released
    assert os.listdir(tmp_path) == ["s.csv"]  # nothing beside the results
    assert sweep_store.lock_path(path).parent == pathlib.Path(tempfile.gettempdir())
    assert sweep_store.lock_path(tmp_path / "." / "s.csv") == sweep_store.lock_path(path)


def test_hashes_that_look_like_numbers_stay_text(base, tmp_path):
    path = tmp_path / "s.csv"
    rows = run_sweep(base, {"vehicle.cog_to_front_axle": [0.9]}, path=path)
    text = path.read_text().replace(rows[0]["input_hash"], "3312486504861e76")
    path.write_text(text)
    assert read_sweep(path)[0]["input_hash"] == "3312486504861e76"


def test_a_failed_point_is_run_again_on_resume_and_its_newest_row_counts(base, tmp_path, monkeypatch):
    simulate_module = sys.modules["exu_bicycle.sweeps.point"]  # patched where it is used
    real = simulate_module.simulate
    path = tmp_path / "s.csv"
    monkeypatch.setattr(simulate_module, "simulate",
                        lambda *a: (_ for _ in ()).throw(RuntimeError("transient")))
    first = run_sweep(base, {"vehicle.cog_to_front_axle": [0.9, 1.0]}, path=path)
    assert {r["status"] for r in first} == {"failed"}
    monkeypatch.setattr(simulate_module, "simulate", real)
    second = run_sweep(base, {"vehicle.cog_to_front_axle": [0.9, 1.0]}, path=path)
    assert {r["status"] for r in second} == {"ok"} and read_sweep(path) == second


def test_real_ctrl_c_stops_a_serial_sweep_and_loses_nothing(tmp_path):
    # 3 s runs (the steer at 2 s), as CLI_ARGS: every point of 0.9-1.4 m is "ok" there too, and
    # the 400 points still take seconds; the resume, the same command, runs in this process
    import signal
    args = [sys.executable, "-m", "exu_bicycle", "sweep", SCENARIOS / "baseline.toml", "--vary",
            "vehicle.cog_to_front_axle=0.9:1.3:400", "--set", "simulation.end_time=3.0",
            "--workers", "1", "--quiet", "--out", tmp_path]
    process = subprocess.Popen(list(map(str, args)), cwd=ROOT, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    path = tmp_path / "baseline_sweep.csv"
    deadline = time.monotonic() + 60
    while not (path.exists() and len(read_sweep(path)) >= 10):
        assert time.monotonic() < deadline and process.poll() is None
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    done = read_sweep(path)
    assert 10 <= len(done) < 400 and {r["status"] for r in done} == {"ok"}
    assert main(list(map(str, args[3:]))) == 0
    rows = read_sweep(path)
    assert [r["point"] for r in rows] == list(range(400)) and {r["status"] for r in rows} == {"ok"}


def test_a_failing_point_is_recorded_and_the_others_complete(base, monkeypatch):
    simulate_module = sys.modules["exu_bicycle.sweeps.point"]  # patched where it is used
    real = simulate_module.simulate

    def flaky(scenario, *built):  # built: the point's model, linearised for its mode row
        if scenario.vehicle.cog_to_front_axle == 1.1:
            raise RuntimeError("injected failure")
        return real(scenario, *built)
    monkeypatch.setattr(simulate_module, "simulate", flaky)
    rows = run_sweep(base, VARY)
    failed = [row for row in rows if row["status"] != "ok"]
    assert [row["vehicle.cog_to_front_axle"] for row in failed] == [1.1]
    assert "injected failure" in failed[0]["error"]
    assert sum(row["status"] == "ok" for row in rows) == 5


def test_local_processes_give_the_serial_rows(base, serial):
    with open_engine("local", 2) as engine:
        assert engine.workers == 2
        rows = run_sweep(base, VARY, executor=engine.executor, workers=2, chunk_size=1)
    assert rows == serial


def test_api_sweep_and_definition_file(base, serial):
    assert exu_bicycle.sweep(base, VARY) == serial
    file = SCENARIOS / "baseline.toml"
    expected = exu_bicycle.sweep(exu_bicycle.load_scenario(file), {"vehicle.cog_to_front_axle": [1.0]})
    for path in (str(file), file):  # a path wherever load_scenario takes one
        assert exu_bicycle.sweep(path, {"vehicle.cog_to_front_axle": [1.0]}) == expected
    with pytest.raises(TypeError, match="Scenario or a scenario file path"):
        exu_bicycle.sweep({"vehicle": {}}, VARY)
    scenario, variations, marks = load_sweep(SCENARIOS / "sweeps" / "cog.toml")
    assert scenario.name == "baseline" and marks == {"under": 0.89, "critical": 1.15, "over": 1.27}
    values = variations["vehicle.cog_to_front_axle"]
    assert len(values) == 81 and values[0] == 0.7 and values[-1] == 1.5
    assert {0.89, 1.15, 1.27} <= set(values)


# --- the command, and the distributed engines on loopback --------------------------------------

CLI_ARGS = [SCENARIOS / "baseline.toml", "--vary", "vehicle.cog_to_front_axle=0.9:1.4:6",
            "--set", "simulation.end_time=3.0", "--quiet"]


def _cli(*args, runner=(sys.executable, "-m", "exu_bicycle"), timeout=240):
    return subprocess.run([*runner, *map(str, args)], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def _rows(path):
    with open(path) as stream:
        return sorted(csv.DictReader(line for line in stream if not line.startswith("#")),
                      key=lambda r: int(r["point"]))


@pytest.fixture(scope="module")
def serial_csv(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    assert main(["sweep", *map(str, CLI_ARGS), "--workers", "1", "--out", str(out)]) == 0
    return _rows(out / "baseline_sweep.csv")


def test_sweep_command_files_and_bad_input(tmp_path, serial_csv, cli):
    assert len(serial_csv) == 6 and {r["status"] for r in serial_csv} == {"ok"}
    p = cli("sweep", *CLI_ARGS, "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    assert _rows(tmp_path / "baseline_sweep.csv") == serial_csv
    assert (tmp_path / "baseline_sweep.png").exists()
    p = cli("sweep", *CLI_ARGS, "--out", tmp_path)  # rerun: resumes, nothing to do
    assert "(6 already in the file), 0 run" in p.stdout
    p = cli("sweep", SCENARIOS / "baseline.toml", "--vary", "vehicle.cog_to_front_axle=1.0,3.0",
             "--out", tmp_path / "bad")
    assert p.returncode == 2 and "vehicle.cog_to_front_axle = 3.0" in p.stderr
    assert "Traceback" not in p.stderr and not (tmp_path / "bad").exists()


def test_two_keys_draw_a_map(tmp_path, cli):
    p = cli("sweep", SCENARIOS / "baseline.toml", "--vary", "vehicle.cog_to_front_axle=1.0:1.4:3",
             "--vary", "speed.initial=20,40", "--set", "simulation.end_time=3.0", "--quiet",
             "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    assert len(_rows(tmp_path / "baseline_sweep.csv")) == 6
    assert (tmp_path / "baseline_sweep_map.png").exists()


@pytest.mark.mpi
def test_mpi_three_ranks_two_workers(tmp_path, serial_csv):
    p = _cli("sweep", *CLI_ARGS, "--executor", "mpi", "--out", tmp_path,
             runner=(mpiexec(), "-n", "3", sys.executable, "-m", "mpi4py.futures", "-m", "exu_bicycle"),
             timeout=180)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "mpi: 2 workers" in p.stdout
    assert _rows(tmp_path / "baseline_sweep.csv") == serial_csv


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.dask
def test_dask_scheduler_and_worker_processes_on_loopback(tmp_path, serial_csv):
    bin_dir = os.path.dirname(sys.executable)
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    scheduler = subprocess.Popen([os.path.join(bin_dir, "dask"), "scheduler", "--host", "127.0.0.1",
                                  "--port", str(port), "--no-dashboard"], cwd=tmp_path, env=env,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = subprocess.Popen([os.path.join(bin_dir, "dask"), "worker", address, "--nworkers", "2",
                               "--nthreads", "1", "--no-dashboard"], cwd=tmp_path, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        from distributed import Client
        while True:  # wait for both worker processes, at most a minute
            try:
                with Client(address, timeout=5) as client:
                    if len(client.scheduler_info()["workers"]) == 2:
                        break
            except OSError:
                pass
            assert time.monotonic() < deadline, "dask workers did not come up"
            time.sleep(0.5)
        p = _cli("sweep", *CLI_ARGS, "--executor", "dask", "--scheduler", address, "--timeout", "120",
                 "--out", tmp_path, timeout=180)
        assert p.returncode == 0, p.stdout + p.stderr
        assert "dask: 2 workers" in p.stdout
        assert _rows(tmp_path / "baseline_sweep.csv") == serial_csv
    finally:
        # the worker first, while its scheduler still answers: stopped together, the worker's
        # goodbye to a scheduler already gone waited out Dask's timeouts (8 s of the test's 17)
        for process in (worker, scheduler):
            process.terminate()
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()


@pytest.mark.parametrize("engine", [("--executor", "mpi"), ("--executor", "dask", "--scheduler",
                                                                "tcp://127.0.0.1:8786")])
def test_workers_with_mpi_or_dask_is_an_error_not_ignored(tmp_path, engine, capsys):
    # the command in this process (an exception would surface here instead of a traceback)
    assert main(["sweep", *map(str, CLI_ARGS), *engine, "--workers", "3",
                 "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.splitlines() == [err.strip()] and "--workers = 3: only for --executor local" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.dask
def test_unreachable_dask_scheduler_is_a_clear_error(tmp_path, monkeypatch, capsys):
    # the command in this process, the scheduler given 0.5 s to answer instead of the 10 s
    # default: a closed port on loopback never answers, Dask retries until the timeout
    import functools

    from exu_bicycle.sweeps import executors
    monkeypatch.setattr(executors, "open_engine",
                        functools.partial(executors.open_engine, connect_timeout_s=0.5))
    assert main(["sweep", *map(str, CLI_ARGS), "--executor", "dask", "--scheduler",
                 f"tcp://127.0.0.1:{_free_port()}", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "--scheduler" in err and "Traceback" not in err and err.splitlines() == [err.strip()]
    assert "after 0.5 s" in err  # Dask's words: the timeout given reached the client


def test_sweep_figure_holds_theory_lines_and_multibody_points(serial):
    import numpy as np

    from exu_bicycle.plotting.sweeps import sweep_figure
    figure = sweep_figure(serial, "vehicle.cog_to_front_axle", {"under": 0.9})
    axes = figure.axes
    assert len(axes) == 4 and axes[2].get_xlabel() == "vehicle.cog_to_front_axle [m]"
    assert [ax.get_ylabel() for ax in axes] == ["ζ [-]", "steady yaw gain r/δ [1/s]",
                                                 "overshoot [%]", "yaw-rate response time [s]"]
    theory = [line for line in axes[1].get_lines() if line.get_label() == "linear theory"][0]
    expected = [np.nan if r["theory_yaw_gain_1_s"] is None else r["theory_yaw_gain_1_s"] for r in serial]
    np.testing.assert_array_equal(theory.get_ydata(), expected)
    points = {line.get_label(): line for line in axes[1].get_lines()}
    assert "multibody" in points and "multibody, spun out" in points  # a = 1.4 m spins


@pytest.fixture(scope="module")
def cog_study(tmp_path_factory):
    """examples/cog_study.py run once at 10 deg and constant speed (the over car spins):
    (the finished process, its --out)."""
    out = tmp_path_factory.mktemp("cog_study")
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "cog_study.py"), "--out", str(out),
                        "--steer", "10", "--constant-speed"], capture_output=True, text=True,
                       timeout=240)
    return p, out


@pytest.mark.xdist_group("cog_study")  # its module fixture computed once
def test_the_cog_study_script_runs(cog_study):
    p, out = cog_study
    assert p.returncode == 0, p.stderr
    assert "critical" in p.stdout and len(read_sweep(out / "cog_study.csv")) == 81
    assert (out / "cog_study.png").exists()
    before = (out / "cog_study.csv").read_text()
    again = subprocess.run([sys.executable, str(ROOT / "examples" / "cog_study.py"), "--out", str(out)],
                           capture_output=True, text=True, timeout=240)
    assert again.returncode == 1 and "another sweep" in again.stderr and "Traceback" not in again.stderr
    assert (out / "cog_study.csv").read_text() == before


@pytest.mark.xdist_group("cog_study")  # its module fixture computed once
def test_the_cog_study_script_prints_a_spun_car_in_words(cog_study):
    # at 10 deg the over car spins: no multibody gain or overshoot ("-"), spun "yes"; it used to
    # stop with a TypeError formatting None, and printed Python's True/False
    p, _ = cog_study
    assert p.returncode == 0, p.stderr
    over = [line.split() for line in p.stdout.splitlines() if line.startswith("over ")]
    assert over == [["over", "1.27", "1.689", "37.075", "-", "-", "yes"]]
    assert not set(p.stdout.split()) & {"None", "nan", "True", "False"}


@pytest.mark.parametrize("shape", ["step", "ramp", "sine", "swept_sine", "path"])
def test_a_sweep_header_names_each_column_once_and_ramp_rows_keep_both_gradients(shape):
    from exu_bicycle.manoeuvres import SHAPES
    from exu_bicycle.sweeps.point import columns
    names = columns([SHAPES[shape]])
    assert len(names) == len(set(names)), sorted(n for n in names if names.count(n) > 1)
    if shape == "ramp":  # the measured fit and the closed form's K, one column each
        assert {"understeer_gradient_deg_g", "theory_understeer_gradient_deg_g"} <= set(names)


# The mode row linearises the point's own model (no second build). Checked against a model
# built for the linearisation alone (the straight-running car of exu_bicycle.linearisation),
# to the last bit, and the run of a model linearised first against a fresh build's run, to
# the last bit: the rows of a sweep are what they were with two builds.
OWN_MODEL_POINTS = [{}, {"vehicle.mass": 1250.0}, {"vehicle.cog_to_front_axle": 1.35},
                    {"vehicle.yaw_inertia": 1900.0, "vehicle.cog_to_front_axle": 0.95},
                    {"speed.mode": "constant", "speed.initial": 21.5},
                    {"tyres.model": "magic_formula"}, {"steer.shape": "sine"}]


@pytest.mark.parametrize("overrides", OWN_MODEL_POINTS)
def test_the_mode_row_of_the_runs_own_model_is_the_straight_models_to_the_last_bit(base, overrides):
    from exu_bicycle.linearisation import straight_running, straight_running_of
    from exu_bicycle.model import build_model
    from exu_bicycle.sweeps.point import mode_row
    scenario = base.updated(overrides)
    model = build_model(scenario)
    own, separate = straight_running_of(model), straight_running(scenario)
    assert own is not None
    for name in ("jacobian", "ground_eigenvalues"):
        assert np.array_equal(getattr(own, name), getattr(separate, name)), name
    assert mode_row(scenario, model) == mode_row(scenario)


@pytest.mark.parametrize("name", ["table", "double_lane_change", "iso4138_constant_radius", "tyre"])
def test_the_own_models_linearisation_holds_for_tables_drivers_and_the_study_tyre(name):
    # a table's steer at t = 0 is -0.0; a driver's command starts at 0; the study's tyre
    from exu_bicycle.linearisation import straight_running, straight_running_of
    from exu_bicycle.model import build_model
    scenario = exu_bicycle.load_scenario(SCENARIOS / f"{name}.toml")
    own, separate = straight_running_of(build_model(scenario)), straight_running(scenario)
    assert np.array_equal(own.jacobian, separate.jacobian)
    assert np.array_equal(own.ground_eigenvalues, separate.ground_eigenvalues)


@pytest.mark.parametrize("overrides, formulation", [
    *[(point, formulation) for point in OWN_MODEL_POINTS[:3] + OWN_MODEL_POINTS[5:6]
      for formulation in ("three_block", "one_body")],
    # the tyre lag's rotors (three-block only: the one-body model refuses a lag)
    ({"tyres.relaxation_length_front": 0.45, "tyres.relaxation_length_rear": 0.6}, "three_block")])
def test_the_numpy_linearisation_is_exudyns_to_the_last_bit(base, overrides, formulation,
                                                          monkeypatch):
    # the linearisation's nullspace by numpy's SVD (no scipy.linalg in a worker) against
    # Exudyn's own ComputeLinearizedSystem, whose SVD is scipy's
    from exu_bicycle.model import build_model, linear, linearise

    def exudyns_function(mbs, settings):
        matrices = mbs.ComputeLinearizedSystem(settings, projectIntoConstraintNullspace=True,
                                               returnConstraintNullspace=True)
        if len(matrices) == 3:  # no joints: Exudyn returns no nullspace
            return (*matrices, np.eye(mbs.systemData.ODE2Size()))
        mass, stiffness, damping, _, nullspace = matrices
        return mass, stiffness, damping, nullspace

    model = build_model(base.updated({**overrides, "simulation.formulation": formulation}))
    mine = linearise(model, "initial", 0.0)
    monkeypatch.setattr(linear, "_projected_matrices", exudyns_function)
    exudyns = linearise(model, "initial", 0.0)
    for name in ("mass", "stiffness", "damping", "position", "velocity"):
        assert np.array_equal(getattr(mine, name), getattr(exudyns, name)), name
    assert mine.time == exudyns.time == 0.0 and mine.lags == exudyns.lags


def test_a_sweep_point_imports_neither_scipy_nor_matplotlib():
    """Nor does a quiet sweep import tqdm: its import (0.08 s) was paid by every sweep before
    its first task, shown or not."""
    code = ("import sys, exu_bicycle\n"
            "from exu_bicycle.sweeps.point import evaluate\n"
            "from exu_bicycle.sweeps.run import run_sweep\n"
            "row = evaluate(exu_bicycle.Scenario().to_mapping(), {'vehicle.mass': 1300.0})\n"
            "assert row['status'] == 'ok' and row['linearised_damping_ratio'] > 0, row\n"
            "rows = run_sweep(exu_bicycle.Scenario(), {'vehicle.mass': [1000.0, 1100.0]})\n"
            "assert [row['status'] for row in rows] == ['ok', 'ok'], rows\n"
            "print(sorted(m for m in sys.modules\n"
            "             if m.split('.')[0] in ('scipy', 'matplotlib', 'tqdm')))")
    process = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             timeout=300, cwd=ROOT)
    assert process.returncode == 0, process.stderr
    assert process.stdout.strip() == "[]"


@pytest.mark.parametrize("count, workers", [(1000, 2), (200, 2), (81, 2), (7, 3), (1, 1)])
def test_the_chunks_on_workers_get_smaller_towards_the_end(count, workers):
    """Every point once, in order; at most 32 and at most count / (8 workers) a chunk, never
    growing, each at most the points left / (4 workers), the last ones single points; run in
    this process (no worker to wait for) the chunks keep that first size."""
    from exu_bicycle.sweeps.run import _default_chunks
    items = list(range(count))
    chunks = _default_chunks(items, workers)
    assert [p for chunk in chunks for p in chunk] == items
    sizes = [len(chunk) for chunk in chunks]
    largest = max(1, min(32, math.ceil(count / (8 * workers))))
    assert sizes[0] == min(largest, math.ceil(count / (4 * workers))) and sizes[-1] == 1
    assert all(a >= b for a, b in zip(sizes, sizes[1:]))
    left = count
    for size in sizes:
        assert size <= max(1, math.ceil(left / (4 * workers)))
        left -= size
    serial = [len(chunk) for chunk in _default_chunks(items, workers, taper=False)]
    assert set(serial[:-1]) <= {largest} and sum(serial) == count


def test_a_sweep_with_its_bar_counts_its_points(base, capsys):
    rows = run_sweep(base, {"vehicle.cog_to_front_axle": [1.0, 1.2]}, progress=True)
    assert [row["status"] for row in rows] == ["ok", "ok"]
    shown = capsys.readouterr().err
    assert "2/2" in shown and "run" in shown, shown


@pytest.mark.parametrize("overrides", OWN_MODEL_POINTS[:5])
def test_a_run_of_a_model_linearised_first_is_a_fresh_builds_to_the_last_bit(base, overrides):
    from exu_bicycle.linearisation import straight_running_of
    from exu_bicycle.model import build_model
    from exu_bicycle.simulate import simulate
    scenario = base.updated(overrides)
    model = build_model(scenario)
    straight_running_of(model)
    linearised_first, fresh = simulate(scenario, model), simulate(scenario)
    for name, values in fresh.columns.items():
        assert np.array_equal(linearised_first.columns[name], values, equal_nan=True), name


def test_a_steer_not_0_at_the_start_linearises_a_straight_model_of_its_own(base, tmp_path):
    from exu_bicycle.linearisation import straight_running_of
    from exu_bicycle.model import build_model
    from exu_bicycle.sweeps.point import mode_row
    table = tmp_path / "turned.csv"
    table.write_text("time_s,steer_deg\n0.0,1.0\n1.0,1.0\n")
    scenario = base.updated({"steer.shape": "table", "steer.start": 0.0, "steer.file": str(table)})
    model = build_model(scenario)
    assert straight_running_of(model) is None  # its t = 0 is not straight running
    assert mode_row(scenario, model) == mode_row(scenario)


def test_a_sweep_of_the_shape_draws_the_metric_the_shapes_share(base, tmp_path, monkeypatch):
    # `sweep --vary steer.shape=step,sine` warned "no sweep figure (KeyError:
    # 'theory_yaw_gain_1_s')": the figure asked every row for the base manoeuvre's panels
    from exu_bicycle.plotting import sweeps as sweep_plots
    base = base.updated({"vehicle.cog_to_front_axle": 1.0})  # underdamped: the step has a peak
    rows = run_sweep(base, {"steer.shape": ["step", "sine"]})
    drawn, save = {}, sweep_plots.save
    monkeypatch.setattr(sweep_plots, "save", lambda figure, path: drawn.setdefault(path, figure) and
                        save(figure, path))
    paths = sweep_plots.save_sweep_figures(rows, ["steer.shape"], tmp_path / "baseline", base.steer)
    assert paths == [tmp_path / "baseline_sweep.png"] and paths[0].stat().st_size > 0
    zeta, peak = [ax for ax in drawn[f"{tmp_path / 'baseline'}_sweep.png"].axes if ax.get_visible()]
    assert peak.get_ylabel() == "peak yaw rate [deg/s]" and peak.get_xlabel() == "steer.shape [-]"
    assert [label.get_text() for label in peak.get_xticklabels()] == ["step", "sine"]
    lines = {line.get_label(): line for line in peak.get_lines()}
    theory, multibody = lines["linear theory"], lines["multibody"]
    assert list(theory.get_ydata()) == [row["theory_peak_yaw_rate_deg_s"] for row in rows]
    assert list(multibody.get_ydata()) == [row["peak_yaw_rate_deg_s"] for row in rows]
    assert np.isfinite(multibody.get_ydata()).all() and np.isfinite(theory.get_ydata()).all()
    assert theory.get_linestyle() == "None"  # a dash per shape, no line from one to the other
    assert list(zeta.get_lines()[0].get_ydata()) == [row["zeta"] for row in rows]


def test_the_shape_with_another_key_draws_each_shapes_own_figure(base, tmp_path, monkeypatch):
    from exu_bicycle.plotting import sweeps as sweep_plots
    rows = run_sweep(base, {"steer.shape": ["step", "sine"],
                            "vehicle.cog_to_front_axle": [1.0, 1.2]})
    drawn = {}
    monkeypatch.setattr(sweep_plots, "save", lambda figure, path: drawn.setdefault(path, figure) and path)
    paths = sweep_plots.save_sweep_figures(rows, ["steer.shape", "vehicle.cog_to_front_axle"],
                                           tmp_path / "baseline", base.steer)
    assert paths == [f"{tmp_path / 'baseline'}_step_sweep.png", f"{tmp_path / 'baseline'}_sine_sweep.png"]
    step, sine = (drawn[path] for path in paths)
    assert [ax.get_ylabel() for ax in step.axes][1:] == ["steady yaw gain r/δ [1/s]", "overshoot [%]",
                                                         "yaw-rate response time [s]"]
    assert [ax.get_ylabel() for ax in sine.axes][1] == "yaw rate gain [deg/s/deg]"
    for figure, shape in ((step, "step"), (sine, "sine")):
        points = [line for line in figure.axes[1].get_lines() if line.get_label() == "multibody"][0]
        assert list(points.get_xdata()) == [1.0, 1.2]
        metric = {"step": "yaw_gain_1_s", "sine": "yaw_rate_gain_deg_s_per_deg"}[shape]
        assert list(points.get_ydata()) == [r[metric] for r in rows if r["steer.shape"] == shape]
