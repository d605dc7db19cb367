"""``exu-bicycle fit LOG.csv --scenario BASE.toml``: the car's parameters from a logged run,
with their 95 % intervals, and how well the fitted car predicts another run (``--validate``)."""
from __future__ import annotations

import argparse
import math
import pathlib
import tempfile

from ..errors import OptionError
from .common import EXIT_OK, check_output_directory

#: channel -> (unit printed, factor SI -> it)
_PRINTED = {"yaw_rate": ("deg/s", 180.0 / math.pi), "lateral_acceleration": ("m/s^2", 1.0),
            "sideslip": ("deg", 180.0 / math.pi)}


def fit_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("log", type=pathlib.Path, metavar="LOG.csv",
                         help="the logged run (CSV: time and channels, one header row)")
    command.add_argument("--scenario", type=pathlib.Path, required=True, metavar="BASE.toml",
                         help="the base scenario: the car, starts and bounds of the fit")
    command.add_argument("--params", default="C_f,C_r,I_z", metavar="KEY,...",
                         help="scenario keys to fit, comma-separated (default C_f,C_r,I_z: "
                              "the cornering stiffnesses and the yaw inertia)")
    command.add_argument("--validate", type=pathlib.Path, default=None, metavar="LOG2.csv",
                         help="a second log the fitted car predicts (NRMSE, figure)")
    command.add_argument("--column", action="append", default=[], metavar="CHANNEL=COL[:UNIT]",
                         help="map a channel to the log's column and unit, e.g. "
                              "yaw_rate=gyro_z:deg/s (channels: time, steer, steering_wheel, "
                              "speed, yaw_rate, lateral_acceleration, sideslip); repeatable")
    command.add_argument("--noise", action="append", default=[], metavar="CHANNEL=SIGMA",
                         help="a channel's noise in the column's unit (default: estimated "
                              "from the log); repeatable")
    command.add_argument("--model", choices=("theory", "multibody"), default="theory",
                         help="the model fitted: the linear theory (default, milliseconds an "
                              "evaluation) or the multibody car")
    command.add_argument("--out", type=pathlib.Path, default=pathlib.Path("output"),
                         metavar="DIR", help="output directory (default: output/)")
    command.add_argument("--set", dest="overrides", action="append", default=[],
                         metavar="TABLE.KEY=VALUE", help="override a key of the base scenario")


def _noise(texts, columns) -> dict:
    """``--noise yaw_rate=0.2`` -> {channel: σ [SI]} (in the unit the column is read in)."""
    from ..export.log_file import DEFAULT_COLUMNS, MEASURED, UNITS
    out = {}
    for text in texts:
        channel, _, value = text.partition("=")
        try:
            sigma = float(value)
        except ValueError:
            sigma = math.nan
        if channel not in MEASURED or not (sigma > 0.0 and math.isfinite(sigma)):
            raise OptionError(f"expected CHANNEL=SIGMA, CHANNEL one of {', '.join(MEASURED)}, "
                              "SIGMA > 0 in the column's unit", key="--noise", value=text)
        out[channel] = sigma * UNITS[DEFAULT_COLUMNS[channel][0]][columns[channel][1]]
    return out


def _nrmse_text(values: dict) -> str:
    return ", ".join(f"{name} {100 * value:.2f} %" for name, value in values.items())


def fit_lines(name: str, fit, log) -> list[str]:
    """What ``fit`` prints: the values with their intervals, NRMSE, the warnings."""
    lines = [f"{name}: {len(fit.parameters)} parameters from {log.time.size} samples over "
             f"{log.duration:.2f} s ({', '.join(log.channels)}), model {fit.model}, "
             f"{fit.evaluations} evaluations"]
    for p, value, half in zip(fit.parameters, fit.values, fit.half_widths):
        lines.append(f"  {p.key:42s} {value:10.5g} +- {half:<9.3g} {p.unit:7s} (start {p.start:g})")
    noise = ", ".join(f"{n} {s * _PRINTED[n][1]:.3g} {_PRINTED[n][0]}" for n, s in fit.noise.items())
    lines.append(f"  noise: {noise}; s^2 = {fit.residual_variance:.3f}")
    pairs = [f"r({j + 1},{k + 1}) = {fit.correlation[j, k]:+.3f}"
             for j in range(len(fit.parameters)) for k in range(j + 1, len(fit.parameters))]
    if pairs:
        lines.append(f"  correlation (the parameters in the order above): {', '.join(pairs)}")
    lines.append(f"  NRMSE fit: {_nrmse_text(fit.nrmse)}")
    lines += [f"  note: {note}" for note in log.notes]
    lines += [f"  warning: {warning}" for warning in fit.warnings]
    return lines


def fit_command(args) -> int:
    from ..export.atomic import OutputSet
    from ..export.fit_files import write_fit
    from ..export.log_file import column_map, read_log
    from ..fit.estimate import fit_log, nrmse, predict_log
    from ..fit.parameters import fit_parameters
    from ..plotting import save
    from ..plotting.fit import fit_figure
    from ..scenario import load_scenario
    scenario = load_scenario(args.scenario, args.overrides)
    keys = [key for key in args.params.split(",") if key.strip()]
    fit_parameters(scenario, keys)  # the keys checked before the logs are read
    columns = column_map(args.column)
    noise = _noise(args.noise, columns)
    ratio = scenario.vehicle.steering_ratio
    log = read_log(args.log, columns, ratio)
    other = read_log(args.validate, columns, ratio) if args.validate else None
    check_output_directory(args.out)
    name = args.log.stem
    with tempfile.TemporaryDirectory() as folder:
        fit = fit_log(scenario, log, keys, args.model, noise, pathlib.Path(folder))
        lines = fit_lines(name, fit, log)
        validation = None
        if other is not None:
            validation = predict_log(fit.scenario, other, args.model, pathlib.Path(folder))
            scores = nrmse(other, validation)
            lines.append(f"  NRMSE validate ({args.validate.name}): {_nrmse_text(scores)}")
            within = ", ".join(
                f"{n} {_rms(other.channels[n] - validation[n]) / fit.noise[n]:.2f}" for n in scores)
            lines.append(f"  validate RMS residual / noise: {within}")
    with OutputSet([], directory=args.out):
        paths = write_fit(fit, args.out, name, log, [f"log {args.log}; base {args.scenario}"])
        paths.append(save(fit_figure(log, fit.prediction, f"{name}: log vs fitted "
                                     f"{fit.model}"), args.out / f"{name}_fit.png"))
        if validation is not None:
            paths.append(save(fit_figure(other, validation, f"{args.validate.stem}: log vs "
                                         f"the car fitted on {name}", "prediction"),
                              args.out / f"{name}_validate.png"))
    print("\n".join(lines))
    print("  -> " + ", ".join(map(str, paths)))
    return EXIT_OK


def _rms(values) -> float:
    import numpy as np
    values = np.asarray(values)
    return float(np.sqrt(np.nanmean(values ** 2)))
