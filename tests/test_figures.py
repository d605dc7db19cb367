"""The figures show what they say: checked through their Axes and artists (ticks, legend
entries, what is drawn where), on small hand-made rows where the drawing is the question."""
import numpy as np
import pytest
from matplotlib.contour import ContourSet

from exu_bicycle.analysis.manoeuvre_metrics import measure
from exu_bicycle.plotting.manoeuvres import manoeuvre_figure
from exu_bicycle.theory.manoeuvres import linear_theory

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
    assert len(figure.legends) == 1  # one legend, under the panels
    assert all(ax.get_legend() is None for ax in figure.axes)
    legend = figure.legends[0]
    labels = [text.get_text() for text in legend.get_texts()]
    # all three points underdamped, none spun: no overdamped, unstable or spun-out entry
    assert sorted(labels) == ["linear theory", "multibody", "underdamped"]
    # below every panel: it covers neither points nor the marks' labels
    figure.canvas.draw()
    box = legend.get_window_extent()
    assert all(box.y1 <= ax.get_window_extent().y0 for ax in figure.axes if ax.get_visible())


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


@pytest.mark.parametrize("name, coarse", [
    ("critical", [5.0, 15.0, 25.0, 35.0, 45.0]),  # the pair breaks away from the real axis near 7 m/s
    ("over", [10.0, 20.0, 30.0, 40.0, 50.0]),     # two real roots, one crossing 0 at 41.4 m/s
])
def test_the_root_locus_theory_follows_the_poles_between_the_sampled_speeds(name, coarse):
    """The theory line follows the poles (the exact 2x2 eigenvalues of tests/references) between
    the few linearised speeds, across the breakaway too, instead of a chord between them."""
    from exu_bicycle import load_scenario
    from exu_bicycle.linearisation import theory_locus, theory_modes
    from exu_bicycle.plotting.modes import root_locus_figure
    from tests.conftest import SCENARIOS
    from tests.references.state_space import state_matrices
    car = load_scenario(SCENARIOS / f"{name}.toml", {"speed.mode": "constant"})
    rows = []
    for v in coarse:
        for i, pole in enumerate(theory_modes(car, v).lateral, start=1):
            rows.append({"speed_m_s": v, "mode": f"lateral_{i}", "real_1_s": pole.real,
                         "imag_rad_s": pole.imag, "theory_real_1_s": pole.real,
                         "theory_imag_rad_s": pole.imag})
    figure = root_locus_figure(rows, name, None, theory_locus(car, coarse[0], coarse[-1]))
    lines = [line for line in figure.axes[1].get_lines() if line.get_color() == "0.2"]
    assert len(lines) == 2
    checks = np.linspace(coarse[0] + 0.5, coarse[-1] - 0.5, 79)
    exact = np.array([sorted(np.linalg.eigvals(state_matrices(car.updated({"speed.initial": v}))[0]).real,
                             reverse=True) for v in checks])
    for k, line in enumerate(lines):  # lateral_1: the larger real part
        drawn = np.interp(checks, line.get_xdata(), line.get_ydata())
        # 400 samples: measured within 4e-3 1/s next to the breakaway's square root, 4e-5
        # elsewhere; the chord through the five speeds was 1.0 (over) and 4.7 (critical) 1/s off
        np.testing.assert_allclose(drawn, exact[:, k], atol=0.02)


def _drawn(figure):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    FigureCanvasAgg(figure).draw()
    return figure.canvas.get_renderer()


def _overlap(box, other) -> bool:
    return box.x0 < other.x1 and other.x0 < box.x1 and box.y0 < other.y1 and other.y0 < box.y1


