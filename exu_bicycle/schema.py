"""The scenario schema: keys, their units and limits, and validation driven by them.

Every field of a scenario dataclass is described once by a :class:`Key`: its name in the
scenario file, its unit there, the factor to SI, its default and the values it accepts.
Validation (:class:`KeyTable`), the loader's unknown-key check and the documentation's key
tables all read these descriptions, so a key cannot be documented one way and checked
another. A table may write each Key on its field (:func:`key_field`) and have
:func:`keys_from_fields` collect them into ``KEYS``, so the default too is written once; a field
a file does not set (data read from a file, a value fixed by the table) says so with
:func:`not_a_key`.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, is_dataclass, replace
from typing import Any, ClassVar

from .errors import ScenarioError

DEG = math.pi / 180.0
"""One degree in radians."""

GRAVITY = 9.81
"""Gravitational acceleration g [m/s^2] (standard gravity 9.80665, rounded as in vehicle-dynamics
texts). Axle loads (:func:`exu_bicycle.physics.tyres.axle_load`) and every "in g" figure use it."""


@dataclass(frozen=True)
class Key:
    """One scenario-file key and how it maps onto a dataclass field.

    Parameters
    ----------
    name : str
        Key in the scenario file (units in the name where they are not SI).
    attribute : str
        Field of the dataclass, in SI.
    default : float or str
        Default, in file units.
    unit : str
        Unit of the file value (for messages and docs).
    doc : str
        One-line meaning.
    scale : float
        SI value = file value * scale.
    minimum, maximum : float, optional
        Allowed range in file units.
    open_minimum, open_maximum : bool
        If True the minimum (maximum) itself is not allowed.
    choices : tuple of str, optional
        Allowed words for a string key.
    """

    name: str
    attribute: str
    default: float | str
    unit: str
    doc: str
    scale: float = 1.0
    minimum: float | None = None
    maximum: float | None = None
    open_minimum: bool = False
    open_maximum: bool = False
    choices: tuple[str, ...] | None = None

    def allowed(self) -> str:
        """Human-readable description of the allowed values."""
        if self.choices:
            return "one of " + ", ".join(f'"{c}"' for c in self.choices)
        parts = []
        if self.minimum is not None:
            parts.append(f"{'>' if self.open_minimum else '>='} {self.minimum:g}")
        if self.maximum is not None:
            parts.append(f"{'<' if self.open_maximum else '<='} {self.maximum:g}")
        text = "a finite number" + (" " + " and ".join(parts) if parts else "")
        return text + (f" [{self.unit}]" if self.unit else "")

    def check(self, table: str, si_value: Any) -> None:
        """Raise :class:`ScenarioError` unless ``si_value`` is allowed for this key."""
        if self.choices is not None:
            if not isinstance(si_value, str) or si_value not in self.choices:
                raise self._refused(table, si_value)
            return
        if isinstance(si_value, bool) or not isinstance(si_value, (int, float)):
            raise self._refused(table, si_value)
        value = si_value / self.scale
        too_low = self.minimum is not None and (
            value <= self.minimum if self.open_minimum else value < self.minimum)
        too_high = self.maximum is not None and (
            value >= self.maximum if self.open_maximum else value > self.maximum)
        if not math.isfinite(value) or too_low or too_high:
            raise self._refused(table, tidy(value))

    def _refused(self, table: str, value: Any) -> ScenarioError:
        """The error of a value this key does not allow (the key named as ``table.name``)."""
        dotted = f"{table}.{self.name}" if table else self.name
        return ScenarioError(f"expected {self.allowed()}", key=dotted, value=value)



class PathKey(Key):
    """A key whose value is the path of a file (text), not a number or a word from a list.

    A subclass says what the file is (:attr:`ALLOWED`, for the message) and whether the key
    may be empty (:attr:`OPTIONAL`: no file)."""

    ALLOWED: ClassVar[str] = "a path to a file"
    OPTIONAL: ClassVar[bool] = True

    def allowed(self) -> str:
        return self.ALLOWED

    def check(self, table: str, si_value: Any) -> None:
        if not isinstance(si_value, str) or not (self.OPTIONAL or si_value.strip()):
            raise ScenarioError(f"expected {self.allowed()}", key=f"{table}.{self.name}",
                                value=si_value)

def tidy(value: float) -> float:
    """A value without the last-digit noise of unit conversion or i * h (5.0200000000000005
    -> 5.02): 12 significant digits."""
    return float(f"{value:.12g}") if math.isfinite(value) else value


_KEY = "key"
"""The name under which :func:`key_field` stores a field's :class:`Key` in its metadata."""


