"""A table keyed by manoeuvre class: how the downstream layers register what they know of
each manoeuvre (its theory, metrics, figures, sweep columns) without the manoeuvre knowing.

A lookup takes a class or an instance and walks its method resolution order, so a subclass
(``LaneChange`` of ``Path``) finds its own entry first and its parent's otherwise (the rule of
:func:`functools.singledispatch`, used where the entry is a single function).
"""
from __future__ import annotations

from collections.abc import Iterator
from typing import Any, Generic, TypeVar

Value = TypeVar("Value")


class ByManoeuvre(Generic[Value]):
    """A registry: manoeuvre class -> value, looked up along the class's MRO.

    Parameters
    ----------
    what : str
        What the values are, for the error of a lookup that finds none.
    default : optional
        The value of a class with no entry (none: KeyError naming the class).
    """

    _NONE = object()

    def __init__(self, what: str, default: Any = _NONE):
        self.what = what
        self.default = default
        self._table: dict[type, Value] = {}

    def register(self, cls: type, value: Value) -> Value:
        """Set the value of ``cls`` (and of its subclasses without their own); returns it."""
        self._table[cls] = value
        return value

    def unregister(self, cls: type) -> None:
        """Remove the entry of ``cls`` (tests add and remove their own manoeuvres)."""
        self._table.pop(cls, None)

    def __getitem__(self, manoeuvre: Any) -> Value:
        cls = manoeuvre if isinstance(manoeuvre, type) else type(manoeuvre)
        for base in cls.__mro__:
            if base in self._table:
                return self._table[base]
        if self.default is not self._NONE:
            return self.default
        raise KeyError(f"no {self.what} registered for the manoeuvre {cls.__name__}")

    def __contains__(self, manoeuvre: Any) -> bool:
        cls = manoeuvre if isinstance(manoeuvre, type) else type(manoeuvre)
        return any(base in self._table for base in cls.__mro__)

    def __iter__(self) -> Iterator[type]:
        return iter(self._table)
