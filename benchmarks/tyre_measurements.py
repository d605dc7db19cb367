"""The nonlinear-tyre figures quoted in the README ("Tyre models", "Spin-out", "How it is
checked"): ODE agreement per tyre law and step, the Magic Formula's small-steer limit, the
saturation level against mu g, spin times, and which axle passes its peak first.

    python -m benchmarks.tyre_measurements
"""
from __future__ import annotations

import pathlib

import numpy as np
from scipy.optimize import minimize_scalar

ROOT = pathlib.Path(__file__).resolve().parents[1]
import exu_bicycle
from exu_bicycle.physics.tyres import lateral_force
from tests.references.bicycle_ode import solve_reference

SCENARIOS = ROOT / "scenarios"


def load(stem, **overrides):
    return exu_bicycle.load_scenario(SCENARIOS / f"{stem}.toml",
                                     {k.replace("__", "."): v for k, v in overrides.items()})


def ode_agreement():
    print("max |yaw rate - ODE| [deg/s] (DOP853, rtol 1e-10)")
    cases = [("under", {}), ("tyre", {}), ("tyre_mf", {}), ("tyre", {"steer__angle_deg": 2.0}),
             ("tyre_mf", {"steer__angle_deg": 3.0}), ("tyre", {"speed__mode": "constant"}),
             ("tyre_mf", {"speed__mode": "constant"})]
    for stem, extra in cases:
        for h in (0.01, 0.002):
            scenario = load(stem, simulation__output_step=h, **extra)
            result, reference = exu_bicycle.simulate(scenario), solve_reference(scenario)
            error = np.abs(result["yaw_rate_deg_s"] - reference["yaw_rate_deg_s"])
            beyond = np.flatnonzero(np.abs(reference["sideslip_deg"]) > 30.0)
            ode_spin = reference["time_s"][beyond[0]] if beyond.size else None
            print(f"  {stem:8s} {str(extra):30s} h={h:<6g} {error.max():.4f} at "
                  f"{result.time[error.argmax()]:.2f} s; spin {result.info['spin_time_s']} "
                  f"(ODE {ode_spin if ode_spin is None else round(ode_spin, 6)})")


def small_steer():
    scenario = load("tyre_mf", steer__angle_deg=0.05)
    magic = exu_bicycle.simulate(scenario)["yaw_rate_deg_s"]
    linear = exu_bicycle.simulate(scenario.updated({"tyres.model": "linear"}))["yaw_rate_deg_s"]
    print(f"MF vs linear at 0.05 deg: max diff {np.abs(magic - linear).max():.3g} deg/s = "
          f"{100 * np.abs(magic - linear).max() / abs(linear[-1]):.4f} % of steady")


def saturation_and_spins():
    print("max |a_y| / (mu g), spin time [s]")
    for mu in (1.0, 0.7, 0.4):
        for steer in (5.0, 10.0):
            for a in (0.89, 1.27):
                result = exu_bicycle.simulate(load("tyre_mf", tyres__friction_coefficient=mu,
                                                   steer__angle_deg=steer,
                                                   vehicle__cog_to_front_axle=a))
                ay = np.abs(result["lateral_acceleration_m_s2"]).max()
                print(f"  mu {mu} steer {steer:4g} deg a {a}: {ay / (mu * 9.81):.4f}, "
                      f"spin {result.info['spin_time_s']}")
    print("max |sideslip| [deg] of the study's linear cars at 5 deg (not spins):")
    for stem in ("critical", "under", "over", "baseline"):
        result = exu_bicycle.simulate(load(stem))
        print(f"  {stem:8s} {np.abs(result['sideslip_deg']).max():.1f}  spun_out {result.info['spun_out']}")
    for threshold in (20.0, 30.0):
        result = exu_bicycle.simulate(load("tyre_mf", simulation__spin_sideslip_deg=threshold))
        print(f"tyre_mf spin time at {threshold:g} deg: {result.info['spin_time_s']}")


def peaks():
    for stem in ("tyre", "tyre_mf"):
        scenario = load(stem)
        result = exu_bicycle.simulate(scenario)
        for axle in ("front", "rear"):
            best = minimize_scalar(lambda x, scenario=scenario, axle=axle:
                                   lateral_force(scenario.tyres, axle, x, vehicle=scenario.vehicle),
                                   bounds=(0.0, 0.6), method="bounded")
            peak_deg = np.degrees(best.x)
            alpha = np.abs(result[f"slip_angle_{axle}_deg"])
            past = np.flatnonzero(alpha > peak_deg)
            print(f"{stem:8s} {axle:5s}: peak {-best.fun:.0f} N at {peak_deg:.2f} deg, first past it "
                  f"at {result.time[past[0]] if past.size else None} s, max slip {alpha.max():.2f} deg")
        print(f"{stem:8s} max |sideslip| {np.abs(result['sideslip_deg']).max():.1f} deg, max |a_y| "
              f"{np.abs(result['lateral_acceleration_m_s2']).max():.2f} m/s^2, yaw rate "
              f"{result['yaw_rate_deg_s'][result.time > 2.5].min():.1f} ... "
              f"{result['yaw_rate_deg_s'].max():.1f} deg/s, spin {result.info['spin_time_s']}")


if __name__ == "__main__":
    ode_agreement()
    small_steer()
    saturation_and_spins()
    peaks()
