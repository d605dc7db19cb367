"""The ``modes`` command: the multibody car's modes from Exudyn's linearisation, beside the
linear theory's; a root locus against speed; the modes about steady turns."""
from __future__ import annotations

import argparse
import math
import sys

from ..errors import InputError, OptionError
from ..export.atomic import OutputSet
from ..export.tables import write_table
from ..result import SolverFailure
from .common import EXIT_OK, check_output_directory, load_all

MODE_COLUMNS = ["speed_m_s", "mode", "real_1_s", "imag_rad_s", "natural_frequency_rad_s",
                "damping_ratio", "stable", "theory_real_1_s", "theory_imag_rad_s",
                "theory_natural_frequency_rad_s", "theory_damping_ratio", "theory_stable"]
"""``<name>_modes.csv``: one row per lateral eigenvalue and speed (docs/results.md)."""
STEADY_COLUMNS = ["steer_deg", "lateral_acceleration_m_s2", "yaw_rate_deg_s", "sideslip_deg",
                  "natural_frequency_rad_s", "damping_ratio", "stable", "settled",
                  "lateral_1_real_1_s", "lateral_1_imag_rad_s", "lateral_2_real_1_s",
                  "lateral_2_imag_rad_s", "speed_pole_1_s", "settling_rad_s2"]
"""``<name>_steady_turn_modes.csv``: one row per held steer angle (docs/results.md)."""
MAX_SPEEDS = 1000
"""Most speeds of ``--vary`` (each is one Exudyn linearisation, ~30 ms: 1000 take ~30 s; a root
locus needs far fewer)."""
SETTLED_RAD_S2 = 1e-5
"""A turn counts as steady when its yaw rate changed by less than this [rad/s²] over the last
second of the run: settled turns measured 5e-8 to 9e-7, a car still weaving or spinning 3e-2."""


def modes_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("--vary", action="append", default=[],
                         metavar="speed.initial=START:STOP:COUNT|v1,v2,...",
                         help="linearise at several speeds and draw the root locus (once)")
    command.add_argument("--steady-steer", default=None, metavar="DEG,DEG,...|START:STOP:COUNT",
                         help="also linearise about the steady turns at these road-wheel steer "
                              "angles [deg]: modes against lateral acceleration")
    command.add_argument("--settle-time", type=float, default=None, metavar="SECONDS",
                         help="run time from straight ahead (the 5 s steer rise included) before a "
                              "steady turn is linearised "
                              "(default 60)")
    command.add_argument("--quiet", action="store_true", help="no progress bar")


def _speeds(args, scenario) -> list[float]:
    if not args.vary:
        return [scenario.speed.initial]
    if len(args.vary) > 1:  # argparse would keep the last one silently
        raise OptionError(f"varied twice (first {args.vary[0]!r}); modes varies speed.initial "
                          "once", key="--vary", value=args.vary[1])
    from ..sweeps.grid import parse_vary
    (vary,) = args.vary
    key, values = parse_vary(vary)
    if key != "speed.initial":
        raise OptionError("only speed.initial can be varied here", key="--vary", value=vary)
    if len(values) > MAX_SPEEDS:
        raise OptionError(f"{len(values)} speeds; at most {MAX_SPEEDS} (one linearisation each)",
                          key="--vary", value=vary)
    for value in values:
        scenario.updated({"speed.initial": value})  # each speed validated as a file would be
    return [float(v) for v in values]


def _angles(args) -> list[float]:
    if args.steady_steer is None:
        return []
    from ..sweeps.grid import parse_vary
    try:
        _, values = parse_vary(f"steer.angle_deg={args.steady_steer}")
        angles = [float(v) for v in values]
    except (ValueError, TypeError, InputError) as error:  # a bad number, parse_vary's error
        raise OptionError("expected DEG,DEG,... or START:STOP:COUNT (road-wheel degrees)",
                          key="--steady-steer", value=args.steady_steer) from error
    bad = [a for a in angles if not (math.isfinite(a) and 0.0 < abs(a) <= 45.0)]
    if bad:
        raise OptionError("expected angles with 0 < |angle| <= 45 deg", key="--steady-steer",
                          value=args.steady_steer)
    return angles


