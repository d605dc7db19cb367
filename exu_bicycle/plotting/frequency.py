"""Bode figure: gain and phase of yaw rate and lateral acceleration per radian of road-wheel
steer against frequency, the linear theory as lines and the multibody estimate as markers,
with the estimate's coherence in its own panel."""
from __future__ import annotations

import numpy as np

from ..analysis.frequency import phase_deg, principal_branch
from . import new_figure

PANELS = (("yaw_rate", "yaw rate r", "r/δ [1/s]"),
          ("lateral_acceleration", "lateral acceleration a_y", "a_y/δ [(m/s²)/rad]"))
"""(quantity, title, gain label) of the figure's two columns."""


def bode_figure(studies):
    """Bode figure of one or several frequency studies (one colour each).

    Parameters
    ----------
    studies : FrequencyStudy or list of them
        :class:`exu_bicycle.study.frequency.FrequencyStudy`: ``frequency``, ``multibody``,
        ``coherence``, ``curve`` (the theory on a dense grid) and ``phases_deg()``.

    Returns
    -------
    matplotlib.figure.Figure
        Three rows (gain, phase, coherence) by two columns (r, a_y); logarithmic frequency
        and gain; the legend below the panels.
    """
    if not isinstance(studies, (list, tuple)):
        studies = [studies]
    figure, axes = new_figure(6.4 + 0.25 * len(studies), nrows=3, ncols=2, sharex=True,
                              gridspec_kw={"height_ratios": [3, 3, 1.6]})
    for index, study in enumerate(studies):
        colour = f"C{index}"
        label = study.scenario.name
        mb_phase, _ = study.phases_deg()
        curve = study.curve
        for column, (q, _, _) in enumerate(PANELS):
            theory = np.asarray(curve[q], dtype=complex)
            phase = principal_branch(phase_deg(theory))
            axes[0, column].plot(curve["frequency"], np.abs(theory), color=colour,
                                 label=f"{label} theory")
            axes[1, column].plot(curve["frequency"], phase, color=colour, label=f"{label} theory")
            if study.frequency.size:
                # at most ~40 markers a curve, evenly spread on the logarithmic axis
                every = list(np.unique(np.geomspace(1, study.frequency.size, 40).astype(int) - 1))
                axes[0, column].plot(study.frequency, np.abs(study.multibody[q]), "o",
                                     color=colour, markersize=3.5, markerfacecolor="none",
                                     markevery=every,
                                     label=f"{label} multibody ({study.method})")
                axes[1, column].plot(study.frequency, mb_phase[q], "o", color=colour,
                                     markersize=3.5, markerfacecolor="none", markevery=every,
                                     label=f"{label} multibody ({study.method})")
                axes[2, column].plot(study.frequency, study.coherence[q], ".-", color=colour,
                                     markersize=4, linewidth=0.8, label=label)
    for column, (_q, title, gain_label) in enumerate(PANELS):
        top, middle, bottom = axes[:, column]
        top.set_title(title)
        top.set_ylabel(gain_label)
        middle.set_ylabel("phase [deg]")
        coherence = ("coherence γ² / fit R² [-]" if any(s.method == "stepped" for s in studies)
                     else "coherence γ² [-]")
        bottom.set_ylabel(coherence if column == 0 else "")
        bottom.axhline(0.95, color="0.4", linestyle="--", linewidth=0.8)
        bottom.set_ylim(min(0.9, bottom.get_ylim()[0]), 1.005)
        bottom.set_xlabel("frequency [Hz]")
        top.set_yscale("log")
        for ax in (top, middle, bottom):
            ax.set_xscale("log")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside lower center", ncol=len(studies),
                  fontsize=7)
    names = ", ".join(s.scenario.name for s in studies)
    figure.suptitle(f"{names}: frequency response per radian of road-wheel steer\n"
                    "lines: linear theory; markers: multibody")
    return figure


__all__ = ["PANELS", "bode_figure"]
