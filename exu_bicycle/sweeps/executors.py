"""Executors for sweeps: local processes, MPI (mpi4py.futures) and Dask distributed.

Each is an existing engine behind the ``concurrent.futures.Executor`` interface; this
module only opens and closes them and says how many workers they have.

- ``local``: ``ProcessPoolExecutor`` with ``workers`` processes (default: all cores), each
  warmed once (Exudyn imported, one model built), never more than the tasks there are and
  never more than :data:`MAX_WORKERS_PER_CORE` per core this process may run on
  (:func:`usable_cores`): ``--workers 100000`` for one task runs it in this process, and a
  request past the cap gets the cap (:func:`local_worker_count`). ``workers = 1`` runs in
  this process. A worker takes the default SIGTERM action and ignores Ctrl-C from the moment
  it is forked (:func:`os.register_at_fork`), so a signal while the pool starts does not run
  the command's handler in a half-started worker.
  The workers never outlive the sweep: when the sweep ends with an exception (Ctrl-C,
  the command's SIGTERM, an error) they are terminated, and each one polls its parent
  every :data:`PARENT_POLL_S` and exits when the parent is gone (killed with SIGKILL, say).
- ``mpi``: ``mpi4py.futures.MPIPoolExecutor``. Launch as
  ``mpiexec -n K+1 python -m mpi4py.futures -m exu_bicycle sweep ... --executor mpi``:
  rank 0 runs the sweep, the other K ranks are the workers. Extra: ``pip install
  exu_bicycle[mpi]`` (mpi4py and the ``mpich`` wheel).
- ``dask``: ``distributed.Client(scheduler).get_executor()``; the workers need
  exu_bicycle installed. A worker that cannot import the task's module makes Dask wait
  forever without an error, so a probe task with a timeout runs first. Extra:
  ``pip install exu_bicycle[dask]``.
"""
from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from .._version import __version__
from ..errors import MissingExtraError, OptionError, stopping
from .point import warm_up

PROBE_TIMEOUT_S = 60.0
"""How long a Dask cluster gets to run the probe task before the sweep gives up."""
CONNECT_TIMEOUT_S = 10.0
"""How long the Dask scheduler gets to answer."""
PARENT_POLL_S = 1.0
"""How often a local worker checks that the sweep process is still there."""
STOP_TIMEOUT_S = 10.0
"""How long terminated local workers get to exit before they are killed."""
MAX_WORKERS_PER_CORE = 2
"""Local workers per usable core at most: a multibody point is pure computation, so more
processes than cores only cost memory (each warmed worker holds Exudyn and a model)."""


@dataclass
class Engine:
    """An open executor (None: this process) and a description for the user."""

    executor: Any
    workers: int
    description: str


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity where the system tells, else
    ``os.cpu_count()``; at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def local_worker_count(workers: int | None, tasks: int | None = None) -> int:
    """The local pool's size: ``workers`` (None: every usable core), at most ``tasks`` and
    at most :data:`MAX_WORKERS_PER_CORE` times :func:`usable_cores`; at least 1.

    >>> local_worker_count(100000, tasks=1)
    1
    """
    cores = usable_cores()
    count = min(workers or cores, MAX_WORKERS_PER_CORE * cores)
    if tasks is not None:
        count = min(count, tasks)
    return max(1, count)


_FORKING_WORKERS = False
"""True while a local pool is open: a process forked then is one of its workers."""


def _worker_signals() -> None:
    """In a freshly forked child of an open pool, before any of its Python code: the default
    SIGTERM action and Ctrl-C ignored (as :func:`_local_worker` sets them again), so that a
    signal which lands while the pool starts kills the half-started worker cleanly instead of
    running the command's handler in it ("Exception ignored in threading" on the shared
    stderr)."""
    if _FORKING_WORKERS:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        if hasattr(signal, "pthread_sigmask"):  # held by _start_workers while it forks
            signal.pthread_sigmask(signal.SIG_UNBLOCK, _HELD)


_HELD = {signal.SIGINT, signal.SIGTERM}


def _start_workers(pool) -> None:
    """Fork the pool's workers now (the first submit does, under the fork start method) with
    SIGINT and SIGTERM held: a signal that arrives meanwhile is raised just after, in this
    thread's own code, not inside the fork's handlers (where Python only prints "Exception
    ignored in _releaseLock" and goes on forking)."""
    if not hasattr(signal, "pthread_sigmask"):
        pool.submit(_probe)
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
    try:
        pool.submit(_probe)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_worker_signals)


def _parent_alive(parent_pid: int) -> bool:
    """True while the process that started this worker runs. POSIX: an orphan is adopted by
    another process, so the parent id changes; Windows keeps the id, so the parent's process
    handle (``multiprocessing.parent_process``) is asked."""
    if os.getppid() != parent_pid:
        return False
    parent = multiprocessing.parent_process()
    return os.name != "nt" or parent is None or parent.is_alive()


def _exit_with_parent(parent_pid: int) -> None:
    while _parent_alive(parent_pid):
        time.sleep(PARENT_POLL_S)
    os._exit(1)  # the sweep is gone: nobody takes this worker's rows


