"""Handling diagrams (ISO 4138): the understeer δ − l/R against the lateral acceleration, with
the linear theory's line K·a_y, the fit range of the understeer gradient and the limit.

The data are :class:`exu_bicycle.analysis.steady_state.SteadyState` objects (quasi-steady
samples, fitted K, limit); nothing is computed here but the lines' ends.
"""
from __future__ import annotations

import math

import numpy as np

from ..analysis.steady_state import FIT_M_S2, describe, direction
from ..schema import GRAVITY
from . import new_figure

METHOD_STYLES = {"constant-radius": ("C0", "-"), "constant-steer": ("C1", "-"),
                 "constant-speed": ("C2", "-")}
LIMIT_MARKERS = {"limit understeer": "s", "limit oversteer": "^", "spin": "X", "not reached": "o"}
PAST_LIMIT = "past the limit"
"""``gid`` of the faint curves past a limit: cut where they leave the frame (:func:`_frame`)."""


def _signed(state):
    """(|a_y| [m/s^2], U [deg]) of a state's samples, with the turn's sign taken out."""
    sign = direction(state.samples)
    return (np.abs(state.samples["lateral_acceleration_m_s2"]),
            sign * state.samples["understeer_deg"])


def _limit_index(state) -> int:
    """Index of the limit's sample (the last sample if there is no limit time)."""
    times = state.samples["time_s"]
    if not len(times):
        return 0
    if not math.isfinite(state.limit.time):
        return len(times) - 1
    return int(np.argmin(np.abs(times - state.limit.time)))


def _draw(ax, state, colour: str, label: str, limit_label: bool = True) -> None:
    """One method's curve up to its limit (solid; faint past it), its fitted K (in the label)
    and its limit marker."""
    ay, understeer = _signed(state)
    k = state.understeer_gradient_deg_g
    fitted = f", K = {k:.3g} °/g" if math.isfinite(k) else ", K not measured"
    at = _limit_index(state)
    ax.plot(ay[:at + 1], understeer[:at + 1], "-", color=colour, label=f"{label}{fitted}")
    ax.plot(ay[at:], understeer[at:], "-", color=colour, linewidth=0.7, alpha=0.35, gid=PAST_LIMIT)
    limit = state.limit
    if math.isfinite(limit.lateral_acceleration):
        ax.plot([limit.lateral_acceleration], [understeer[at]], LIMIT_MARKERS[limit.kind],
                color=colour, markersize=7, markeredgecolor="k",
                label=f"{limit.kind} at {limit.lateral_acceleration:.2f} m/s²" if limit_label else None)


def _frame(ax, states) -> None:
    """y limits from the curves up to their limits; past the limit the understeer of a car that
    is no longer steady runs off: drawn faint up to where it leaves the frame, then an arrow
    head on the frame's edge says it goes on."""
    values = [0.0]
    for state in states:
        ay, understeer = _signed(state)
        at = _limit_index(state)
        values += [float(np.nanmin(understeer[:at + 1], initial=0.0)),
                   float(np.nanmax(understeer[:at + 1], initial=0.0)),
                   state.theory_gradient_deg_g * float(np.nanmax(ay, initial=0.0)) / GRAVITY]
    low, high = min(values), max(values)
    margin = 0.15 * (high - low) + 0.2
    low, high = low - margin, high + margin
    ax.set_ylim(low, high)
    ax.set_xlim(0.0, 1.05 * _top(states))
    for line in [line for line in ax.get_lines() if line.get_gid() == PAST_LIMIT]:
        x, y = (np.asarray(values, dtype=float) for values in line.get_data())
        outside = np.flatnonzero(~((y >= low) & (y <= high)))
        if not len(outside):
            continue
        k = outside[0]
        edge = high if y[k] > high else low
        if k > 0:  # up to the edge, where it leaves
            x_edge = np.interp(edge, sorted((y[k - 1], y[k])), [x[k - 1], x[k]] if y[k - 1] <= y[k]
                               else [x[k], x[k - 1]])
            x, y = np.append(x[:k], x_edge), np.append(y[:k], edge)
        else:
            x, y = x[:1], np.array([edge])
        line.set_data(x, y)
        ax.plot(x[-1:], y[-1:], "^" if edge == high else "v", color=line.get_color(),
                alpha=0.5, markersize=4, clip_on=False)