def _mode_rows(speed, mine, theirs) -> list[dict]:
    rows = []
    for own, theory in zip(mine.rows(), theirs.rows()):
        rows.append({"speed_m_s": speed, **own,
                     **{f"theory_{k}": v for k, v in theory.items() if k != "mode"}})
    return rows


def _steady_row(angle, linearised) -> dict:
    state, modes = linearised.state, linearised.modes
    settled = state["settling_rad_s2"] < SETTLED_RAD_S2
    row = {name: None for name in STEADY_COLUMNS}
    row.update(steer_deg=angle, settled=settled, settling_rad_s2=state["settling_rad_s2"],
               lateral_acceleration_m_s2=state["lateral_acceleration_m_s2"],
               yaw_rate_deg_s=math.degrees(state["yaw_rate_rad_s"]),
               sideslip_deg=state["sideslip_deg"])
    if settled:
        (l1, l2), pole = modes.lateral, modes.speed_pole
        row.update(natural_frequency_rad_s=modes.natural_frequency,
                   damping_ratio=modes.damping_ratio, stable=modes.stable,
                   lateral_1_real_1_s=l1.real, lateral_1_imag_rad_s=l1.imag,
                   lateral_2_real_1_s=l2.real, lateral_2_imag_rad_s=l2.imag,
                   speed_pole_1_s=pole.real)
    return row


def _pair_text(modes) -> str:
    first, second = modes.lateral
    pole = (f"{first.real:.4g} ± {abs(first.imag):.4g}j" if first.imag
            else f"{first.real:.4g}, {second.real:.4g}")
    if modes.natural_frequency is None:
        return f"λ = {pole} 1/s (unstable: no ω_n, ζ)"
    return (f"λ = {pole} 1/s, ω_n {modes.natural_frequency:.4g} rad/s, ζ {modes.damping_ratio:.4g}"
            + ("" if modes.stable else " (unstable)"))


def modes_command(args) -> int:
    from ..linearisation import SETTLE_TIME
    scenario = load_all(args, make_out=False)[0]
    speeds = _speeds(args, scenario)
    angles = _angles(args)
    if args.settle_time is not None and not angles:
        raise OptionError("only with --steady-steer (the time before a steady turn is "
                          "linearised)", key="--settle-time", value=args.settle_time)
    settle = SETTLE_TIME if args.settle_time is None else args.settle_time
    if not (math.isfinite(settle) and 10.0 <= settle <= 3600.0 and (2.0 * settle).is_integer()):
        raise OptionError("expected seconds between 10 and 3600, a multiple of 0.5",
                          key="--settle-time", value=args.settle_time)
    check_output_directory(args.out)
    name = scenario.name
    targets = {"modes": args.out / f"{name}_modes.csv"}
    if len(speeds) > 1:
        targets["locus"] = args.out / f"{name}_root_locus.png"
    if angles:
        targets["steady"] = args.out / f"{name}_steady_turn_modes.csv"
        targets["steady_png"] = args.out / f"{name}_steady_turn_modes.png"
    with OutputSet(targets.values()):  # checked now, in place together at the end
        written = _modes(scenario, speeds, angles, settle, targets, getattr(args, "quiet", False))
    print(f"  -> {', '.join(map(str, written))}", flush=True)
    return EXIT_OK


