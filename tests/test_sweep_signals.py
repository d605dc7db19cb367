"""A sweep stopped by a real signal: SIGTERM (kill, timeout, Slurm's scancel) and Ctrl-C keep
the finished points and stop the workers; after SIGKILL of the sweep process its workers
exit by themselves and the same command resumes. Nothing but the results is left in --out."""
import os
import signal
import subprocess
import sys
import time
import warnings

import filelock
import psutil
import pytest

import exu_bicycle
from exu_bicycle import read_sweep
from exu_bicycle.sweeps import store as sweep_store

from tests.conftest import ROOT, SCENARIOS

POINTS = 600
#: a grid that takes several seconds on two workers (3 s runs), so the signal finds it running
ARGS = [SCENARIOS / "baseline.toml", "--vary", f"vehicle.cog_to_front_axle=0.7:1.5:{POINTS}",
        "--set", "simulation.end_time=3.0", "--quiet"]
START_TIMEOUT_S = 120  # first finished chunk, on a loaded 2-core machine
STOP_TIMEOUT_S = 60  # the command's exit after SIGTERM / SIGINT


def _command(out, workers):
    return [sys.executable, "-m", "exu_bicycle", "sweep", *map(str, ARGS), "--workers", str(workers),
            "--out", str(out)]


def _finished(path):
    if not path.exists():
        return 0
    with warnings.catch_warnings():  # a row being written just now does not parse yet
        warnings.simplefilter("ignore")
        return len(read_sweep(path)) if path.stat().st_size else 0


def _start(out, workers):
    """The sweep command, running, with at least one finished chunk in its file; its workers."""
    process = subprocess.Popen(_command(out, workers), cwd=ROOT, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + START_TIMEOUT_S
    while _finished(out / "baseline_sweep.csv") < 1:
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "no finished chunk in time"
        time.sleep(0.05)
    workers_seen = psutil.Process(process.pid).children()
    assert len(workers_seen) == (workers if workers > 1 else 0)
    return process, workers_seen


@pytest.fixture
def leftovers():
    """Processes a failing test would leave running: killed at its end."""
    processes = []
    yield processes
    for process in processes:
        if not _gone(process):
            process.kill()


def _gone(process: psutil.Process) -> bool:
    try:
        return not process.is_running() or process.status() == psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return True


@pytest.mark.parametrize("sig, code, word, workers", [
    (signal.SIGTERM, 143, "terminated (SIGTERM)", 2),
    (signal.SIGTERM, 143, "terminated (SIGTERM)", 1),
    (signal.SIGINT, 130, "interrupted", 2),
])
def test_sigterm_and_ctrl_c_keep_the_finished_points_and_stop_the_workers(tmp_path, leftovers, sig,
                                                                          code, word, workers):
    process, children = _start(tmp_path, workers)
    leftovers += [psutil.Process(process.pid), *children]
    process.send_signal(sig)
    _, err = process.communicate(timeout=STOP_TIMEOUT_S)
    assert process.returncode == code, err
    path = tmp_path / "baseline_sweep.csv"
    done = read_sweep(path)
    assert 1 <= len(done) < POINTS and {r["status"] for r in done} == {"ok"}
    assert err.splitlines() == [f"exu-bicycle: {word}; {len(done)} finished points kept in {path} "
                                "(the same command resumes)"]
    assert [c.pid for c in children if not _gone(c)] == []  # stopped before the command exited
    assert os.listdir(tmp_path) == ["baseline_sweep.csv"]  # no lock file, no partial figure
    lock = filelock.FileLock(sweep_store.lock_path(path), timeout=0)
    lock.acquire()  # filelock.Timeout if a process still held the sweep's lock
    lock.release()


def test_after_sigkill_the_workers_exit_and_the_same_command_resumes(tmp_path, leftovers):
    process, children = _start(tmp_path, 2)
    leftovers += children
    process.kill()  # SIGKILL: no handler runs, the workers are orphaned
    process.wait(timeout=30)
    deadline = time.monotonic() + 10  # the workers notice the parent is gone within 10 s
    while not all(map(_gone, children)):
        assert time.monotonic() < deadline, [c.pid for c in children if not _gone(c)]
        time.sleep(0.1)
    process.communicate(timeout=30)  # close the pipes (the workers held them too)
    path = tmp_path / "baseline_sweep.csv"
    before = _finished(path)
    assert 1 <= before < POINTS
    p = subprocess.run(_command(tmp_path, 2), cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert f"({before} already in the file), {POINTS - before} run" in p.stdout
    with open(path) as stream:  # every point exactly once in the file itself, not only in read_sweep
        points = sorted(int(line.split(",", 1)[0]) for line in stream
                        if not line.startswith(("#", "point")))
    assert points == list(range(POINTS))
    assert sorted(os.listdir(tmp_path)) == ["baseline_sweep.csv", "baseline_sweep.png"]


@pytest.mark.parametrize("kind", ["Terminated", "KeyboardInterrupt"])
def test_a_signal_that_comes_back_from_exudyn_as_another_error_still_stops_the_sweep(kind, monkeypatch):
    """A SIGTERM or Ctrl-C that lands inside Exudyn's C++ code (measured: in AddObject while a
    point's model is built) can come back as a RuntimeError whose chain holds no interrupt.
    The handler noted it, so the point raises the interrupt instead of being recorded as a
    failed point (which made the sweep finish with exit 0)."""
    from exu_bicycle import errors
    from exu_bicycle.cli.common import Terminated
    from exu_bicycle.sweeps.point import evaluate
    interrupt = {"Terminated": Terminated, "KeyboardInterrupt": KeyboardInterrupt}[kind]
    simulate_module = sys.modules["exu_bicycle.simulate"]

    def signal_inside_exudyn(scenario, *built):  # built: the point's model
        errors.note_interrupt(interrupt)  # what the command's handler does first
        raise RuntimeError("Exudyn: AddObject failed")
    monkeypatch.setattr(simulate_module, "simulate", signal_inside_exudyn)
    base = exu_bicycle.load_scenario(ROOT / "scenarios" / "baseline.toml").to_mapping()
    try:
        with pytest.raises(interrupt) as caught:
            evaluate(base, {})
        assert type(caught.value) is interrupt
    finally:
        errors.forget_interrupts()

    def error_inside_exudyn(scenario, *built):  # built: the point's model
        raise RuntimeError("Exudyn: AddObject failed")
    monkeypatch.setattr(simulate_module, "simulate", error_inside_exudyn)
    row = evaluate(base, {})  # with no signal noted, the same error is a failed point
    assert row["status"] == "failed" and "AddObject failed" in row["error"]
