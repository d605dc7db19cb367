"""Modes of the multibody car from Exudyn's linearisation: against the closed form at straight
running, the critical speed, and the modes about steady turns against an independent
body-frame Jacobian of the reference ODE (tests/references/steady_turn.py)."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import exu_bicycle
from exu_bicycle.analysis.modes import pair_frequency_damping, pair_modes
from exu_bicycle.linearisation import steady_turn, straight_running
from exu_bicycle.theory.bicycle import characteristic_speed, yaw_equation
from tests.conftest import SCENARIOS, main_in_process
from tests.conftest import csv_rows as _rows
from tests.references import steady_turn as reference

#: (CoG to front axle a [m], speed [m/s]) not used by any scenario file: complex pairs
#: (a < 1.1), near critical damping and real (overdamped) pairs (a > 1.2)
HIDDEN = [(0.93, 27.0), (1.04, 38.5), (1.12, 21.0), (1.21, 30.0), (1.25, 24.5)]


def constant(name, **overrides):
    return exu_bicycle.load_scenario(SCENARIOS / f"{name}.toml",
                                     {"speed.mode": "constant", **overrides})


# --- the pure part ------------------------------------------------------------------------------

@pytest.mark.parametrize("pair, omega, zeta", [
    ((-1 + 2j, -1 - 2j), math.sqrt(5.0), 1.0 / math.sqrt(5.0)),   # s² + 2 s + 5
    ((-1.0, -4.0), 2.0, 1.25),                                      # s² + 5 s + 4
    ((0.5 + 1j, 0.5 - 1j), math.sqrt(1.25), -0.5 / math.sqrt(1.25)),  # negative damping
])
def test_pair_frequency_and_damping_of_known_polynomials(pair, omega, zeta):
    assert pair_frequency_damping(*pair) == pytest.approx((omega, zeta), rel=1e-15)


def test_a_saddle_has_no_frequency_and_is_unstable():
    modes = pair_modes([0.3, -5.0])
    assert (modes.natural_frequency, modes.damping_ratio, modes.stable) == (None, None, False)
    assert modes.lateral == (0.3, -5.0)  # the slower (larger real part) first


# --- straight running: Exudyn's linearisation against the closed form -------------------------

@pytest.fixture(scope="module")
def hidden_cars():
    out = []
    for a, speed in HIDDEN:
        scenario = constant("baseline", **{"vehicle.cog_to_front_axle": a, "speed.initial": speed})
        out.append((scenario, straight_running(scenario), yaw_equation(scenario)))
    return out


def test_linearised_zeta_and_omega_n_are_the_closed_form_at_hidden_cars(hidden_cars):
    """ω_n = sqrt(k/I), ζ = c/(2 I ω_n) of the yaw equation. Measured: <= 2e-15 relative (the
    car is linear in straight running; Exudyn's numerical differentiation is then exact up to
    rounding); the tolerance 1e-9 allows rounding through its relative step 1e-7 (1e-16/1e-7),
    far inside the issue's 1e-4."""
    classes = set()
    for _scenario, linearised, closed in hidden_cars:
        modes = linearised.modes
        assert modes.natural_frequency == pytest.approx(closed.natural_frequency, rel=1e-9)
        assert modes.damping_ratio == pytest.approx(closed.damping_ratio, rel=1e-9)
        assert modes.stable
        classes.add("real" if modes.lateral[0].imag == 0 else "complex")
    assert classes == {"real", "complex"}  # both kinds of pair were checked


def test_the_speed_pole_is_the_controller_gain_and_nothing_else_is_left(hidden_cars):
    """du/dt = k_u (u0 - u), k_u = 20 1/s: the excluded pole is -20 (measured within 1e-8,
    Exudyn's numerical derivative of the controller), and the body-frame Jacobian has
    exactly three eigenvalues: no rigid-body zeros among them."""
    for _, linearised, _ in hidden_cars:
        assert linearised.modes.speed_pole == pytest.approx(-20.0, abs=1e-6)
        eigenvalues = np.linalg.eigvals(linearised.jacobian)
        assert eigenvalues.size == 3 and np.all(np.abs(eigenvalues) > 0.1)
        # the ground frame has the three rigid-body modes x, y, psi (|λ| < 1e-6 measured)
        assert np.sum(np.abs(linearised.ground_eigenvalues) < 1e-5) == 3


