"""Sweep figures: the damping ratio and a manoeuvre's metrics against one swept key (theory as
lines, multibody as points), and the damping-ratio map over two keys."""
from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from ..analysis.manoeuvre_metrics import metric_units
from ..manoeuvres import (
    SHAPES,
    LaneChange,
    Path,
    Pulse,
    Ramp,
    Sine,
    SineWithDwell,
    Step,
    SweptSine,
    Table,
)
from ..manoeuvres.registry import ByManoeuvre
from ..parameters import Scenario
from . import new_figure, save

SPUN_MARK_HEIGHT = 0.03
"""Height of the spun-out crosses in a sweep panel, as a fraction of the axes (not data, so
they do not scale the axis)."""

_REGIONS = {"underdamped": "#d6e6f5", "overdamped": "#fbe3c8", "unstable": "#dddddd"}

ZETA_CAP = 3.0
"""The damping-ratio map's colours end at ζ = 3 (ζ -> infinity at the stability limit);
larger values take the colour bar's top colour."""

SWEEP_MARGINS_IN = {"left": 0.72, "right": 0.1, "bottom": 0.47, "top": 0.44}
"""Margins of the one-key sweep figure [in] (fixed: the figure's panels, labels and legend are
laid out the same whatever the data, so matplotlib's constrained layout, a third of the cost
of drawing the figure, is not needed); between panels ``SWEEP_SPACING``."""
SWEEP_SPACING = {"wspace": 0.36, "hspace": 0.1}
"""Space between the sweep figure's panels, as a fraction of a panel's width and height."""
SWEEP_LEGEND_IN = 0.42
"""Height [in] of the band under the panels that holds the sweep figure's legend (outside
the panels: inside one it covered the marks' labels and, near a stability limit, points)."""

MULTIBODY_ZETA = "linearised_damping_ratio"
"""The row column of the multibody car's damping ratio (Exudyn's linearisation at the point),
drawn as points on the ζ panel."""


def _region(row) -> str:
    if not row["stable"] or row["zeta"] is None:
        return "unstable"
    return "underdamped" if row["zeta"] < 1.0 else "overdamped"


def _shade_regions(axes, x, rows, pad: float = 0.0) -> None:
    """Shade the x ranges where the theory is under-/overdamped or unstable (``pad`` beyond the
    first and last x); ζ = 1 dashed."""
    kinds = [_region(r) for r in rows]
    edges = np.concatenate([[x[0] - pad], 0.5 * (x[1:] + x[:-1]), [x[-1] + pad]])
    start = 0
    for i in range(1, len(kinds) + 1):
        if i == len(kinds) or kinds[i] != kinds[start]:
            axes.axvspan(edges[start], edges[i], color=_REGIONS[kinds[start]], zorder=0, linewidth=0)
            start = i
    zeta = np.array([np.nan if r["zeta"] is None else r["zeta"] for r in rows])
    for i in range(len(x) - 1):
        if np.isfinite(zeta[i]) and np.isfinite(zeta[i + 1]) and (zeta[i] - 1) * (zeta[i + 1] - 1) < 0:
            crossing = x[i] + (1 - zeta[i]) / (zeta[i + 1] - zeta[i]) * (x[i + 1] - x[i])
            axes.axvline(crossing, color="0.3", linestyle="--", linewidth=0.8, zorder=1)


LABELS = {"yaw_gain_1_s": "steady yaw gain r/δ [1/s]", "overshoot_percent": "overshoot [%]",
          "response_time_s": "yaw-rate response time [s]"}
"""Axis labels of metrics whose names do not say it all (others: the name and its unit)."""


def metric_label(name: str, unit: str) -> str:
    """An axis label for a metric: :data:`LABELS`, else its name in words with its unit."""
    if name in LABELS:
        return LABELS[name]
    words = name
    for suffix in ("_deg_s_per_deg", "_m_s2_per_deg", "_deg_s", "_m_s2", "_deg_g", "_deg", "_m_s",
                   "_1_s", "_s", "_m", "_percent"):
        if words.endswith(suffix):
            words = words[: -len(suffix)]
            break
    return f"{words.replace('_', ' ')} [{unit}]"


