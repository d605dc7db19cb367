"""exu_bicycle: the classic three-block multibody "bicycle" car in Exudyn.

Scenario file -> validated :class:`Scenario` -> Exudyn model -> :class:`Result` -> export.
Importing the package is light: Exudyn is imported when the first model is built, matplotlib
when the first figure is drawn, and the sweep machinery (process pools) when
:func:`sweep` or :func:`read_sweep` is first used (PEP 562 module ``__getattr__``).

>>> import exu_bicycle
>>> car = exu_bicycle.Scenario(name="critical").updated({"vehicle.cog_to_front_axle": 1.15})
>>> result = exu_bicycle.simulate(car)
>>> round(result.summary()["steady_yaw_rate_deg_s"], 1)
62.5
>>> scenario = exu_bicycle.load_scenario("scenarios/critical.toml")   # doctest: +SKIP
>>> result.to_csv("output/critical.csv")                              # doctest: +SKIP
"""
from . import program as _program

_program.install_early()  # the exu-bicycle process only: a signal while it starts is one line
from ._version import __version__  # noqa: E402
from .errors import InputError, ScenarioError
from .export.adams import read_adams
from .export.tables import read_csv
from .manoeuvres import Manoeuvre, Steer
from .parameters import Scenario, Simulation, Speed, Tyres, Vehicle
from .result import COLUMNS, Result
from .scenario import load_scenario
from .simulate import simulate

__all__ = ["COLUMNS", "InputError", "Manoeuvre", "Result", "Scenario", "ScenarioError",
           "Simulation", "Speed", "Steer", "Tyres", "Vehicle", "__version__", "load_scenario",
           "linear_theory", "read_adams", "read_csv", "read_sweep", "simulate", "sweep"]

#: public names loaded on first use: name -> module (the sweeps bring process pools; the
#: theory of each manoeuvre, all the linear responses)
_LAZY = {"sweep": "exu_bicycle.sweeps.run", "read_sweep": "exu_bicycle.sweeps.store",
         "linear_theory": "exu_bicycle.theory.manoeuvres"}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'exu_bicycle' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_LAZY])
