"""Errors of bad input, and how to find what caused an error.

Everything a user can get wrong (a scenario file, a key, a value, a command-line option, a
missing optional package, a sweep file of another sweep, an output that cannot be written) is an
:class:`InputError`: its message is one line that names the file (when known), the key and the
value, and says what is allowed. The command line prints it as ``exu-bicycle: error: <message>``
and exits with code 2, without a traceback and before anything is written. The subclasses say
which kind of input it was, for callers that want to tell them apart.
"""
from __future__ import annotations

from typing import Any


class InputError(ValueError):
    """Input that cannot be used: ``[source: ]key = value: reason`` on one line.

    Parameters
    ----------
    message : str
        What is wrong and what is allowed (kept as :attr:`reason`).
    key : str, optional
        The key or option, e.g. ``vehicle.mass`` or ``--workers``.
    value : any, optional
        The value given (shown with ``repr``).
    source : str, optional
        The file it came from.
    """

    def __init__(self, message: str, *, key: str | None = None, value: Any = None,
                 source: str | None = None):
        self.key, self.value, self.source, self.reason = key, value, source, message
        super().__init__(self._text())

    def _text(self) -> str:
        where = f"{self.source}: " if self.source else ""
        if self.key is None:
            return where + self.reason
        return f"{where}{self.key} = {self.value!r}: {self.reason}"

    def with_source(self, source: str) -> InputError:
        """The same error (same class), naming the file it came from."""
        error = type(self).__new__(type(self))
        error.__dict__.update(self.__dict__)
        error.source = source
        error.args = (error._text(),)
        return error


class ScenarioError(InputError):
    """A scenario file, table, key or value (in a file, ``--set`` or an override mapping)
    that cannot be used."""


class LogError(InputError):
    """A logged run (``fit LOG.csv``, ``compare --against FILE``) or its column mapping that
    cannot be used: no time column, times not increasing, text in a channel, an unknown unit,
    too short."""


class OptionError(InputError):
    """A command-line option value that cannot be used (``--out``, ``--workers``,
    ``--timeout``, ``--name``, ``--speed-kmh``, ``--executor``, ``--scheduler``)."""


class MissingExtraError(InputError):
    """An optional dependency that is not installed (mpi4py for ``--executor mpi``, dask
    distributed for ``--executor dask``); the message says which extra to install."""


class SweepDefinitionError(InputError):
    """The grid of a sweep that cannot be used: ``--vary``, or a sweep definition file
    (``scenario = FILE``, ``[vary]``, ``[set]``, ``[marks]``)."""


class SweepFileError(InputError):
    """A sweep results file that cannot be used: another sweep's, not a sweep file, or
    being written by another run."""


class OutputError(InputError):
    """An output file that cannot be written (a directory in the way, no permission, a full
    disk): ``cannot write PATH: REASON``.

    Attributes
    ----------
    filename : str
    strerror : str
        The operating system's reason.
    errno : int or None
    """

    def __init__(self, filename, strerror: str, errno: int | None = None):
        self.filename, self.strerror, self.errno = str(filename), strerror, errno
        super().__init__(f"cannot write {filename}: {strerror}")

    def __reduce__(self):
        return type(self), (self.filename, self.strerror, self.errno)

    @classmethod
    def from_os_error(cls, error: OSError, path) -> OutputError:
        """The OutputError of an OSError met while writing ``path``."""
        return cls(path, error.strerror or str(error), error.errno)


def cause_of(error: BaseException | None, kind: type) -> BaseException | None:
    """The first exception of type ``kind`` in ``error``'s chain (itself, then its cause or
    context, and so on), or None. Exudyn hands a Ctrl-C inside its solver back as a
    SystemError whose context is the KeyboardInterrupt."""
    while error is not None:
        if isinstance(error, kind):
            return error
        error = error.__cause__ or error.__context__
    return None


class Terminated(KeyboardInterrupt):
    """SIGTERM (``kill``, ``timeout``, Slurm's ``scancel``), raised in the main thread so that
    it is handled like Ctrl-C: finished work kept, workers stopped; exit 143 (128 + 15)."""


_NOTED: list[type[BaseException]] = []


def note_interrupt(kind: type[BaseException]) -> None:
    """Record that a signal arrived (``kind``: KeyboardInterrupt or a subclass), before its
    handler raises it. A signal that lands while Exudyn's C++ code runs can come back as an
    unrelated error (a RuntimeError from ``AddObject``) with no trace of the interrupt in its
    chain; :func:`noted_interrupt` still tells."""
    _NOTED.append(kind)


def noted_interrupt() -> type[BaseException] | None:
    """The kind of the last signal :func:`note_interrupt` recorded since
    :func:`forget_interrupts`, or None."""
    return _NOTED[-1] if _NOTED else None


def forget_interrupts() -> None:
    """Start afresh (a command starts with no signal recorded)."""
    _NOTED.clear()


_STOPPING: list[bool] = []


class stopping:
    """``with stopping(): ...`` marks a bounded stop under way (workers being terminated,
    the finished points counted): the command's signal handler only notes a signal that
    arrives meanwhile instead of raising it into the clean-up (:func:`is_stopping`)."""

    def __enter__(self):
        _STOPPING.append(True)
        return self

    def __exit__(self, *_):
        _STOPPING.pop()


def is_stopping() -> bool:
    """True inside :class:`stopping`."""
    return bool(_STOPPING)


__all__ = ["InputError", "LogError", "MissingExtraError", "OptionError", "OutputError", "ScenarioError",
           "SweepDefinitionError", "SweepFileError", "Terminated", "cause_of", "forget_interrupts",
           "is_stopping", "note_interrupt", "noted_interrupt", "stopping"]
