"""Shared fixtures: the study's scenario files, the project root, a solver made to fail."""
import importlib
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"

#: the study's three CoG positions: file stem -> a [m]
STUDY = {"critical": 1.15, "under": 0.89, "over": 1.27}


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(params=sorted(STUDY))
def study_file(request):
    """Each of the study's scenario files."""
    return SCENARIOS / f"{request.param}.toml"


@pytest.fixture
def failing_solver(monkeypatch):
    """Make the real solver fail at the steer: two Newton iterations, no step halving.

    Wraps ``exu_bicycle.simulate``'s model builder for the test's duration (the package
    exports the function ``simulate``, so the module is fetched with importlib); runs of the
    study's drive scenarios then stop at t = 2.01 s with the history to 2.00 s.
    """
    simulate_module = importlib.import_module("exu_bicycle.simulate")
    build = simulate_module.build_model

    def build_failing(scenario):
        model = build(scenario)
        model.settings.timeIntegration.adaptiveStep = False
        model.settings.timeIntegration.newton.maxIterations = 2
        return model

    monkeypatch.setattr(simulate_module, "build_model", build_failing)
