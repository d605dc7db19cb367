"""Tyre property files (``.tir``): read, check and keep what a Magic Formula tyre needs.

A ``.tir`` file is the exchange format of MSC Adams, MF-Tyre, CarSim and Project Chrono:
``[SECTION]`` headers, ``NAME = value`` lines with ``$`` comments after the value, ``!`` or
``$`` comment lines, quoted strings, and tables (``[SHAPE]``: a ``{radial width}`` header and
rows of numbers). :func:`read_tir` reads one (pure Python, no Exudyn) into a
:class:`TyreFile`:

- formats: ``PROPERTY_FILE_FORMAT = 'PAC2002'`` and ``'MF_05'`` (MF 5.2 equations, ``FITTYP``
  5, 6, 21, 52 or absent) and MF 6.1 / 6.2 (``FITTYP`` 61 or 62, with any or no
  ``PROPERTY_FILE_FORMAT``); anything else is refused;
- any key order, files without ``[MDI_HEADER]``, LF or CRLF line ends, UTF-8 or Latin-1;
- ``[UNITS]``: SI only (meter, newton, radian, kg, second, pascal); a file without
  ``[UNITS]`` is taken as SI; any other unit is refused;
- every key is kept (unknown ones too, for the integration that may want them); the keys the
  pure-slip lateral force needs (:data:`LATERAL_KEYS`) must be there and finite; the scaling
  factors (:data:`SCALING_FACTORS`, ``LFZO``, ``LMUY``, ``LKY``, ...) are 1 when absent.

Everything wrong with a file is a :class:`TyreFileError`: one line naming the file and, where it
applies, the line number and the key. The file is refused before it is read when it is not a
regular file (a FIFO, a directory) or larger than :data:`MAX_BYTES`; content with control bytes (a
binary file) is refused too. Files are kept by path, modification time and size (at most
:data:`CACHE_SIZE` of them), so an edited file is read again.
"""
from __future__ import annotations

import functools
import math
import os
import re
import stat
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from .errors import InputError

MAX_BYTES = 1024 * 1024
"""Largest .tir file read [bytes] (1 MiB; the public car files are 12-19 kB)."""

CACHE_SIZE = 16
"""Files kept after reading (by path, modification time and size)."""

MF52, MF6 = "MF 5.2", "MF 6.x"
"""The two equation sets: PAC2002 / MF 5.2 and MF 6.1 / 6.2."""

FITTYPS = {5: (MF52, "MF 5.0"), 6: (MF52, "MF 5.2"), 21: (MF52, "MF 5.2"),
           52: (MF52, "MF 5.2"), 61: (MF6, "MF 6.1"), 62: (MF6, "MF 6.2")}
"""``FITTYP`` values read: their equation set and version. 6 and 21 are how MF-Tyre 5.2 files
number themselves (MFeval's reading), 5 is MF-Tyre 5.0 (same pure-slip lateral equations)."""

FORMATS = {"PAC2002": MF52, "MF_05": MF52}
"""``PROPERTY_FILE_FORMAT`` values read without a ``FITTYP`` (MF 6.x files are told by
their ``FITTYP``; their ``PROPERTY_FILE_FORMAT`` varies between tools and is not checked)."""

SI_UNITS = {
    "LENGTH": ("meter", "metre", "m"),
    "FORCE": ("newton", "n"),
    "ANGLE": ("radian", "radians", "rad"),
    "MASS": ("kg", "kilogram"),
    "TIME": ("second", "seconds", "sec", "s"),
    "PRESSURE": ("pascal", "pa"),
}
"""Accepted spellings (case-insensitive) of the ``[UNITS]`` entries: SI only."""

LATERAL_KEYS = {
    MF52: ("FNOMIN", "PCY1", "PDY1", "PDY2", "PEY1", "PEY2", "PEY3", "PKY1", "PKY2",
           "PHY1", "PHY2", "PVY1", "PVY2"),
    MF6: ("FNOMIN", "PCY1", "PDY1", "PDY2", "PEY1", "PEY2", "PEY3", "PKY1", "PKY2", "PKY4",
          "PHY1", "PHY2", "PVY1", "PVY2"),
}
"""Coefficients the pure-slip lateral force at zero camber needs, per equation set."""

