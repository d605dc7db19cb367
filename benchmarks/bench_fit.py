"""A three-parameter fit (C_f, C_r, I_z) on a 20 s log (issue 23).

The log: the independent ODE of the car (tests/references/bicycle_ode.py) driven by a 2 deg,
0.5 Hz sine of 8 periods at 80 km/h, sampled at 97 Hz with +-30 % jitter, noise 0.2 deg/s and
0.05 m/s^2 (tests/references/synthetic_log.py). The fit starts 20-25 % off (C_f 1300, C_r 700
N/deg, I_z 2000 kg m^2). Each model ``--repeat`` times: median wall time of ``fit_log`` and
its model evaluations (the Jacobian's included).

    python -m benchmarks.bench_fit [--repeat 3] [--models theory,one_body,three_block]
"""
from __future__ import annotations

import argparse
import pathlib
import statistics
import tempfile
import time

import exu_bicycle
from exu_bicycle.export.log_file import read_log
from exu_bicycle.fit.estimate import fit_log
from tests.references.synthetic_log import clean_log, logger_times, noisy, write_log

ROOT = pathlib.Path(__file__).resolve().parents[1]
GUESS = {"tyres.cornering_stiffness_front_N_per_deg": 1300.0,
         "tyres.cornering_stiffness_rear_N_per_deg": 700.0, "vehicle.yaw_inertia": 2000.0}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--models", default="theory,one_body,three_block")
    args = parser.parse_args()
    car = exu_bicycle.load_scenario(ROOT / "scenarios" / "sine.toml").updated(
        {"steer.cycles": 8, "steer.angle_deg": 2.0, "simulation.end_time": 20.0})
    with tempfile.TemporaryDirectory() as folder:
        folder = pathlib.Path(folder)
        log = read_log(write_log(folder / "log.csv",
                                 noisy(clean_log(car, logger_times(20.0, seed=0)), 0)))
        for name in args.models.split(","):
            model = "theory" if name == "theory" else "multibody"
            base = car.updated({**GUESS, "simulation.formulation":
                                "three_block" if name == "theory" else name})
            walls, fit = [], None
            for _ in range(args.repeat):
                start = time.perf_counter()
                fit = fit_log(base, log, model=model, folder=folder)
                walls.append(time.perf_counter() - start)
            values = ", ".join(f"{v:.5g} +- {h:.2g}" for v, h in zip(fit.values, fit.half_widths))
            print(f"{name:12s} {log.time.size} samples: wall {statistics.median(walls):.2f} s, "
                  f"{fit.evaluations} evaluations; {values}")


if __name__ == "__main__":
    main()
