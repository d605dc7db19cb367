"""Parameter studies: a grid of scenario overrides, multibody and theory at each point, one
CSV row per point, run on any ``concurrent.futures.Executor`` (:mod:`.executors`: local
processes, MPI, Dask). The public entry points are :func:`exu_bicycle.sweep` and
:func:`exu_bicycle.read_sweep`.
"""
