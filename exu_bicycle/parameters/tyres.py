"""The ``[tyres]`` table: the tyre lateral-force model, its coefficients or tyre property
files, and the relaxation lengths.

``model = "tir"`` puts a tyre property file on each axle (``front_file``, ``rear_file``; a
relative path is relative to the scenario file, :func:`exu_bicycle.scenario.load_scenario`).
The files are read once, when the table is built (:func:`exu_bicycle.tyre_files.read_tir`,
which keeps an unchanged file), and held by the table (``front_tyre``, ``rear_tyre``); a
missing or broken file is one :class:`~exu_bicycle.errors.ScenarioError` naming the key and
the file. The relaxation lengths are numbers [m] (0: no lag, the default) or the word
``"file"`` (``tir`` only: the file's σ_α at the static tyre load,
:func:`exu_bicycle.physics.tyres.relaxation_lengths`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

from ..errors import ScenarioError
from ..schema import DEG, Key, KeyTable, PathKey, key_field, keys_from_fields, not_a_key
from ..tyre_files import RELAXATION_KEYS, TyreFile, TyreFileError, read_tir

FROM_FILE = "file"
"""The relaxation-length value that takes σ_α from the axle's tyre property file."""

MAX_RELAXATION_LENGTH = 5.0
"""Largest relaxation length accepted [m] (a car tyre's is 0.3-0.5 m, a truck tyre's ~1 m)."""


class TyreFileKey(PathKey):
    """A key whose value is the path of a ``.tir`` file (text; "" when the model is not tir)."""

    ALLOWED = "a path to a .tir tyre property file (relative to the scenario file)"


class RelaxationKey(Key):
    """A relaxation length: a number of metres, or ``"file"`` (the tyre file's σ_α)."""

    def allowed(self) -> str:
        return (f"a number >= 0 and <= {MAX_RELAXATION_LENGTH:g} [m] (0: no lag), or "
                f"\"{FROM_FILE}\" (model tir: the file's sigma_alpha at the static tyre load)")

    def check(self, table: str, si_value: Any) -> None:
        if si_value == FROM_FILE and isinstance(si_value, str):
            return
        if isinstance(si_value, bool) or not isinstance(si_value, (int, float)) \
                or not math.isfinite(si_value) or not 0.0 <= si_value <= MAX_RELAXATION_LENGTH:
            raise ScenarioError(f"expected {self.allowed()}", key=f"{table}.{self.name}",
                                value=si_value)