PRESSURE_KEYS = ("PPY1", "PPY2", "PPY3", "PPY4")
"""MF 6.x pressure coefficients of the lateral force, needed when ``INFLPRES`` differs from
``NOMPRES`` (at the nominal pressure their terms are exactly 1)."""

RELAXATION_KEYS = {MF52: ("PTY1", "PTY2", "UNLOADED_RADIUS"),
                   MF6: ("LATERAL_STIFFNESS", "PCFY1", "PCFY2", "PCFY3")}
"""Coefficients of the lateral relaxation length, needed only when it is asked for."""

SCALING_FACTORS = ("LFZO", "LCY", "LMUY", "LEY", "LKY", "LHY", "LVY", "LSGAL")
"""Scaling factors of the lateral force and relaxation length: 1 when absent."""

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][+-]?\d+)?")
_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_SECTION = re.compile(r"\[\s*([A-Za-z0-9_]+)\s*\]")
_CONTROL = re.compile(rb"[\x00-\x08\x0b\x0e-\x19\x1b-\x1f\x7f]")
"""Bytes no text file holds (all control bytes but tab, LF, FF, CR and the DOS end mark)."""


class TyreFileError(InputError):
    """A tyre property file that cannot be used: ``FILE: [line N: ]reason`` on one line."""


@dataclass(frozen=True)
class TyreFile:
    """What a ``.tir`` file holds.

    Attributes
    ----------
    path : str
    equations : {"MF 5.2", "MF 6.x"}
        The equation set (:data:`MF52` for PAC2002 / MF 5.2, :data:`MF6` for MF 6.1 / 6.2).
    version : str
        As the file says it: ``"PAC2002"``, ``"MF_05"``, ``"MF 6.1"`` or ``"MF 6.2"``.
    side : {"left", "right"}
        ``TYRESIDE``: the side the tyre was measured on (``'UNKNOWN'`` or absent: left).
    sections : mapping
        ``{SECTION: {KEY: value}}`` of every key in the file (numbers as float, quoted values
        as str); keys before the first section are under ``""``.
    tables : mapping
        ``{SECTION: (header, rows)}`` of the table sections (``[SHAPE]``, load curves): the
        ``{...}`` header text (or ``""``) and the rows as tuples of float.
    """

    path: str
    equations: str
    version: str
    side: str
    sections: Mapping[str, Mapping[str, float | str]]
    tables: Mapping[str, tuple[str, tuple[tuple[float, ...], ...]]]
    flat: Mapping[str, float | str] = field(init=False, repr=False, compare=False)
    """Every key of every section, made once (:meth:`number` runs at every tyre evaluation)."""
    numbers: dict[str, float] = field(init=False, repr=False, compare=False)
    """The numbers of :attr:`flat`, what :meth:`number` reads first (a dict: the fastest get)."""

    def __post_init__(self):
        flat = {key: value for keys in self.sections.values() for key, value in keys.items()}
        object.__setattr__(self, "flat", MappingProxyType(flat))
        object.__setattr__(self, "numbers", {k: v for k, v in flat.items() if not isinstance(v, str)})

    def __reduce__(self):
        """Pickled as plain dicts (a read-only mapping does not pickle), for process pools."""
        sections = {name: dict(keys) for name, keys in self.sections.items()}
        return _rebuild, (self.path, self.equations, self.version, self.side, sections,
                          dict(self.tables))

    def values(self) -> dict[str, float | str]:
        """Every key of every section in one mapping (a key is in one section only)."""
        return dict(self.flat)

    def has(self, key: str) -> bool:
        """Whether the file has ``key`` (in any section)."""
        return key in self.flat

    def number(self, key: str, default: float | None = None) -> float:
        """``key``'s value as a float, ``default`` when absent; TyreFileError if missing or a string."""
        value = self.numbers.get(key)
        if value is not None:
            return value
        if key in self.flat:
            raise TyreFileError(f"{key} = {self.flat[key]!r}: expected a number", source=self.path)
        if default is None:
            raise TyreFileError(f"{key} is missing", source=self.path)
        return default

    def scale(self, key: str) -> float:
        """A scaling factor (:data:`SCALING_FACTORS`): its value, 1 when absent."""
        value = self.numbers.get(key)
        return self.number(key, 1.0) if value is None else value

    def require(self, keys, purpose: str) -> None:
        """Refuse the file unless every one of ``keys`` is a number there (naming ``purpose``)."""
        for key in keys:
            if not self.has(key):
                raise TyreFileError(f"{key} is missing ({purpose} needs it)", source=self.path)
            self.number(key)


