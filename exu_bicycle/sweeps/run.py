"""Running a sweep: the points not yet in its file, in chunks on a
``concurrent.futures.Executor`` (``None``: this process; :mod:`.executors` opens local
processes, MPI ranks or a Dask cluster), each finished chunk appended to the file.
"""
from __future__ import annotations

import concurrent.futures
import concurrent.futures.process
import contextlib
import math
import os
import pathlib
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

from ..parameters import Scenario
from ..scenario import load_scenario
from .grid import prepare, shapes_of
from .point import evaluate_chunk, failed_row
from .store import SweepFile, SweepWarning, header, identity, read_sweep


def _chunks(items: list, size: int) -> list[list]:
    return [items[i:i + size] for i in range(0, len(items), size)]


def _default_chunks(items: list, workers: int, taper: bool = True) -> list[list]:
    """The default chunks: about eight per worker, at most 32 points each, and with ``taper``
    (points on workers) smaller towards the end, each at most the points left over 4 x the
    workers, down to one point, so that no worker sits idle while another runs a whole last
    chunk (guided scheduling; a 1000-point sweep on 2 workers: 54 chunks, not 32)."""
    workers = max(1, workers)
    largest = max(1, min(32, math.ceil(len(items) / (8 * workers))))
    if not taper:
        return _chunks(items, largest)
    chunks, start = [], 0
    while start < len(items):
        size = max(1, min(largest, math.ceil((len(items) - start) / (4 * workers))))
        chunks.append(items[start:start + size])
        start += size
    return chunks


def as_scenario(scenario: Scenario | str | os.PathLike) -> Scenario:
    """A Scenario as it is, a path (str or path-like) read with :func:`exu_bicycle.load_scenario`."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, os.PathLike)):
        return load_scenario(scenario)
    raise TypeError(f"expected a Scenario or a scenario file path, not {type(scenario).__name__}")


def run_sweep(base: Scenario | str | os.PathLike, variations: Mapping[str, Sequence], executor=None,
              path: str | pathlib.Path | None = None, progress: bool = False,
              chunk_size: int | None = None, workers: int = 1,
              timeout: float | None = None, report: str | None = None,
              points: Sequence[Mapping[str, Any]] | None = None) -> list[dict[str, Any]]:
    """Run a sweep and return every row of the grid, in grid order.

    Parameters
    ----------
    base : Scenario, or a scenario file path (as for :func:`exu_bicycle.load_scenario`)
    variations : mapping of dotted key -> sequence of values
        File keys and units, as for ``--set``.
    executor : concurrent.futures.Executor, optional
        Where the points run; None: in this process, one after another.
    path : path, optional
        Sweep CSV (:class:`~exu_bicycle.sweeps.store.SweepFile`): rows are appended as chunks
        finish; points already done in it are not run again and their rows are read back from it.
    progress : bool
        Show a tqdm bar (points done, rate, ETA).
    chunk_size : int, optional
        Points per task; default about eight tasks per worker, at most 32 points each, the
        last ones smaller (:func:`_default_chunks`).
    workers : int
        Worker count, for the default chunk size.
    timeout : float, optional
        Give up (TimeoutError) when no task has finished for this many seconds: guards
        against a cluster whose workers cannot run the task or have stopped.
    report : str, optional
        The name of the report sweep that owns ``path``: a file of an earlier report sweep
        there is replaced rather than refused (:class:`~exu_bicycle.sweeps.store.SweepFile`, ``replace``).
    points : list, optional
        :func:`exu_bicycle.sweeps.grid.prepare` of ``base`` and ``variations``, if the caller
        has it already (the command validates the grid first): not prepared again.

    Raises
    ------
    ScenarioError
        A point is not a valid scenario; ``path`` holds another sweep or another run is
        writing it (nothing is run or written).

    A worker process that dies (``BrokenProcessPool``) fails the points it still had; they
    are recorded as failed and run again on resume. An interrupt (KeyboardInterrupt)
    cancels the tasks not started and propagates; finished chunks are in the file.
    """
    base = as_scenario(base)
    points = prepare(base, variations) if points is None else list(points)
    keys = list(variations)
    store = (SweepFile(pathlib.Path(path), header(keys, shapes_of(points)),
                       identity(base, keys, points, report),
                       replace=report is not None)
             if path is not None else None)
    with store.locked() if store is not None else contextlib.nullcontext():
        rows = _run(points, base.to_mapping(), store, executor, progress, chunk_size, workers,
                    timeout)
        if store is not None and len(rows) < len(points):
            fresh = {row["input_hash"] for row in rows}
            with warnings.catch_warnings():  # the rows that do not parse were named on reading
                warnings.simplefilter("ignore", SweepWarning)
                rows += [row for row in read_sweep(store.path)
                         if row["input_hash"] not in fresh and row["input_hash"] in store.done]
    index = {p["hash"]: p["point"] for p in points}
    rows = [{**row, "point": index[row["input_hash"]]} for row in rows if row["input_hash"] in index]
    return sorted(rows, key=lambda row: row["point"])


class _NoBar:
    """What :func:`_run` calls of a tqdm bar, doing nothing: without ``progress`` tqdm is not
    imported (0.08 s on the way to the first task)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        return False

    def update(self, count: int) -> None:
        pass


