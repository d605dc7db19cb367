"""Scenario files (TOML) and ``table.key=value`` overrides -> validated :class:`Scenario`.

A file states only what differs from the defaults in :mod:`exu_bicycle.parameters`; an
unknown table or key is an error, so a typo never falls back to a default silently.
"""
from __future__ import annotations

import pathlib
from collections.abc import Iterable, Mapping
from typing import Any

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

from .errors import ScenarioError
from .files import NotRegularFile, read_regular
from .parameters import Scenario, merge_overrides, scenario_from_mapping

MAX_SCENARIO_BYTES = 1024 * 1024
"""Largest scenario file read (1 MiB); a larger one, or an endless one, is refused."""


def load_scenario(path: str | pathlib.Path,
                  overrides: Mapping[str, Any] | Iterable[str] | None = None) -> Scenario:
    """Read a scenario file and apply overrides.

    Parameters
    ----------
    path : str or pathlib.Path
        TOML scenario file, UTF-8 (a byte-order mark is allowed), at most
        :data:`MAX_SCENARIO_BYTES`. ``name`` defaults to the file's stem.
    overrides : mapping or iterable of str, optional
        Dotted file keys and values, ``{"steer.angle_deg": 0.5}``, or strings
        ``"steer.angle_deg=0.5"`` as given to ``--set``.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        Missing, unreadable or too large file, broken TOML, unknown key or bad value; the message
        names the file, the key and the value.
    """
    path = pathlib.Path(path)
    source = str(path)
    try:  # a regular file only, bounded: a FIFO or /dev/zero must not block or read forever
        raw = read_regular(path, MAX_SCENARIO_BYTES)
    except FileNotFoundError:
        raise ScenarioError("no such scenario file", source=source) from None
    except NotRegularFile as error:
        raise ScenarioError(f"not a scenario file: it {error.strerror}", source=source) from None
    except OSError as error:
        raise ScenarioError(f"cannot read the scenario file ({error})", source=source) from None
    if len(raw) > MAX_SCENARIO_BYTES:
        raise ScenarioError("larger than 1 MiB: not a scenario file (a scenario is a few hundred "
                            "bytes of TOML)", source=source)
    try:
        text = raw.decode("utf-8-sig")  # a byte-order mark (Windows editors) is dropped
    except UnicodeDecodeError as error:
        raise ScenarioError(f"cannot read the scenario file (not UTF-8: {error})", source=source) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(f"not valid TOML: {error}", source=source) from None
    data.setdefault("name", path.stem)
    _resolve_paths(data, path.parent)
    try:
        if overrides is not None:
            data = merge_overrides(data, parse_overrides(overrides))
        return scenario_from_mapping(data)
    except ScenarioError as error:
        raise error.with_source(source) from None


PATH_KEYS = (("steer", "file"), ("tyres", "front_file"), ("tyres", "rear_file"),
             ("speed", "file"))
"""The (table, key) of the keys that are paths: relative to the scenario file."""


def _resolve_paths(data: dict, folder: pathlib.Path) -> None:
    """Make the file's own relative paths (a steer table, the tyre files) relative to the
    scenario file (an empty path stays empty: no file)."""
    for table, key in PATH_KEYS:
        section = data.get(table)
        if isinstance(section, dict) and isinstance(section.get(key), str) \
                and section[key].strip():
            file = pathlib.Path(section[key])
            if not file.is_absolute():
                section[key] = str(folder / file)


def parse_override(text: str) -> tuple[str, Any]:
    """Split ``"table.key=value"``; the value is read as a TOML value, a bare word as a string.

    >>> parse_override("speed.mode=constant")
    ('speed.mode', 'constant')
    >>> parse_override("steer.angle_deg=0.5")
    ('steer.angle_deg', 0.5)
    """
    key, sep, raw = text.partition("=")
    key, raw = key.strip(), raw.strip()
    if not sep or not key:
        raise ScenarioError("expected table.key=value", key="--set", value=text)
    try:
        value = tomllib.loads(f"value = {raw}")["value"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def parse_overrides(overrides: Mapping[str, Any] | Iterable[str]) -> dict[str, Any]:
    """Overrides as a mapping of dotted key -> value (strings are parsed like ``--set``)."""
    if isinstance(overrides, Mapping):
        return dict(overrides)
    if isinstance(overrides, str):
        overrides = [overrides]
    return dict(parse_override(item) for item in overrides)


__all__ = ["MAX_SCENARIO_BYTES", "PATH_KEYS", "load_scenario", "parse_override", "parse_overrides"]
