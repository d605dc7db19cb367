"""The figures of a fit: the log beside the fitted model, channel by channel, with the
residuals underneath; and an external run laid over this one (``compare --against``)."""
from __future__ import annotations

import math

from . import new_figure

#: channel -> (axis label, factor SI -> plotted unit)
LABELS = {"yaw_rate": ("yaw rate r [°/s]", 180.0 / math.pi),
          "lateral_acceleration": ("lateral acceleration a_y [m/s²]", 1.0),
          "sideslip": ("sideslip β [°]", 180.0 / math.pi)}


def fit_figure(log, prediction: dict, title: str, label: str = "fitted model"):
    """Per measured channel: the log (dots) and the model (line) above, model − log below."""
    channels = list(log.channels)
    figure, axes = new_figure(2.6 * len(channels) + 0.6, nrows=2 * len(channels), ncols=1,
                              sharex=True, squeeze=False,
                              gridspec_kw={"height_ratios": [3, 1] * len(channels)})
    for k, name in enumerate(channels):
        text, factor = LABELS[name]
        top, bottom = axes[2 * k, 0], axes[2 * k + 1, 0]
        top.plot(log.time, log.channels[name] * factor, ".", markersize=1.5, color="0.45",
                 label="log")
        top.plot(log.time, prediction[name] * factor, color="C0", label=label)
        top.set_ylabel(text)
        top.legend(loc="best")
        bottom.plot(log.time, (prediction[name] - log.channels[name]) * factor, ".",
                    markersize=1.5, color="C3")
        bottom.set_ylabel("model − log\n" + text[text.index("["):])
    axes[-1, 0].set_xlabel("time [s]")
    axes[0, 0].set_title(title)
    return figure


def against_figure(time, traces: dict, differences: dict, title: str):
    """An external run over this one: for each column, multibody, theory and external above,
    multibody − external and theory − external below. ``traces``: column -> {label: values};
    ``differences``: column -> {label: values}, all on ``time``."""
    names = list(traces)
    figure, axes = new_figure(2.6 * len(names) + 0.6, nrows=2 * len(names), ncols=1,
                              sharex=True, squeeze=False,
                              gridspec_kw={"height_ratios": [3, 1] * len(names)})
    for k, column in enumerate(names):
        top, bottom = axes[2 * k, 0], axes[2 * k + 1, 0]
        for label, values in traces[column].items():
            top.plot(time, values, label=label)
        for label, values in differences[column].items():
            bottom.plot(time, values, label=label)
        top.set_ylabel(column)
        bottom.set_ylabel("difference")
        top.legend(loc="best")
        bottom.legend(loc="best")
    axes[-1, 0].set_xlabel("time [s]")
    axes[0, 0].set_title(title)
    return figure
