"""Atomic file writes: the one way the package writes an output file.

Each file is written to a temporary file beside its target and renamed into place, so a
failed write never leaves half a file; :func:`write_files` does it for several files
together (a run's CSV and ``.tab``: both or neither). A file that cannot be written raises
:class:`~exu_bicycle.errors.OutputError`, one line naming it.
"""
from __future__ import annotations

import errno
import os
import pathlib
import shutil
from typing import Mapping

from ..errors import OutputError

def check_target(path: pathlib.Path) -> pathlib.Path:
    """Raise :class:`OutputError` if something other than a regular file (a directory, a
    device) is in the place of an output file; return the path."""
    path = pathlib.Path(path)
    if path.exists() and not path.is_file():
        if path.is_dir():
            raise OutputError(path, "Is a directory", errno.EISDIR)
        raise OutputError(path, "not a regular file", errno.EEXIST)
    return path


def write_text(path: str | pathlib.Path, text: str) -> pathlib.Path:
    """Write one text file (UTF-8) atomically (see :func:`write_files`)."""
    return write_files({pathlib.Path(path): text})[0]


def write_bytes(path: str | pathlib.Path, data: bytes) -> pathlib.Path:
    """Write one binary file (a figure) atomically (see :func:`write_files`)."""
    return write_files({pathlib.Path(path): data})[0]


def write_files(contents: Mapping[pathlib.Path, str | bytes]) -> list[pathlib.Path]:
    """Write several files so that all of them are replaced or none is; a ``str`` is written
    as UTF-8 text (newlines as they are), ``bytes`` as they are.

    Each is written to a temporary file beside its target; only when every temporary is
    complete are they renamed into place, each old file kept aside (a hard link, else a copy)
    until all renames succeeded. If anything fails, the new files are removed, the old ones
    put back and the temporaries deleted.

    Raises
    ------
    OutputError
        A target cannot be written (checked first: an existing target that is not a regular
        file, e.g. a directory), naming it.
    """
    paths = [pathlib.Path(p) for p in contents]
    for path in paths:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise OutputError.from_os_error(error, path.parent) from None
        check_target(path)
    temporaries = {path: path.with_name(f".{path.name}.{os.getpid()}.tmp") for path in paths}
    kept: dict[pathlib.Path, pathlib.Path] = {}
    placed: list[pathlib.Path] = []
    current = paths[0] if paths else None
    try:
        for (path, temporary), content in zip(temporaries.items(), contents.values()):
            current = path
            if isinstance(content, bytes):
                temporary.write_bytes(content)
            else:
                temporary.write_text(content, encoding="utf-8", newline="")
        for path, temporary in temporaries.items():
            current = path
            if path.exists():
                kept[path] = _keep_aside(path)
            os.replace(temporary, path)
            placed.append(path)
    except BaseException as error:
        for path in placed:  # back to the old state: each new file out, its old one back in
            if path in kept:
                _quietly(os.replace, kept.pop(path), path)
            else:
                _quietly(path.unlink, missing_ok=True)
        for old in kept.values():  # not replaced: the old file is still in place
            _quietly(old.unlink, missing_ok=True)
        for temporary in temporaries.values():
            _quietly(temporary.unlink, missing_ok=True)
        if isinstance(error, OSError):
            raise OutputError.from_os_error(error, current) from None
        raise
    for old in kept.values():
        _quietly(old.unlink, missing_ok=True)
    return paths


def _keep_aside(path: pathlib.Path) -> pathlib.Path:
    """A second name for an existing file (hard link; a copy where links are not allowed)."""
    old = path.with_name(f".{path.name}.{os.getpid()}.old")
    old.unlink(missing_ok=True)
    try:
        os.link(path, old)
    except OSError:
        shutil.copy2(path, old)
    return old


def _quietly(action, *args, **kwargs) -> None:
    """Best-effort clean-up: an error here must not hide the one being reported."""
    try:
        action(*args, **kwargs)
    except OSError:
        pass
