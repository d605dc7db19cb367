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


def tyre_file_figure(slip, loads, scenario):
    """A car's tyre property files: F_y(α) at several loads, |K_yα|(F_z), |μ_y|(F_z) and
    σ_α(F_z), front file solid, rear dashed.

    Parameters
    ----------
    slip, loads : dict
        :func:`exu_bicycle.physics.tyre_file_curves.slip_table` and
        :func:`~exu_bicycle.physics.tyre_file_curves.load_table`.
    scenario : Scenario

    Returns
    -------
    matplotlib.figure.Figure
    """
    with rc_context(STYLE):
        figure, axes = new_figure(5.6, nrows=2, ncols=2)
        force, stiffness, friction, sigma = axes.ravel()
        styles = {"front": "-", "rear": "--"}
        for axle, style in styles.items():
            curves = [k for k in slip if k.startswith(f"{axle}_Fy_at_")]
            for i, name in enumerate(curves):
                factor = name[len(f"{axle}_Fy_at_"):-len("_Fz0_N")]
                force.plot(slip["slip_angle_deg"], slip[name], style, color=f"C{i}",
                           label=f"{axle}, F_z = {factor} F'_z0")
            for ax, column in ((stiffness, "Ky_N_per_deg"), (friction, "mu_y"),
                               (sigma, "sigma_m")):
                ax.plot(loads["vertical_load_N"], loads[f"{axle}_{column}"], style, color="C0",
                        label=axle)
        force.set_xlabel("slip angle α [deg]")
        force.set_ylabel("tyre lateral force F_y [N]")
        force.legend(fontsize="x-small", loc="upper right")
        for ax, label in ((stiffness, "cornering stiffness |K_yα| [N/deg]"),
                          (friction, "friction coefficient |μ_y| [-]"),
                          (sigma, "relaxation length σ_α [m]")):
            ax.set_xlabel("vertical load F_z [N]")
            ax.set_ylabel(label)
            ax.legend(fontsize="x-small")
            for axle in ("front", "rear"):  # the static tyre load of each axle
                ax.axvline(axle_load(scenario.vehicle, axle) / scenario.vehicle.tyre_count,
                           color="0.6", linewidth=0.6, linestyle=styles[axle])
        figure.suptitle(f"{scenario.name}: tyre property files (one tyre; static loads marked)")
        return figure


def axle_curve_figure(columns, limits, scenario):
    """Axle characteristics with load transfer (Pacejka, *Tire and Vehicle Dynamics*, ch. 1):
    F_yi / F_zi against |α|, front and rear side by side, at the fixed a_y of the table (thin)
    and the handling diagram's curve (bold), each axle's limit a_y / g dotted.

    Parameters
    ----------
    columns : dict
        :func:`exu_bicycle.physics.axle_characteristics.axle_curve_table`.
    limits : dict
        :func:`~exu_bicycle.physics.axle_characteristics.axle_limits` (a_y / g per axle).
    scenario : Scenario

    Returns
    -------
    matplotlib.figure.Figure
    """
    with rc_context(STYLE):
        figure, axes = new_figure(3.0, ncols=2, sharey=True)
        slip = columns["slip_angle_deg"]
        for ax, axle in zip(axes, ("front", "rear")):
            fixed = [k for k in columns if k.startswith(f"{axle}_Fy_per_Fz_at_")]
            for i, name in enumerate(fixed):
                ax.plot(slip, columns[name], color=f"C{i}", linewidth=1.0,
                        label=f"loads at a_y = {name[len(f'{axle}_Fy_per_Fz_at_'):-1]} g")
            ax.plot(slip, columns[f"{axle}_characteristic_Fy_per_Fz"], color="k", linewidth=2.2,
                    label="characteristic (a_y = F_y/F_z g)")
            ax.axhline(limits[axle], color="k", linestyle=":", linewidth=1.0,
                       label=f"limit a_y = {limits[axle]:.3f} g")
            ax.set_title(f"{axle} axle, roll-stiffness share "
                         f"{_share(scenario, axle):g}")
            ax.set_xlabel("slip angle |α| [deg]")
            ax.legend(fontsize="x-small", loc="lower right")
        axes[0].set_ylabel("axle F_y / axle load F_z [-]")
        figure.suptitle(f"{scenario.name}: axle characteristics with load transfer, "
                        f"h = {scenario.vehicle.cog_height:g} m")
        return figure


def _share(scenario, axle: str) -> float:
    """The axle's share of the roll stiffness [-]."""
    front = scenario.vehicle.roll_stiffness_front_share
    return front if axle == "front" else round(1.0 - front, 12)
