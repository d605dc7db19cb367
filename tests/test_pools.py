"""Local pools are bounded: never more workers than tasks, never more than
MAX_WORKERS_PER_CORE per usable core (``--workers 100000`` for one frequency forked over 1 300
processes and brought in the OOM killer; ``sweep`` started 24 workers for 3 points). No test
here forks more than two workers: the sizes are read from a stand-in executor."""
import concurrent.futures
import os
import signal
import time

import pytest

from exu_bicycle.sweeps import executors
from exu_bicycle.sweeps.executors import MAX_WORKERS_PER_CORE, open_engine
from tests.conftest import SCENARIOS


class _Recorder:
    """Stands in for ProcessPoolExecutor: records the size asked for, starts nothing."""

    sizes: list = []

    def __init__(self, max_workers, **_):
        self.sizes.append(max_workers)

    def submit(self, fn, *args, **kwargs):
        pass

    def shutdown(self, wait=True, cancel_futures=False):
        pass


@pytest.fixture
def recorder(monkeypatch):
    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", _Recorder)
    _Recorder.sizes = []
    return _Recorder.sizes


@pytest.mark.parametrize("workers, tasks, cores, expected", [
    (64, 2, 2, 2),  # capped at the task count
    (64, 100, 2, 2 * MAX_WORKERS_PER_CORE),  # capped at the cores' multiple
    (None, 100, 3, 3),  # the default: every usable core
    (100000, 1, 2, 1),  # one task: this process, no pool at all
    (3, None, 2, 3),  # tasks not known: only the cores' cap
])
def test_a_local_pool_is_capped_at_its_tasks_and_at_a_multiple_of_the_cores(
        recorder, monkeypatch, workers, tasks, cores, expected):
    monkeypatch.setattr(executors, "usable_cores", lambda: cores)
    with open_engine("local", workers, tasks=tasks) as engine:
        assert engine.workers == expected
    assert recorder == ([] if expected == 1 else [expected])
    assert engine.description == ("serial, in this process" if expected == 1
                                  else f"local: {expected} worker processes")


def test_usable_cores_is_the_affinity_where_the_system_tells():
    if hasattr(os, "sched_getaffinity"):
        assert executors.usable_cores() == len(os.sched_getaffinity(0))
    assert executors.usable_cores() >= 1


@pytest.mark.skipif(not hasattr(os, "fork"), reason="POSIX fork")
def test_a_process_forked_while_a_pool_is_open_has_the_worker_signal_actions(recorder):
    """A worker forked while the pool starts must not run the command's handlers (a SIGTERM
    there printed "Exception ignored in: <module 'threading'>" tracebacks)."""
    def handler(signum, frame):
        raise KeyboardInterrupt
    previous = signal.signal(signal.SIGTERM, handler), signal.signal(signal.SIGINT, handler)
    try:
        with open_engine("local", 2, tasks=2):
            pid = os.fork()
            if pid == 0:  # the child: report its signal actions in its exit status
                ok = (signal.getsignal(signal.SIGTERM) == signal.SIG_DFL
                      and signal.getsignal(signal.SIGINT) == signal.SIG_IGN)
                os._exit(0 if ok else 1)
            _, status = os.waitpid(pid, 0)
    finally:
        signal.signal(signal.SIGTERM, previous[0])
        signal.signal(signal.SIGINT, previous[1])
    assert os.waitstatus_to_exitcode(status) == 0


def test_sweep_starts_no_more_workers_than_points(tmp_path, cli):
    p = cli("sweep", SCENARIOS / "baseline.toml", "--vary", "vehicle.mass=800,900",
            "--workers", "4", "--set", "simulation.end_time=2.5", "--quiet", "--out", tmp_path)
    assert p.returncode == 0, p.stderr
    assert "run on local: 2 worker processes" in p.stdout, p.stdout


def _signal_masks(pid) -> dict:
    with open(f"/proc/{pid}/status") as status:
        return {line.split(":")[0]: int(line.split()[1], 16) for line in status
                if line.startswith(("SigBlk", "SigIgn", "SigCgt"))}


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="reads /proc")
def test_real_workers_take_sigterm_by_default_and_ignore_ctrl_c():
    """Two real workers (forked while SIGINT and SIGTERM are held in the parent): neither
    signal left blocked in them, SIGTERM not caught (terminate() kills), SIGINT ignored."""
    import psutil
    bit = {name: 1 << (number - 1) for name, number in (("INT", signal.SIGINT), ("TERM", signal.SIGTERM))}
    with open_engine("local", 2, tasks=2) as engine:
        children = psutil.Process().children()
        assert engine.workers == 2 and len(children) == 2
        for child in children:
            # glibc's fork holds every signal in the child until the fork returns there: read
            # the worker once it is running (within 10 s), not in that instant
            deadline = time.monotonic() + 10.0
            masks = _signal_masks(child.pid)
            while masks["SigBlk"] & (bit["INT"] | bit["TERM"]) and time.monotonic() < deadline:
                time.sleep(0.01)
                masks = _signal_masks(child.pid)
            assert not masks["SigBlk"] & (bit["INT"] | bit["TERM"]), masks
            assert not masks["SigCgt"] & bit["TERM"] and masks["SigIgn"] & bit["INT"], masks
    assert signal.pthread_sigmask(signal.SIG_BLOCK, []) == set()  # the parent's mask restored