def test_in_drive_mode_the_speed_pole_is_the_drag():
    """F = F_drive - c_d u|u|: d(du/dt)/du = -2 c_d u / m, a pole slower than the controller's
    and close to the under car's lateral real part (-3.67 1/s): still told apart."""
    scenario = exu_bicycle.load_scenario(SCENARIOS / "under.toml")
    linearised = straight_running(scenario)
    drag = -2.0 * scenario.speed.drag_coefficient * scenario.speed.initial / scenario.vehicle.mass
    assert linearised.modes.speed_pole == pytest.approx(drag, rel=1e-6)
    closed = yaw_equation(scenario)
    assert linearised.modes.natural_frequency == pytest.approx(closed.natural_frequency, rel=1e-9)


def test_the_pole_crosses_into_the_right_half_plane_at_the_critical_speed():
    """The over car's slower real pole is zero at the theory's sqrt(-l g / K) = 41.4 m/s.
    Measured: 9e-14 relative apart (brentq to 1e-9 m/s); tolerance 1e-10 relative (about
    the root finder's step), far inside the issue's 0.5 %."""
    scenario = constant("over")
    kind, critical = characteristic_speed(scenario)
    assert kind == "critical_speed" and critical == pytest.approx(41.4, abs=0.05)

    def largest_real(speed):
        return max(e.real for e in straight_running(scenario, speed).modes.lateral)
    assert largest_real(40.0) < 0.0 < largest_real(43.0)
    crossing = brentq(largest_real, 40.0, 43.0, xtol=1e-9)
    assert crossing == pytest.approx(critical, rel=1e-10)
    assert not straight_running(scenario, 42.0).modes.stable


# --- steady turns: the body-frame linearisation against the reference ODE's Jacobian ----------

#: (scenario, overrides, held road-wheel steer angles [deg]): the over car with Magic Formula
#: tyres loses its steady turn at 0.2330 deg (a_y 6.6 m/s², where the slow real pole reaches 0),
#: the understeer tyre_mf car stays stable while its damping falls; the critical car at 1 deg
#: is the issue's measured case
STEADY = [("over", {"tyres.model": "magic_formula"}, [0.05, 0.15, 0.2, 0.225]),
          ("tyre_mf", {}, [1.0, 3.0, 4.5]),
          ("critical", {"tyres.model": "magic_formula"}, [1.0])]


@pytest.fixture(scope="module")
def turns():
    out = []
    for name, overrides, angles in STEADY:
        scenario = constant(name, **overrides)
        out += [(scenario, angle, steady_turn(scenario, angle, 80.0)) for angle in angles]
    return out


def _state(linearised):
    s = linearised.state
    return [s["forward_speed_m_s"], s["lateral_speed_m_s"], s["yaw_rate_rad_s"]]


def test_steady_turn_modes_are_the_reference_body_frame_jacobians(turns):
    """At the multibody's own state: measured |Δω_n|/ω_n <= 5e-7 and |Δζ| <= 1e-6 (Exudyn's
    numerical differentiation, step 1e-7 relative); tolerances 1e-5 (the issue asked 1 % and
    0.01). The ground-frame linearisation of the same state is off by 1.1 % in ω_n at the
    critical car's 1 deg and has a spurious real pole (docs/modes.md)."""
    for scenario, angle, linearised in turns:
        assert linearised.state["settling_rad_s2"] < 1e-5, (scenario.name, angle)
        omega, zeta, _ = reference.lateral_pair(scenario, math.radians(angle), _state(linearised))
        modes = linearised.modes
        assert modes.natural_frequency == pytest.approx(omega, rel=1e-5), (scenario.name, angle)
        assert modes.damping_ratio == pytest.approx(zeta, abs=1e-5), (scenario.name, angle)
        assert modes.stable
        assert modes.speed_pole == pytest.approx(-20.0, abs=1e-5)  # no spurious pole left