def key_field(default: float | str, unit: str, doc: str, *, name: str | None = None,
              scale: float = 1.0, minimum: float | None = None, maximum: float | None = None,
              open_minimum: bool = False, open_maximum: bool = False,
              choices: tuple[str, ...] | None = None, kind: type[Key] = Key) -> Any:
    """A dataclass field described by a :class:`Key`, its default written once, in file units.

    Parameters
    ----------
    default : float or str
        Default in file units; the field's own default is the SI value ``default * scale``
        (for a number), the product the loader takes for a key the file leaves out.
    name : str, optional
        Key in the scenario file; the field's name if not given.
    unit, doc, scale, minimum, maximum, open_minimum, open_maximum, choices
        As in :class:`Key`.
    kind : type, optional
        The class of the Key: :class:`Key` or a subclass with its own ``allowed`` and
        ``check`` (a path, say).

    Returns
    -------
    dataclasses.Field
        The field; :func:`keys_from_fields` completes its Key with the field's name.
    """
    key = kind(name or "", "", default, unit, doc, scale=scale, minimum=minimum,
               maximum=maximum, open_minimum=open_minimum, open_maximum=open_maximum,
               choices=choices)
    si_default = default if choices is not None else default * scale
    return field(default=si_default, metadata={_KEY: key})


def not_a_key(default: Any, *, compare: bool = True, repr: bool = True) -> Any:
    """A dataclass field with no :class:`Key`: no file sets it (data read from a file, a value
    the table fixes, or an inherited field the subclass has no key for).

    Parameters
    ----------
    default : object
        The field's default (immutable).
    compare, repr : bool
        As in :func:`dataclasses.field`.

    Returns
    -------
    dataclasses.Field
        The field; :func:`keys_from_fields` leaves it out of ``KEYS``.
    """
    return field(default=default, compare=compare, repr=repr, metadata={_KEY: None})


def keys_from_fields(cls: type) -> type:
    """Class decorator (above ``@dataclass``): set ``cls.KEYS`` from the fields' Keys.

    Every field must come from :func:`key_field` or :func:`not_a_key` (inherited fields
    first, as :func:`dataclasses.fields` gives them; a subclass redefines an inherited field to
    change its Key); the Keys keep the fields' order, and each names its field as ``attribute``
    (and as ``name`` unless :func:`key_field` was given one).

    Raises
    ------
    TypeError
        If ``cls`` is not a dataclass, writes its own ``KEYS`` too, or has a field not made by
        :func:`key_field` or :func:`not_a_key` (a programming error, found at import).
    """
    if not is_dataclass(cls) or "KEYS" in vars(cls):
        raise TypeError(f"{cls.__name__}: @keys_from_fields goes above @dataclass, on a class "
                        "that does not write KEYS itself")
    keys = []
    for f in fields(cls):
        if _KEY not in f.metadata:
            raise TypeError(f"{cls.__name__}.{f.name}: every field needs a key_field(...) "
                            "or not_a_key(...)")
        key = f.metadata[_KEY]
        if key is None:
            continue
        keys.append(replace(key, name=key.name or f.name, attribute=f.name))
    cls.KEYS = tuple(keys)
    return cls


class KeyTable:
    """Mixin: validation and file-unit conversion driven by ``KEYS``."""

    TABLE: ClassVar[str]
    KEYS: ClassVar[tuple[Key, ...]]

    def __post_init__(self) -> None:
        for key in self.KEYS:
            value = getattr(self, key.attribute)
            key.check(self.TABLE, value)
            if key.choices is None:  # plain floats, so int input and numpy scalars compare alike
                object.__setattr__(self, key.attribute, float(value))
        self._check_together()

    def _check_together(self) -> None:
        """Checks that involve more than one key (override where needed)."""

    @classmethod
    def check_keys(cls, values: Mapping[str, Any]) -> None:
        """Refuse a key this table does not have (ScenarioError naming it and the allowed)."""
        allowed = {key.name for key in cls.KEYS}
        for name in values:
            if name not in allowed:
                raise ScenarioError(
                    f"unknown key in [{cls.TABLE}]; allowed: {', '.join(sorted(allowed))}",
                    key=f"{cls.TABLE}.{name}", value=values[name])

    @classmethod
    def from_file_values(cls, values: Mapping[str, Any]):
        """Build from a mapping of file keys (file units); missing keys take defaults."""
        kwargs = {}
        for key in cls.KEYS:
            value = values.get(key.name, key.default)
            if key.choices is None and isinstance(value, (int, float)) and not isinstance(value, bool):
                value = value * key.scale
            kwargs[key.attribute] = value
        return cls(**kwargs)

    def file_values(self) -> dict[str, Any]:
        """The table as file keys and file-unit values."""
        out = {}
        for key in self.KEYS:
            value = getattr(self, key.attribute)
            out[key.name] = value if key.choices is not None else tidy(value / key.scale)
        return out


__all__ = ["DEG", "GRAVITY", "Key", "KeyTable", "key_field", "keys_from_fields", "not_a_key",
           "tidy"]
