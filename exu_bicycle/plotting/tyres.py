"""Tyre curves: lateral force against slip angle of the tyre models, front and rear."""
from __future__ import annotations

from matplotlib import rc_context

from ..physics.tyres import axle_load
from . import STYLE, new_figure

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
    with rc_context(STYLE):
        return _draw_tyre_curves(columns, scenario)


def _draw_tyre_curves(columns, scenario):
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
