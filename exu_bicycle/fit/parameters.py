"""The parameters of a fit: scenario keys, their starting values and bounds, in file units.

Any numeric key of the scenario may be fitted (``vehicle.yaw_inertia``,
``tyres.relaxation_length_front``, ``vehicle.cog_to_front_axle``, ...). The start is the base
scenario's value; the bounds are [start / :data:`SPAN`, start · :data:`SPAN`] (for a
positive start), narrowed to what the key allows. The optimiser works on the scaled value
x = value / start, so that every parameter is of order 1.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..errors import OptionError
from ..parameters import Scenario

DEFAULT_KEYS = ("tyres.cornering_stiffness_front_N_per_deg",
                "tyres.cornering_stiffness_rear_N_per_deg", "vehicle.yaw_inertia")
"""C_f, C_r and I_z: what a logged step or sine identifies."""

SHORT_NAMES = {"C_f": DEFAULT_KEYS[0], "C_r": DEFAULT_KEYS[1], "I_z": DEFAULT_KEYS[2]}
"""Names the command line also accepts for the default keys."""

SPAN = 10.0
"""The bounds' factor either side of the start."""


@dataclass(frozen=True)
class FitParameter:
    """One fitted key: its start and bounds in file units (``unit``)."""

    key: str
    start: float
    lower: float
    upper: float
    unit: str


def _key(scenario: Scenario, dotted: str):
    table, _, name = dotted.partition(".")
    part = getattr(scenario, table, None) if table in Scenario.tables() else None
    for key in getattr(part, "KEYS", ()):
        if key.name == name:
            return key, part.file_values()[name]
    raise OptionError("not a key of the scenario (table.key, e.g. vehicle.yaw_inertia)",
                      key="--params", value=dotted)


def fit_parameters(scenario: Scenario, keys=DEFAULT_KEYS) -> list[FitParameter]:
    """The :class:`FitParameter` of each key (a :data:`SHORT_NAMES` name or ``table.key``);
    OptionError (exit 2) for a key that is not numeric, is given twice or has no usable start."""
    out = []
    for name in keys:
        dotted = SHORT_NAMES.get(name.strip(), name.strip())
        key, value = _key(scenario, dotted)
        if key.choices is not None or isinstance(value, bool) or not isinstance(value, (int, float)):
            raise OptionError("not a numeric key", key="--params", value=dotted)
        if any(p.key == dotted for p in out):
            raise OptionError("given twice", key="--params", value=dotted)
        if value <= 0.0:
            raise OptionError(f"the base scenario's value {value:g} is not positive: the fit "
                              "scales by it (set a positive start with --set)", key="--params",
                              value=dotted)
        lower, upper = value / SPAN, value * SPAN
        if key.minimum is not None:
            lower = max(lower, key.minimum * (1.0 + 1e-9) if key.open_minimum else key.minimum)
        if key.maximum is not None:
            upper = min(upper, key.maximum * (1.0 - 1e-9) if key.open_maximum else key.maximum)
        out.append(FitParameter(dotted, float(value), float(lower), float(upper), key.unit))
    return out


def with_values(scenario: Scenario, parameters, values) -> Scenario:
    """The scenario with each parameter's key set to its value (file units), validated."""
    return scenario.updated({p.key: float(v) for p, v in zip(parameters, values)})


__all__ = ["DEFAULT_KEYS", "FitParameter", "SHORT_NAMES", "fit_parameters", "with_values"]