def _bar(progress: bool, total: int, initial: int):
    """The tqdm bar of the points done (:class:`_NoBar` without ``progress``)."""
    if not progress:
        return _NoBar()
    from tqdm import tqdm
    return tqdm(total=total, initial=initial, unit="run", dynamic_ncols=True)


def _run(points, base_mapping, store, executor, progress, chunk_size, workers, timeout) -> list:
    """Evaluate the points not yet done; append each finished chunk; return the new rows."""
    todo = [p for p in points if store is None or p["hash"] not in store.done]
    chunks = (_chunks(todo, chunk_size) if chunk_size else
              _default_chunks(todo, workers, taper=executor is not None))
    rows: list[dict[str, Any]] = []
    with _bar(progress, len(points), len(points) - len(todo)) as bar:
        def finished(chunk_rows):
            rows.extend(chunk_rows)
            if store is not None:
                store.append(chunk_rows)
            bar.update(len(chunk_rows))
        if executor is None:
            for chunk in chunks:
                finished(evaluate_chunk(base_mapping, chunk))
            return rows
        pending = {executor.submit(evaluate_chunk, base_mapping, chunk): chunk
                   for chunk in chunks}
        try:
            while pending:
                done, _ = concurrent.futures.wait(pending, timeout=timeout,
                                                  return_when=concurrent.futures.FIRST_COMPLETED)
                if not done:
                    outstanding = sum(len(chunk) for chunk in pending.values())
                    raise TimeoutError(f"no task finished within --timeout {timeout:g} s; "
                                       f"{outstanding} points outstanding (rerun to resume)")
                for future in done:
                    chunk = pending.pop(future)
                    try:
                        finished(future.result())
                    except concurrent.futures.process.BrokenProcessPool as error:
                        finished([failed_row(p, f"worker process died ({error})")
                                  for p in chunk])
        except BaseException:
            for future in pending:
                future.cancel()
            raise
    return rows


def sweep(scenario: Scenario | str | os.PathLike, variations: Mapping[str, Sequence],
          executor=None, **options) -> list[dict[str, Any]]:
    """Run a parameter study: ``exu_bicycle.sweep(scenario, {key: values}, executor=None)``.

    ``scenario`` is a Scenario or a scenario file path (anything
    :func:`exu_bicycle.load_scenario` reads). Returns the table as a list of dicts, one per
    grid point in grid order (keys: ``point``, the varied keys,
    :func:`exu_bicycle.sweeps.point.columns`). Options as :func:`run_sweep`.

    The study's three cars (its CoG positions a [m]), in this process:

    >>> import exu_bicycle
    >>> rows = exu_bicycle.sweep(exu_bicycle.Scenario(),
    ...                          {"vehicle.cog_to_front_axle": [0.89, 1.15, 1.27]})
    >>> [(row["vehicle.cog_to_front_axle"], round(row["zeta"], 2), row["status"]) for row in rows]
    [(0.89, 0.65, 'ok'), (1.15, 0.99, 'ok'), (1.27, 1.69, 'ok')]
    """
    return run_sweep(scenario, variations, executor=executor, **options)
