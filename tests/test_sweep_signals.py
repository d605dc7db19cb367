"""A sweep stopped by a real signal: SIGTERM (kill, timeout, Slurm's scancel) and Ctrl-C keep
the finished points and stop the workers; after SIGKILL of the sweep process its workers
exit by themselves and the same command resumes. Nothing but the results is left in --out."""
import contextlib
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


def _command(out, workers, points=POINTS):
    args = [str(arg).replace(f":{POINTS}", f":{points}") for arg in ARGS]
    return [sys.executable, "-m", "exu_bicycle", "sweep", *args, "--workers", str(workers),
            "--out", str(out)]


def _finished(path):
    if not path.exists():
        return 0
    with warnings.catch_warnings():  # a row being written just now does not parse yet
        warnings.simplefilter("ignore")
        return len(read_sweep(path)) if path.stat().st_size else 0


def _start(out, workers, points=POINTS):
    """The sweep command, running, with at least one finished chunk in its file; its workers."""
    process = subprocess.Popen(_command(out, workers, points), cwd=ROOT, stdout=subprocess.PIPE,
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
    assert err.splitlines() == [f"exu-bicycle: {word}; {len(done)} finished "
                                f"point{'s' * (len(done) != 1)} kept in {path} "
                                "(the same command resumes)"]
    assert [c.pid for c in children if not _gone(c)] == []  # stopped before the command exited
    assert os.listdir(tmp_path) == ["baseline_sweep.csv"]  # no lock file, no partial figure
    lock = filelock.FileLock(sweep_store.lock_path(path), timeout=0)
    lock.acquire()  # filelock.Timeout if a process still held the sweep's lock
    lock.release()


#: the SIGKILL test's grid: its first chunk of 13 points (the default chunk for 2 workers) is in the
#: file a fraction of a second after the pool starts, the kill follows at once, ~180 points (over a
#: second on two workers) are left for the resume to run (600 left ~550, 4.5 s of it)
KILLED_POINTS = 200


def test_after_sigkill_the_workers_exit_and_the_same_command_resumes(tmp_path, leftovers):
    process, children = _start(tmp_path, 2, KILLED_POINTS)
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
    assert 1 <= before < KILLED_POINTS
    p = subprocess.run(_command(tmp_path, 2, KILLED_POINTS), cwd=ROOT, capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert f"({before} already in the file), {KILLED_POINTS - before} run" in p.stdout
    with open(path) as stream:  # every point exactly once in the file itself, not only in read_sweep
        points = sorted(int(line.split(",", 1)[0]) for line in stream
                        if not line.startswith(("#", "point")))
    assert points == list(range(KILLED_POINTS))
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
    simulate_module = sys.modules["exu_bicycle.sweeps.point"]  # patched where it is used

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


#: when the signal is sent after the program's first line ran [s]: during the package's imports
#: (~1-2 s), while the pool starts and while it runs; SIGINT and SIGTERM alternate. A dozen runs,
#: ~19 s of waiting plus each stop, two at a time: ~10 s in all (measured, idle machine: imports
#: to 0.8 s, the pool starting at 1.2 s, points kept from 1.7 s on, one at a time or two). The
#: interpreter's own start-up before that line (site-packages, the editable install's finder:
#: 0.26-0.36 s measured, over 0.5 s under load) is no program's to handle, so each delay counts
#: from when the process catches SIGTERM (which Python itself never does).
DELAYS_S = [0.0, 0.02, 0.1, 0.25, 0.5, 0.8, 1.2, 1.7, 2.3, 3.0, 4.0, 5.0]
LONG_POINTS = 5 * POINTS
"""The sweep the signals are sent to: longer than the last delay (its points are never all run)."""
NICE = 10
"""The signalled sweeps' niceness: a nice-0 process on the same core gets ~90 % of it, yet not the
lowest (19: 1.5 %), so that on a machine loaded by other jobs a sweep still starts and stops
within START_TIMEOUT_S and STOP_TIMEOUT_S."""


def _catches_sigterm(pid) -> bool:
    try:
        with open(f"/proc/{pid}/status") as status:
            mask = next(int(line.split()[1], 16) for line in status if line.startswith("SigCgt:"))
    except (OSError, StopIteration):
        return True  # gone already, or no /proc: send now
    return bool(mask & (1 << (signal.SIGTERM - 1)))


_HOOK = """
import signal, sys
class Report:  # at the first import of numpy (the package's heavy imports): SIGTERM's action
    def find_spec(self, name, path=None, target=None):
        if name == "numpy":
            sys.meta_path.remove(self)
            print(getattr(signal.getsignal(signal.SIGTERM), "__name__", "default"), flush=True)
        return None
sys.meta_path.insert(0, Report())
sys.argv[0] = "exu-bicycle"  # as the console script
import exu_bicycle
"""


def test_the_program_catches_signals_before_its_heavy_imports():
    """Before, the handlers came with the command, after ~1-2 s of imports, during which a
    signal printed a traceback (SIGINT) or killed the process without a word (SIGTERM)."""
    p = subprocess.run([sys.executable, "-c", _HOOK], cwd=ROOT, capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["exit_at_once"]


def _signal_once(number: int, delay: float, out) -> tuple:
    """Start the long sweep (at niceness NICE), send signal ``number % 2`` (SIGINT,
    SIGTERM) ``delay`` s after the process catches SIGTERM: (s sent after that, the signal's
    name, exit code, stderr lines, the workers seen still running, the files left in ``out``)."""
    sig = (signal.SIGINT, signal.SIGTERM)[number % 2]
    # still running at the last delay on an idle machine (600 points took under 4 s)
    process = subprocess.Popen(_command(out, 2, LONG_POINTS), cwd=ROOT, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    try:
        # at a lower priority (its pool inherits it): the waiting is the test's, and its two
        # workers, busy until the signal, leave the CPU to the other tests
        with contextlib.suppress(ProcessLookupError):
            os.setpriority(os.PRIO_PROCESS, process.pid, NICE)
        deadline = time.monotonic() + START_TIMEOUT_S
        while not _catches_sigterm(process.pid):
            assert time.monotonic() < deadline and process.poll() is None
            time.sleep(0.002)
        started = time.monotonic()
        time.sleep(delay)
        workers = []
        try:
            workers = psutil.Process(process.pid).children()
        except psutil.NoSuchProcess:
            pass
        sent = time.monotonic() - started
        process.send_signal(sig)
        _, err = process.communicate(timeout=STOP_TIMEOUT_S)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    left = set(os.listdir(out)) if out.exists() else set()
    return (round(sent, 3), sig.name, process.returncode, err.splitlines(),
            [w.pid for w in workers if not _gone(w)], left)


def _streams(delays, count: int) -> list[list[int]]:
    """The indices of ``delays`` in ``count`` lists of nearly equal total delay (the longest
    first, each to the list with the least so far)."""
    streams = [[] for _ in range(count)]
    for index in sorted(range(len(delays)), key=lambda k: -delays[k]):
        min(streams, key=lambda stream: sum(delays[k] for k in stream)).append(index)
    return streams


def test_a_signal_at_any_moment_gives_the_exit_code_and_one_line(tmp_path):
    """A signal from the imports to the running pool: its code and one line. Before, one
    during the imports printed a traceback (SIGINT) or ended the process without a word
    (SIGTERM: -15), one while the interpreter shut down "Exception ignored in: <module
    'threading'>". The dozen runs go two at a time (two streams of ~9.5 s of delays, the runs
    of each one after the other): half the test's time."""
    from concurrent.futures import ThreadPoolExecutor

    def stream(indices):
        return [(k, _signal_once(k, DELAYS_S[k], tmp_path / f"run{k}")) for k in indices]
    with ThreadPoolExecutor(2) as pool:
        runs = [run for done in pool.map(stream, _streams(DELAYS_S, 2)) for run in done]
    assert sorted(k for k, _ in runs) == list(range(len(DELAYS_S)))
    for _, (sent, name, code, lines, alive, left) in sorted(runs):
        outcome = (sent, name, code, lines)
        word = "interrupted" if name == "SIGINT" else "terminated (SIGTERM)"
        assert code == (130 if name == "SIGINT" else 143), outcome
        assert len(lines) == 1 and lines[0].startswith(f"exu-bicycle: {word}"), outcome
        assert alive == [], outcome
        assert left <= {"baseline_sweep.csv"}, outcome


_SWALLOWED = """
import gc, signal, sys, time
from exu_bicycle import program
signal.signal(signal.SIGTERM, program.raise_interrupt)
sys.unraisablehook = program.redeliver if sys.argv[1] == "program" else sys.__unraisablehook__

class Callback:  # a __del__ runs where its exception cannot be raised, as importlib's
    def __del__(self):  # module-lock callback did when a SIGTERM landed in an import
        signal.raise_signal(signal.SIGTERM)

try:
    Callback()
    gc.collect()
    time.sleep(1.0)  # the command going on
    print("ran on")
except program.Terminated:
    print("terminated")
"""


@pytest.mark.parametrize("hook, printed", [("program", "terminated"), ("default", "ran on")])
def test_a_signal_raised_where_python_drops_it_is_delivered_again(hook, printed):
    """A SIGTERM at 0.255 s, while the command imported a module, raised Terminated inside
    importlib's module-lock callback, where Python prints "Exception ignored" and goes on:
    the sweep ran on and exited 0 (seen once in the test above). The program's
    unraisablehook (program.redeliver) delivers the signal again, so it raises in the
    command's own code; the default hook shows what happened before."""
    p = subprocess.run([sys.executable, "-c", _SWALLOWED, hook], cwd=ROOT, capture_output=True,
                       text=True, timeout=60)
    assert p.stdout.strip() == printed, (p.stdout, p.stderr)
    assert ("Exception ignored" in p.stderr) == (hook == "default"), p.stderr


def test_a_second_signal_during_the_stop_is_noted_not_raised_into_it():
    """A second Ctrl-C while the workers were being stopped raised into the clean-up (a
    traceback from concurrent.futures); now it is noted, and a signal outside a stop raises."""
    from exu_bicycle import errors
    from exu_bicycle.program import raise_interrupt
    previous = signal.signal(signal.SIGINT, raise_interrupt)
    try:
        errors.forget_interrupts()
        with errors.stopping():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)  # the handler runs here, in the main thread
        assert errors.noted_interrupt() is KeyboardInterrupt
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
    finally:
        signal.signal(signal.SIGINT, previous)
        errors.forget_interrupts()
