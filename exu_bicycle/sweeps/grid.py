"""The grid of a sweep: ``--vary`` texts and sweep definition files -> varied keys and values,
every point validated before anything runs, each identified by a hash of its scenario.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import pathlib
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import ScenarioError, SweepDefinitionError
from ..files import NotRegularFile, read_regular
from ..parameters import Scenario, merge_overrides, scenario_from_mapping
from ..scenario import MAX_SCENARIO_BYTES, load_scenario, parse_override, tomllib

MAX_POINTS = 1_000_000
"""Largest grid a sweep accepts (a typo in COUNT should not fill the memory)."""


def parse_vary(text: str) -> tuple[str, list]:
    """``table.key=START:STOP:COUNT`` (evenly spaced, ends included) or ``table.key=v1,v2,...``.

    Values are read like ``--set`` values (TOML, a bare word is a string).

    >>> parse_vary("vehicle.cog_to_front_axle=1.0:1.2:3")
    ('vehicle.cog_to_front_axle', [1.0, 1.1, 1.2])
    >>> parse_vary("speed.mode=drive,constant")
    ('speed.mode', ['drive', 'constant'])
    """
    key, sep, spec = text.partition("=")
    key = key.strip()
    if not sep or not key or not spec.strip():
        raise SweepDefinitionError("expected --vary table.key=START:STOP:COUNT or table.key=v1,v2,...",
                            key="--vary", value=text)
    if ":" in spec:
        parts = spec.split(":")
        try:
            start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
            if len(parts) != 3 or count < 1 or not (math.isfinite(start) and math.isfinite(stop)):
                raise ValueError
        except (ValueError, IndexError):
            raise SweepDefinitionError("expected START:STOP:COUNT with finite numbers and COUNT a "
                                       "whole number >= 1 written with digits only (e.g. 81)",
                                key="--vary", value=text) from None
        if count == 1 and start != stop:
            raise SweepDefinitionError("COUNT = 1 with START != STOP; give one value or COUNT >= 2",
                                key="--vary", value=text)
        if count > MAX_POINTS:
            raise SweepDefinitionError(f"COUNT above {MAX_POINTS}", key="--vary", value=text)
        return key, [float(f"{v:.12g}") for v in np.linspace(start, stop, count)]
    values = [parse_override(f"{key}={item}")[1] for item in spec.split(",")]
    if len({json.dumps(v) for v in values}) < len(values):
        raise SweepDefinitionError("a value is given twice", key="--vary", value=text)
    return key, values


def parse_variations(texts: Sequence[str]) -> dict[str, list]:
    """Several ``--vary`` texts (:func:`parse_vary`) -> {key: values}, in the order given; a key
    varied twice is an error."""
    variations: dict[str, list] = {}
    for text in texts:
        key, values = parse_vary(text)
        if key in variations:
            raise SweepDefinitionError("varied twice", key="--vary", value=text)
        variations[key] = values
    return variations


def _plain(value):
    """numpy scalars as Python numbers (they pickle, hash and print as plain values)."""
    return value.item() if isinstance(value, np.generic) else value


def grid(variations: Mapping[str, Sequence]) -> list[dict[str, Any]]:
    """The full grid of the varied keys, the last key varying fastest."""
    keys = list(variations)
    size = math.prod(len(v) for v in variations.values())
    if size > MAX_POINTS:
        raise SweepDefinitionError(f"the grid has {size} points, more than {MAX_POINTS}", key="--vary",
                            value=" x ".join(str(len(v)) for v in variations.values()))
    return [dict(zip(keys, map(_plain, values))) for values in itertools.product(*variations.values())]


def input_hash(mapping: Mapping[str, Any]) -> str:
    """Identity of a point: a hash of its complete scenario (file keys and units)."""
    return hashlib.sha256(json.dumps(mapping, sort_keys=True).encode()).hexdigest()[:16]


def prepare(base: Scenario, variations: Mapping[str, Sequence]) -> list[dict[str, Any]]:
    """Every point validated before any run: a list of {"point", "overrides", "hash",
    "shape"} (``shape``: the point's manoeuvre class).

    Raises
    ------
    ScenarioError
        For the first point whose overrides are not a valid scenario, naming the point.
    """
    if not variations:
        raise SweepDefinitionError("nothing to vary; give at least one --vary table.key=...")
    points = []
    base_mapping = base.to_mapping()
    for index, overrides in enumerate(grid(variations)):
        try:
            scenario = scenario_from_mapping(merge_overrides(base_mapping, overrides))
        except ScenarioError as error:
            raise ScenarioError(f"{error.reason} (sweep point {index})", key=error.key,
                                value=error.value) from None
        points.append({"point": index, "overrides": overrides,
                       "hash": input_hash(scenario.to_mapping()), "shape": type(scenario.steer)})
    return points


def shapes_of(points: Sequence[Mapping[str, Any]]) -> list[type]:
    """The manoeuvre classes of a grid's points, in first-seen order."""
    return list(dict.fromkeys(point["shape"] for point in points))


def load_sweep(path: str | pathlib.Path) -> tuple[Scenario, dict[str, list], dict[str, float]]:
    """A sweep definition file -> (base scenario, variations, marks).

    TOML with ``scenario`` (a scenario file, relative to this one), ``[vary]`` (each key a
    list of values or ``{start, stop, count}``), optional ``[set]`` (overrides of the base)
    and ``[marks]`` (labelled values of the first varied key, drawn on the curves).
    """
    path = pathlib.Path(path)
    try:  # a regular file only, bounded (a FIFO would block the command)
        raw = read_regular(path, MAX_SCENARIO_BYTES)
        if len(raw) > MAX_SCENARIO_BYTES:
            raise SweepDefinitionError("larger than 1 MiB: not a sweep definition",
                                       source=str(path))
        data = tomllib.loads(raw.decode("utf-8-sig"))
    except FileNotFoundError:
        raise SweepDefinitionError("no such sweep file", source=str(path)) from None
    except NotRegularFile as error:
        raise SweepDefinitionError(f"not a sweep file: it {error.strerror}", source=str(path)) from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as error:
        raise SweepDefinitionError(f"cannot read the sweep file ({error})", source=str(path)) from None
    unknown = set(data) - {"scenario", "vary", "set", "marks"}
    if unknown or "scenario" not in data or not isinstance(data.get("vary"), dict):
        raise SweepDefinitionError("expected scenario = FILE, [vary] and optional [set], [marks]",
                            key=", ".join(sorted(unknown)) or "vary", value=None, source=str(path))
    base = load_scenario(path.parent / data["scenario"], data.get("set", {}))
    variations = {}
    for key, spec in data["vary"].items():
        if isinstance(spec, dict):
            spec = f"{spec.get('start')}:{spec.get('stop')}:{spec.get('count')}"
        elif isinstance(spec, list):
            spec = ",".join(json.dumps(v) for v in spec)
        try:
            variations.update([parse_vary(f"{key}={spec}")])
        except SweepDefinitionError as error:
            raise error.with_source(str(path)) from None
    marks = data.get("marks", {})
    for name, value in marks.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SweepDefinitionError("expected a number (a value of the varied key)", key=f"marks.{name}",
                                value=value, source=str(path))
    return base, variations, {str(k): float(v) for k, v in marks.items()}
