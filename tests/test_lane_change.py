"""ISO 3888-1 double lane change: the layout's dimensions, the cone check on tracks built to
clip a cone or to miss them all, the command (files, figure, exit codes) and the bisection."""

import numpy as np
import pytest

import exu_bicycle
from exu_bicycle.analysis.manoeuvre_metrics import measure
from exu_bicycle.analysis.path_metrics import cones_touched
from exu_bicycle.cli import main
from exu_bicycle.manoeuvres.lane_change import CONE_RADIUS_M, CONES_PER_LIMIT, cones, layout
from exu_bicycle.result import Result
from tests.conftest import ROOT

SCENARIO = ROOT / "scenarios" / "double_lane_change.toml"


def test_the_layout_follows_iso_3888_1_for_the_vehicle_width():
    """Widths 1.1 w + 0.25, 1.2 w + 0.25, 1.3 w + 0.25; sections 15, 30, 25, 25, 15 + 15 m;
    section 3's right limit 3.5 m left of section 1's, section 5's in line with it."""
    for width in (1.6, 2.0):
        g1, g3, g5 = layout(width, 3.5, 20.0)
        assert g1.left - g1.right == pytest.approx(1.1 * width + 0.25)
        assert g3.left - g3.right == pytest.approx(1.2 * width + 0.25)
        assert g5.left - g5.right == pytest.approx(1.3 * width + 0.25)
        assert (g1.x_start, g1.x_end, g3.x_start, g3.x_end, g5.x_start, g5.x_end) == pytest.approx(
            (20.0, 35.0, 65.0, 90.0, 115.0, 145.0))
        assert g3.right - g1.right == pytest.approx(3.5)
        assert g5.right == pytest.approx(g1.right) and g1.centre == pytest.approx(0.0)
    assert len(cones(layout(1.6, 3.5, 20.0))) == 3 * 2 * CONES_PER_LIMIT


def _straight(y, vehicle, x_from=0.0, x_to=170.0):
    x = np.arange(x_from, x_to, 0.2)
    return x, np.full_like(x, y), np.zeros_like(x)


def test_a_body_edge_past_a_lane_limit_touches_a_cone_and_one_inside_does_not():
    """A straight track along section 1 (lane 2.01 m wide for a 1.6 m car): on the centre line
    the body's sides are 0.205 m inside the limits (cones 0.15 m further out): no cone; shifted
    0.3 m left the left side is 0.095 m past the limit, into the cones' 0.15 m radius."""
    vehicle = exu_bicycle.Scenario().vehicle
    gates = layout(vehicle.width, 3.5, 20.0)
    section_1 = cones(gates[:1])
    x, y, heading = _straight(0.0, vehicle, 0.0, 40.0)
    assert not cones_touched(vehicle, x, y, heading, section_1).any()
    x, y, heading = _straight(0.3, vehicle, 0.0, 40.0)
    touched = cones_touched(vehicle, x, y, heading, section_1)
    assert touched.sum() == CONES_PER_LIMIT  # every cone of the left limit, none on the right
    assert (section_1[touched, 1] > 0).all()
    # the margin is where it should be: 0.14 m past the cone's base edge is no touch
    x, y, heading = _straight(0.205 + CONE_RADIUS_M - 0.01, vehicle, 0.0, 40.0)
    assert cones_touched(vehicle, x, y, heading, section_1).any()
    x, y, heading = _straight(0.205 - 0.01, vehicle, 0.0, 40.0)
    assert not cones_touched(vehicle, x, y, heading, section_1).any()


def _kinematic_result(scenario, shift=0.0):
    """A Result whose CoG runs exactly along the centre line (+ ``shift`` left) with the
    body heading along it: what a perfect driver would do."""
    path = scenario.steer.reference_path(scenario)
    points = path.points()
    heading = np.unwrap(np.arctan2(np.gradient(points[:, 1]), np.gradient(points[:, 0])))
    time = np.arange(len(points)) * 0.01
    columns = {"time_s": time, "x_m": points[:, 0], "y_m": points[:, 1] + shift,
               "heading_deg": np.degrees(heading), "steer_deg": np.zeros_like(time),
               "lateral_acceleration_m_s2": np.zeros_like(time),
               "yaw_rate_deg_s": np.zeros_like(time)}
    return Result(columns=columns, scenario=scenario, info={"spin_time_s": None})


