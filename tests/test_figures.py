"""The figures show what they say: checked through their Axes and artists (ticks, legend
entries, what is drawn where), on small hand-made rows where the drawing is the question."""
import numpy as np
import pytest
from matplotlib.contour import ContourSet

LANE_CHANGE_PANELS = {"cones_hit": "-", "max_lateral_error_m": "m",
                      "peak_lateral_acceleration_m_s2": "m/s^2"}


def _lane_change_rows():
    """Three lane-change sweep points (entry speed): the theory underdamped throughout."""
    rows = []
    for i, (speed, cones, error, ay) in enumerate([(15.0, 0, 0.28, 4.8), (20.0, 0, 0.63, 7.0),
                                                   (25.0, 1, 1.06, 7.9)]):
        rows.append({"speed.initial": speed, "zeta": 0.99, "stable": True, "spun_out": False,
                     "linearised_damping_ratio": 0.99 - 0.001 * i,
                     "cones_hit": cones, "theory_cones_hit": cones,
                     "max_lateral_error_m": error, "theory_max_lateral_error_m": error * 1.01,
                     "peak_lateral_acceleration_m_s2": ay,
                     "theory_peak_lateral_acceleration_m_s2": ay * 1.02})
    return rows


def test_a_count_panel_has_whole_number_ticks():
    from exu_bicycle.plotting.sweeps import sweep_figure
    figure = sweep_figure(_lane_change_rows(), "speed.initial", metrics=LANE_CHANGE_PANELS)
    cones = figure.axes[1]
    assert cones.get_ylabel() == "cones hit [-]"
    ticks = cones.get_yticks()
    assert len(ticks) >= 2 and np.all(ticks == np.round(ticks)), ticks


def test_the_sweep_legend_has_no_entry_for_what_is_not_drawn():
    from exu_bicycle.plotting.sweeps import sweep_figure
    figure = sweep_figure(_lane_change_rows(), "speed.initial", metrics=LANE_CHANGE_PANELS)
    legend = figure.axes[1].get_legend()
    labels = [text.get_text() for text in legend.get_texts()]
    # all three points underdamped, none spun: no overdamped, unstable or spun-out entry
    assert sorted(labels) == ["linear theory", "multibody", "underdamped"]


def test_the_zeta_panel_shows_the_multibody_damping_ratio():
    from exu_bicycle.plotting.sweeps import sweep_figure
    rows = _lane_change_rows()
    figure = sweep_figure(rows, "speed.initial", metrics=LANE_CHANGE_PANELS)
    zeta = figure.axes[0]
    points = [line for line in zeta.get_lines() if line.get_label() == "multibody"]
    assert len(points) == 1
    np.testing.assert_array_equal(points[0].get_ydata(),
                                  [r["linearised_damping_ratio"] for r in rows])


def test_the_map_colours_large_damping_ratios_as_its_colour_bar_says():
    """ζ ≥ 3 (here up to 8, growing towards the stability limit) is in the colour bar's top
    (yellow) colour, not left white: every grid point's ζ lies in one filled region."""
    from exu_bicycle.plotting.sweeps import ZETA_CAP, sweep_map_figure
    xs, ys = [0.9, 1.0, 1.1, 1.2], [20.0, 25.0, 30.0]
    rows = [{"a.x": x, "speed.initial": y, "zeta": 0.5 + 2.5 * i + 0.1 * j, "stable": True,
             "spun_out": False, "critical_speed_m_s": None}
            for i, x in enumerate(xs) for j, y in enumerate(ys)]
    assert max(r["zeta"] for r in rows) > ZETA_CAP
    figure = sweep_map_figure(rows, "a.x", "speed.initial")
    (filled,) = [c for c in figure.axes[0].collections if isinstance(c, ContourSet) and c.filled]
    paths = filled.get_paths()
    for row in rows:
        inside = [k for k, path in enumerate(paths) if len(path.vertices)
                  and path.contains_point((row["a.x"], row["speed.initial"]), radius=1e-9)]
        assert inside, f"ζ = {row['zeta']:.2f} at ({row['a.x']}, {row['speed.initial']}) is not coloured"
        if row["zeta"] > ZETA_CAP:
            assert inside == [len(paths) - 1]  # the "max" region: the colour bar's top colour