def _theory(ax, k_deg_g: float, top: float) -> None:
    span = np.array([0.0, top])
    ax.plot(span, k_deg_g * span / GRAVITY, "--", color="k", linewidth=1.0,
            label=f"linear theory K·a_y, K = {k_deg_g:.3g} °/g")
    ax.axvspan(*FIT_M_S2, color="0.92", zorder=0, label="K fit range")
    ax.axhline(0.0, color="0.6", linewidth=0.6)
    ax.set_xlabel("lateral acceleration |a_y| [m/s²]")
    ax.set_ylabel("understeer δ − l/R [deg]")


def _top(states) -> float:
    tops = [np.nanmax(np.abs(s.samples["lateral_acceleration_m_s2"]), initial=0.0) for s in states]
    return max([1.0, *tops])


def handling_diagram_figure(state, run):
    """One method on one car: U against |a_y| with the theory's K·a_y, the fit range and the
    limit; the title names the car, the method and its manoeuvre."""
    figure, ax = new_figure(3.8)
    colour, _ = METHOD_STYLES[state.method]
    _theory(ax, state.theory_gradient_deg_g, _top([state]))
    _draw(ax, state, colour, f"multibody, {state.method}")
    _frame(ax, [state])
    ax.legend(loc="best", fontsize=7)
    ax.set_title(f"{run.name}: handling diagram (ISO 4138 {state.method})\n{describe(run, state.method)}",
                 fontsize=9)
    return figure


def handling_diagrams_figure(cars: dict):
    """Several cars side by side, each with its methods: ``cars`` maps a car's name to a dict
    method -> SteadyState (one panel per car, the theory's line from the first method's K; the
    limit markers' shapes in the first panel's legend)."""
    from matplotlib.lines import Line2D
    figure, axes = new_figure(5.2, ncols=len(cars), squeeze=False)
    for number, (ax, (name, states)) in enumerate(zip(axes[0], cars.items())):
        first = next(iter(states.values()))
        _theory(ax, first.theory_gradient_deg_g, _top(states.values()))
        for method, state in states.items():
            _draw(ax, state, METHOD_STYLES[method][0], method, limit_label=False)
        _frame(ax, states.values())
        ax.set_xlabel("|a_y| [m/s²]")
        kinds = sorted({s.limit.kind for s in states.values()})
        ax.set_title(f"{name}: {', '.join(kinds)}", fontsize=8)
        handles, labels = ax.get_legend_handles_labels()
        if number == 0:
            handles += [Line2D([], [], linestyle="", marker=marker, color="0.7",
                               markeredgecolor="k", label=kind)
                        for kind, marker in LIMIT_MARKERS.items()]
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=5.5)
    figure.suptitle("Handling diagrams (ISO 4138), multibody model; faint: past the limit")
    return figure


def roll_share_figure(columns: dict, kinds: list, run, method: str):
    """The limit balance against the front roll-stiffness share: each axle's quasi-static limit
    a_y (lines) and the multibody run's largest steady a_y (markers by limit kind,
    :data:`LIMIT_MARKERS`); ``columns`` from
    :func:`exu_bicycle.study.roll_share.roll_share_table`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    figure, ax = new_figure(3.2)
    share = np.asarray(columns["roll_stiffness_front_share"])
    for axle, colour in (("front", "C0"), ("rear", "C3")):
        ax.plot(share, columns[f"{axle}_limit_ay_m_s2"], "-", color=colour, marker=".",
                label=f"{axle} axle limit, quasi-static")
    for kind in dict.fromkeys(kinds):
        chosen = [i for i, k in enumerate(kinds) if k == kind]
        ax.plot(share[chosen], np.asarray(columns["multibody_limit_ay_m_s2"])[chosen],
                LIMIT_MARKERS[kind], color="k", linestyle="none", label=f"multibody: {kind}")
    ax.set_xlabel("front share of the roll stiffness K_φf / K_φ [-]")
    ax.set_ylabel("limit lateral acceleration a_y [m/s^2]")
    ax.legend(fontsize="x-small")
    ax.set_title(f"{run.name}: limit balance, {method}, h = {run.vehicle.cog_height:g} m")
    return figure


__all__ = ["handling_diagram_figure", "handling_diagrams_figure", "roll_share_figure"]
