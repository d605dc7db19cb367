"""The cost of load transfer and the driven axle's combined slip in the multibody model (issue
22, model/loaded.py: one ObjectGenericODE2 on the body and a massless node of the two lagged
accelerations): each car as shipped, with h = 0.55 m, and with h = 0.55 m rear-driven, both
user-function paths, interleaved; median wall time, the solver's ``solve_time_s``, its steps.

``--instructions``: valgrind's callgrind instead (symbolic path; independent of the machine's
load): a warm-up run and then 0 or ``--runs`` runs; the difference over ``--runs`` is one
``exu_bicycle.simulate``.

    python -m benchmarks.bench_loaded [--repeat 5]
    python -m benchmarks.bench_loaded --instructions [--runs 3] [--car NAME ...]
"""
from __future__ import annotations

from benchmarks import variants

CARS = ("critical", "tyre_mf", "tir_sedan")
VARIANTS = {"shipped": {}, "h055": {"vehicle.cog_height": 0.55},
            "h055_rear": {"vehicle.cog_height": 0.55, "vehicle.driven_axle": "rear"}}

if __name__ == "__main__":
    variants.main(__doc__, "benchmarks.bench_loaded", CARS, VARIANTS, "case")
