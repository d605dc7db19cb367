"""The NHTSA fishhook with its amplitude found first, as NHTSA's procedure does.

A is 6.5 times the steering-wheel angle that gives 0.3 g in a slowly increasing steer (the
FMVSS 126 reference angle of S7.6: 13.5 °/s at the steering wheel, A by linear regression at
0.3 g; :func:`exu_bicycle.study.fmvss126.procedure_scenarios` builds that ramp, here at the
fishhook's speed). The fishhook (:class:`exu_bicycle.manoeuvres.Fishhook`) then turns the
steering wheel at 720 °/s to A, dwells 250 ms, turns to -A, holds 3 s and returns, at a speed
held constant (NHTSA releases the throttle: see docs/manoeuvres.md).
"""
from __future__ import annotations

import math

from ..errors import ScenarioError
from ..manoeuvres.fishhook import STEERING_WHEEL_RATE_DEG_S
from ..parameters import Scenario
from .fmvss126 import START_S, procedure_scenarios, reference_angle

MULTIPLE_OF_REFERENCE = 6.5
"""NHTSA's fishhook amplitude in multiples of the 0.3 g angle."""
SPEED_KMH = 50.0 * 1.609344
"""50 mph [km/h]: the fishhook's highest entrance speed and that of its slowly increasing steer."""
SETTLE_S = 1.5
"""The run lasts 1.5 s past the return to straight ahead."""


def fishhook_scenario(scenario: Scenario, speed_kmh: float = SPEED_KMH) -> tuple[Scenario, float]:
    """(the fishhook scenario, A at the road wheels [deg]) for a car: its vehicle and tyres, the
    slowly increasing steer run at ``speed_kmh`` to find the 0.3 g angle, then the fishhook at
    6.5 times it, 720 °/s / ``vehicle.steering_ratio``, 250 ms dwell, 3 s hold, constant speed.
    """
    ramp, _ = procedure_scenarios(scenario, speed_kmh)
    reference = reference_angle(ramp)
    amplitude = MULTIPLE_OF_REFERENCE * reference
    ratio = scenario.vehicle.steering_ratio
    if amplitude > 45.0:
        raise ScenarioError(f"6.5 x the 0.3 g angle is {amplitude:.1f} deg at the road wheels, "
                            "beyond the model's 45 deg", key="vehicle.steering_ratio", value=ratio)
    fishhook = scenario.updated({"speed.mode": "constant", "speed.initial": speed_kmh / 3.6,
                                 "steer.shape": "fishhook", "steer.start": START_S,
                                 "steer.angle_deg": amplitude,
                                 "steer.rate_deg_s": STEERING_WHEEL_RATE_DEG_S / ratio,
                                 "steer.dwell": 0.25, "steer.hold": 3.0})
    end = math.ceil(fishhook.steer.input_end + SETTLE_S)
    return fishhook.updated({"simulation.end_time": end}), amplitude
