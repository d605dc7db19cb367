"""The limit balance against the roll-stiffness share (``steady-state --roll-share``): for each
front share K_φf/K_φ the axles' quasi-static limit a_y (the axle characteristics with load
transfer, :mod:`exu_bicycle.physics.axle_characteristics`; Pacejka, *Tire and Vehicle
Dynamics*, ch. 1) beside the largest steady a_y of the multibody run of the ISO 4138 method
and the kind of limit it ends in (:func:`exu_bicycle.analysis.steady_state.limit_of`).

The quasi-static car limit is the lower of the two axles' (the axle that saturates first
decides: the front gives limit understeer, the rear limit oversteer). Moving the share to the
front moves transfer to the front axle: with load-sensitive tyres its limit falls and the
rear's rises.
"""
from __future__ import annotations

import math
import pathlib

from ..errors import OptionError
from ..export.atomic import check_target
from ..export.tables import write_columns
from ..parameters import Scenario
from ..physics.axle_characteristics import AXLES, axle_limits, has_axle_characteristics
from ..schema import GRAVITY
from .steady_state import MethodOptions, method_scenario, run_method

SHARE_KEY = "vehicle.roll_stiffness_front_share"


def parse_shares(text: str) -> list[float]:
    """``"0.4,0.5,0.6"`` -> [0.4, 0.5, 0.6]: each a number in [0, 1] (OptionError naming
    ``--roll-share`` otherwise)."""
    try:
        shares = [float(part) for part in text.split(",")]
    except ValueError:
        raise OptionError("expected comma-separated numbers in [0, 1], e.g. 0.4,0.7",
                          key="--roll-share", value=text) from None
    if not all(math.isfinite(s) and 0.0 <= s <= 1.0 for s in shares):
        raise OptionError("each share must lie in [0, 1]", key="--roll-share", value=text)
    return shares


def check_balance_car(scenario: Scenario) -> None:
    """The car must have load transfer and load-sensitive tyres (OptionError otherwise)."""
    if not has_axle_characteristics(scenario):
        raise OptionError("needs load transfer (vehicle.cog_height > 0) and load-sensitive "
                          f"tyres (tir or magic_formula); the car has h = "
                          f"{scenario.vehicle.cog_height:g} m, tyres {scenario.tyres.model!r}",
                          key="--roll-share", value=scenario.name)


def roll_share_table(scenario: Scenario, method: str, options: MethodOptions, shares,
                     overrides: dict | None = None) -> tuple[dict, list[str]]:
    """Columns (units in the names) per share and the multibody runs' limit kinds.

    Columns: ``roll_stiffness_front_share`` [-], ``front_limit_ay_m_s2`` and
    ``rear_limit_ay_m_s2`` (quasi-static, each axle), ``quasi_static_limit_ay_m_s2`` (the
    lower), ``multibody_limit_ay_m_s2`` (the largest quasi-steady |a_y| of the run)."""
    columns = {name: [] for name in ("roll_stiffness_front_share", "front_limit_ay_m_s2",
                                     "rear_limit_ay_m_s2", "quasi_static_limit_ay_m_s2",
                                     "multibody_limit_ay_m_s2")}
    kinds = []
    for share in shares:
        car = scenario.updated({SHARE_KEY: share})
        run = method_scenario(car, method, options, overrides)
        check_balance_car(run)
        limits = axle_limits(run)
        state, _ = run_method(car, method, options, overrides)
        values = [share, *(limits[axle] * GRAVITY for axle in AXLES),
                  min(limits.values()) * GRAVITY, state.limit.lateral_acceleration]
        for name, value in zip(columns, values):
            columns[name].append(value)
        kinds.append(state.limit.kind)
    return columns, kinds


def roll_share_lines(columns: dict, kinds: list[str]) -> list[str]:
    """One printed line per share."""
    lines = []
    for i, kind in enumerate(kinds):
        front, rear = columns["front_limit_ay_m_s2"][i], columns["rear_limit_ay_m_s2"][i]
        lines.append(f"share {columns['roll_stiffness_front_share'][i]:g}: quasi-static limit "
                     f"front {front:.2f}, rear {rear:.2f} m/s^2 ({'front' if front < rear else 'rear'}"
                     f" first); multibody {kind} at {columns['multibody_limit_ay_m_s2'][i]:.2f} m/s^2")
    return lines


def roll_share_files(name: str, out: pathlib.Path) -> list[pathlib.Path]:
    """The files :func:`write_roll_share` writes: the table and its figure."""
    return [out / f"{name}_roll_share.csv", out / f"{name}_roll_share.png"]


def write_roll_share(columns: dict, kinds: list[str], run: Scenario, method: str,
                     out: pathlib.Path) -> list[pathlib.Path]:
    """``<name>_roll_share.csv`` and ``<name>_roll_share.png``."""
    from ..plotting import save
    from ..plotting.steady_state import roll_share_figure
    targets = [check_target(path) for path in roll_share_files(run.name, out)]
    meta = {"scenario_name": run.name, "method": method, "multibody_limits": kinds,
            "scenario": run.to_mapping()}
    table = write_columns(targets[0], columns, "exu_bicycle limit balance against the "
                          "roll-stiffness share", meta)
    return [table, save(roll_share_figure(columns, kinds, run, method), targets[1])]


__all__ = ["SHARE_KEY", "check_balance_car", "parse_shares", "roll_share_files",
           "roll_share_lines", "roll_share_table", "write_roll_share"]