def test_steady_turns_are_the_reference_equilibria(turns):
    """The multibody's settled turn against the reference's root of (u', v', r') = 0, and the
    modes there: measured yaw rate within 3e-6 relative and ω_n within 3e-5 (the settled
    state's own residue near the limit, where the slow pole is -0.19 1/s); tolerances 1e-4
    and 1e-3."""
    for scenario, angle, linearised in turns:
        state = reference.equilibrium(scenario, math.radians(angle), _state(linearised))
        assert linearised.state["yaw_rate_rad_s"] == pytest.approx(state[2], rel=1e-4)
        omega, zeta, _ = reference.lateral_pair(scenario, math.radians(angle), state)
        assert linearised.modes.natural_frequency == pytest.approx(omega, rel=1e-3)
        assert linearised.modes.damping_ratio == pytest.approx(zeta, abs=1e-3)


def test_damping_and_frequency_fall_with_lateral_acceleration(turns):
    for name in ("over", "tyre_mf"):
        rows = sorted(((lin.state["lateral_acceleration_m_s2"], lin.modes) for sc, _, lin in turns
                       if sc.name == name), key=lambda row: row[0])
        omegas = [modes.natural_frequency for _, modes in rows]
        assert omegas == sorted(omegas, reverse=True), name
        if name == "tyre_mf":  # the understeer car: less damped as the front saturates
            zetas = [modes.damping_ratio for _, modes in rows]
            assert zetas == sorted(zetas, reverse=True)
    over = [lin for sc, _, lin in turns if sc.name == "over"]
    slow = max(e.real for e in over[-1].modes.lateral)  # at 0.225 deg, near the limit
    assert -0.3 < slow < 0.0  # from -0.70 1/s in straight running towards 0 at the limit


def test_past_the_limit_there_is_no_steady_turn():
    """Beyond 0.2330 deg the over car's turn does not exist: the reference finds no root on
    the branch and the multibody car does not settle (it spins)."""
    scenario = constant("over", **{"tyres.model": "magic_formula"})
    linearised = steady_turn(scenario, 0.25, 20.0)
    assert linearised.state["settling_rad_s2"] > 1e-3


def test_the_ground_frame_is_wrong_about_a_turn(turns):
    """The issue's measurement, kept as the reason for the body frame: at the critical car's
    1 deg the ground-frame eigenvalues are -1.911 ± 0.357j and a real -0.041 1/s."""
    (linearised,) = [lin for sc, _, lin in turns if sc.name == "critical"]
    ground = linearised.ground_eigenvalues
    pair = ground[np.argmax(ground.imag)]
    assert pair == pytest.approx(-1.911 + 0.357j, abs=1e-3)
    assert np.any(np.abs(ground + 0.041) < 1e-3)
    assert linearised.modes.lateral[0] == pytest.approx(-1.9326 + 0.3632j, abs=1e-4)


# --- the command and its figures -----------------------------------------------------------------

@pytest.fixture(scope="module")
def command_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("modes")
    p = main_in_process("modes", SCENARIOS / "over.toml", "--out", out, "--set",
                        "speed.mode=constant", "--vary", "speed.initial=36:46:6",
                        "--steady-steer", "0.1,0.2")
    assert p.returncode == 0, p.stderr
    return out, p


def test_modes_command_writes_the_modes_beside_the_theory(command_out):
    out, p = command_out
    rows = _rows(out / "over_modes.csv")
    assert list(rows[0]) == ["speed_m_s", "mode", "real_1_s", "imag_rad_s",
                             "natural_frequency_rad_s", "damping_ratio", "stable",
                             "theory_real_1_s", "theory_imag_rad_s",
                             "theory_natural_frequency_rad_s", "theory_damping_ratio",
                             "theory_stable"]
    assert len(rows) == 12 and {r["mode"] for r in rows} == {"lateral_1", "lateral_2"}
    for row in rows:
        assert float(row["real_1_s"]) == pytest.approx(float(row["theory_real_1_s"]), rel=1e-9)
        assert row["stable"] == row["theory_stable"] == ("True" if float(row["speed_m_s"]) < 41.4
                                                         else "False")
    assert "-20 1/s" in p.stdout and "excluded" in open(out / "over_modes.csv").read()
    steady = _rows(out / "over_steady_turn_modes.csv")
    assert [float(r["steer_deg"]) for r in steady] == [0.1, 0.2]
    assert all(r["settled"] == "True" for r in steady)
    assert float(steady[1]["lateral_acceleration_m_s2"]) > float(steady[0]["lateral_acceleration_m_s2"])
    assert sorted(x.name for x in out.iterdir()) == [
        "over_modes.csv", "over_root_locus.png", "over_steady_turn_modes.csv",
        "over_steady_turn_modes.png"]