def test_the_steady_turn_legend_covers_no_points():
    """Turns up to 9.2 m/s^2 (where the legend used to sit over the last points): the legend
    is outside both panels."""
    from exu_bicycle.plotting.modes import steady_turn_figure
    rows = [{"steer_deg": d, "lateral_acceleration_m_s2": ay, "natural_frequency_rad_s": w,
             "damping_ratio": z, "settled": True}
            for d, ay, w, z in [(0.25, 0.6, 6.9, 0.72), (1.0, 2.4, 6.1, 0.66), (2.0, 4.8, 5.0, 0.58),
                                (3.0, 7.1, 3.9, 0.50), (3.5, 8.4, 3.0, 0.44), (4.0, 9.0, 2.2, 0.35),
                                (4.2, 9.2, 1.6, 0.30)]]
    figure = steady_turn_figure(rows, "tyre_mf")
    renderer = _drawn(figure)
    legends = figure.legends + [ax.get_legend() for ax in figure.axes if ax.get_legend()]
    assert len(legends) == 1
    box = legends[0].get_window_extent(renderer)
    for ax in figure.axes:
        assert not _overlap(box, ax.get_window_extent(renderer)), "the legend is inside a panel"


@pytest.fixture(scope="module")
def lane_change_run():
    import exu_bicycle
    from exu_bicycle.study.lane_change import lane_change_scenario
    from tests.conftest import SCENARIOS
    scenario = lane_change_scenario(exu_bicycle.load_scenario(SCENARIOS / "double_lane_change.toml"),
                                    80 / 3.6)
    return exu_bicycle.simulate(scenario)


def test_the_lane_change_top_view_shows_every_outline_whole(lane_change_run):
    from exu_bicycle.plotting.lane_change import lane_change_figure
    metrics = measure(lane_change_run.scenario.steer, lane_change_run)
    (axes,) = lane_change_figure(lane_change_run, metrics).axes
    outlines = [line for line in axes.lines if len(line.get_xdata()) == 5
                and line.get_xdata()[0] == line.get_xdata()[-1]]
    assert len(outlines) >= 20
    low, high = axes.get_xlim()
    for outline in outlines:
        assert low <= min(outline.get_xdata()) and max(outline.get_xdata()) <= high


