"""Figure of the FMVSS 126 procedure: yaw-rate ratios and lateral displacement against the
steering-wheel amplitude, both steer directions, with the standard's limits."""
from __future__ import annotations

from ..analysis.dwell_metrics import DISPLACEMENT_LIMIT_M, RATIO_LIMITS
from . import new_figure


def sine_with_dwell_figure(procedure):
    """Two panels over the amplitude [deg, steering wheel]: the yaw-rate ratios at 1.00 s and
    1.75 s after completion of steer with their limits (dashed), and the lateral displacement at
    1.07 s with its limit from 5A (shaded where it does not apply)."""
    figure, (top, bottom) = new_figure(5.0, nrows=2, sharex=True)
    markers = {"counter-clockwise": "o", "clockwise": "+"}
    colours = {"yaw_rate_ratio_1_00_s": "C0", "yaw_rate_ratio_1_75_s": "C1"}
    for direction, marker in markers.items():
        runs = [r for r in procedure.runs if r["direction"] == direction]
        amplitude = [r["amplitude_steering_wheel_deg"] for r in runs]
        for name, (after, _) in RATIO_LIMITS.items():
            values = [float("nan") if r[name] is None else r[name] for r in runs]
            top.plot(amplitude, values, marker=marker, color=colours[name], markersize=5,
                     linestyle="-" if direction == "counter-clockwise" else ":",
                     label=f"{after:.2f} s after COS, {direction}")
        bottom.plot(amplitude, [float("nan") if r["lateral_displacement_1_07_s_m"] is None
                                else r["lateral_displacement_1_07_s_m"] for r in runs],
                    marker=marker, color="C2", markersize=5,
                    linestyle="-" if direction == "counter-clockwise" else ":", label=direction)
    spun = [r["amplitude_steering_wheel_deg"] for r in procedure.runs if r["spun_out"]]
    if spun:
        top.axvspan(min(spun), max(r["amplitude_steering_wheel_deg"] for r in procedure.runs),
                    color="#f6d5d5", zorder=0, label="the car spun out")
    for name, (after, limit) in RATIO_LIMITS.items():
        top.axhline(limit, color=colours[name], linestyle="--", linewidth=0.9)
        top.annotate(f"limit {limit:g} ({after:.2f} s)", (0.0, limit), xycoords=("axes fraction", "data"),
                     xytext=(4, 3), textcoords="offset points", ha="left", fontsize=7)
        # at the left, where the small amplitudes' ratios are near 0 and no legend goes
    top.set_ylabel("yaw rate / ψ̇_peak [-]")
    top.legend(loc="best", fontsize=7, title_fontsize=7,  # the note where "best" puts it, off the points
               title="ψ̇_peak: the first yaw-rate peak after the steer reverses")
    start = 5.0 * procedure.reference_sw_deg
    bottom.axhline(DISPLACEMENT_LIMIT_M, color="C2", linestyle="--", linewidth=0.9,
                   label=f"limit {DISPLACEMENT_LIMIT_M:g} m (from 5A)")
    bottom.axvspan(0.0, start, color="0.9", zorder=0, label="limit not required (< 5A)")
    bottom.set_xlim(left=0.0)
    bottom.set_ylabel("displacement at 1.07 s [m]")
    bottom.set_xlabel("steering-wheel amplitude [deg]")
    bottom.legend(loc="best", fontsize=7)
    verdict = "passes" if procedure.passes else "FAILS"
    top.set_title(f"{procedure.scenario.name}: FMVSS 126 sine with dwell, A = "
                  f"{procedure.reference_sw_deg:.1f}° at the steering wheel\n"
                  f"the passive car (no ESC) {verdict}")
    return figure