def test_root_locus_figure_axes(command_out):
    from exu_bicycle.plotting.modes import root_locus_figure
    out, _ = command_out
    rows = [{k: (v if k == "mode" else float(v) if v else None) for k, v in r.items()
             if k not in ("stable", "theory_stable")} for r in _rows(out / "over_modes.csv")]
    figure = root_locus_figure(rows, "over", 41.419)
    plane, real = figure.axes[:2]
    assert plane.get_xlabel() == "real part [1/s]" and plane.get_ylabel() == "imaginary part [rad/s]"
    assert real.get_xlabel() == "speed [m/s]" and real.get_ylabel() == "real part [1/s]"
    assert len(plane.collections) == 2 and len(plane.get_lines()) >= 2  # multibody, theory
    labels = [line.get_label() for line in real.get_lines()]
    assert "linear theory" in labels and "theory critical speed 41.4 m/s" in labels
    critical = [line for line in real.get_lines() if "critical" in line.get_label()][0]
    assert critical.get_xdata()[0] == pytest.approx(41.419)
    assert figure.axes[2].get_ylabel() == "speed [m/s]"  # the colour bar


def test_steady_turn_figure_axes():
    from exu_bicycle.plotting.modes import steady_turn_figure
    rows = [{"steer_deg": d, "lateral_acceleration_m_s2": ay, "natural_frequency_rad_s": w,
             "damping_ratio": z, "settled": ok} for d, ay, w, z, ok in
            [(1, 3.0, 5.4, 0.64, True), (3, 8.0, 3.3, 0.49, True), (5, 0.0, None, None, False)]]
    figure = steady_turn_figure(rows, "x")
    omega, zeta = figure.axes
    assert omega.get_xlabel() == zeta.get_xlabel() == "lateral acceleration a_y [m/s²]"
    assert omega.get_ylabel() == "natural frequency ω_n [rad/s]"
    assert zeta.get_ylabel() == "damping ratio ζ [-]"
    assert list(omega.get_lines()[0].get_ydata()) == [5.4, 3.3]  # the unsettled turn left out
    assert "not steady from 5° steer" in figure.get_suptitle()


@pytest.mark.parametrize("option", [["--vary", "vehicle.mass=900:1000:3"],
                                    ["--vary", "speed.initial=-5,10"],
                                    ["--steady-steer", "abc"], ["--steady-steer", "0,1"],
                                    ["--settle-time", "3"]])
def test_bad_options_are_one_line_exit_2_nothing_written(tmp_path, option, cli):
    p = cli("modes", SCENARIOS / "over.toml", "--out", tmp_path / "out", *option)
    assert p.returncode == 2, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
    assert option[0] in p.stderr or "speed.initial" in p.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


# --- sweep columns and the report ---------------------------------------------------------------

