"""The file's own combined slip in the loaded multibody model (model/loaded.py: each tyre
group's slip ratio κ the rate of a coordinate of the massless node, its residual
F_x(α, κ) - d̂ held at 0; physics/file_combined_axles): what the node holds against the
tyres' roots, the output columns against the forces the model applied, the start. The runs
against the independent ODE (κ by brentq) are in tests/test_loaded_multibody.py (STEPS,
braking in a turn, the sliding car, both user-function paths)."""
import pathlib

import numpy as np

import exu_bicycle
from exu_bicycle.mathops import MATH
from exu_bicycle.model import build_model, solve
from exu_bicycle.model.forces import steer_function
from exu_bicycle.model.loaded import initial_rates, initial_states, loaded_forces
from exu_bicycle.physics import file_combined_axles
from exu_bicycle.physics.loaded_axles import car_forces, node_layout
from exu_bicycle.simulate import on_output_grid, simulate
from tests.references import combined_axle
from tests.references.pacejka_reference import coefficients

ROOT = pathlib.Path(__file__).resolve().parents[1]
VAN_FILE = ROOT / "data" / "tyres" / "mf_185_80R14.tir"


def _van(**overrides):
    return exu_bicycle.load_scenario(ROOT / "scenarios" / "van_tir.toml",
                                     {"simulation.user_functions": "python", **overrides})


def test_the_van_carries_a_slip_ratio_per_tyre_side():
    """scenarios/van_tir.toml (the file on both axles, two tyres each): the node is ã_x, ã_y
    and four slip ratios; no held pure-slip forces (no room: model/loaded.py)."""
    assert node_layout(_van()) == ("accel_x", "accel_y", "kappa_front_0", "kappa_front_1",
                                   "kappa_rear_0", "kappa_rear_1")
    assert node_layout(_van(**{"vehicle.tyres_per_axle": 1})) == (
        "accel_x", "accel_y", "kappa_front_0", "kappa_rear_0")


def test_the_node_holds_each_tyres_slip_ratio_and_the_columns_are_its_forces():
    """A 4° step on the front-driven van, fixed steps (every output sample a solver step):
    the node's slip ratios (its coordinates' rates) are the tyres' roots recomputed here on
    numpy by bisection from the body's sensors and the lagged accelerations within 2e-5
    (measured 5.5e-6 in the step's transient: the Newton iteration stops at a relative
    residual of 1e-5, a residual of 0.1 N in F_x), and the lateral-force columns (which take κ
    by that bisection) are the lateral forces at the node's κ, the forces the model applied,
    within 1e-5 of the peak (measured 6.5e-7)."""
    scenario = _van(**{"simulation.step_schedule": "fixed", "steer.angle_deg": 4.0})
    grid = on_output_grid(scenario, solve(build_model(scenario))[0])[0]
    names, rates = node_layout(scenario), grid["loaded_accelerations_t"]
    held = grid["loaded_accelerations"]
    u, v = grid["body_velocity_local"][:, 0], grid["body_velocity_local"][:, 1]
    state = (scenario, u, v, grid["body_angular_velocity"][:, 2],
             scenario.steer.steer_angle(grid["time"]), held[:, 0], held[:, 1], grid["time"])
    roots = car_forces(*state)["slip_ratios"]
    node = {axle: [rates[:, j] for j, name in enumerate(names)
                   if name.startswith(f"kappa_{axle}_")] for axle in ("front", "rear")}
    for axle in ("front", "rear"):
        for kappa, root in zip(node[axle], roots[axle]):
            assert np.abs(kappa - root).max() <= 2e-5
    assert np.abs(node["front"][0]).max() > 0.01  # the front tyres drive the turn
    applied = car_forces(*state, slip_ratios=node)
    result = simulate(scenario)
    for axle in ("front", "rear"):
        lateral = applied[axle][1]
        assert np.abs(result[f"lateral_force_{axle}_N"] - lateral).max() <= 1e-5 * np.abs(
            lateral).max()


def test_the_start_holds_the_demand_at_t0():
    """The van in drive mode (2500 N less drag 0.8 u|u| on the front axle at t = 0): the node's
    initial slip ratios (model/loaded.py initial_rates) are where each tyre gives its share, the
    reference's brentq root on its own PAC2002 F_x (tests/references/combined_axle) within
    1e-10, and the force function's slip residuals at the start are below 1e-6 N."""
    scenario = _van(**{"speed.mode": "drive", "speed.drive_force": 2500.0,
                       "speed.drag_coefficient": 0.8})
    rates, states = initial_rates(scenario), initial_states(scenario)
    names = node_layout(scenario)
    p = coefficients(VAN_FILE.read_text(encoding="latin-1"))
    demand = {"front": 2500.0 - 0.8 * scenario.speed.initial ** 2, "rear": 0.0}
    for j, name in enumerate(names):
        if name.startswith("kappa_"):
            _, axle, group = name.split("_")
            static = file_combined_axles.static_tyre_load(scenario, axle)
            ends = combined_axle.bracket(tuple(sorted(p.items())), static)
            root = combined_axle.tyre(p, 0.0, demand[axle] / 2.0, static, group == "0", ends)[2]
            assert abs(rates[j] - root) <= 1e-10, name
    assert rates[names.index("kappa_front_0")] > 0.01  # driving
    forces = loaded_forces(scenario, MATH, steer_function(scenario, MATH))
    start = forces(None, 0.0, 0, [0.0, 0.0, 0.0, *states],
                   [scenario.speed.initial, 0.0, 0.0, *rates])
    slip_residuals = [start[3 + j] for j, name in enumerate(names) if name.startswith("kappa_")]
    assert np.abs(slip_residuals).max() <= 1e-6