@keys_from_fields
@dataclass(frozen=True)
class Tyres(KeyTable):
    """Tyre lateral-force model (formulas in :mod:`exu_bicycle.physics.tyres`).

    Attributes
    ----------
    model : str
        ``"linear"``: F_y = -C_alpha * alpha; ``"report"``: the study's function as printed,
        from the static axle mass; ``"magic_formula"``: Pacejka's Magic Formula with peak
        mu * F_z and slope C_alpha at zero slip; ``"tir"``: the tyre property files'
        Magic Formula with load dependence (:mod:`exu_bicycle.physics.pacejka`),
        ``vehicle.tyres_per_axle`` tyres at their share of the static axle load.
    cornering_stiffness_front, cornering_stiffness_rear : float
        Axle cornering stiffness magnitudes C_alpha [N/rad] (positive; the study's SAE
        values are the negatives of these). Used by ``linear`` and ``magic_formula``; the
        study's function has its own slope (150 N/rad per kg of axle mass), a tir axle its
        file's.
    friction_coefficient : float
        mu, peak lateral force / axle load (``magic_formula``) [-].
    shape_factor : float
        Magic Formula C [-]; 1 < C <= 2 gives a peak D at a finite slip and a force that
        never turns against the slip.
    curvature_factor : float
        Magic Formula E [-], E <= 1 (Pacejka 2005, sec. 4.3.2): E < 0 brings the peak to a
        smaller slip and sharpens it, E -> 1 moves it out and flattens it.
    front_file, rear_file : str
        The axles' ``.tir`` files (``tir``; "" otherwise).
    relaxation_length_front, relaxation_length_rear : float or str
        σ [m] of each axle's first-order slip lag σ/u dα'/dt + α' = α (0: none), or
        ``"file"`` (``tir``: the file's σ_α at the static tyre load).
    front_tyre, rear_tyre : TyreFile or None
        The files as read (``tir``; None otherwise).
    """

    MODELS: ClassVar[tuple[str, ...]] = ("linear", "report", "magic_formula", "tir")
    TABLE: ClassVar[str] = "tyres"

    model: str = key_field("linear", "", "lateral-force model", choices=MODELS)
    cornering_stiffness_front: float = key_field(
        1068.0, "N/deg", "front axle cornering stiffness, magnitude (study: -1068 N/deg, SAE "
        "sign)", name="cornering_stiffness_front_N_per_deg", scale=1.0 / DEG, minimum=0.0,
        open_minimum=True)
    cornering_stiffness_rear: float = key_field(
        890.0, "N/deg", "rear axle cornering stiffness, magnitude (study: -890 N/deg, SAE sign)",
        name="cornering_stiffness_rear_N_per_deg", scale=1.0 / DEG, minimum=0.0,
        open_minimum=True)
    friction_coefficient: float = key_field(1.0, "-", "mu: Magic Formula peak D = mu * axle load",
                                            minimum=0.0, open_minimum=True, maximum=3.0)
    shape_factor: float = key_field(1.3, "-", "Magic Formula shape factor C", minimum=1.0,
                                    open_minimum=True, maximum=2.0)
    curvature_factor: float = key_field(-1.0, "-", "Magic Formula curvature factor E",
                                        maximum=1.0, open_maximum=True)
    front_file: str = key_field("", "", "front tyre property file (.tir; model tir), relative to "
                                "the scenario file", choices=(), kind=TyreFileKey)
    rear_file: str = key_field("", "", "rear tyre property file (.tir; model tir), relative to "
                               "the scenario file", choices=(), kind=TyreFileKey)
    relaxation_length_front: float | str = key_field(
        0.0, "m", "front relaxation length sigma of the slip lag (0: none; \"file\": the tir "
        "file's at the static load)", choices=(), kind=RelaxationKey)
    relaxation_length_rear: float | str = key_field(
        0.0, "m", "rear relaxation length sigma of the slip lag (0: none; \"file\": the tir "
        "file's at the static load)", choices=(), kind=RelaxationKey)
    front_tyre: TyreFile | None = not_a_key(None, compare=False, repr=False)
    rear_tyre: TyreFile | None = not_a_key(None, compare=False, repr=False)

    def _check_together(self) -> None:
        for axle in ("front", "rear"):
            key = f"relaxation_length_{axle}"
            value = getattr(self, key)
            if value != FROM_FILE:
                object.__setattr__(self, key, float(value))
            elif self.model != "tir":
                raise ScenarioError(f"\"{FROM_FILE}\" needs tyres.model = \"tir\" (the other "
                                    "models have no file); give a length in m",
                                    key=f"tyres.{key}", value=value)
        if self.model != "tir":
            return
        for axle in ("front", "rear"):
            if getattr(self, f"{axle}_tyre") is None:
                object.__setattr__(self, f"{axle}_tyre", self._read(axle))

    def _read(self, axle: str) -> TyreFile:
        """The axle's file, read and checked (every failure one line naming the key)."""
        key, path = f"tyres.{axle}_file", getattr(self, f"{axle}_file")
        if not path.strip():
            raise ScenarioError("model \"tir\" needs a .tir file on each axle", key=key,
                                value=path)
        try:
            tyre = read_tir(path)
            if getattr(self, f"relaxation_length_{axle}") == FROM_FILE:
                tyre.require(RELAXATION_KEYS[tyre.equations], f"relaxation_length_{axle} = "
                             f"\"{FROM_FILE}\"")
        except TyreFileError as error:
            raise ScenarioError(error.reason, key=key, value=path) from None
        return tyre

    def tyre(self, axle: str) -> TyreFile:
        """The tyre property file of ``axle`` (model tir)."""
        if axle not in ("front", "rear"):
            raise ValueError(f"axle must be 'front' or 'rear', not {axle!r}")
        tyre = getattr(self, f"{axle}_tyre")
        if tyre is None:
            raise ValueError(f"tyre model {self.model!r} has no tyre files")
        return tyre

    @property
    def lagged(self) -> bool:
        """Whether either axle has a slip lag (a relaxation length > 0 or from the file)."""
        return any(value == FROM_FILE or value > 0.0
                   for value in (self.relaxation_length_front, self.relaxation_length_rear))


__all__ = ["FROM_FILE", "MAX_RELAXATION_LENGTH", "RelaxationKey", "TyreFileKey", "Tyres"]
