"""Parameter studies: a grid of scenario overrides, multibody and theory at each point, one
CSV row per point. The public entry points are :func:`exu_bicycle.sweep` and
:func:`exu_bicycle.read_sweep`.

- :mod:`.grid`: ``--vary`` texts and sweep definition files -> the validated points;
- :mod:`.point`: one point's runs -> its row (the executors' task);
- :mod:`.store`: the results file (identity, resume, lock, reading back);
- :mod:`.run`: the points not yet done, in chunks on an executor;
- :mod:`.executors`: local processes, MPI ranks (mpi4py) or a Dask cluster behind the
  ``concurrent.futures.Executor`` interface.
"""