def _local_worker(parent_pid: int) -> None:
    """Initializer of a local worker: the default SIGTERM action (a forked worker would
    otherwise inherit the command's handler and survive ``terminate()``), Ctrl-C ignored (a
    terminal sends it to every process of the job; the sweep process handles it and stops
    the workers), a watchdog that exits when the parent is gone, then the warm-up."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_exit_with_parent, args=(parent_pid,), daemon=True,
                     name="exu_bicycle parent watchdog").start()
    warm_up()


def _stop_workers(pool) -> None:
    """Cancel what has not started and terminate the worker processes (running tasks are
    abandoned); wait for them to exit, killing any that do not within STOP_TIMEOUT_S.
    ``shutdown(cancel_futures=True)`` alone lets running tasks finish.

    The pool's manager thread sees its workers die and tears the pool down as broken; an
    exception it meets there (the processes are being joined and killed here at the same
    time) is the stop's own doing, not news: it is kept off stderr (:func:`_quiet_thread`,
    while this waits for the thread), where a signalled command prints one line."""
    manager = getattr(pool, "_executor_manager_thread", None)
    with stopping(), _quiet_thread(manager):  # a further signal is noted, not raised
        _terminate(pool)
        if manager is not None:
            manager.join(STOP_TIMEOUT_S)


@contextlib.contextmanager
def _quiet_thread(thread: threading.Thread | None) -> Iterator[None]:
    """While inside, an exception that ends ``thread`` is not printed (``threading.excepthook``
    for that thread only; any other thread's goes to the hook as before)."""
    previous = threading.excepthook

    def hook(args):
        if thread is None or args.thread is not thread:
            previous(args)
    threading.excepthook = hook
    try:
        yield
    finally:
        threading.excepthook = previous


def _terminate(pool) -> None:
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(ProcessLookupError, ValueError, AttributeError):
            process.terminate()
    deadline = time.monotonic() + STOP_TIMEOUT_S
    for process in processes:
        with contextlib.suppress(ValueError, AttributeError):
            process.join(max(0.0, deadline - time.monotonic()))
            if process.is_alive():
                process.kill()
                process.join(1.0)


def _probe() -> str:
    """A task that only imports the package: proves a worker can run sweep tasks."""
    return __version__


@contextlib.contextmanager
def open_engine(kind: str = "local", workers: int | None = None,
                scheduler: str | None = None, tasks: int | None = None,
                connect_timeout_s: float | None = None) -> Iterator[Engine]:
    """Open the executor of ``kind`` ("local", "mpi", "dask") and close it afterwards.

    ``workers`` and ``tasks`` (the most tasks that will run at once, e.g. the points of a
    sweep; None: not known) size a local pool (:func:`local_worker_count`).
    ``connect_timeout_s``: how long a Dask scheduler gets to answer [s] (None:
    :data:`CONNECT_TIMEOUT_S`).

    Raises
    ------
    MissingExtraError
        mpi4py or dask distributed is not installed.
    OptionError
        Unknown kind, MPI not launched through ``mpi4py.futures``, no ``--scheduler``, or a Dask
        scheduler that cannot be reached or whose workers cannot import exu_bicycle (within
        :data:`PROBE_TIMEOUT_S`).
    """
    global _FORKING_WORKERS
    if kind == "local":
        count = local_worker_count(workers, tasks)
        if count == 1:
            yield Engine(None, 1, "serial, in this process")
            return
        from concurrent.futures import ProcessPoolExecutor
        pool = ProcessPoolExecutor(max_workers=count, initializer=_local_worker,
                                   initargs=(os.getpid(),))
        _FORKING_WORKERS = True
        try:
            _start_workers(pool)
            yield Engine(pool, count, f"local: {count} worker processes")
        except BaseException:
            _stop_workers(pool)
            raise
        else:
            pool.shutdown(wait=True)
        finally:
            _FORKING_WORKERS = False
        return
    if kind == "mpi":
        try:
            from mpi4py import MPI
            from mpi4py.futures import MPIPoolExecutor
        except ImportError:
            raise MissingExtraError("needs mpi4py: pip install 'exu_bicycle[mpi]'",
                                key="--executor", value=kind) from None
        if "mpi4py.run" not in sys.modules or MPI.COMM_WORLD.Get_size() < 2:
            # plain `mpiexec ... -m exu_bicycle` runs the whole sweep on every rank; without
            # mpiexec, MPIPoolExecutor tries to spawn workers and may hang
            raise OptionError("launch as: mpiexec -n K+1 python -m mpi4py.futures -m exu_bicycle "
                                "sweep ... --executor mpi (rank 0 runs the sweep, K ranks work)",
                                key="--executor", value=kind)
        with MPIPoolExecutor() as pool:
            count = pool.num_workers
            yield Engine(pool, count, f"mpi: {count} workers")
        return
    if kind == "dask":
        if not scheduler:
            raise OptionError("needs --scheduler tcp://HOST:PORT", key="--executor", value=kind)
        try:
            from distributed import Client
        except ImportError:
            raise MissingExtraError("needs dask distributed: pip install 'exu_bicycle[dask]'",
                                key="--executor", value=kind) from None
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S if connect_timeout_s is None
                            else connect_timeout_s)
        except (OSError, TimeoutError) as error:
            raise OptionError(f"cannot reach the Dask scheduler ({error})", key="--scheduler",
                                value=scheduler) from None
        with client:
            try:
                client.submit(_probe, pure=False).result(timeout=PROBE_TIMEOUT_S)
            except Exception as error:  # includes the hang of workers that cannot import us
                raise OptionError(f"the Dask workers did not run a probe task within "
                                    f"{PROBE_TIMEOUT_S:g} s ({type(error).__name__}); is "
                                    "exu_bicycle installed where they run?", key="--scheduler",
                                    value=scheduler) from None
            count = len(client.scheduler_info()["workers"])
            yield Engine(client.get_executor(), count, f"dask: {count} workers at {scheduler}")
        return
    raise OptionError('expected "local", "mpi" or "dask"', key="--executor", value=kind)
