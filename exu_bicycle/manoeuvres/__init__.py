"""The manoeuvres: one class per ``steer.shape`` and the registry the rest of the package asks.

======================  =================================================================
shape                   input (module)
======================  =================================================================
``step``                ADAMS STEP cubic ramp to a held angle, ISO 7401 (:mod:`.step`)
``ramp``                slowly increasing steer, ISO 4138 / FMVSS 126 (:mod:`.ramp`)
``sine``                sine of whole or half periods, ISO 7401 (:mod:`.sine`)
``pulse``               triangular pulse, ISO 7401 (:mod:`.pulse`)
``swept_sine``          constant-amplitude chirp, ISO 7401 (:mod:`.swept_sine`)
``sine_with_dwell``     FMVSS 126 / UN R140 ESC input (:mod:`.sine_with_dwell`)
``fishhook``            NHTSA fishhook: ramp, dwell, reverse, hold (:mod:`.fishhook`)
``braking_in_turn``     held steer + brake step, ISO 7975 (:mod:`.in_turn`)
``lift_off_in_turn``    held steer + lift-off, ISO 9816 (:mod:`.in_turn`)
``straight_stop``       no steer + brake step (:mod:`.straight_stop`)
``table``               steer record from a CSV file (:mod:`.table`)
``path``                closed loop: a driver follows a circle or a polyline (:mod:`.path`)
``lane_change``         closed loop: ISO 3888-1 double lane change (:mod:`.lane_change`)
======================  =================================================================

Each class is an input only (:mod:`.base`): its keys, δ(t) and breakpoints (an
:class:`OpenLoop` input) or a driver's target (a :class:`ClosedLoop` one), its reference
instant. A new manoeuvre is a subclass of one of the two passed to :func:`register`, plus its
registrations in the layers downstream, keyed by its class: its metrics
(:func:`exu_bicycle.analysis.manoeuvre_metrics.register`, required), and where the defaults do
not fit its theory (:func:`exu_bicycle.theory.manoeuvres.linear_response`), figures
(:data:`exu_bicycle.plotting.manoeuvres.FIGURES`, :data:`exu_bicycle.plotting.sweeps.PANELS`)
and sweep columns (:data:`exu_bicycle.sweeps.columns.SWEEP_COLUMNS`); docs/manoeuvres.md has
the recipe. No other module changes.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..errors import ScenarioError
from .base import ClosedLoop, Manoeuvre, OpenLoop
from .fishhook import Fishhook
from .in_turn import BrakingInTurn, LiftOffInTurn
from .lane_change import LaneChange
from .path import Path
from .pulse import Pulse
from .ramp import Ramp
from .sine import Sine
from .sine_with_dwell import SineWithDwell
from .step import Step
from .straight_stop import StraightStop
from .swept_sine import SweptSine
from .table import Table

SHAPES: dict[str, type[Manoeuvre]] = {}
"""``steer.shape`` -> its class, in registration order."""

DEFAULT_SHAPE = "step"


def register(cls: type[Manoeuvre]) -> type[Manoeuvre]:
    """Add a manoeuvre class under its ``SHAPE`` (usable as a class decorator)."""
    if not cls.SHAPE or not isinstance(cls.SHAPE, str):
        raise ValueError(f"{cls.__name__} has no SHAPE")
    SHAPES[cls.SHAPE] = cls
    return cls


def unregister(shape: str) -> None:
    """Remove a registered shape (tests add and remove their own)."""
    SHAPES.pop(shape, None)


for _cls in (Step, Ramp, Sine, Pulse, SweptSine, SineWithDwell, Table, Path, LaneChange,
             Fishhook, BrakingInTurn, LiftOffInTurn, StraightStop):
    register(_cls)


def manoeuvre_class(shape: Any) -> type[Manoeuvre]:
    """The class of a ``steer.shape``; ScenarioError naming the shapes if there is none."""
    if not isinstance(shape, str) or shape not in SHAPES:
        raise ScenarioError("expected one of " + ", ".join(f'"{s}"' for s in SHAPES),
                            key="steer.shape", value=shape)
    return SHAPES[shape]


def allowed_keys(shape: str) -> list[str]:
    """The ``[steer]`` keys of a shape, ``shape`` first."""
    return ["shape", *(key.name for key in manoeuvre_class(shape).KEYS)]


def steer_from_file_values(values: Mapping[str, Any]) -> Manoeuvre:
    """The ``[steer]`` table (file keys, file units) -> its validated manoeuvre.

    ``shape`` picks the class (default ``step``); a key the shape does not have is an error
    that names the shape and its keys.
    """
    shape = values.get("shape", DEFAULT_SHAPE)
    cls = manoeuvre_class(shape)
    allowed = allowed_keys(shape)
    for key, value in values.items():
        if key not in allowed:
            raise ScenarioError(f'not a key of steer.shape = "{shape}"; its keys: '
                                + ", ".join(allowed), key=f"steer.{key}", value=value)
    return cls.from_file_values({k: v for k, v in values.items() if k != "shape"})


class Steer:
    """The ``[steer]`` table: its ``shape`` picks the manoeuvre class that validates the rest.

    Plays the part of a key table for the scenario loader (:meth:`check_keys`,
    :meth:`from_file_values`) and the documentation (:meth:`keys`).
    """

    TABLE = "steer"

    @staticmethod
    def check_keys(values: Mapping[str, Any]) -> None:
        """Done by :func:`steer_from_file_values`, which knows the shape."""

    @staticmethod
    def from_file_values(values: Mapping[str, Any]) -> Manoeuvre:
        return steer_from_file_values(values)

    @staticmethod
    def keys() -> list[tuple[str, Any]]:
        """(shape, Key) of every registered shape, in registration order."""
        return [(shape, key) for shape, cls in SHAPES.items() for key in cls.KEYS]


__all__ = ["Steer", "DEFAULT_SHAPE", "BrakingInTurn", "ClosedLoop", "Fishhook", "LaneChange",
           "LiftOffInTurn", "Manoeuvre", "OpenLoop", "Path",
           "Pulse", "Ramp", "SHAPES", "Sine", "SineWithDwell", "Step", "StraightStop", "SweptSine", "Table",
           "allowed_keys", "manoeuvre_class", "register", "steer_from_file_values",
           "unregister"]
