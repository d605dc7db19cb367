"""Shared fixtures: the study's scenario files and the project root."""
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
