"""The ``[speed]`` table: how the car's forward speed is driven or held (the laws:
:mod:`exu_bicycle.physics.speed_control`)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from ..errors import ScenarioError
from ..schema import KeyTable, key_field, keys_from_fields, not_a_key, tidy
from .speed_table import FileKey, read_speed_table


@keys_from_fields
@dataclass(frozen=True)
class Speed(KeyTable):
    """Longitudinal speed control.

    Attributes
    ----------
    mode : str
        ``"drive"``: body-fixed force drive_force - drag_coefficient*u*|u| (the study's
        ACCELERATION_F and RETARDING_F); ``"constant"``: a controller holds u at ``initial``;
        ``"ramp"``: the same controller makes u follow a ramp from ``initial`` at
        ``ramp_rate`` from ``ramp_start`` up to ``ramp_end_speed``, then holds it
        (:func:`exu_bicycle.physics.speed_control.reference_speed`); ``"brake"``: the same
        controller holds ``initial`` until ``brake_start``, then makes u fall at
        ``deceleration`` down to ``brake_end_speed`` and holds that; ``"lift_off"``: the
        controller holds ``initial`` until ``lift_off_time``, then no drive force: the car
        coasts against ``coast_force + coast_drag_coefficient*u*|u|`` (and its tyres).
        ``"table"``: the same controller follows the speed of a table (``file``:
        :mod:`.speed_table`).
    initial : float
        Forward speed at t = 0 [m/s].
    drive_force : float
        Constant drive force [N].
    drag_coefficient : float
        Drag force per speed squared [N s^2/m^2].
    ramp_rate : float
        du/dt of the ramp [m/s^2] (mode ramp).
    ramp_start : float
        Time the ramp begins [s] (mode ramp).
    ramp_end_speed : float
        Speed at which the ramp stops and is held [m/s] (mode ramp); above ``initial``.
    brake_start : float
        Time the brake step begins [s] (mode brake).
    deceleration : float
        Target deceleration -du/dt of the brake step [m/s^2] (mode brake), > 0.
    brake_end_speed : float
        Speed at which the braking stops and is held [m/s] (mode brake); below ``initial``.
    lift_off_time : float
        Time the drive force is cut [s] (mode lift_off).
    coast_force : float
        Constant retarding force after lift-off [N] (engine braking and rolling resistance).
    coast_drag_coefficient : float
        Aerodynamic drag per speed squared after lift-off [N s^2/m^2].
    file : str
        The speed table (mode table), absolute or relative to the scenario file.
    times, speeds : tuple of float
        Its rows [s, m/s], read from the file (mode table).
    """

    mode: str = key_field("drive", "", "speed control", choices=("drive", "constant", "ramp",
                                                                 "brake", "lift_off", "table"))
    initial: float = key_field(33.3, "m/s", "forward speed at t = 0 (slip angles and the linear "
                               "theory divide by it)", minimum=1.0, maximum=150.0)
    drive_force: float = key_field(60000.0, "N", "drive force (mode drive)", minimum=0.0)
    drag_coefficient: float = key_field(53.0, "N s^2/m^2",
                                        "drag = coefficient * u * abs(u) (mode drive)",
                                        minimum=0.0)
    ramp_rate: float = key_field(0.5, "m/s^2", "du/dt of the speed ramp (mode ramp)",
                                 minimum=0.0, open_minimum=True, maximum=10.0)
    ramp_start: float = key_field(0.0, "s", "time the speed ramp begins (mode ramp)",
                                  minimum=0.0)
    ramp_end_speed: float = key_field(40.0, "m/s", "speed at which the ramp stops and is held "
                                      "(mode ramp); > speed.initial", minimum=1.0, maximum=150.0)
    brake_start: float = key_field(3.0, "s", "time the brake step begins (mode brake)",
                                   minimum=0.0)
    deceleration: float = key_field(4.0, "m/s^2", "target deceleration of the brake step "
                                    "(mode brake); at most friction_coefficient * g is "
                                    "transmitted", minimum=0.0, open_minimum=True, maximum=15.0)
    brake_end_speed: float = key_field(1.0, "m/s", "speed at which the braking ends and is "
                                       "held (mode brake; the slip angles divide by u, so not "
                                       "0); < speed.initial", minimum=0.5, maximum=150.0)
    lift_off_time: float = key_field(3.0, "s", "time the drive force is cut (mode lift_off)",
                                     minimum=0.0)
    coast_force: float = key_field(400.0, "N", "retarding force after lift-off: engine "
                                   "braking and rolling resistance (mode lift_off)",
                                   minimum=0.0, maximum=100000.0)
    coast_drag_coefficient: float = key_field(0.4, "N s^2/m^2", "aerodynamic drag = "
                                              "coefficient * u * abs(u) after lift-off (mode "
                                              "lift_off; 0.4: 1/2 rho c_d A of a small car)",
                                              minimum=0.0, maximum=1000.0)
    file: str = key_field("", "", "CSV of time_s, speed_m_s the controller follows (mode table; "
                          "relative to the scenario file)", choices=(), kind=FileKey)
    times: tuple = not_a_key((), compare=False, repr=False)
    speeds: tuple = not_a_key((), compare=False, repr=False)

    TABLE: ClassVar[str] = "speed"

    def _check_together(self) -> None:
        if self.mode == "ramp" and self.ramp_end_speed <= self.initial:
            raise ScenarioError(f"the speed ramp must rise: ramp_end_speed > speed.initial = "
                                f"{self.initial:g} m/s", key="speed.ramp_end_speed",
                                value=tidy(self.ramp_end_speed))
        if self.mode == "brake" and self.brake_end_speed >= self.initial:
            raise ScenarioError(f"the brake step must slow the car: brake_end_speed < "
                                f"speed.initial = {self.initial:g} m/s",
                                key="speed.brake_end_speed", value=tidy(self.brake_end_speed))
        if self.mode == "table" and not self.times:
            times, speeds = read_speed_table(self.file)
            object.__setattr__(self, "times", times)
            object.__setattr__(self, "speeds", speeds)

    @property
    def brake_end(self) -> float:
        """Time the brake step reaches ``brake_end_speed`` [s] (mode brake)."""
        return self.brake_start + (self.initial - self.brake_end_speed) / self.deceleration

    def file_values(self) -> dict[str, Any]:
        """The table as file keys, ``file`` only when set (mode table): the scenario written into
        every result's metadata stays what it was before the speed table existed."""
        values = super().file_values()
        if not values["file"]:
            del values["file"]
        return values

    @property
    def ramp_end(self) -> float:
        """Time the ramp reaches ``ramp_end_speed`` [s] (mode ramp)."""
        return self.ramp_start + (self.ramp_end_speed - self.initial) / self.ramp_rate