def test_sweep_rows_carry_the_linearised_modes_through_critical_damping():
    """A CoG sweep's rows: the linearised ζ goes through 1 between a = 1.0 and 1.3 m, and
    equals the closed form (1e-9 as above)."""
    from exu_bicycle.sweeps.point import columns, evaluate
    base = constant("baseline", **{"simulation.end_time": 2.5}).to_mapping()
    zetas = []
    for a in (1.0, 1.3):
        row = evaluate(base, {"vehicle.cog_to_front_axle": a})
        assert row["status"] == "ok", row["error"]
        closed = yaw_equation(exu_bicycle.Scenario().updated(
            {**{f"speed.{k}": v for k, v in base["speed"].items()}, "vehicle.cog_to_front_axle": a}))
        assert row["linearised_damping_ratio"] == pytest.approx(closed.damping_ratio, rel=1e-9)
        assert row["linearised_natural_frequency_rad_s"] == pytest.approx(
            closed.natural_frequency, rel=1e-9)
        zetas.append(row["linearised_damping_ratio"])
    assert zetas[0] < 1.0 < zetas[1]
    assert {"linearised_damping_ratio", "linearised_natural_frequency_rad_s"} <= set(
        columns([type(exu_bicycle.Scenario().steer)]))


def test_report_modes_table_of_the_study_cars():
    from exu_bicycle.study.report import modes_section
    cars = [exu_bicycle.load_scenario(SCENARIOS / f"{n}.toml") for n in ("critical", "under", "over")]
    lines = modes_section(cars)
    rows = [line for line in lines if line.startswith("| ") and line.split("|")[1].strip() in
            ("critical", "under", "over")]
    assert len(rows) == 3
    for line, expected in zip(rows, ["0.988144 / 0.988144", "0.648667 / 0.648667",
                                     "1.68946 / 1.68946"]):
        assert expected in line  # ζ of the study's cars, multibody / theory


def test_linearise_uses_the_state_and_time_it_is_given_and_puts_the_initial_values_back():
    """The two traps of ComputeLinearizedSystem: it linearises at the initial values and the
    static solver's start time. After a run to the critical car's 1 deg turn: "initial" is
    still straight running (the closed form), "current" is the turn; at t = 0 the steer offset
    reads 0 deg instead of 1 deg and ω_n moves by 8e-5 (measured), 8x the steady-turn
    tolerance above. Linearising does not change the model: Exudyn's static solver overwrites
    the current state with the initial one, and linearise puts both back."""
    from exu_bicycle import model
    from exu_bicycle.analysis.modes import body_frame_jacobian, body_frame_modes
    scenario = constant("critical", **{"tyres.model": "magic_formula", "steer.angle_deg": 1.0,
                                       "steer.start": 0.0, "simulation.end_time": 30.0})
    built = model.build_model(scenario)
    model.solve(built)

    def modes(lin):
        return body_frame_modes(body_frame_jacobian(lin.mass, lin.damping, lin.position[2],
                                                    lin.velocity))
    straight = modes(model.linearise(built, "initial"))
    assert straight.natural_frequency == pytest.approx(
        yaw_equation(scenario).natural_frequency, rel=1e-9)  # Magic Formula slope = C_alpha
    turn = model.linearise(built, "current")
    assert turn.time == pytest.approx(30.0)
    at_zero = model.linearise(built, "current", 0.0)
    assert abs(modes(at_zero).natural_frequency / modes(turn).natural_frequency - 1.0) > 5e-5
    assert modes(model.linearise(built, "initial")) == straight  # initial values put back