def _modes(scenario, speeds, angles, settle, targets, quiet: bool = False) -> list:
    """The straight-running modes, root locus and steady turns: the files written (a progress
    bar over the speeds on a terminal unless ``quiet``)."""
    from ..linearisation import steady_turn, straight_running, theory_locus, theory_modes
    from ..theory.bicycle import characteristic_speed
    name = scenario.name
    rows, poles = [], set()
    from tqdm import tqdm
    progress = len(speeds) > 1 and not quiet and sys.stderr.isatty()
    with tqdm(total=len(speeds), unit="speed", disable=not progress, dynamic_ncols=True,
              file=sys.stderr) as bar:
        for speed in speeds:
            linearised = straight_running(scenario, speed)
            theory = theory_modes(scenario, speed)
            rows += _mode_rows(speed, linearised.modes, theory)
            poles.add(round(linearised.modes.speed_pole.real, 6))
            bar.write(f"{name}: V = {speed:g} m/s: multibody {_pair_text(linearised.modes)}; "
                      f"theory {_pair_text(theory)}", file=sys.stdout)
            bar.update()
    sys.stdout.flush()
    kind, limit = characteristic_speed(scenario)
    comments = [f"exu_bicycle modes of {name}: Exudyn's linearisation at straight running "
                "(body frame) beside the linear theory's state matrix",
                f"excluded: the speed mode ({scenario.speed.mode} speed control) at "
                f"{', '.join(f'{p:.4g}' for p in sorted(poles))} 1/s and the rigid-body modes "
                "x, y, psi (eigenvalue 0)",
                f"theory {kind.replace('_', ' ')}: {limit:.6g} m/s"]
    written = [write_table(targets["modes"], MODE_COLUMNS,
                           [[row[c] for c in MODE_COLUMNS] for row in rows], comments)]
    cause = ("the controller's -k_u" if scenario.speed.mode in ("constant", "brake", "lift_off")
             else "the drag's -2 c_d u / m")  # linearised at t = 0: brake, lift_off still held
    print(f"  excluded: the speed mode {', '.join(f'{p:.4g}' for p in sorted(poles))} 1/s ({cause}), "
          "the rigid-body modes x, y, ψ (0)", flush=True)
    if "locus" in targets:
        from ..plotting import save
        from ..plotting.modes import root_locus_figure
        critical = limit if kind == "critical_speed" else None
        written.append(save(root_locus_figure(rows, name, critical,
                                              theory_locus(scenario, min(speeds), max(speeds))),
                            targets["locus"]))
    if angles:
        steady = []
        for angle in angles:
            try:
                row = _steady_row(angle, steady_turn(scenario, angle, settle))
            except SolverFailure:  # the solver gave up (a spin it could not follow): no turn
                row = {name: None for name in STEADY_COLUMNS}
                row.update(steer_deg=angle, settled=False)
                print(f"  steady turn at {angle:g} deg: the solver stopped (no steady turn)",
                      flush=True)
                steady.append(row)
                continue
            steady.append(row)
            text = ("no steady turn (still changing: spun or weaving)" if not row["settled"] else
                    f"{_pair_text(steady_turn_modes_of(row))}")
            print(f"  steady turn at {angle:g} deg: a_y {row['lateral_acceleration_m_s2']:.4g} m/s², "
                  f"{text}", flush=True)
        from ..plotting import save
        from ..plotting.modes import steady_turn_figure
        written.append(write_table(targets["steady"], STEADY_COLUMNS,
                                   [[row[c] for c in STEADY_COLUMNS] for row in steady],
                                   [f"exu_bicycle steady-turn modes of {name}: body-frame "
                                    f"linearisation after {settle:g} s at each held steer angle "
                                    f"(constant speed {scenario.speed.initial:g} m/s if "
                                    "speed.mode = constant)"]))
        written.append(save(steady_turn_figure(steady, name), targets["steady_png"]))
    return written


def steady_turn_modes_of(row):
    """The :class:`~exu_bicycle.analysis.modes.Modes` of a steady-turn row (for printing)."""
    from ..analysis.modes import pair_modes
    return pair_modes([complex(row["lateral_1_real_1_s"], row["lateral_1_imag_rad_s"]),
                       complex(row["lateral_2_real_1_s"], row["lateral_2_imag_rad_s"])])
