"""The Exudyn model of the three-block bicycle, one concern a module:

- :mod:`.engine`: Exudyn, imported once (the fast module unless someone chose);
- :mod:`.build`: the bodies, joints, markers, loads and sensors (:func:`build_model`); with
  :mod:`.one_body` (``simulation.formulation = "one_body"``: one rigid body, explicit RK4) the
  only modules that create Exudyn items;
- :mod:`.forces`: the user functions and the seam for the axle force law (:func:`.forces.axle_law`,
  the one place the tyre model × axle × transient is chosen);
- :mod:`.driver`: the closed-loop steer (:func:`.driver.closed_loop`; the driver's pre-step
  function);
- :mod:`.graphics`: the parts' Exudyn graphics; :mod:`.solution`: Exudyn's solution file and
  its replay;
- :mod:`.settings`: solver settings and the sensors' write period; :mod:`.info`: the solver info;
- :mod:`.fixed`, :mod:`.scheduled`: the fixed-step and the scheduled solve, :mod:`.run`:
  :func:`solve`, which picks one;
- :mod:`.linear`: Exudyn's linearisation (:func:`linearise`).
"""
from . import engine  # noqa: F401  (first: Exudyn's module is chosen before anything loads it)
from .build import KINEMATICS, SENSORS, Model, build_model
from .linear import Linearisation, linearise
from .run import solve
from .solution import replay_solution, write_solution_file

__all__ = ["KINEMATICS", "Linearisation", "Model", "SENSORS", "build_model", "linearise",
           "replay_solution", "solve", "write_solution_file"]
