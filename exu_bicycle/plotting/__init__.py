"""Figures (matplotlib, Agg backend, never a window). Imported only when a figure is drawn.

Every ``*_figure`` function takes computed data (Results, tables) and returns a matplotlib
Figure; :func:`save` writes it. No physics is computed here.
"""
from __future__ import annotations

import math
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

A4_WIDTH_IN = 6.3
"""Text width of an A4 page with 25 mm margins [in]: figures are drawn at this width so the
fonts read at print size."""

STYLE = {"font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9, "legend.fontsize": 8,
         "axes.grid": True, "grid.alpha": 0.3, "lines.linewidth": 1.4, "savefig.dpi": 200}


def new_figure(height_in: float = 3.4, **subplots):
    """A report-width figure and its axes, in the project style."""
    with plt.rc_context(STYLE):
        figure, axes = plt.subplots(figsize=(A4_WIDTH_IN, height_in), constrained_layout=True,
                                    **subplots)
    return figure, axes


def save(figure, path: str | pathlib.Path) -> pathlib.Path:
    """Save as PNG (written beside and renamed, so no half file) and close the figure.

    Raises :class:`exu_bicycle.errors.OutputError` (one line naming the file) if it cannot be
    written."""
    from ..errors import OutputError
    from ..export.atomic import check_target
    path = pathlib.Path(path)
    temporary = path.with_name(f".{path.stem}.tmp{path.suffix}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        check_target(path)
        with plt.rc_context(STYLE):
            figure.savefig(temporary)
        temporary.replace(path)
    except OSError as error:
        temporary.unlink(missing_ok=True)
        raise OutputError.from_os_error(error, path) from None
    finally:
        plt.close(figure)
    return path


def _label(result, zeta: float | None = None) -> str:
    a = result.scenario.vehicle.cog_to_front_axle
    text = f"{result.scenario.name} (a = {a:.2f} m"
    return text + (f", ζ = {zeta:.2f})" if zeta is not None else ")")


def speed_figure(results, zetas=None):
    """Speed vs time of multibody runs (the study's Fig. 2)."""
    figure, axes = new_figure()
    for result in results:
        zeta = (zetas or {}).get(result.scenario.name)
        axes.plot(result.time, result["speed_m_s"],
                  label=f"{_label(result, zeta)}, {result.scenario.speed.mode}")
    steer = results[0].scenario.steer
    axes.axvline(steer.reference_time, color="0.5", linestyle=":", linewidth=1.0)
    axes.set_xlabel("time [s]")
    axes.set_ylabel("speed |V| [m/s]")
    axes.set_title(f"Speed of the CoG, multibody model (reference instant {steer.reference_time:g} s, "
                   "dotted)")
    axes.legend(loc="best")
    return figure


def yaw_rate_figure(results, title: str, zetas=None):
    """Yaw rate vs time of several runs of one kind (the study's Figs. 3 and 4)."""
    figure, axes = new_figure()
    for result in results:
        axes.plot(result.time, result["yaw_rate_deg_s"],
                  label=_label(result, (zetas or {}).get(result.scenario.name)))
    axes.set_xlabel("time [s]")
    axes.set_ylabel("yaw rate r [°/s]")
    axes.set_title(title)
    axes.legend(loc="best")
    return figure


def damping_text(zeta: float | None, damping: str) -> str:
    """"ζ = 0.649 (underdamped)", or "unstable (past the critical speed)" when the linear car
    has no ζ (None or NaN: k <= 0)."""
    if zeta is None or not math.isfinite(zeta):
        return "unstable (past the critical speed)"
    return f"ζ = {zeta:.3f} ({damping})"


def overlay_figure(multibody, theory, zeta: float | None, damping: str):
    """Multibody and theory yaw rate of one car, and their difference (Figs. 5-7).

    ``zeta`` is the theory's damping ratio (None past the critical speed) and ``damping`` its
    class. A multibody run that spun out has its spin time marked by a vertical line (in the
    legend and the title): its yaw rate after it is that of a car sliding sideways.
    """
    figure, (top, bottom) = new_figure(4.2, nrows=2, sharex=True,
                                       gridspec_kw={"height_ratios": [3, 1]})
    top.plot(multibody.time, multibody["yaw_rate_deg_s"],
             label=f"multibody (Exudyn), {multibody.scenario.speed.mode} speed")
    stable = theory.info.get("stable", True)
    top.plot(theory.time, theory["yaw_rate_deg_s"], linestyle="--",
             label=f"linear theory, V = {theory.info.get('speed_m_s', 0.0):.4g} m/s"
                   + ("" if stable else ", unstable: grows without bound"))
    top.set_ylabel("yaw rate r [°/s]")
    name = multibody.scenario.name
    title = (f"{name}: a = {multibody.scenario.vehicle.cog_to_front_axle:.2f} m, "
             f"{damping_text(zeta, damping)},\n{multibody.scenario.steer.describe()}")
    spin_time = multibody.info.get("spin_time_s") if multibody.info.get("spun_out") else None
    if spin_time is not None:
        spin = f"multibody spun out at {spin_time:g} s"
        for ax in (top, bottom):
            ax.axvline(spin_time, color="C3", linestyle=":", linewidth=1.2,
                       label=spin if ax is top else None)
        title += f"\n{spin} (|sideslip| > {multibody.info.get('spin_sideslip_deg', 30):g}°)"
    top.set_title(title)
    top.legend(loc="best")
    bottom.plot(multibody.time, multibody["yaw_rate_deg_s"] - theory["yaw_rate_deg_s"], color="0.3")
    bottom.set_xlabel("time [s]")
    bottom.set_ylabel("multibody − theory [°/s]")
    return figure


def tyre_curve_figure(columns, scenario):
    """Lateral force vs slip angle, front and rear axle side by side.

    Parameters
    ----------
    columns : dict
        :func:`exu_bicycle.physics.tyres.tyre_curve_table`: ``slip_angle_deg`` and
        ``<model>_front_N`` / ``<model>_rear_N`` for each model.
    scenario : Scenario
        Its tyre model is drawn bold, the other models faint behind it.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from ..physics.tyres import axle_load
    with plt.rc_context(STYLE):
        return _draw_tyre_curves(columns, scenario, axle_load)


def _draw_tyre_curves(columns, scenario, axle_load):
    figure, axes = new_figure(3.0, ncols=2, sharey=True)
    chosen = scenario.tyres.model
    models = [k[: -len("_front_N")] for k in columns if k.endswith("_front_N")]
    colours = {m: f"C{i}" for i, m in enumerate(models)}
    for ax, axle in zip(axes, ("front", "rear")):
        for model in sorted(models, key=lambda m: m == chosen):  # the chosen one on top
            bold = model == chosen
            ax.plot(columns["slip_angle_deg"], columns[f"{model}_{axle}_N"], color=colours[model],
                    linewidth=2.2 if bold else 1.0, alpha=1.0 if bold else 0.35,
                    label=model + (" (scenario)" if bold else ""), zorder=3 if bold else 2)
        ax.set_title(f"{axle} axle, static load {axle_load(scenario.vehicle, axle):.0f} N")
        ax.set_xlabel("slip angle α [deg]")
        ax.axhline(0.0, color="0.5", linewidth=0.6)
        ax.axvline(0.0, color="0.5", linewidth=0.6)
    axes[0].set_ylabel("lateral force F_y [N]")
    handles, labels = axes[0].get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda i: models.index(labels[i].split(" ")[0]))
    axes[0].legend([handles[i] for i in order], [labels[i] for i in order], loc="lower left")
    figure.suptitle(f"{scenario.name}: tyre lateral force, a = "
                    f"{scenario.vehicle.cog_to_front_axle:g} m")
    return figure


SPUN_MARK_HEIGHT = 0.03
"""Height of the spun-out crosses in a sweep panel, as a fraction of the axes (not data, so
they do not scale the axis)."""

_REGIONS = {"underdamped": "#d6e6f5", "overdamped": "#fbe3c8", "unstable": "#dddddd"}


def _region(row) -> str:
    if not row["stable"] or row["zeta"] is None:
        return "unstable"
    return "underdamped" if row["zeta"] < 1.0 else "overdamped"


def _shade_regions(axes, x, rows) -> None:
    """Shade the x ranges where the theory is under-/overdamped or unstable; ζ = 1 dashed."""
    import numpy as np
    kinds = [_region(r) for r in rows]
    edges = np.concatenate([[x[0]], 0.5 * (x[1:] + x[:-1]), [x[-1]]])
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

    ``metrics``: {name: unit} of the panels (a manoeuvre's ``SWEEP_PANELS`` with their units;
    default the step's steady yaw gain, overshoot and response time); the theory's values are
    the rows' ``theory_<name>``.

    Theory as lines, multibody as points; where the multibody car spun out it has no
    metrics, and a cross at the foot of the panel marks the point instead. The background is
    blue where the theory is underdamped, orange where overdamped, grey where unstable, with
    ζ = 1 dashed. ``marks`` labels particular values of the key (e.g. the study's cars).
    """
    import numpy as np
    from matplotlib.patches import Patch
    numeric = all(isinstance(r[key], (int, float)) and not isinstance(r[key], bool) for r in rows)
    rows = sorted(rows, key=lambda r: r[key]) if numeric else list(rows)
    labels = [str(r[key]) for r in rows]
    x = np.array([r[key] for r in rows], dtype=float) if numeric else np.arange(len(rows), dtype=float)

    def column(name):
        return np.array([np.nan if r[name] is None else r[name] for r in rows], dtype=float)
    figure, axes = new_figure(5.2, nrows=2, ncols=2, sharex=True)
    if metrics is None:
        metrics = {"yaw_gain_1_s": "1/s", "overshoot_percent": "%", "response_time_s": "s"}
    panels = [("ζ [-]", "zeta", None)] + [(metric_label(name, unit), f"theory_{name}", name)
                                         for name, unit in list(metrics.items())[:3]]
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    spun = np.array([bool(r["spun_out"]) for r in rows])
    for ax, (label, theory, multibody) in zip(axes.flat, panels):
        _shade_regions(ax, x, rows)
        ax.plot(x, column(theory), color="C0", label="linear theory", zorder=3)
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
        if multibody:  # near the stability limit the theory runs away: keep the points readable
            values = np.append(column(multibody), np.nan)
            top = np.nanmax(np.abs(values)) if np.isfinite(values).any() else np.nan
            if np.isfinite(top) and np.nanmax(np.append(np.abs(column(theory)), 0.0)) > 3.0 * top:
                ax.set_ylim(min(0.0, np.nanmin(values) * 1.2), 1.5 * top)
        if not numeric:
            ax.set_xticks(x, labels)
        for name, value in (marks or {}).items():
            ax.axvline(value, color="k", linewidth=0.8, zorder=2)
            ax.annotate(name, (value, 1.0), xycoords=("data", "axes fraction"), xytext=(2, -10),
                        textcoords="offset points", fontsize=7)
    for ax in axes[1]:
        ax.set_xlabel(f"{key} [{_unit_of(key)}]")
    handles, labels = axes.flat[1].get_legend_handles_labels()
    handles += [Patch(color=c, label=k) for k, c in _REGIONS.items()]
    axes.flat[1].legend(handles=handles, loc="best", fontsize=7)
    figure.suptitle(f"Sweep of {key}: theory (lines) and multibody (points)")
    return figure


def sweep_map_figure(rows, key_x: str, key_y: str):
    """Map of the theory's damping ratio over two varied keys (colours capped at ζ = 3), with
    the stability boundary (red; the exact critical speed where one key is the speed) and
    ζ = 1 (white dashed); spun multibody runs are crossed."""
    import numpy as np
    from matplotlib.lines import Line2D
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
    filled = axes.contourf(X, Y, np.minimum(zeta, 3.0), levels=np.linspace(0.0, 3.0, 31),
                           cmap="viridis", extend="max")
    figure.colorbar(filled, ax=axes, label="damping ratio ζ [-] (theory; ≥ 3 in yellow)")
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


def _unit_of(key: str) -> str:
    from ..parameters import Scenario
    table, _, name = key.partition(".")
    cls = Scenario.tables().get(table)
    for k in getattr(cls, "KEYS", ()):
        if k.name == name:
            return k.unit or "-"
    return "-"
