"""exu_bicycle: the classic three-block multibody "bicycle" car in Exudyn.

Scenario file -> validated :class:`Scenario` -> Exudyn model -> :class:`Result` -> export.

>>> import exu_bicycle
>>> scenario = exu_bicycle.load_scenario("scenarios/critical.toml")   # doctest: +SKIP
>>> result = exu_bicycle.simulate(scenario)                           # doctest: +SKIP
>>> result.to_csv("output/critical.csv")                              # doctest: +SKIP
"""
from ._version import __version__
from .errors import InputError
from .export.adams import read_adams
from .export.tables import read_csv
from .parameters import Manoeuvre, Scenario, ScenarioError, Simulation, Speed, Steer, Tyres, Vehicle
from .result import COLUMNS, Result
from .scenario import load_scenario
from .simulate import simulate
from .sweeps.run import sweep
from .sweeps.store import read_sweep

__all__ = ["COLUMNS", "InputError", "Manoeuvre", "Result", "Scenario", "ScenarioError", "Simulation", "Speed", "Steer",
           "Tyres", "Vehicle", "load_scenario", "read_adams", "read_csv", "read_sweep", "simulate",
           "sweep",
           "__version__"]