def _scene(result):
    from exu_bicycle.plotting.animation import _Scene, frame_plan
    scene = _Scene(result, frame_plan(result["time_s"], 20, 1.0))
    scene.draw(len(scene.plan) // 2)
    return scene


def test_the_lane_change_animation_draws_the_cones_and_lanes(lane_change_run):
    from exu_bicycle.manoeuvres.lane_change import cones
    scenario = lane_change_run.scenario
    expected = cones(scenario.steer.gates(scenario.vehicle))
    scene = _scene(lane_change_run)
    for ax in (scene.view, scene.overview):
        (drawn,) = [line for line in ax.get_lines() if line.get_marker() == "^"]
        np.testing.assert_array_equal(np.column_stack(drawn.get_data()), expected)
        limits = [line for line in ax.get_lines() if len(line.get_xdata()) == 2
                  and line.get_ydata()[0] == line.get_ydata()[1]]
        assert len(limits) == 2 * len(scenario.steer.gates(scenario.vehicle))  # both sides of each gate


def test_the_animation_text_is_readable_and_its_path_inset_labelled(lane_change_run):
    """At 80 dpi a 640 x 360 frame's texts are at least 9 pt (10 pixels); the path inset has
    its axis labels and ticks like the yaw-rate trace."""
    from exu_bicycle.plotting.animation import FRAME_SIZE_IN
    scene = _scene(lane_change_run)
    renderer = _drawn(scene.figure)
    texts = [text for text in scene.figure.findobj(lambda a: hasattr(a, "get_fontsize")
                                                   and hasattr(a, "get_text"))
             if text.get_text() and text.get_visible()]
    assert texts and min(text.get_fontsize() for text in texts) >= 9
    assert scene.overview.get_xlabel() == "x [m]" and scene.overview.get_ylabel() == "y [m]"
    assert all(label.get_text() for label in scene.overview.get_xticklabels()
               if label.get_visible())
    width = FRAME_SIZE_IN[0] * scene.figure.dpi
    title = scene.figure.get_suptitle()
    box = scene.figure._suptitle.get_window_extent(renderer)
    assert title and 0 <= box.x0 and box.x1 <= width  # the title is not cut at the frame's edges


def test_the_overlay_labels_stay_in_their_panels_and_the_title_in_the_figure(lane_change_run):
    """The double lane change's long description: the title is wrapped inside the figure; the
    lower panel's y label does not reach into the upper panel."""
    from exu_bicycle.plotting.time import overlay_figure
    scenario = lane_change_run.scenario
    figure = overlay_figure(lane_change_run, linear_theory(scenario), 0.99, "underdamped")
    renderer = _drawn(figure)
    top, bottom = figure.axes
    title = top.title.get_window_extent(renderer)
    assert 0 <= title.x0 and title.x1 <= figure.bbox.width, "the title is cut at the edges"
    label = bottom.yaxis.label.get_window_extent(renderer)
    panel = bottom.get_window_extent(renderer)
    assert panel.y0 - 1 <= label.y0 and label.y1 <= panel.y1 + 1, "the y label leaves its panel"


def test_the_sine_with_dwell_instants_stay_inside_the_panel():
    """BOS, COS, COS + 1.00 s and COS + 1.75 s: each label inside the yaw-rate panel (the last
    one used to run past its right edge into the steer axis's tick labels), none on another."""
    import exu_bicycle
    from tests.conftest import SCENARIOS
    scenario = exu_bicycle.load_scenario(SCENARIOS / "sine_with_dwell.toml")
    figure = manoeuvre_figure("instants", exu_bicycle.simulate(scenario), linear_theory(scenario))
    renderer = _drawn(figure)
    top = figure.axes[0]
    panel = top.get_window_extent(renderer)
    labels = [text for text in top.texts if text.get_text().startswith(("BOS", "COS"))]
    assert len(labels) == 4
    boxes = [label.get_window_extent(renderer) for label in labels]
    for label, box in zip(labels, boxes):
        assert panel.x0 <= box.x0 and box.x1 <= panel.x1, label.get_text()
    for i, box in enumerate(boxes):
        assert not any(_overlap(box, other) for other in boxes[i + 1:])


def _procedure():
    """A made-up FMVSS 126 series (A = 18.3°): ratios near 0 at small amplitudes, then a spin."""
    from types import SimpleNamespace

    from exu_bicycle.study.fmvss126 import amplitude_series
    runs = []
    for direction in ("counter-clockwise", "clockwise"):
        for amplitude in amplitude_series(18.3):
            spun = amplitude > 80.0
            ratio = 1.0 if spun else 0.002 * amplitude / 10.0
            runs.append({"direction": direction, "amplitude_steering_wheel_deg": amplitude,
                         "yaw_rate_ratio_1_00_s": ratio, "yaw_rate_ratio_1_75_s": ratio * 1.02,
                         "lateral_displacement_1_07_s_m": min(1.0 + amplitude / 40.0, 4.0),
                         "spun_out": spun})
    return SimpleNamespace(runs=runs, reference_sw_deg=18.3, passes=False,
                           scenario=SimpleNamespace(name="critical"))


def test_the_fmvss126_figure_labels_its_limits_and_keeps_its_note_off_the_points():
    from exu_bicycle.analysis.dwell_metrics import DISPLACEMENT_LIMIT_M
    from exu_bicycle.plotting.fmvss126 import sine_with_dwell_figure
    figure = sine_with_dwell_figure(_procedure())
    renderer = _drawn(figure)
    top, bottom = figure.axes
    labels = [text.get_text() for text in bottom.get_legend().get_texts()]
    assert f"limit {DISPLACEMENT_LIMIT_M:g} m (from 5A)" in labels
    notes = [artist for artist in [*top.texts, top.get_legend()._legend_title_box._text]
             if "ψ̇_peak:" in artist.get_text()]
    assert len(notes) == 1
    note = notes[0].get_window_extent(renderer)
    for line in top.get_lines():
        points = top.transData.transform(np.column_stack(line.get_data()))
        assert not any(note.contains(*point) for point in points), "the note covers a point"


def _steady_state(method, ay, understeer, limit_at):
    """A made-up handling diagram: quasi-steady samples and a limit at sample ``limit_at``."""
    from types import SimpleNamespace
    time = np.linspace(0.0, 100.0, len(ay))
    samples = {"lateral_acceleration_m_s2": np.asarray(ay), "understeer_deg": np.asarray(understeer),
               "time_s": time}
    limit = SimpleNamespace(kind="limit understeer", lateral_acceleration=ay[limit_at],
                            time=time[limit_at])
    return SimpleNamespace(method=method, samples=samples, understeer_gradient_deg_g=0.3,
                           theory_gradient_deg_g=0.3, limit=limit)


def test_the_handling_diagram_keeps_the_past_limit_curves_inside_its_frame():
    """Past the limit U runs to 40° (a car sliding on): the faint curve stops at the frame's
    edge with an arrow head there, the curve up to the limit is whole."""
    from exu_bicycle.plotting.steady_state import handling_diagrams_figure
    ay = np.linspace(0.5, 8.0, 60)
    understeer = 0.03 * ay
    understeer[50:] = np.linspace(understeer[49], 40.0, 10)  # past the limit at sample 49
    figure = handling_diagrams_figure({"critical": {
        "constant-radius": _steady_state("constant-radius", ay, understeer, 49)}})
    ax = figure.axes[0]
    low, high = ax.get_ylim()
    assert high < 5.0  # framed on the curve up to the limit, not on the 40° past it
    for line in ax.get_lines():
        x, y = (np.asarray(values, dtype=float) for values in line.get_data())
        assert np.all((y >= low - 1e-9) & (y <= high + 1e-9)), f"{line.get_label()} leaves the frame"
    arrows = [line for line in ax.get_lines() if line.get_marker() == "^" and not line.get_clip_on()]
    assert len(arrows) == 1 and arrows[0].get_ydata()[0] == pytest.approx(high)


def test_the_wheel_load_figure_draws_the_loaded_columns():
    """A loaded run's figure (plotting/loads.py): the four wheel loads and the two axles' F_x
    in kN, as the result's columns, a dotted line at each start load; a plain run has none
    (study.compare writes it only for a loaded run)."""
    import pathlib

    import exu_bicycle
    from exu_bicycle.plotting.loads import WHEELS, has_loads, wheel_load_figure
    from exu_bicycle.result import COLUMNS, LOADED_COLUMNS, Result
    root = pathlib.Path(__file__).resolve().parents[1]
    scenario = exu_bicycle.load_scenario(root / "scenarios" / "tir_sedan.toml",
                                         {"vehicle.cog_height": 0.55})
    time = np.linspace(0.0, 2.0, 21)
    columns = {name: np.zeros_like(time) for name in COLUMNS}
    columns["time_s"] = time
    loads = {name: 3000.0 + 100.0 * k + 50.0 * time for k, name in enumerate(LOADED_COLUMNS)}
    result = Result(columns={**columns, **loads}, scenario=scenario)
    assert has_loads(result) and not has_loads(Result(columns=columns, scenario=scenario))
    top, bottom = wheel_load_figure(result).axes
    drawn = {line.get_label(): line.get_ydata() for line in top.get_lines()}
    for name, (label, _, _) in WHEELS.items():
        np.testing.assert_allclose(drawn[label], loads[name] / 1e3)
    starts = sorted(float(line.get_ydata()[0]) for line in top.get_lines()
                    if line.get_linestyle() == ":" and len(line.get_ydata()))
    assert starts == sorted(loads[name][0] / 1e3 for name in WHEELS)
    forces = {line.get_label(): line.get_ydata() for line in bottom.get_lines()}
    np.testing.assert_allclose(forces["rear axle"], loads["longitudinal_force_rear_N"] / 1e3)
    assert top.get_ylabel() == "wheel load F_z [kN]"
