"""The study's CoG study as a script: move the CoG along the wheelbase and watch the yaw
response change from underdamped through critical to overdamped and, at this speed, past
the stability limit.

    python examples/cog_study.py [--out output] [--steer 5.0] [--constant-speed]

Runs the study's baseline car through ``exu_bicycle.sweep`` on all local cores, prints the
table at the study's three CoG positions and writes output/cog_study.csv and .png.
"""
import argparse
import pathlib
import sys

import exu_bicycle
from exu_bicycle.plotting import save
from exu_bicycle.plotting.sweeps import sweep_figure
from exu_bicycle.sweeps.executors import open_engine

SCENARIOS = pathlib.Path(__file__).resolve().parents[1] / "scenarios"
STUDY_CARS = {"under": 0.89, "critical": 1.15, "over": 1.27}  # a [m], the study's files


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("output"))
    parser.add_argument("--steer", type=float, default=5.0, help="steer angle [deg]")
    parser.add_argument("--constant-speed", action="store_true", help="hold 33.3 m/s")
    args = parser.parse_args()
    overrides = {"steer.angle_deg": args.steer, "name": "cog_study"}
    if args.constant_speed:
        overrides["speed.mode"] = "constant"
    car = exu_bicycle.load_scenario(SCENARIOS / "baseline.toml", overrides)
    positions = [round(0.70 + 0.01 * i, 2) for i in range(81)]  # 0.70 ... 1.50 m
    with open_engine("local") as engine:
        rows = exu_bicycle.sweep(car, {"vehicle.cog_to_front_axle": positions},
                                 executor=engine.executor, workers=engine.workers,
                                 path=args.out / "cog_study.csv", progress=sys.stderr.isatty())
    figure = sweep_figure(rows, "vehicle.cog_to_front_axle", STUDY_CARS)
    png = save(figure, args.out / "cog_study.png")
    print(f"{len(rows)} CoG positions, {engine.description}; {args.out / 'cog_study.csv'}, {png}")
    print("\n".join(table(rows)))


def cell(value, spec: str) -> str:
    """A table cell: "-" for a metric the run does not have (None or NaN: past the critical
    speed, or after a spin), yes/no for a flag, else the number formatted with ``spec``."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if value is None or value != value:
        return "-"
    return format(value, spec)


def table(rows) -> list[str]:
    """The study's three cars from the sweep rows, one line each."""
    lines = [f"{'car':9s} {'a [m]':>6s} {'zeta':>6s} {'theory r/delta':>15s} "
             f"{'multibody r/delta':>18s} {'overshoot %':>12s} spun"]
    by_a = {row["vehicle.cog_to_front_axle"]: row for row in rows}
    for name, a in STUDY_CARS.items():
        row = by_a[a]
        lines.append(f"{name:9s} {a:6.2f} {cell(row['zeta'], '.3f'):>6s} "
                     f"{cell(row['theory_yaw_gain_1_s'], '.3f'):>15s} "
                     f"{cell(row['yaw_gain_1_s'], '.3f'):>18s} "
                     f"{cell(row['overshoot_percent'], '.2f'):>12s} {cell(row['spun_out'], '')}")
    return lines


if __name__ == "__main__":
    try:
        main()
    except exu_bicycle.InputError as error:  # e.g. --out holds another sweep's cog_study.csv
        sys.exit(f"cog_study: error: {error}")
