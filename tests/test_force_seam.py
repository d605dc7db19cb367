"""The seam for the axle force law (exu_bicycle.model.forces): the Exudyn builder runs the law
the seam gives it and knows no tyre model itself.

Reference: the independent ODE of tests/references/bicycle_ode.py (scipy, its own linear-tyre
forces) for the car whose tyres are the law's, against the multibody run of a car whose
scenario says other tyres while the seam hands the builder that law.
"""
import ast
import math

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle.model import build, forces
from tests.conftest import ROOT, SCENARIOS
from tests.references.bicycle_ode import solve_reference

ODE_TOLERANCE_DEG_S = 0.05
"""The bar on the yaw rate against the independent ODE for cars other than the study's
(test_multibody_vs_references; the step schedule here is planned for the file's tyres, not the
law's: measured 0.019 deg/s, 0.024 at the fixed step)."""


def _linear_law(axle: str, stiffness: float) -> forces.AxleLaw:
    """F_y = -C α, α = atan2(v_y, |v_x|), written here (not the package's tyre functions)."""
    def lateral(longitudinal_velocity, lateral_velocity, ops):
        return -stiffness * ops.atan2(lateral_velocity, ops.abs(longitudinal_velocity))
    return forces.AxleLaw(axle=axle, lateral=lateral)


@pytest.mark.parametrize("user_functions", ["symbolic", "python"])
def test_the_builder_runs_the_law_the_seam_gives(monkeypatch, user_functions):
    stiffer = {"tyres.cornering_stiffness_front_N_per_deg": 1600.0,
               "tyres.cornering_stiffness_rear_N_per_deg": 1400.0}
    said = exu_bicycle.load_scenario(SCENARIOS / "critical.toml",
                                     {"simulation.user_functions": user_functions})
    meant = said.updated(stiffer)
    per_rad = {axle: value / math.radians(1.0) for axle, value in
               zip(("front", "rear"), stiffer.values())}
    laws = {axle: _linear_law(axle, per_rad[axle]) for axle in ("front", "rear")}
    monkeypatch.setattr(build, "axle_laws", lambda scenario: laws)  # where the builder asks
    run = exu_bicycle.simulate(said)["yaw_rate_deg_s"]
    reference = solve_reference(meant)["yaw_rate_deg_s"]
    other = solve_reference(said)["yaw_rate_deg_s"]
    assert np.abs(run - reference).max() < ODE_TOLERANCE_DEG_S
    assert np.abs(run - other).max() > 100 * ODE_TOLERANCE_DEG_S  # the law, not the file's tyres


def test_a_law_with_states_gets_a_lag_rotor_from_the_builder(monkeypatch):
    """A law with one state (the lagged slip angle) is built with one lag rotor per axle (a
    body and its pin, model/lag.py) and its rotor sensors; nothing else changes."""
    plain = build.build_model(exu_bicycle.Scenario())
    law = forces.AxleLaw(axle="front", lateral=lambda vx, vy, ops: 0.0 * vy, states=1,
                         force=lambda alpha, ops: -5e4 * alpha, relaxation_length=0.4)
    monkeypatch.setattr(build, "axle_laws", lambda scenario: {
        "front": law, "rear": forces.AxleLaw(**{**law.__dict__, "axle": "rear"})})
    model = build.build_model(exu_bicycle.Scenario())
    objects = model.mbs.systemData.NumberOfObjects()
    assert objects == plain.mbs.systemData.NumberOfObjects() + 4
    assert {"lag_front", "lag_rear"} <= set(model.parts)
    assert {"lag_front_rotation", "lag_rear_angular_velocity"} <= set(model.sensors)


def test_the_builder_knows_no_tyre_model():
    """build.py names neither the tyre physics nor the tyre model: the law comes from forces."""
    tree = ast.parse((ROOT / "exu_bicycle" / "model" / "build.py").read_text(encoding="utf-8"))
    imported = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    attributes = {node.attr for node in ast.walk(tree) if isinstance(node, ast.Attribute)}
    assert not any(module and "tyres" in module for module in imported)
    assert "tyres" not in attributes  # no scenario.tyres: which tyre it is, the builder never reads
