"""The closed-loop steer in the model: whether a scenario has one (:func:`closed_loop`), the
driver's command as the user functions read it (:class:`DriverCommand`) and the pre-step
function that runs the driver once per solver step (:func:`driver_pre_step`)."""
from __future__ import annotations

import math

from ..manoeuvres import ClosedLoop
from ..mathops import MATH, NUMPY
from ..parameters import Scenario
from ..physics.driver import DriverMemory, steer_command
from .engine import exu


def closed_loop(scenario: Scenario) -> bool:
    """Whether the scenario's steer is a driver's, decided during the run (a path to follow),
    rather than an open-loop input δ(t): the model's one test of it."""
    return isinstance(scenario.steer, ClosedLoop)


class DriverCommand:
    """The driver's steer command as the user functions read it: an Exudyn symbolic variable
    (``exu.symbolic.variables``, read by the recorded C++ functions) or, for plain-Python user
    functions, a float attribute; :meth:`set` writes it once per step.

    Exudyn's variables are global to the process, so every model shares one: each model's
    pre-step function sets it before every step of its own solve, and one process solves one
    model at a time (a sweep of 1000 points adds no variables)."""

    NAME = "exu_bicycle_driver_steer"

    def __init__(self, symbolic: bool):
        self.value = 0.0
        self.symbolic = symbolic
        if symbolic:
            self.name = self.NAME
            variables = exu.symbolic.variables
            if variables.Exists(self.name):
                variables.Set(self.name, 0.0)
            else:
                variables.Add(self.name, 0.0)

    def read(self, ops):
        """The command inside a user function: the symbolic variable in a recorded (symbolic)
        one, the float in a Python one (``ops`` MATH or NUMPY: also the Python item of a
        symbolic model, :func:`exu_bicycle.model.loaded.symbolic_fits`)."""
        if self.symbolic and ops is not MATH and ops is not NUMPY:
            return exu.symbolic.variables.Get(self.name)
        return self.value

    def set(self, value: float) -> None:
        self.value = value
        if self.symbolic:
            exu.symbolic.variables.Set(self.name, value)


def driver_pre_step(mbs, scenario: Scenario, body: int, command: DriverCommand):
    """The pre-step user function that runs the driver
    (:func:`exu_bicycle.physics.driver.steer_command`) once per solver step from the body's
    state at the step's start and sets ``command``; set on ``mbs`` and returned (keep it
    alive with the model). Its ``reset()`` puts the driver back to the start."""
    node = mbs.GetObject(body)["nodeNumber"]
    coordinates = []  # the body's first ODE2 coordinate, known once the model is assembled
    driver, wheelbase = scenario.driver, scenario.vehicle.wheelbase
    path = scenario.steer.reference_path(scenario)
    data = mbs.systemData
    memory = [DriverMemory()]
    start_of_step = exu.ConfigurationType.StartOfStep

    def pre_step(mbs, t):  # t: the step's end; the state: its start
        step = t - data.GetTime(start_of_step)  # the solver step (shorter if it was halved)
        if not coordinates:
            coordinates.append(mbs.GetNodeODE2Index(node))
        index = coordinates[0]
        q = data.GetODE2Coordinates()
        v = data.GetODE2Coordinates_t()
        x, y, psi = q[index], q[index + 1], q[index + 2]
        vx, vy = v[index], v[index + 1]
        u = math.cos(psi) * vx + math.sin(psi) * vy
        delta, memory[0] = steer_command(driver, wheelbase, path, x, y, psi, u, memory[0], step)
        command.set(delta)
        return True

    def reset():
        """Back to the start: the car straight, the driver's memory empty (before each solve:
        the variable is shared, and a model may be solved twice, see
        :func:`exu_bicycle.model.run.solve`)."""
        memory[0] = DriverMemory()
        command.set(0.0)

    pre_step.reset = reset
    mbs.SetPreStepUserFunction(pre_step)
    return pre_step
