"""Reading an input file (a scenario, a steer table, a path, a sweep definition): a regular
file only, and at most a bounded number of bytes.

A FIFO, a socket or a device given as an input would block the command on ``open`` or
``read`` (a FIFO without a writer) or never end (``/dev/zero``); it is refused at once. The
file is opened without blocking and checked on the open descriptor, so it cannot be swapped
between the check and the read.
"""
from __future__ import annotations

import os
import stat


class NotRegularFile(OSError):
    """An input path that is a directory, FIFO, socket or device (``strerror`` says which)."""


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device")):
        if test(mode):
            return name
    return "not a regular file"


def read_regular(path: str | os.PathLike, max_bytes: int) -> bytes:
    """The first ``max_bytes + 1`` bytes of a regular file (the caller refuses a longer one).

    Raises
    ------
    NotRegularFile
        ``path`` is not a regular file (its ``strerror`` names the kind, e.g. "a FIFO (named
        pipe)"); nothing is read from it.
    OSError
        It cannot be opened or read (FileNotFoundError if it does not exist).
    """
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    descriptor = os.open(path, flags)  # O_NONBLOCK: a FIFO without a writer opens at once
    try:
        mode = os.fstat(descriptor).st_mode
        if not stat.S_ISREG(mode):
            kind = _kind(mode)
            raise NotRegularFile(0, f"is {kind}, not a regular file" if kind[0] == "a" else kind,
                                 str(path))
        if hasattr(os, "set_blocking"):
            os.set_blocking(descriptor, True)
        with os.fdopen(descriptor, "rb", closefd=True) as stream:
            descriptor = None
            return stream.read(max_bytes + 1)
    finally:
        if descriptor is not None:
            os.close(descriptor)


def check_regular(path: str | os.PathLike) -> None:
    """Raise :class:`NotRegularFile` if ``path`` exists and is not a regular file (for a reader
    that opens the file itself, e.g. the csv module's, after this check; ``stat`` does not
    block on a FIFO). A missing file is left to the reader's own error."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return
    if not stat.S_ISREG(mode):
        kind = _kind(mode)
        raise NotRegularFile(0, f"is {kind}, not a regular file" if kind[0] == "a" else kind,
                             str(path))


__all__ = ["NotRegularFile", "check_regular", "read_regular"]
