"""The ``exu-bicycle`` process itself: what SIGINT (Ctrl-C) and SIGTERM do at every moment,
from the interpreter's start-up to its exit.

- **Starting** (importing the package, ~1-2 s) and **exiting** (after the command returned):
  nothing is being written, so a signal ends the process at once with one line
  (``exu-bicycle: interrupted`` / ``exu-bicycle: terminated (SIGTERM)``) and exit code 130 /
  143 (:func:`exit_at_once`). Without it a signal during the imports printed a traceback, and
  one during the interpreter's shut-down "Exception ignored in: <module 'threading'>".
- **Running** a command (:func:`raise_interrupt`): a signal raises KeyboardInterrupt
  (SIGINT) or :class:`~exu_bicycle.errors.Terminated` (SIGTERM) in the main thread, so
  finished work is kept, workers are stopped and temporaries removed; a signal while that
  stop runs (:class:`exu_bicycle.errors.stopping`; bounded: the workers get
  :data:`exu_bicycle.sweeps.executors.STOP_TIMEOUT_S`) is noted, not raised into it, so the
  clean-up is not broken off half-way (a second Ctrl-C gave a traceback from
  ``concurrent.futures``); one raised where Python drops exceptions (a weakref callback of
  an import) is sent again (:func:`redeliver`).
- An **interrupted** command leaves through :func:`finish`: the streams flushed, then
  ``os._exit`` — the interpreter's exit handlers would join the pool's threads, which once
  waited over 90 s on a lock the killed workers held.

Only the program's own process does this (the console script, or ``python -m exu_bicycle``:
:data:`ACTIVE`); importing the package elsewhere changes no signal action. Light: imports
only the standard library and :mod:`exu_bicycle.errors`.
"""
from __future__ import annotations

import os
import signal
import sys
import threading

from .errors import Terminated, is_stopping, note_interrupt

EXIT_INTERRUPTED, EXIT_TERMINATED = 130, 143  # 128 + SIGINT, 128 + SIGTERM (shell convention)
LINES = {signal.SIGINT: ("exu-bicycle: interrupted", EXIT_INTERRUPTED),
         signal.SIGTERM: ("exu-bicycle: terminated (SIGTERM)", EXIT_TERMINATED)}
"""The one line and the exit code of each signal."""


def _is_program() -> bool:
    """True in the process of the ``exu-bicycle`` console script or ``python -m exu_bicycle``
    (read at the package's first import: ``-m`` shows as ``sys.argv[0] == "-m"`` then)."""
    name = os.path.basename(sys.argv[0]) if sys.argv else ""
    if name in ("exu-bicycle", "exu-bicycle.exe", "exu-bicycle-script.py"):
        return True
    arguments = list(getattr(sys, "orig_argv", []))
    return name == "-m" and "-m" in arguments and \
        arguments[arguments.index("-m") + 1:arguments.index("-m") + 2] == ["exu_bicycle"]


ACTIVE = _is_program()
"""This process is the program (not a library user, a test or an MPI worker rank)."""


def _flush() -> None:
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:  # a closed pipe, a flush the signal interrupted: the exit goes on
            pass


def exit_at_once(signum, frame) -> None:
    """The signal action while nothing is being written (start-up, exit): one line on stderr,
    then ``os._exit`` with the signal's code."""
    line, code = LINES.get(signum, LINES[signal.SIGTERM])
    _flush()
    try:
        os.write(2, (line + "\n").encode())
    except OSError:
        pass
    os._exit(code)


def raise_interrupt(signum, frame) -> None:
    """The signal action while a command runs: note the signal
    (:func:`exu_bicycle.errors.note_interrupt`) and raise it in the main thread, unless a stop
    is under way (:func:`exu_bicycle.errors.is_stopping`): then it is only noted."""
    kind = Terminated if signum == signal.SIGTERM else KeyboardInterrupt
    note_interrupt(kind)
    if not is_stopping():
        raise kind()


REDELIVERY_S = 0.01
"""[s] how long after a dropped signal :func:`redeliver` sends it again."""


def redeliver(unraisable) -> None:
    """``sys.unraisablehook`` of the program: a signal's exception that :func:`raise_interrupt`
    raised where Python cannot raise (a weakref callback or ``__del__``: importlib's module-lock
    callback while a command imports a module) is printed as "Exception ignored" and dropped,
    and the command ran on to exit 0; the signal is sent again instead, :data:`REDELIVERY_S`
    later from a timer thread (sent at once it would raise inside this hook, which drops it
    too), to raise in the command's own code. Anything else goes to the default hook."""
    error = unraisable.exc_value
    if isinstance(error, KeyboardInterrupt):
        signum = signal.SIGTERM if isinstance(error, Terminated) else signal.SIGINT
        timer = threading.Timer(REDELIVERY_S, os.kill, (os.getpid(), signum))
        timer.daemon = True
        timer.start()
    else:
        sys.__unraisablehook__(unraisable)


def install_early() -> None:
    """In the program's process only: :func:`exit_at_once` for SIGINT and SIGTERM (the
    package's first import calls this, before the heavy imports) and :func:`redeliver`."""
    if ACTIVE:
        for signum in LINES:
            signal.signal(signum, exit_at_once)
        sys.unraisablehook = redeliver


def finish(code: int) -> int:
    """The command's exit code; an interrupted program (130, 143) exits here at once
    (module docstring), anything else returns ``code``."""
    if ACTIVE and code in (EXIT_INTERRUPTED, EXIT_TERMINATED):
        _flush()
        os._exit(code)
    return code


__all__ = ["ACTIVE", "EXIT_INTERRUPTED", "EXIT_TERMINATED", "LINES", "exit_at_once", "finish",
           "install_early", "raise_interrupt", "redeliver"]
