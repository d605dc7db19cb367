"""Step-size accuracy of the multibody solve against the independent ODE (README, "How it
is checked"): the max yaw-rate error [deg/s] on the output grid (output_step 0.01 s) for
the study's three cars at fixed solver steps h = 0.01, 0.005, 0.002 s (``max_solver_step``,
``step_schedule = "fixed"``), and
the observed order log(e1 / e2) / log(h1 / h2) between neighbouring steps.

The reference is ``tests/references/bicycle_ode.py`` (DOP853, rtol = atol = 1e-10, the steer ramp as
its own segment).

    python -m benchmarks.step_size_accuracy [--steps 0.01 0.005 0.002] [SCENARIO.toml ...]
"""
from __future__ import annotations

import argparse
import math
import pathlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
import exu_bicycle
from tests.references.bicycle_ode import solve_reference

STEPS_S = (0.01, 0.005, 0.002)
STUDY = ("critical", "under", "over")


def yaw_rate_errors(scenario, steps=STEPS_S) -> dict[float, tuple[float, float]]:
    """Solver step [s] -> (max |yaw rate - ODE| [deg/s], time of the max [s])."""
    reference = solve_reference(scenario)["yaw_rate_deg_s"]
    errors = {}
    for h in steps:
        result = exu_bicycle.simulate(scenario.updated({"simulation.max_solver_step": h,
                                                        "simulation.step_schedule": "fixed"}))
        error = np.abs(result["yaw_rate_deg_s"] - reference)
        errors[h] = (float(error.max()), float(result.time[error.argmax()]))
    return errors


def observed_orders(errors: dict[float, tuple[float, float]]) -> list[float]:
    """log(e1 / e2) / log(h1 / h2) between neighbouring steps."""
    steps = sorted(errors, reverse=True)
    return [math.log(errors[h1][0] / errors[h2][0]) / math.log(h1 / h2)
            for h1, h2 in zip(steps[:-1], steps[1:])]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=pathlib.Path,
                        default=[ROOT / "scenarios" / f"{name}.toml" for name in STUDY])
    parser.add_argument("--steps", nargs="+", type=float, default=list(STEPS_S))
    args = parser.parse_args(argv)
    steps = sorted(args.steps, reverse=True)
    print("max |yaw rate - ODE| [deg/s] at solver step h (output_step 0.01 s); time of the max [s]; "
          "observed order between neighbouring h")
    print(f"{'scenario':9s} " + " ".join(f"{'h=' + format(h, 'g'):>16s}" for h in steps) + "   order")
    for path in args.scenarios:
        scenario = exu_bicycle.load_scenario(path)
        errors = yaw_rate_errors(scenario, steps)
        cells = " ".join(f"{errors[h][0]:9.5f} ({errors[h][1]:4.2f})" for h in steps)
        orders = ", ".join(f"{p:.2f}" for p in observed_orders(errors))
        print(f"{scenario.name:9s} {cells}   {orders}")


if __name__ == "__main__":
    main()
