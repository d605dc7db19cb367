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
    """Save as PNG (written beside and renamed, so no half file) and close the figure."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.stem}.tmp{path.suffix}")
    with plt.rc_context(STYLE):
        figure.savefig(temporary)
    plt.close(figure)
    temporary.replace(path)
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
    axes.set_title("Speed of the CoG, multibody model (steer at "
                   f"{steer.reference_time:.3g} s, dotted)")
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


def overlay_figure(multibody, theory, zeta: float, damping: str):
    """Multibody and theory yaw rate of one car, and their difference (Figs. 5-7)."""
    figure, (top, bottom) = new_figure(4.2, nrows=2, sharex=True,
                                       gridspec_kw={"height_ratios": [3, 1]})
    top.plot(multibody.time, multibody["yaw_rate_deg_s"],
             label=f"multibody (Exudyn), {multibody.scenario.speed.mode} speed")
    top.plot(theory.time, theory["yaw_rate_deg_s"], linestyle="--",
             label=f"linear theory, V = {theory.info.get('speed_m_s', 0.0):.4g} m/s")
    top.set_ylabel("yaw rate r [°/s]")
    name = multibody.scenario.name
    top.set_title(f"{name}: a = {multibody.scenario.vehicle.cog_to_front_axle:.2f} m, "
                  f"ζ = {zeta:.3f} ({damping}), steer {math.degrees(multibody.scenario.steer.angle):.3g}°")
    top.legend(loc="best")
    bottom.plot(multibody.time, multibody["yaw_rate_deg_s"] - theory["yaw_rate_deg_s"], color="0.3")
    bottom.set_xlabel("time [s]")
    bottom.set_ylabel("difference [°/s]")
    return figure


def tyre_curve_figure(columns, scenario):
    """Lateral force vs slip angle, front and rear axle side by side.

    Parameters
    ----------
    columns : dict
        :func:`exu_bicycle.tyres.tyre_curve_table`: ``slip_angle_deg`` and
        ``<model>_front_N`` / ``<model>_rear_N`` for each model.
    scenario : Scenario
        Its tyre model is drawn bold, the other models faint behind it.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from .tyres import axle_load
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
