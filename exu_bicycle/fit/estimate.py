"""Weighted least squares of a car's parameters on a log, with 95 % confidence intervals.

The residual of channel c at sample i is weighted by that channel's noise σ_c (estimated by
:func:`~exu_bicycle.fit.noise.noise_level` or given), so every channel counts by what it
tells: ε_{ci}(p) = (y_c(t_i; p) - y_{ci}) / σ_c. ``scipy.optimize.least_squares`` (trust
region reflective, within the bounds of :mod:`~exu_bicycle.fit.parameters`) minimises
Σ ε². At the optimum p̂, with J = ∂ε/∂p and N samples, P parameters
(Seber & Wild, *Nonlinear Regression*, 1989, §2.1 and §5.1):

.. math:: s^2 = \\frac{Σ ε^2}{N - P}, \\qquad
          \\operatorname{cov} \\hat p ≈ s^2 (J^T J)^{-1}, \\qquad
          \\hat p_k ± t_{0.975, N-P} \\sqrt{\\operatorname{cov}_{kk}}

(the weights are in ε, so J^T J is J^T W J of the unweighted residuals; s² ≈ 1 when the noise
is what σ says). The correlation r_{jk} = cov_{jk}/sqrt(cov_jj cov_kk); |r| > :data:`CORRELATED`
means two parameters cannot be told apart from the log. A direction of J^T J (columns scaled
to unit length) with an eigenvalue below :data:`SINGULAR` of the largest carries no information:
the parameters in it are not identifiable, their intervals are infinite; so is a parameter whose
column of J is below sqrt(:data:`SINGULAR`) of the longest (the channels do not change with it).

NRMSE of a channel: sqrt(mean((y - y_log)²)) / (max y_log - min y_log).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import LogError
from .models import driven_scenario, multibody_prediction, theory_prediction, write_steer_table
from .noise import noise_level
from .parameters import DEFAULT_KEYS, fit_parameters, with_values

CORRELATED = 0.95
SINGULAR = 1e-9
LOOSE = 0.5
"""An interval half-width above this fraction of the value: the log says little about it."""


@dataclass(frozen=True)
class Fit:
    """What :func:`fit_log` found.

    Attributes
    ----------
    parameters : list of FitParameter
    values, half_widths : numpy.ndarray
        Fitted values and 95 % interval half-widths [file units]; inf where not identifiable.
    correlation : numpy.ndarray
        P × P; NaN in the rows of parameters that are not identifiable.
    noise : dict
        σ per channel [SI], as used in the weights.
    nrmse : dict
        Per channel, at the fit.
    prediction : dict
        The fitted model's channels at the log's times [SI].
    scenario : Scenario
        The base scenario with the fitted values.
    model : str
        ``theory`` or ``multibody``.
    warnings : list of str
    evaluations : int
        Model evaluations (Jacobian columns included).
    residual_variance : float
        s² (≈ 1 if the noise levels are right).
    """

    parameters: list
    values: np.ndarray
    half_widths: np.ndarray
    correlation: np.ndarray
    noise: dict
    nrmse: dict
    prediction: dict
    scenario: object
    model: str
    warnings: list = field(default_factory=list)
    evaluations: int = 0
    residual_variance: float = math.nan

    def contains(self, key: str, value: float) -> bool:
        """Whether ``value`` lies in the 95 % interval of ``key``."""
        k = [p.key for p in self.parameters].index(key)
        return abs(value - self.values[k]) <= self.half_widths[k]


def nrmse(log, prediction: dict) -> dict:
    """sqrt(mean((y - y_log)²)) / range(y_log) per channel, finite samples only."""
    out = {}
    for name, measured in log.channels.items():
        keep = np.isfinite(measured)
        span = float(np.ptp(measured[keep]))
        error = float(np.sqrt(np.mean((prediction[name][keep] - measured[keep]) ** 2)))
        out[name] = error / span if span > 0.0 else math.nan
    return out


def channel_noise(log, given: dict | None = None) -> dict:
    """σ per measured channel [SI]: ``given`` where it has the channel, else estimated; a floor
    of 1e-6 of the channel's range keeps a noise-free log usable."""
    given = given or {}
    out = {}
    for name, values in log.channels.items():
        sigma = given.get(name)
        if sigma is None:
            sigma = noise_level(log.time, values)
        span = float(np.nanmax(values) - np.nanmin(values))
        out[name] = max(float(sigma), 1e-6 * span, 1e-12)
    return out


def _interval_stats(jac: np.ndarray, ssr: float, samples: int):
    """(95 % half-widths in x, correlation, s², the parameters the channels do not change with,
    the groups of parameters of which only a combination is determined) from the scaled
    Jacobian (module docstring)."""
    from scipy.stats import t as student
    count = jac.shape[1]
    dof = max(samples - count, 1)
    s2 = ssr / dof
    norms = np.linalg.norm(jac, axis=0)
    flat = norms <= SINGULAR ** 0.5 * norms.max()
    safe = np.where(flat, 1.0, norms)
    normal = (jac / safe).T @ (jac / safe)
    normal[flat, :] = normal[:, flat] = 0.0
    eigenvalues, vectors = np.linalg.eigh(normal)
    weak = eigenvalues < SINGULAR * max(eigenvalues.max(), 1e-300)
    groups = [tuple(np.flatnonzero((np.abs(vectors[:, k]) > 0.1) & ~flat))
              for k in np.flatnonzero(weak)]
    groups = [g for g in groups if len(g) > 1]
    lost = flat.copy()
    for group in groups:
        lost[list(group)] = True
    cov = np.full((count, count), np.nan)
    keep = ~lost
    if keep.any():
        sub = np.linalg.inv(normal[np.ix_(keep, keep)])
        cov[np.ix_(keep, keep)] = s2 * sub / np.outer(safe[keep], safe[keep])
    sd = np.sqrt(np.diag(cov))
    correlation = cov / np.outer(sd, sd)
    factor = float(student.ppf(0.975, dof))
    return np.where(lost, math.inf, factor * sd), correlation, s2, flat, groups