def _rebuild(path, equations, version, side, sections, tables) -> TyreFile:
    return TyreFile(path, equations, version, side,
                    MappingProxyType({name: MappingProxyType(keys)
                                      for name, keys in sections.items()}),
                    MappingProxyType(tables))


def read_tir(path) -> TyreFile:
    """Read and check a ``.tir`` file (module docstring); the same object for an unchanged file.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    TyreFile

    Raises
    ------
    TyreFileError
        One line naming the file (and the line and key): not a regular file, larger than
        :data:`MAX_BYTES`, binary, a line that is not ``KEY = value``, a section header or a
        table row, a value that is not a number or a quoted string, a key twice, a unit that
        is not SI, an unsupported format or ``FITTYP``, a missing lateral coefficient, or
        coefficients that do not make an ISO-signed tyre.
    """
    path = os.fspath(path)
    try:
        info = os.stat(path)
    except OSError as error:
        raise TyreFileError(f"cannot read the tyre file ({error.strerror or error})",
                            source=path) from None
    if not stat.S_ISREG(info.st_mode):
        raise TyreFileError("is not a regular file", source=path)
    if info.st_size > MAX_BYTES:
        raise TyreFileError(f"is larger than {MAX_BYTES // 1024} KiB ({info.st_size} bytes); "
                            f"a tyre file is a few tens of kB", source=path)
    return _read(path, info.st_mtime_ns, info.st_size)


@functools.lru_cache(maxsize=CACHE_SIZE)
def _read(path: str, mtime_ns: int, size: int) -> TyreFile:
    try:
        with open(path, "rb") as stream:
            raw = stream.read(MAX_BYTES + 1)
    except OSError as error:
        raise TyreFileError(f"cannot read the tyre file ({error.strerror or error})",
                            source=path) from None
    if len(raw) > MAX_BYTES:
        raise TyreFileError(f"is larger than {MAX_BYTES // 1024} KiB", source=path)
    control = _CONTROL.search(raw)
    if control is not None:
        raise TyreFileError(f"is not a text file (control byte 0x{raw[control.start()]:02x} at "
                            f"byte {control.start()}): expected a .tir tyre property file",
                            source=path)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    sections, tables = _parse(path, text)
    tyre = TyreFile(path=path, sections=sections, tables=tables, **_identify(path, sections))
    _check(tyre)
    return tyre