def sweep_figure(rows, key: str, marks: dict[str, float] | None = None,
                 metrics: dict[str, str] | None = None):
    """ζ and up to three manoeuvre metrics against one varied key.

    ``metrics``: {name: unit} of the panels (a manoeuvre's :func:`panels` with their units;
    default the step's steady yaw gain, overshoot and response time); the theory's values are
    the rows' ``theory_<name>``.

    Theory as lines, multibody as points (on the ζ panel the damping ratio of Exudyn's
    linearisation at the point); where the multibody car spun out it has no
    metrics, and a cross at the foot of the panel marks the point instead. The background is
    blue where the theory is underdamped, orange where overdamped, grey where unstable, with
    ζ = 1 dashed. ``marks`` labels particular values of the key (e.g. the study's cars). A key
    of text values (``steer.shape``, ``speed.mode``) is drawn as categories in the rows' order,
    the theory as a dash per category instead of a line. A row without a panel's column
    (another manoeuvre's metric) has no value there.
    """
    numeric = all(isinstance(r[key], (int, float)) and not isinstance(r[key], bool) for r in rows)
    rows = sorted(rows, key=lambda r: r[key]) if numeric else list(rows)
    labels = [str(r[key]) for r in rows]
    x = np.array([r[key] for r in rows], dtype=float) if numeric else np.arange(len(rows), dtype=float)

    def column(name):
        return np.array([np.nan if r.get(name) is None else r[name] for r in rows], dtype=float)
    if metrics is None:
        metrics = {"yaw_gain_1_s": "1/s", "overshoot_percent": "%", "response_time_s": "s"}
    zeta_points = MULTIBODY_ZETA if any(r.get(MULTIBODY_ZETA) is not None for r in rows) else None
    panels = [("ζ [-]", "zeta", zeta_points)] + [(metric_label(name, unit), f"theory_{name}", name)
                                         for name, unit in list(metrics.items())[:3]]
    rows_of_panels = 1 if len(panels) <= 2 else 2  # the bottom row carries the x labels
    height = 2.9 * rows_of_panels - 0.6 * (rows_of_panels - 1) + SWEEP_LEGEND_IN
    figure, axes = new_figure(height, nrows=rows_of_panels, ncols=2, sharex=True, squeeze=False)
    figure.set_layout_engine(None)  # fixed margins (SWEEP_MARGINS_IN)
    width, margins = figure.get_figwidth(), SWEEP_MARGINS_IN
    bottom = margins["bottom"] + SWEEP_LEGEND_IN
    figure.subplots_adjust(left=margins["left"] / width, right=1.0 - margins["right"] / width,
                           bottom=bottom / height, top=1.0 - margins["top"] / height,
                           **SWEEP_SPACING)
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    spun = np.array([bool(r["spun_out"]) for r in rows])
    for ax, (label, theory, multibody) in zip(axes.flat, panels):
        _shade_regions(ax, x, rows, pad=0.0 if numeric else 0.5)  # categories: a cell each
        ax.plot(x, column(theory), *(() if numeric else ("_",)), color="C0", markersize=14,
                label="linear theory", zorder=3)
        if multibody:
            values = column(multibody)
            ax.plot(x[~spun], values[~spun], "o", color="C1", markersize=3, label="multibody", zorder=4)
            if spun.any():  # no steady state, no metrics: a cross at the foot of the panel
                ax.plot(x[spun], np.full(spun.sum(), SPUN_MARK_HEIGHT), "x", color="C3", markersize=4,
                        label="multibody, spun out", zorder=4, clip_on=False,
                        transform=ax.get_xaxis_transform())
        ax.set_ylabel(label)
        if theory == "zeta" and np.nanmax(np.append(column("zeta"), 0.0)) > 3.0:
            ax.set_ylim(0.0, 3.0)  # ζ -> infinity as k -> 0 at the stability limit
        if multibody and theory != "zeta":  # near the stability limit the theory runs away:
            # keep the points readable
            values = np.append(column(multibody), np.nan)
            top = np.nanmax(np.abs(values)) if np.isfinite(values).any() else np.nan
            if np.isfinite(top) and np.nanmax(np.append(np.abs(column(theory)), 0.0)) > 3.0 * top:
                ax.set_ylim(min(0.0, np.nanmin(values) * 1.2), 1.5 * top)
        if multibody and _counts(np.append(column(theory), column(multibody))):
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # cones hit: no 0.5 ticks
        if not numeric:
            ax.set_xticks(x, labels)
            ax.set_xlim(-0.5, len(rows) - 0.5)
        for name, value in (marks or {}).items():
            ax.axvline(value, color="k", linewidth=0.8, zorder=2)
            # along the line, from the top: neighbouring marks (0.12 m apart on the CoG
            # sweep) cannot run into each other
            ax.annotate(name, (value, 1.0), xycoords=("data", "axes fraction"), xytext=(2, -3),
                        textcoords="offset points", fontsize=7, rotation=90, ha="left",
                        va="top")
    for ax in axes[-1]:
        ax.set_xlabel(f"{key} [{_unit_of(key)}]")
    handles = {}  # one entry per thing drawn somewhere: no empty entries
    for ax in axes.flat[: len(panels)]:
        for line in ax.get_lines():
            if not line.get_label().startswith("_") and np.isfinite(
                    np.asarray(line.get_ydata(), dtype=float)).any():
                handles.setdefault(line.get_label(), line)
    shown = {_region(r) for r in rows}
    handles.update({k: Patch(color=c, label=k) for k, c in _REGIONS.items() if k in shown})
    figure.legend(handles=list(handles.values()), loc="lower center", ncol=3, fontsize=7,
                  frameon=False, bbox_to_anchor=(0.5, 0.0))
    figure.suptitle(f"Sweep of {key}: theory ({'lines' if numeric else 'dashes'}) and multibody (points)")
    return figure