def test_pass_and_fail_of_the_manoeuvre_on_constructed_tracks():
    """The centre line itself passes; the same track 0.35 m to the left clips cones (section
    1's left limit is 0.205 m from the body's side on the centre line); a track that stops
    before the last gate has not completed the course and fails."""
    scenario = exu_bicycle.load_scenario(SCENARIO)
    steer = scenario.steer
    on_line = measure(steer, _kinematic_result(scenario))
    assert on_line["passed"] and on_line["completed"] and on_line["cones_hit"] == 0
    assert abs(on_line["max_lateral_error_m"]) < 0.01
    clipped = measure(steer, _kinematic_result(scenario, shift=0.35))
    assert not clipped["passed"] and clipped["completed"] and clipped["cones_hit"] > 0
    short = _kinematic_result(scenario)
    keep = short["x_m"] < 130.0
    short = Result({k: v[keep] for k, v in short.columns.items()}, scenario, short.info)
    assert short["x_m"][-1] < 145.0
    metrics = measure(steer, short)
    assert not metrics["completed"] and not metrics["passed"]


@pytest.fixture(scope="module")
def command_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("lane_change")
    code = main(["lane-change", str(SCENARIO), "--speed", "50km/h", "--out", str(out)])
    return code, out


def test_the_command_writes_the_path_the_run_and_the_figure(command_run):
    code, out = command_run
    assert code == 0
    files = sorted(p.name for p in out.iterdir())
    assert files == ["double_lane_change_lane_change.csv", "double_lane_change_lane_change.png",
                     "double_lane_change_lane_change_path.csv"]
    path = np.loadtxt(out / "double_lane_change_lane_change_path.csv", delimiter=",",
                      skiprows=2)
    gates = layout(1.6, 3.5, 20.0)
    at_gate_3 = (path[:, 0] >= gates[1].x_start) & (path[:, 0] <= gates[1].x_end)
    assert path[at_gate_3, 1] == pytest.approx(gates[1].centre, abs=1e-6)
    run = exu_bicycle.read_csv(out / "double_lane_change_lane_change.csv")
    assert run["speed_m_s"][0] == pytest.approx(50 / 3.6)
    assert run["x_m"][-1] > gates[-1].x_end  # the run covers the course


def test_the_figure_shows_cones_lane_limits_and_outlines():
    from exu_bicycle.plotting.lane_change import lane_change_figure
    scenario = exu_bicycle.load_scenario(SCENARIO, {"simulation.end_time": 8.0})
    from exu_bicycle.study.lane_change import lane_change_scenario
    scenario = lane_change_scenario(scenario, 80 / 3.6)
    result = exu_bicycle.simulate(scenario)
    metrics = measure(scenario.steer, result)
    figure = lane_change_figure(result, metrics)
    (axes,) = figure.axes
    assert axes.get_xlabel() == "x [m]" and axes.get_ylabel() == "y [m]"
    verdict = "passed" if metrics["passed"] else "FAILED"
    assert verdict in axes.get_title() and "80.0 km/h" in axes.get_title()
    markers = [line for line in axes.lines if line.get_marker() == "^"]
    assert sum(len(line.get_xdata()) for line in markers) == 30
    touched = [line for line in markers if line.get_color() == "red"]
    assert sum(len(line.get_xdata()) for line in touched) == metrics["cones_hit"]
    outlines = [line for line in axes.lines if len(line.get_xdata()) == 5
                and line.get_marker() in ("None", "", None)
                and line.get_xdata()[0] == line.get_xdata()[-1]]
    assert len(outlines) >= 20  # the body every 0.25 s over the ~145 m course
    for outline in outlines:  # each outline is the body's rectangle: width 1.6 m, length 3.94 m
        xy = np.column_stack([outline.get_xdata(), outline.get_ydata()])
        sides = np.hypot(*np.diff(xy, axis=0).T)
        assert sorted(sides) == pytest.approx([1.6, 1.6, 3.94, 3.94], abs=1e-9)


def test_the_limit_speed_by_bisection_brackets_pass_and_fail():
    """On a narrow bracket (17-24 m/s, 1 m/s): the limit passes, limit + tolerance fails."""
    from exu_bicycle.study.lane_change import find_limit
    base = exu_bicycle.load_scenario(SCENARIO)
    limit, rows = find_limit(base, 17.0, 24.0, 1.0)
    assert limit is not None and 17.0 <= limit < 24.0
    passed = {row["speed.initial"]: row["passed"] for row in rows}
    assert passed[limit]
    assert any(speed > limit and not ok and speed - limit <= 1.0 for speed, ok in passed.items())
    assert all(row["status"] == "ok" for row in rows)


@pytest.mark.parametrize("speed", ["fast", "80 mph", "-3m/s", "1000km/h"])
def test_a_speed_without_unit_or_out_of_range_exits_2(tmp_path, capsys, speed):
    code = main(["lane-change", str(SCENARIO), f"--speed={speed}", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "--speed" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