def _parse(path: str, text: str):
    """``(sections, tables)`` of the file's text (read-only mappings)."""
    sections: dict[str, dict[str, float | str]] = {"": {}}
    tables: dict[str, tuple[str, list[tuple[float, ...]]]] = {}
    seen: dict[str, tuple[str, int]] = {}
    section = ""
    for number, raw in enumerate(text.splitlines(), start=1):
        def refuse(reason: str, number: int = number):
            raise TyreFileError(f"line {number}: {reason}", source=path)
        line = raw.strip().rstrip("\x1a")
        if not line or line[0] in "$!":
            continue
        if line.startswith("["):
            match = _SECTION.match(line)
            if not match or not _is_comment(line[match.end():]):
                refuse(f"expected a section header [NAME], got {line!r}")
            section = match.group(1).upper()
            if section in sections:
                refuse(f"section [{section}] appears twice")
            sections[section] = {}
            continue
        if line.startswith("{"):
            header = line[:line.index("}") + 1] if "}" in line else ""
            if not header or not _is_comment(line[len(header):]):
                refuse(f"expected a table header {{...}}, got {line!r}")
            tables.setdefault(section, (header, []))
            continue
        if "=" not in line.split("$")[0]:
            cells = line.split("$")[0].split()
            if not all(_NUMBER.fullmatch(cell) for cell in cells):
                refuse(f"expected KEY = value, a section header or a table row, got {line!r}")
            row = tuple(_float(cell) for cell in cells)
            if not all(math.isfinite(value) for value in row):
                refuse(f"table row is not finite numbers: {line!r}")
            tables.setdefault(section, ("", []))[1].append(row)
            continue
        key, _, rest = line.partition("=")
        key = key.strip()
        if not _KEY.fullmatch(key):
            refuse(f"expected a key name before '=', got {key!r}")
        value = _value(rest.strip(), key, refuse)
        if key in seen:
            refuse(f"{key} appears twice (first in [{seen[key][0]}] at line {seen[key][1]})")
        seen[key] = (section, number)
        sections[section][key] = value
    return (MappingProxyType({name: MappingProxyType(keys) for name, keys in sections.items()}),
            MappingProxyType({name: (header, tuple(rows))
                              for name, (header, rows) in tables.items()}))


def _value(text: str, key: str, refuse):
    """A value: a quoted string or a finite number, then nothing or a comment."""
    if not text or text[0] in "$!":
        refuse(f"{key} has no value")
    if text[0] in "'\"":
        end = text.find(text[0], 1)
        if end < 0:
            refuse(f"{key} = {text}: the quoted string is not closed")
        if not _is_comment(text[end + 1:]):
            refuse(f"{key} = {text}: unexpected text after the quoted string")
        return text[1:end].strip()
    match = _NUMBER.match(text)
    if not match or not _is_comment(text[match.end():]):
        refuse(f"{key} = {text.split('$')[0].strip()!r}: not a number (quote a text value)")
    return _float(match.group())


def _float(cell: str) -> float:
    return float(cell.replace("D", "e").replace("d", "e"))


def _is_comment(rest: str) -> bool:
    rest = rest.strip()
    return not rest or rest[0] in "$!"


def _model_key(sections, key: str):
    for keys in sections.values():
        if key in keys:
            return keys[key]
    return None


