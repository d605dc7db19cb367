"""The ``[vehicle]`` table: body, geometry and tyres per axle of the bicycle model."""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from ..errors import ScenarioError
from ..schema import KeyTable, key_field, keys_from_fields, tidy


@keys_from_fields
@dataclass(frozen=True)
class Vehicle(KeyTable):
    """Body and geometry of the bicycle model.

    Attributes
    ----------
    mass : float
        Body mass m [kg].
    yaw_inertia : float
        Yaw moment of inertia about the CoG, I_z [kg m^2].
    wheelbase : float
        l [m].
    cog_to_front_axle : float
        a, distance CoG -> front axle [m]; b = l - a.
    tyre_block_mass : float
        Mass of each tyre block [kg]; 0 reproduces the study's massless blocks.
    steering_ratio : float
        Steering-wheel angle over road-wheel angle [-]; the model steers the road wheels, the
        ratio only converts (``steering_wheel_deg``, FMVSS 126's steering-wheel amplitudes).
    width : float
        Overall body width [m]: the ISO 3888-1 lane widths and the body's rectangle.
    front_overhang, rear_overhang : float
        Front axle to front bumper, rear axle to rear bumper [m]: the body's rectangle (length
        = front_overhang + wheelbase + rear_overhang), used only for the lane change's cones.
    tyres_per_axle : float
        Tyres on each axle, a whole number 1-4 (``tyres.model = "tir"``: the axle force is
        that many of the file's tyres at their share of the static axle load, half of them
        mirrored, :func:`exu_bicycle.physics.pacejka.axle_force`; the axle models ``linear``,
        ``report`` and ``magic_formula`` describe whole axles and do not read it).
    """

    mass: float = key_field(906.0, "kg", "body mass m", minimum=0.0, open_minimum=True)
    yaw_inertia: float = key_field(1556.0, "kg m^2", "yaw inertia I_z about the CoG",
                                   minimum=0.0, open_minimum=True)
    wheelbase: float = key_field(2.54, "m", "wheelbase l", minimum=0.0, open_minimum=True)
    cog_to_front_axle: float = key_field(1.22, "m", "a, CoG to front axle (b = l - a); 0 < a < l",
                                         minimum=0.0, open_minimum=True)
    tyre_block_mass: float = key_field(0.0, "kg", "mass of each tyre block (the study: 0)",
                                       minimum=0.0)
    steering_ratio: float = key_field(
        16.0, "-", "steering-wheel angle / road-wheel angle (a typical passenger car; the study "
        "has none): the steering_wheel_deg column and FMVSS 126 amplitudes", minimum=1.0,
        maximum=50.0)
    width: float = key_field(1.6, "m", "overall body width (a small hatchback; the study has "
                             "none): ISO 3888-1 lane widths and the body rectangle", minimum=0.5,
                             maximum=3.0)
    front_overhang: float = key_field(0.8, "m", "front axle to front bumper (the body rectangle "
                                      "of the lane change)", minimum=0.0, maximum=3.0)
    rear_overhang: float = key_field(0.6, "m", "rear axle to rear bumper (the body rectangle of "
                                     "the lane change)", minimum=0.0, maximum=3.0)
    tyres_per_axle: float = key_field(
        2.0, "-", "tyres on each axle, a whole number (tyres.model = \"tir\": the axle is that "
        "many file tyres at their share of the static axle load, half mirrored)", minimum=1.0,
        maximum=4.0)
    cog_height: float = key_field(
        0.0, "m", "h, CoG height above the ground; 0 (the study's planar car): no load "
        "transfer at all, whatever the other height keys say", minimum=0.0, maximum=3.0)
    track_front: float = key_field(1.4, "m", "front track t_f (a small hatchback; the study "
                                   "has none): lateral load transfer", minimum=0.5, maximum=3.0)
    track_rear: float = key_field(1.4, "m", "rear track t_r (a small hatchback; the study has "
                                  "none): lateral load transfer", minimum=0.5, maximum=3.0)
    roll_centre_height_front: float = key_field(
        0.0, "m", "front roll-centre height h_rf (0: all lateral transfer elastic); <= h when "
        "h > 0", minimum=0.0, maximum=3.0)
    roll_centre_height_rear: float = key_field(
        0.0, "m", "rear roll-centre height h_rr (0: all lateral transfer elastic); <= h when "
        "h > 0", minimum=0.0, maximum=3.0)
    roll_stiffness_front_share: float = key_field(
        0.6, "-", "front share of the roll stiffness K_phi_f / K_phi (a front-engined car's "
        "typical 0.6; the study has none): the elastic lateral transfer", minimum=0.0,
        maximum=1.0)
    driven_axle: str = key_field(
        "body", "", "which axle carries the speed controller's force: \"body\" (the study's "
        "ACCELERATION_F: a force on the body at the CoG, no tyre carries it) or the tyres of "
        "\"front\", \"rear\" or \"all\"", choices=("body", "front", "rear", "all"))
    brake_front_share: float = key_field(
        0.7, "-", "front axle's share of a braking force (a typical passenger car's 0.7; the "
        "study has no brakes)", minimum=0.0, maximum=1.0)
    load_transfer_time_constant: float = key_field(
        0.05, "s", "tau of the first-order lag tau da'/dt + a' = a of the accelerations the "
        "wheel loads are computed from (cog_height > 0 or a driven axle): it breaks the "
        "algebraic loop loads -> forces -> accelerations; about a car's roll response time",
        minimum=0.001, maximum=1.0)

    TABLE: ClassVar[str] = "vehicle"

    def _check_together(self) -> None:
        if self.cog_to_front_axle >= self.wheelbase:
            raise ScenarioError(
                f"the CoG must lie between the axles: 0 < a < wheelbase = {self.wheelbase:g} m",
                key="vehicle.cog_to_front_axle", value=tidy(self.cog_to_front_axle))
        if self.tyres_per_axle != round(self.tyres_per_axle):
            raise ScenarioError("expected a whole number of tyres, 1 to 4",
                                key="vehicle.tyres_per_axle", value=tidy(self.tyres_per_axle))
        if self.cog_height > 0.0:
            for axle in ("front", "rear"):
                height = getattr(self, f"roll_centre_height_{axle}")
                if height > self.cog_height:
                    raise ScenarioError(
                        f"a roll centre above the CoG (h = {self.cog_height:g} m) would roll "
                        f"the body into the turn; expected at most h",
                        key=f"vehicle.roll_centre_height_{axle}", value=tidy(height))

    @property
    def tyre_count(self) -> int:
        """``tyres_per_axle`` as an int."""
        return int(self.tyres_per_axle)

    @property
    def cog_to_rear_axle(self) -> float:
        """b = l - a [m]."""
        return self.wheelbase - self.cog_to_front_axle


__all__ = ["Vehicle"]
