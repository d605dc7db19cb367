"""Instruction counts (valgrind's callgrind) of one run: the scheduled and the fixed-step
multibody car against the scipy RK45 peer, a measure that does not depend on how busy or slow
the machine is (seconds do: a VM that runs Python 3x slower one afternoon moves the time ratio).

Each case runs under ``valgrind --tool=callgrind`` twice, with 1 and with 1 + N runs after a
warm-up run (imports, caches); the difference over N is the instructions of one run:
``exu_bicycle.simulate`` (build, schedule, solve, output grid) or the peer's ``solve_ivp``
(RK45, rtol 1e-6, atol 1e-8, ``t_eval`` on the output grid). Instructions are not seconds: the
interpreter's instructions and Exudyn's C++ do not run at the same rate (see the README's
performance page for both). Needs valgrind (on this machine's image); ~1 min a case.

    python -m benchmarks.bench_instructions [--car critical] [--runs 5]
    python -m benchmarks.bench_instructions --phases [--car critical]
    python -m benchmarks.bench_instructions --phases --car critical --formulation one_body

``--phases``: one process under callgrind, one run after the warm-up, cut into parts at marker
calls (``os.getppid``, ``--dump-before=getppid``): the schedule alone, the model's build (the
schedule included), the solve, the post-processing (the output grid, columns, spin and force
records: ``simulate``'s own steps), the RK45 peer, and ``simulate`` end to end.

``--formulation one_body``: the car's run in that ``simulation.formulation`` (the one-body,
explicit model) instead of the default three-block model; the peer is the same.
"""
from __future__ import annotations

import argparse
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _scenario(car: str, formulation: str):
    import exu_bicycle
    scenario = exu_bicycle.load_scenario(ROOT / "scenarios" / f"{car}.toml")
    return scenario.updated({"simulation.formulation": formulation})


def one_case(what: str, car: str, runs: int, formulation: str = "three_block") -> None:
    """The process valgrind measures: a warm-up run, then ``runs`` runs of ``what``."""
    sys.path.insert(0, str(ROOT))
    import exu_bicycle
    from tests.references.bicycle_ode import solve_reference
    scenario = _scenario(car, formulation)
    if what == "fixed":
        scenario = scenario.updated({"simulation.step_schedule": "fixed",
                                     "simulation.max_solver_step": 0.01})

    def once():
        if what == "rk45":
            solve_reference(scenario, method="RK45", rtol=1e-6, atol=1e-8, break_points=False)
        else:
            exu_bicycle.simulate(scenario)
    for _ in range(runs + 1):
        once()


PHASES = ("schedule", "build", "solve", "post", "rk45", "simulate")


def phase_case(car: str, formulation: str = "three_block") -> None:
    """The process ``--phases`` measures: a warm-up, then each phase between two markers."""
    import importlib
    import os
    sys.path.insert(0, str(ROOT))
    import exu_bicycle
    from exu_bicycle import model, schedule
    from tests.references.bicycle_ode import solve_reference
    simulate = importlib.import_module("exu_bicycle.simulate")
    scenario = _scenario(car, formulation)

    def peer():
        solve_reference(scenario, method="RK45", rtol=1e-6, atol=1e-8, break_points=False)
    exu_bicycle.simulate(scenario)
    peer()
    os.getppid()
    schedule.response_bounds(scenario, schedule.time_scales(scenario))
    schedule.step_schedule(scenario)
    os.getppid()
    built = model.build_model(scenario)
    os.getppid()
    histories, info = model.solve(built)
    os.getppid()
    simulate._result(scenario, histories, {**info, "solver_failure": None})
    os.getppid()
    peer()
    os.getppid()
    exu_bicycle.simulate(scenario)
    os.getppid()
    print(f"steps {info['solver_steps']} segments {info['segments']} newton {info['newton_iterations']} "
          f"jacobians {info['jacobian_updates']}")


def phases(car: str, folder: pathlib.Path, formulation: str = "three_block") -> dict:
    out = folder / "phases.out"
    done = subprocess.run(["valgrind", "--tool=callgrind", "--dump-before=getppid",
                           f"--callgrind-out-file={out}", sys.executable, "-m",
                           "benchmarks.bench_instructions", "--case", "phases", "--car", car,
                           "--formulation", formulation],
                          cwd=ROOT, check=True, capture_output=True, text=True)
    parts = sorted(folder.glob("phases.out.*"), key=lambda f: int(f.suffix[1:]))
    counts = [int(re.search(r"^(?:summary|totals): (\d+)", f.read_text(), re.M).group(1)) for f in parts]
    return dict(zip(PHASES, counts[1:1 + len(PHASES)])), done.stdout.strip()


def instructions(what: str, car: str, runs: int, folder: pathlib.Path,
                 formulation: str = "three_block") -> int:
    out = folder / f"{what}.{runs}.out"
    subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable,
                    "-m", "benchmarks.bench_instructions", "--case", what, "--car", car,
                    "--runs", str(runs), "--formulation", formulation],
                   cwd=ROOT, check=True, capture_output=True)
    return int(re.search(r"^summary: (\d+)", out.read_text(), re.M).group(1))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--car", default="critical")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--phases", action="store_true",
                        help="instructions of each phase of one run (module docstring)")
    parser.add_argument("--formulation", default="three_block", choices=("three_block", "one_body"),
                        help="the model's simulation.formulation (module docstring)")
    parser.add_argument("--case", choices=("manoeuvre", "fixed", "rk45", "phases"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.case == "phases":
        return phase_case(args.car, args.formulation)
    if args.case:
        return one_case(args.case, args.car, args.runs, args.formulation)
    if shutil.which("valgrind") is None:
        sys.exit("bench_instructions: valgrind is not on the PATH")
    if args.phases:
        with tempfile.TemporaryDirectory() as folder:
            counts, solver = phases(args.car, pathlib.Path(folder), args.formulation)
        print(f"# {args.car} ({args.formulation}): instructions of each phase of one run "
              f"(callgrind, after a warm-up); {solver}")
        for name, count in counts.items():
            print(f"{name:9s} {count / 1e6:7.2f} M")
        run = counts["build"] + counts["solve"] + counts["post"]
        print(f"build + solve + post {run / 1e6:.2f} M, ratio to RK45 {run / counts['rk45']:.2f}; "
              f"simulate / RK45 {counts['simulate'] / counts['rk45']:.2f}")
        return None
    per_run = {}
    with tempfile.TemporaryDirectory() as folder:
        for what in ("manoeuvre", "fixed", "rk45"):
            counts = [instructions(what, args.car, n, pathlib.Path(folder), args.formulation)
                      for n in (0, args.runs)]
            per_run[what] = (counts[1] - counts[0]) / args.runs
    print(f"# {args.car} ({args.formulation}): instructions of one run "
          f"(callgrind, {args.runs} runs after a warm-up)")
    for what, count in per_run.items():
        print(f"{what:10s} {count / 1e6:7.1f} M  ratio to RK45 {count / per_run['rk45']:.2f}")


if __name__ == "__main__":
    main()