def test_why_the_ground_frame_is_wrong_about_a_turn():
    """docs/modes.md's explanation, measured on Exudyn's own matrices at the critical car's
    1 deg turn: in the body frame the heading's column of the Jacobian must be zero (nothing
    depends on where the car points). With Exudyn's projected K it is not (ṙ row -0.074 1/s²,
    the spurious pole); with the two terms the constant-nullspace projection leaves out -
    the joint reactions' ∂(C_qᵀλ)/∂q and the blocks' velocity change with the heading at the
    yaw rate r - added to the unprojected K, the ṙ entry is 1.4e-6 and the u̇, v̇ entries
    4e-4 (from 5e-3: the noise of Exudyn's numerical K, ~1e-5 of its entries of 28 m/s² per
    rad), and the six eigenvalues are three zeros (|λ| <= 4e-7), -20 and the body-frame pair.
    Tolerances: 1e-5 for the ṙ entry and the zeros, 1e-3 for the others."""
    import contextlib
    import io

    from exu_bicycle import model
    from exu_bicycle.model.engine import exu
    scenario = constant("critical", **{"tyres.model": "magic_formula", "steer.angle_deg": 1.0,
                                       "steer.start": 0.0, "simulation.end_time": 30.0})
    built = model.build_model(scenario)
    model.solve(built)
    mbs, cfg = built.mbs, exu.ConfigurationType
    state = mbs.systemData.GetSystemState(cfg.Current)
    q, qt, lam = (np.asarray(state[i], dtype=float) for i in (0, 1, 3))
    settings = exu.SimulationSettings()
    settings.staticSolver.loadStepStart = mbs.systemData.GetTime(cfg.Current)

    def node(part):
        return list(mbs.systemData.GetNodeLTGODE2(mbs.GetObject(built.parts[part])["nodeNumber"]))

    body, front, rear = node("body"), node("front"), node("rear")

    def linearised(coordinates, **flags):
        mbs.systemData.SetSystemState([coordinates, qt, state[2], lam, state[4]], cfg.Initial)
        with contextlib.redirect_stdout(io.StringIO()):
            return [np.asarray(m) for m in mbs.ComputeLinearizedSystem(settings, **flags)]

    mass, stiffness, damping = linearised(q)[:3]
    nullspace = linearised(q, projectIntoConstraintNullspace=True,
                           returnConstraintNullspace=True)[4]
    reactions = np.empty((9, 9))  # ∂(C_q^T λ)/∂q at fixed λ, central differences
    for j in range(9):
        e = np.zeros(9)
        e[j] = 1e-6
        reactions[:, j] = (linearised(q + e, returnConstraintJacobian=True)[3] @ lam
                           - linearised(q - e, returnConstraintJacobian=True)[3] @ lam) / 2e-6
    psi, r = q[body[2]], qt[body[2]]
    c, s = math.cos(psi), math.sin(psi)
    a, b = scenario.vehicle.cog_to_front_axle, scenario.vehicle.cog_to_rear_axle
    moved = np.zeros(9)  # ∂q̇/∂ψ of the blocks at fixed yaw rate: -r R(ψ) (axle offset)
    moved[front[:2]] = -r * np.array([c * a, s * a])
    moved[rear[:2]] = -r * np.array([-c * b, -s * b])
    velocity_term = np.zeros((9, 9))
    velocity_term[:, body[2]] = damping @ moved
    to_body = np.linalg.inv(nullspace[:, body])

    def heading_column_and_eigenvalues(k):
        m_b, k_b, d_b = (to_body @ nullspace @ x @ nullspace.T @ to_body.T
                         for x in (mass, k, damping))
        ground = np.block([[np.zeros((3, 3)), np.eye(3)],
                           [-np.linalg.solve(m_b, k_b), -np.linalg.solve(m_b, d_b)]])
        xd, yd = qt[body[0]], qt[body[1]]
        u, v = c * xd + s * yd, -s * xd + c * yd
        to_w = np.eye(6)  # (x, y, ψ, ẋ, ẏ, ψ̇) -> (x, y, ψ, u, v, r) and its rate along the turn
        to_w[3, 2:5], to_w[4, 2:5] = (v, c, s), (-u, -s, c)
        rate = np.zeros((6, 6))
        rate[3, 3:5], rate[4, 3:5] = (-s * r, c * r), (-c * r, -s * r)
        body_frame = (to_w @ ground + rate) @ np.linalg.inv(to_w)
        return body_frame[3:, 2], np.linalg.eigvals(body_frame)

    column, _ = heading_column_and_eigenvalues(stiffness)
    assert column[2] == pytest.approx(-0.074, abs=2e-3)
    column, eigenvalues = heading_column_and_eigenvalues(stiffness + reactions + velocity_term)
    assert abs(column[2]) < 1e-5 and np.abs(column).max() < 1e-3
    eigenvalues = eigenvalues[np.argsort(np.abs(eigenvalues))]
    assert np.abs(eigenvalues[:3]).max() < 1e-5
    assert eigenvalues[3:] == pytest.approx(
        sorted([-1.93258 + 0.36319j, -1.93258 - 0.36319j, -20.0], key=abs), abs=1e-4)