def _warnings(parameters, values, half, correlation, flat, groups) -> list[str]:
    out = []
    for p, gone in zip(parameters, flat):
        if gone:
            out.append(f"{p.key} is not identifiable from this log: the channels do not change "
                       "with it (a steady turn says nothing of the yaw inertia); its interval is "
                       "unbounded")
    for group in groups:
        names = " and ".join(parameters[k].key for k in group)
        out.append(f"only a combination of {names} is determined by this log: each alone is "
                   "not identifiable, their intervals are unbounded")
    for p, value, width in zip(parameters, values, half):
        if math.isfinite(width) and width > LOOSE * abs(value):
            out.append(f"{p.key} is poorly determined: +-{width:.3g} on {value:.4g} {p.unit}")
    for j in range(len(parameters)):
        for k in range(j + 1, len(parameters)):
            r = correlation[j, k]
            if np.isfinite(r) and abs(r) > CORRELATED:
                out.append(f"{parameters[j].key} and {parameters[k].key} are correlated "
                           f"(r = {r:+.3f}): this log barely tells them apart")
    return out


def fit_log(scenario, log, keys=DEFAULT_KEYS, model: str = "theory", noise: dict | None = None,
            folder=None, start: np.ndarray | None = None) -> Fit:
    """Fit the scenario's ``keys`` to the log (module docstring).

    Parameters
    ----------
    scenario : Scenario
        The base: starts, bounds and every key not fitted.
    log : Log
    keys : sequence of str
        Scenario keys (``table.key``; C_f, C_r, I_z for the defaults).
    model : str
        ``theory`` or ``multibody`` (:mod:`~exu_bicycle.fit.models`); a multibody fit of a car
        with linear tyres starts from the theory's fit (unless the log's speed varies too much
        for the theory).
    noise : dict, optional
        σ per channel [SI]; estimated where not given.
    folder : pathlib.Path
        Where the multibody model's steer table is written (model ``multibody``).
    start : array, optional
        Starting values [file units] (default: the base scenario's).
    """
    from scipy.optimize import least_squares
    parameters = fit_parameters(scenario, keys)
    scale = np.array([p.start for p in parameters])
    sigma = channel_noise(log, noise)
    names = list(log.channels)
    masks = {name: np.isfinite(log.channels[name]) for name in names}
    if model == "multibody" and start is None and scenario.tyres.model == "linear":
        try:
            start = fit_log(scenario, log, keys, "theory", noise).values
        except LogError:  # a speed that varies: the theory has one; start from the base
            start = None
    if model == "theory":
        base, predict = scenario, (lambda s: theory_prediction(s, log))
    else:
        base = driven_scenario(scenario, log, write_steer_table(log, folder / "logged_steer.csv"))
        predict = lambda s: multibody_prediction(s, log)  # noqa: E731
    counter = [0]

    def residuals(x):
        counter[0] += 1
        predicted = predict(with_values(base, parameters, x * scale))
        return np.concatenate([((predicted[n] - log.channels[n]) / sigma[n])[masks[n]]
                               for n in names])

    x0 = np.ones(len(parameters)) if start is None else np.asarray(start, float) / scale
    lower = np.array([p.lower for p in parameters]) / scale
    upper = np.array([p.upper for p in parameters]) / scale
    x0 = np.clip(x0, lower * (1 + 1e-9), upper * (1 - 1e-9))
    solution = least_squares(residuals, x0, bounds=(lower, upper), method="trf",
                             diff_step=1e-6 if model == "theory" else 1e-3, x_scale=1.0)
    samples = solution.fun.size
    half_x, correlation, s2, flat, groups = _interval_stats(solution.jac, 2.0 * solution.cost,
                                                            samples)
    values = solution.x * scale
    half = half_x * scale
    fitted = with_values(scenario, parameters, values)
    prediction = predict(with_values(base, parameters, values))
    return Fit(parameters, values, half, correlation, sigma, nrmse(log, prediction), prediction,
               fitted, model, _warnings(parameters, values, half, correlation, flat, groups),
               counter[0], s2)


def predict_log(scenario, log, model: str = "theory", folder=None) -> dict:
    """A (fitted) scenario's channels on another log (``--validate``)."""
    if model == "theory":
        return theory_prediction(scenario, log)
    return multibody_prediction(driven_scenario(
        scenario, log, write_steer_table(log, folder / "validation_steer.csv")), log)


__all__ = ["CORRELATED", "Fit", "channel_noise", "fit_log", "nrmse", "predict_log"]