def _identify(path: str, sections) -> dict:
    """The equation set, version and side from ``FITTYP``, ``PROPERTY_FILE_FORMAT``,
    ``TYRESIDE`` and ``USE_MODE``; the units are checked here too."""
    def refuse(reason: str):
        raise TyreFileError(reason, source=path)
    for key, value in sections.get("UNITS", {}).items():
        if key in SI_UNITS and str(value).strip().lower() not in SI_UNITS[key]:
            refuse(f"[UNITS] {key} = {value!r}: only SI units are read "
                   f"({'/'.join(SI_UNITS[key][:2])}); convert the file")
    fittyp = _model_key(sections, "FITTYP")
    form = _model_key(sections, "PROPERTY_FILE_FORMAT")
    if fittyp is not None:
        if isinstance(fittyp, str) or fittyp != int(fittyp) or int(fittyp) not in FITTYPS:
            shown = repr(fittyp) if isinstance(fittyp, str) else f"{fittyp:g}"
            refuse(f"FITTYP = {shown}: unsupported Magic Formula version "
                   f"(read: {', '.join(str(k) for k in FITTYPS)})")
        equations, version = FITTYPS[int(fittyp)]
        if equations == MF52 and isinstance(form, str) and form.upper() not in FORMATS:
            refuse(f"PROPERTY_FILE_FORMAT = {form!r} with FITTYP = {int(fittyp)}: "
                   f"expected one of {', '.join(FORMATS)}")
        if equations == MF6 and isinstance(form, str) and form.upper() in FORMATS:
            refuse(f"PROPERTY_FILE_FORMAT = {form!r} with FITTYP = {int(fittyp)}: an MF 5.2 "
                   f"format with an MF 6 version; correct one of them")
        if equations == MF52 and isinstance(form, str):
            version = form.upper()
    elif isinstance(form, str) and form.upper() in FORMATS:
        equations, version = FORMATS[form.upper()], form.upper()
    else:
        refuse(f"PROPERTY_FILE_FORMAT = {form!r} and no FITTYP: unsupported tyre model "
               f"(read: {', '.join(FORMATS)}, or FITTYP {', '.join(str(k) for k in FITTYPS)})")
    use_mode = _model_key(sections, "USE_MODE")
    if isinstance(use_mode, float) and use_mode < 0:
        refuse(f"USE_MODE = {use_mode:g}: mirrored characteristics are not read; "
               f"set TYRESIDE instead")
    side = _model_key(sections, "TYRESIDE")
    side = "UNKNOWN" if side is None else str(side).upper()
    if side not in ("LEFT", "RIGHT", "UNKNOWN"):
        refuse(f"TYRESIDE = {side!r}: expected 'LEFT', 'RIGHT' or 'UNKNOWN'")
    return {"equations": equations, "version": version,
            "side": "right" if side == "RIGHT" else "left"}


def _check(tyre: TyreFile) -> None:
    """The lateral coefficients are there, finite and make an ISO-signed tyre."""
    tyre.require(LATERAL_KEYS[tyre.equations], "the lateral force")
    if tyre.equations == MF6 and pressure_change(tyre) != 0.0:
        tyre.require(PRESSURE_KEYS, f"the lateral force at INFLPRES = {tyre.number('INFLPRES'):g}")
    for key in SCALING_FACTORS:
        tyre.scale(key)

    def refuse(key: str, reason: str):
        raise TyreFileError(f"{key} = {tyre.number(key):g}: {reason}", source=tyre.path)
    if tyre.number("FNOMIN") <= 0:
        refuse("FNOMIN", "the nominal load must be positive")
    if tyre.scale("LFZO") <= 0:
        refuse("LFZO", "the nominal load's scaling factor must be positive")
    if tyre.number("PCY1") * tyre.scale("LCY") <= 0:
        refuse("PCY1", "the shape factor Cy = PCY1 LCY must be positive")
    if tyre.number("PKY2") <= 0:
        refuse("PKY2", "the load of the largest cornering stiffness must be positive")
    if tyre.number("PKY1") * tyre.scale("LKY") >= 0:
        refuse("PKY1", "the cornering stiffness PKY1 LKY must be negative (ISO signs: the "
                       "force opposes the slip); the file is not in ISO (W-axis) signs")
    if tyre.equations == MF6 and not 0 < tyre.number("PKY4") < 2 * math.pi:
        refuse("PKY4", "the curvature of the stiffness law must be in (0, 2 pi)")


def pressure_change(tyre: TyreFile) -> float:
    """dp_i = (INFLPRES - NOMPRES) / NOMPRES of an MF 6.x file (0 when either is absent)."""
    if not (tyre.has("INFLPRES") and tyre.has("NOMPRES")):
        return 0.0
    nominal = tyre.number("NOMPRES")
    if nominal <= 0:
        raise TyreFileError(f"NOMPRES = {nominal:g}: the nominal pressure must be positive",
                            source=tyre.path)
    return (tyre.number("INFLPRES") - nominal) / nominal


__all__ = ["CACHE_SIZE", "FITTYPS", "FORMATS", "LATERAL_KEYS", "MAX_BYTES", "MF52", "MF6",
           "PRESSURE_KEYS", "RELAXATION_KEYS", "SCALING_FACTORS", "SI_UNITS", "TyreFile",
           "TyreFileError", "pressure_change", "read_tir"]