def sweep_map_figure(rows, key_x: str, key_y: str):
    """Map of the theory's damping ratio over two varied keys (colours capped at ζ = 3), with
    the stability boundary (red; the exact critical speed where one key is the speed) and
    ζ = 1 (white dashed); spun multibody runs are crossed."""
    xs = sorted({r[key_x] for r in rows})
    ys = sorted({r[key_y] for r in rows})
    zeta = np.full((len(ys), len(xs)), np.nan)
    stable = np.zeros_like(zeta)
    for r in rows:
        i, j = ys.index(r[key_y]), xs.index(r[key_x])
        zeta[i, j] = np.nan if r["zeta"] is None else r["zeta"]
        stable[i, j] = 1.0 if r["stable"] else 0.0
    figure, axes = new_figure(4.2)
    X, Y = np.meshgrid(xs, ys)
    # above the cap (not at it: a value on the top level is left out) -> the "max" colour
    filled = axes.contourf(X, Y, np.minimum(zeta, 2.0 * ZETA_CAP),
                           levels=np.linspace(0.0, ZETA_CAP, 31), cmap="viridis", extend="max")
    figure.colorbar(filled, ax=axes, label=f"damping ratio ζ [-] (theory; ≥ {ZETA_CAP:g} in yellow)")
    handles = []
    if np.nanmin(zeta) < 1.0 < np.nanmax(zeta):
        axes.contour(X, Y, zeta, levels=[1.0], colors="w", linestyles="--", linewidths=1.0)
        handles.append(Line2D([], [], color="w", linestyle="--", label="ζ = 1"))
    if 0.0 < stable.mean() < 1.0:
        if key_y == "speed.initial" and any(r["critical_speed_m_s"] for r in rows):
            boundary = sorted({(r[key_x], r["critical_speed_m_s"]) for r in rows if r["critical_speed_m_s"]})
            axes.plot(*zip(*boundary), color="r", linewidth=2.0)
        else:
            axes.contour(X, Y, stable, levels=[0.5], colors="r", linewidths=2.0)
        handles.append(Line2D([], [], color="r", linewidth=2.0, label="stability limit (theory)"))
    spun = [(r[key_x], r[key_y]) for r in rows if r["spun_out"]]
    if spun:
        handles.append(axes.plot(*zip(*spun), "x", color="r", markersize=4,
                                 label="multibody spun out")[0])
    axes.set_ylim(min(ys), max(ys))
    if handles:
        axes.legend(handles=handles, loc="upper left", facecolor="0.85")
    axes.set_xlabel(f"{key_x} [{_unit_of(key_x)}]")
    axes.set_ylabel(f"{key_y} [{_unit_of(key_y)}]")
    axes.set_title("Damping ratio of the linear theory over two keys")
    return figure


def _counts(values) -> bool:
    """Whether the finite ``values`` are all whole numbers (a count such as cones hit)."""
    finite = values[np.isfinite(values)]
    return bool(finite.size) and bool(np.all(finite == np.round(finite)))


def _unit_of(key: str) -> str:
    table, _, name = key.partition(".")
    cls = Scenario.tables().get(table)
    for k in getattr(cls, "KEYS", ()):
        if k.name == name:
            return k.unit or "-"
    return "-"


PANELS: ByManoeuvre[tuple] = ByManoeuvre("sweep panels", default=None)
"""Manoeuvre class -> up to three of its metrics drawn against a swept key (theory as lines,
multibody as points); by default its first three metrics."""
PANELS.register(Step, ("yaw_gain_1_s", "overshoot_percent", "response_time_s"))
PANELS.register(Ramp, ("understeer_gradient_deg_g", "steer_at_0_3g_deg",
                       "max_lateral_acceleration_m_s2"))
