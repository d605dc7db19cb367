"""The ``sweep`` command: a parameter study on local processes, MPI ranks or a Dask cluster,
resumable, interrupted cleanly by Ctrl-C or SIGTERM."""
from __future__ import annotations

import argparse
import contextlib
import sys

from ..errors import OptionError, ScenarioError
from .common import (
    EXIT_FAILURE,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_TERMINATED,
    Terminated,
    check_output_directory,
    check_workers,
    load_all,
)


def sweep_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("--vary", action="append", default=[], required=True,
                         metavar="TABLE.KEY=START:STOP:COUNT|v1,v2,...",
                         help="a key to vary: evenly spaced START:STOP:COUNT or a list; repeat "
                              "for a grid")
    command.add_argument("--workers", type=int, default=None, metavar="N",
                         help="local worker processes (default: all cores; 1 = this process); "
                              "only with --executor local")
    command.add_argument("--executor", default="local", choices=("local", "mpi", "dask"),
                         help="where the points run (default: local)")
    command.add_argument("--scheduler", default=None, metavar="ADDRESS",
                         help="Dask scheduler address, e.g. tcp://127.0.0.1:8786")
    command.add_argument("--timeout", type=float, default=600.0, metavar="SECONDS",
                         help="give up when no chunk of points has finished for this long; the "
                              "finished points stay in the file (mpi, dask; default 600)")
    command.add_argument("--name", default=None, metavar="NAME",
                         help="name the results DIR/NAME_sweep.csv (default: the scenario's "
                              "name), e.g. to keep two grids of one scenario in one DIR")
    command.add_argument("--quiet", action="store_true", help="no progress bar")


def _kept(path, count: int | None = None) -> str:
    """What a stopped sweep leaves: its ``count`` finished points (None: not counted) in the
    file, or no file at all."""
    if not path.is_file():
        return f"no point had finished, nothing written to {path}"
    if count is None:
        return f"the finished points are in {path}"
    return f"{count} finished point{'' if count == 1 else 's'} kept in {path} (the same command resumes)"


def _import_figures_early(engine):
    """Import the figure module (matplotlib: 0.4-0.8 s) in a thread of this process while the
    workers run the points, where this process only waits for them; None (nothing started)
    when the points run in this process. The thread is started after the pool's workers were
    forked, so none of them inherits it; an import that fails is left to the import after the
    run, which reports it."""
    if engine.executor is None:
        return None
    import threading

    def load():
        with contextlib.suppress(Exception):
            import matplotlib  # noqa: F401  (the figure module's own imports follow)

            from ..plotting import sweeps  # noqa: F401
    thread = threading.Thread(target=load, daemon=True, name="exu_bicycle figure import")
    thread.start()
    return thread


def sweep_command(args) -> int:
    import time
    import warnings

    from ..sweeps.executors import open_engine
    from ..sweeps.grid import parse_variations, prepare, shapes_of
    from ..sweeps.run import run_sweep
    from ..sweeps.store import SweepFile, SweepWarning, finished_points, header, identity
    (scenario,) = load_all(args, make_out=False)
    variations = parse_variations(args.vary)
    check_workers(args.workers)
    if args.workers is not None and args.executor != "local":
        raise OptionError("only for --executor local; with mpi the workers are the ranks but "
                            "rank 0 (mpiexec -n K+1), with dask the cluster's", key="--workers",
                            value=args.workers)
    if not args.timeout > 0:
        raise OptionError("expected a positive number of seconds", key="--timeout", value=args.timeout)
    name = scenario.name
    if args.name is not None:
        try:
            name = scenario.renamed(args.name).name  # the rule of scenario names (file names)
        except ScenarioError as error:
            raise OptionError(error.reason, key="--name", value=args.name) from None
    points = prepare(scenario, variations)  # every point validated before anything starts
    check_output_directory(args.out)
    path = args.out / f"{name}_sweep.csv"
    keys = list(variations)
    shown: set[str] = set()

    def show(message, *_, **__):  # a row that does not parse: one line, once (read twice)
        if str(message) not in shown:
            shown.add(str(message))
            print(f"exu-bicycle: warning: {message}", file=sys.stderr)
    with warnings.catch_warnings():
        warnings.simplefilter("always", SweepWarning)
        warnings.showwarning = show
        already = SweepFile(path, header(keys, shapes_of(points)),
                            identity(scenario, keys, points)).done  # refuses another sweep's file
        if len(variations.get("speed.initial", ())) > 1 and scenario.speed.mode == "drive":
            print("exu-bicycle: warning: speed.initial is varied in drive mode: the multibody car "
                  "settles at sqrt(drive_force/drag_coefficient) before the steer whatever its "
                  "initial speed, the theory runs at speed.initial; add --set speed.mode=constant "
                  "to compare like with like", file=sys.stderr)
        skipped = sum(point["hash"] in already for point in points)
        progress = not args.quiet and sys.stderr.isatty()
        started = time.perf_counter()
        try:
            with open_engine(args.executor, args.workers, args.scheduler,
                             tasks=len(points) - skipped) as engine:
                importing = _import_figures_early(engine)
                try:
                    rows = run_sweep(scenario, variations, executor=engine.executor, path=path,
                                     progress=progress, workers=engine.workers,
                                     timeout=None if args.executor == "local" else args.timeout,
                                     points=points)
                except TimeoutError as error:
                    print(f"exu-bicycle: error: {error}; {_kept(path)}", file=sys.stderr)
                    return EXIT_FAILURE
        except KeyboardInterrupt as interrupt:  # Ctrl-C or SIGTERM; open_engine stopped the workers
            warnings.simplefilter("ignore", SweepWarning)
            kept = finished_points(path, points)
            terminated = isinstance(interrupt, Terminated)
            print(f"exu-bicycle: {'terminated (SIGTERM)' if terminated else 'interrupted'}; "
                  f"{_kept(path, kept)}", file=sys.stderr)
            return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED
    elapsed = time.perf_counter() - started
    failed = [row for row in rows if row["status"] != "ok"]
    if importing is not None:
        importing.join()
    try:  # the figure after the run (matplotlib imported meanwhile, _import_figures_early)
        from ..plotting.sweeps import save_sweep_figures
        figures = save_sweep_figures(rows, keys, args.out / name, scenario.steer)
    except Exception as error:  # a figure must not turn a finished sweep into a failure
        print(f"exu-bicycle: warning: no sweep figure ({type(error).__name__}: {error})", file=sys.stderr)
        figures = []
    print(f"{scenario.name}: {len(points)} points ({skipped} already in the file), "
          f"{len(points) - skipped} run on {engine.description} in {elapsed:.2f} s; "
          f"{len(failed)} failed, {sum(bool(r['spun_out']) for r in rows)} spun out -> {path}"
          + "".join(f", {f}" for f in figures), flush=True)
    for row in failed[:5]:
        print(f"  point {row['point']}: {row['error']}", file=sys.stderr)
    return EXIT_FAILURE if rows and len(failed) == len(rows) else EXIT_OK
