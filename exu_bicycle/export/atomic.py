"""Atomic file writes: the one way the package writes an output file.

Each file is written to a temporary file beside its target and renamed into place, so a
failed write never leaves half a file; :func:`write_files` does it for several files
together (a run's CSV and ``.tab``: both or neither). A file that cannot be written raises
:class:`~exu_bicycle.errors.OutputError`, one line naming it.

A command's files together: an :class:`OutputSet` checks all of a command's targets before
the work starts, and while it is open every write to one of them is staged (its temporary
written, not yet renamed); when the block ends normally they are all put in place together,
and when it ends with an exception (a bad input found late, a solver failure that raises,
Ctrl-C, SIGTERM) the staged temporaries are deleted and every old file stays as it was.
"""
from __future__ import annotations

import errno
import os
import pathlib
import shutil
from collections.abc import Iterable, Mapping

from ..errors import OutputError

_OPEN: list[OutputSet] = []
"""The output sets open now, innermost last."""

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
        _prepare(path)
    temporaries = {path: _temporary(path) for path in paths}
    current = paths[0] if paths else None
    try:
        for (path, temporary), content in zip(temporaries.items(), contents.values()):
            current = path
            if isinstance(content, bytes):
                temporary.write_bytes(content)
            else:
                temporary.write_text(content, encoding="utf-8", newline="")
    except BaseException as error:
        for temporary in temporaries.values():
            _quietly(temporary.unlink, missing_ok=True)
        if isinstance(error, OSError):
            raise OutputError.from_os_error(error, current) from None
        raise
    staging = _OPEN[-1] if _OPEN else None
    if staging is not None and all(path in staging for path in paths):
        staging.stage(temporaries)  # put in place with the rest of the command's files
        return paths
    _place(temporaries)
    return paths


def _prepare(path: pathlib.Path) -> None:
    """The target's directory made and the target checked (:func:`check_target`)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OutputError.from_os_error(error, path.parent) from None
    check_target(path)


def _temporary(path: pathlib.Path) -> pathlib.Path:
    return path.with_name(f".{path.name}.{os.getpid()}.tmp")


def _place(temporaries: Mapping[pathlib.Path, pathlib.Path | None]) -> None:
    """Rename each complete temporary onto its target (None: remove the target), all or none:
    each old file is kept aside (a hard link, else a copy) until every rename succeeded; if
    anything fails the new files are removed, the old ones put back and the temporaries
    deleted."""
    kept: dict[pathlib.Path, pathlib.Path] = {}
    placed: list[pathlib.Path] = []
    current = next(iter(temporaries), None)
    try:
        for path, temporary in temporaries.items():
            current = path
            if path.exists():
                kept[path] = _keep_aside(path)
            if temporary is None:
                path.unlink()
            else:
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
            if temporary is not None:
                _quietly(temporary.unlink, missing_ok=True)
        if isinstance(error, OSError):
            raise OutputError.from_os_error(error, current) from None
        raise
    for old in kept.values():
        _quietly(old.unlink, missing_ok=True)


class OutputSet:
    """A command's output files, all in place together or none (module docstring).

    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> with OutputSet([folder / "a.csv", folder / "b.png"]):
    ...     _ = write_text(folder / "a.csv", "x\\n")
    ...     [p.name for p in folder.iterdir() if not p.name.startswith(".")]  # staged only
    []
    >>> sorted(p.name for p in folder.iterdir())
    ['a.csv']

    Parameters
    ----------
    targets : iterable of path
        Every file the command may write (each checked now, its directory made:
        :class:`OutputError` before any work if one cannot be written).
    directory : path, optional
        For a command whose file names follow from its results (``compare``, ``report``: a
        figure per run, per section): every file written in this directory (or below it)
        while the set is open is one of its files too, checked when written. A file that
        cannot be written then stops the command with nothing of it in place.
    """

    def __init__(self, targets: Iterable[str | os.PathLike],
                 directory: str | os.PathLike | None = None):
        self.targets = [pathlib.Path(t) for t in targets]
        for path in self.targets:
            _prepare(path)
        self.directory = None if directory is None else pathlib.Path(directory).resolve()
        self._staged: dict[pathlib.Path, pathlib.Path | None] = {}

    def __contains__(self, path) -> bool:
        path = pathlib.Path(path)
        if path in self.targets:
            return True
        return self.directory is not None and self.directory in path.resolve().parents

    def stage(self, temporaries: Mapping[pathlib.Path, pathlib.Path]) -> None:
        """Keep complete temporaries (target -> temporary) for :meth:`commit`; a target staged
        again replaces its earlier temporary."""
        for path, temporary in temporaries.items():
            earlier = self._staged.get(path)
            if earlier is not None and earlier != temporary:
                _quietly(earlier.unlink, missing_ok=True)
            self._staged[path] = temporary

    def temporary(self, path) -> pathlib.Path:
        """A temporary for ``path`` (a target) that another program fills (Exudyn's solution
        file); staged now, put in place by :meth:`commit` if it was written."""
        path = pathlib.Path(path)
        if path not in self.targets:
            raise ValueError(f"{path} is not a target of this output set")
        temporary = _temporary(path)
        self.stage({path: temporary})
        return temporary

    def remove(self, path) -> None:
        """Remove the old ``path`` (a target) on commit (an earlier run's file that would
        no longer match the new ones)."""
        path = pathlib.Path(path)
        if path not in self.targets:
            raise ValueError(f"{path} is not a target of this output set")
        self.stage({path: None})

    def commit(self) -> list[pathlib.Path]:
        """Put every staged file in place together (:func:`_place`); the paths written."""
        staged = {path: temporary for path, temporary in self._staged.items()
                  if temporary is None and path.exists()
                  or temporary is not None and temporary.exists()}
        for path, temporary in self._staged.items():
            if path not in staged and temporary is not None:
                _quietly(temporary.unlink, missing_ok=True)
        self._staged = {}
        _place(staged)
        return [path for path, temporary in staged.items() if temporary is not None]

    def discard(self) -> None:
        """Delete every staged temporary; the targets stay as they were."""
        for temporary in self._staged.values():
            if temporary is not None:
                _quietly(temporary.unlink, missing_ok=True)
        self._staged = {}

    def __enter__(self) -> OutputSet:
        _OPEN.append(self)
        return self

    def __exit__(self, kind, error, traceback) -> None:
        _OPEN.remove(self)
        if kind is None:
            self.commit()
        else:
            self.discard()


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