for _cls in (Sine, Pulse):
    PANELS.register(_cls, ("yaw_rate_gain_deg_s_per_deg", "lateral_acceleration_gain_m_s2_per_deg",
                           "yaw_rate_lag_s"))
PANELS.register(SweptSine, ("peak_yaw_rate_deg_s", "peak_lateral_acceleration_m_s2"))
PANELS.register(SineWithDwell, ("yaw_rate_ratio_1_00_s", "yaw_rate_ratio_1_75_s",
                                "lateral_displacement_1_07_s_m"))
PANELS.register(Table, ("peak_yaw_rate_deg_s", "peak_lateral_acceleration_m_s2", "peak_sideslip_deg"))
PANELS.register(Path, ("settled_steer_deg", "settled_lateral_error_m",
                       "peak_lateral_acceleration_m_s2"))
PANELS.register(LaneChange, ("cones_hit", "max_lateral_error_m", "peak_lateral_acceleration_m_s2"))


def panels(steer) -> tuple[str, ...]:
    """The names of a manoeuvre's sweep panels (:data:`PANELS`)."""
    names = PANELS[steer]
    return tuple(metric_units(steer))[:3] if names is None else names


def panel_metrics(steer) -> dict[str, str]:
    """{name: unit} of a manoeuvre's panels (the metrics :func:`sweep_figure` draws)."""
    units = metric_units(steer)
    return {name: units[name] for name in panels(steer)}


def shared_metrics(shapes) -> dict[str, str]:
    """{name: unit} of the metrics every manoeuvre class of ``shapes`` has, at most three: the
    first one's panels among them, then its other shared metrics (step and sine: the peak yaw
    rate only). Empty if they share none (the figure then shows ζ alone)."""
    first, *others = shapes
    units, other_units = metric_units(first), [metric_units(other) for other in others]
    shared = [name for name in units if all(name in other for other in other_units)]
    ordered = [name for name in panels(first) if name in shared]
    ordered += [name for name in shared if name not in ordered]
    return {name: units[name] for name in ordered[:3]}


def shape_groups(rows, steer) -> dict[type, list]:
    """A sweep's rows by manoeuvre class, in first-seen order: a row's ``steer.shape`` where
    the shape is varied, else the base scenario's manoeuvre ``steer``."""
    groups: dict[type, list] = {}
    for row in rows:
        shape = SHAPES[row["steer.shape"]] if "steer.shape" in row else type(steer)
        groups.setdefault(shape, []).append(row)
    return groups


def sweep_metrics(rows, steer) -> dict[str, str]:
    """{name: unit} of the panels of a one-key sweep figure: the manoeuvre's panel metrics
    (:func:`panel_metrics`), or, if the rows hold several manoeuvres (``steer.shape`` varied),
    the metrics they share (:func:`shared_metrics`)."""
    shapes = list(shape_groups(rows, steer))
    return panel_metrics(shapes[0]) if len(shapes) == 1 else shared_metrics(shapes)


def save_sweep_figures(rows, keys, stem, steer) -> list:
    """Draw and save the figure of a sweep's rows: the manoeuvre's panel metrics over the one key
    that varies (``<stem>_sweep.png``), or the damping-ratio map over two numeric keys
    (``<stem>_sweep_map.png``); none for more. ``steer`` is the base scenario's manoeuvre.

    Where ``steer.shape`` is varied: alone, one figure over the shapes with the metrics they
    share (:func:`sweep_metrics`); with other keys, the figure of each shape's rows over them
    as above, named ``<stem>_<shape>_sweep.png`` (``_sweep_map.png``). Returns the paths."""
    groups = shape_groups(rows, steer)
    others = [k for k in keys if k != "steer.shape"]
    if len(groups) > 1 and any(len({str(r[k]) for r in rows}) > 1 for k in others):
        return [path for shape, group in groups.items()
                for path in _save_figures(group, others, f"{stem}_{shape.SHAPE}", shape)]
    return _save_figures(rows, keys, stem, steer)


def _save_figures(rows, keys, stem, steer) -> list:
    """:func:`save_sweep_figures` of rows of one manoeuvre, or of one key (the shape) alone."""
    varying = [k for k in keys if len({str(r[k]) for r in rows}) > 1]
    numeric = all(isinstance(r[k], (int, float)) for r in rows for k in varying)
    if len(varying) == 1:
        return [save(sweep_figure(rows, varying[0], metrics=sweep_metrics(rows, steer)),
                     f"{stem}_sweep.png")]
    if len(varying) == 2 and numeric:
        return [save(sweep_map_figure(rows, *varying), f"{stem}_sweep_map.png")]
    return []
