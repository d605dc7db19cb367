"""The example logs of ``exu-bicycle fit`` (docs/fit.md): a "test car" driven through a sine
and a step, logged the way a data logger would log it.

    python examples/logged_runs.py [--out data/logs]

The test car is the study's default car with other stiffnesses and inertia (C_f 1200, C_r 950
N/deg, I_z 1700 kg m^2), run by the multibody model at 80 km/h: a 2 deg, 0.5 Hz sine of three
periods (10 s) and a 1.5 deg step (6 s). Each run is read at 97 Hz with +-30 % jitter on each
interval (np.interp of the 100 Hz output), and noise is added: 0.2 deg/s on the yaw rate,
0.05 m/s^2 on the lateral acceleration (an IMU's), seeds 1 and 2. The columns are a logger's:
``t`` [s], ``hand_wheel`` [deg at the steering wheel, ratio 16], ``v`` [km/h], ``gyro_z``
[deg/s], ``acc_y`` [m/s^2]; so ``fit`` reads them with ``--column`` options.
"""
import argparse
import pathlib

import numpy as np

import exu_bicycle

ROOT = pathlib.Path(__file__).resolve().parents[1]
TEST_CAR = {"tyres.cornering_stiffness_front_N_per_deg": 1200.0,
            "tyres.cornering_stiffness_rear_N_per_deg": 950.0, "vehicle.yaw_inertia": 1700.0}
RUNS = {"sine_log": ({"steer.cycles": 3, "steer.angle_deg": 2.0, "simulation.end_time": 10.0}, 1),
        "step_log": ({"steer.shape": "step", "steer.start": 1.0, "steer.duration": 0.2,
                      "steer.angle_deg": 1.5, "simulation.end_time": 6.0}, 2)}


def logged(result, seed: int) -> str:
    rng = np.random.default_rng(seed)
    end = result.time[-1]
    steps = (1.0 + rng.uniform(-0.3, 0.3, int(end * 97 * 1.5))) / 97.0
    t = np.concatenate([[0.0], np.cumsum(steps)])
    t = t[t <= end]
    read = {name: np.interp(t, result.time, result[name]) for name in result.columns}
    columns = {"t": t, "hand_wheel": read["steering_wheel_deg"], "v": read["forward_speed_m_s"] * 3.6,
               "gyro_z": read["yaw_rate_deg_s"] + rng.normal(0.0, 0.2, t.size),
               "acc_y": read["lateral_acceleration_m_s2"] + rng.normal(0.0, 0.05, t.size)}
    lines = [f"# {result.scenario.name}: exu_bicycle multibody run of a test car, read at 97 Hz "
             "with jitter, noise 0.2 deg/s and 0.05 m/s^2 (examples/logged_runs.py)",
             ",".join(columns)]
    lines += [",".join(f"{x:.6g}" for x in row) for row in zip(*columns.values())]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "data" / "logs")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    sine = exu_bicycle.load_scenario(ROOT / "scenarios" / "sine.toml")
    for name, (keys, seed) in RUNS.items():
        result = exu_bicycle.simulate(sine.updated({**TEST_CAR, **keys}).renamed(name))
        (args.out / f"{name}.csv").write_text(logged(result, seed), encoding="utf-8")
        print(f"{args.out / name}.csv")


if __name__ == "__main__":
    main()
