"""The tyre relaxation lag's cost in the multibody model (issue 21): each car with σ = 0 and with
σ = 0.4 m on both axles (model/lag.py: one massless lag rotor per axle), both user-function
paths, interleaved; median wall time, the solver's own ``solve_time_s`` and its steps.

``--instructions``: valgrind's callgrind instead (the symbolic path; a count that does not depend
on how busy the machine is): each case under callgrind with a warm-up run and then 0 or
``--runs`` runs; the difference over ``--runs`` is one ``exu_bicycle.simulate``.

    python -m benchmarks.bench_lag [--repeat 5]
    python -m benchmarks.bench_lag --instructions [--runs 3] [--car NAME ...]
"""
from __future__ import annotations

from benchmarks import variants

CARS = ("critical", "tyre_mf", "tir_sedan")
VARIANTS = {f"{sigma:g}": {"tyres.relaxation_length_front": sigma,
                            "tyres.relaxation_length_rear": sigma} for sigma in (0.0, 0.4)}
"""σ [m] on both axles -> the keys."""

if __name__ == "__main__":
    variants.main(__doc__, "benchmarks.bench_lag", CARS, VARIANTS, "σ [m]")
