"""Frequency responses estimated from time histories, and the ISO 7401 frequency-domain
characteristic values of a response (pure numpy/scipy; no runs, no files).

Estimators
----------
**H1** (:func:`h1_estimate`): the cross-spectral density of input u and output y over the
input's auto-spectral density, both by Welch's method (``scipy.signal.csd`` and
``scipy.signal.welch``: the record cut into overlapping segments of ``nperseg`` samples, each
windowed and transformed, the periodograms averaged), with the ordinary coherence

.. math:: H_1(f) = \\frac{G_{uy}(f)}{G_{uu}(f)}, \\qquad
          γ^2_{uy}(f) = \\frac{|G_{uy}(f)|^2}{G_{uu}(f) G_{yy}(f)} ∈ [0, 1]

(Bendat & Piersol, *Random Data*, 4th ed. 2010, §9.1; ISO 7401:2011 cl. 12 computes the
random-input transfer function as a cross-spectrum over an auto-spectrum). γ² = 1 means the
output is, at that frequency, entirely a linear response to the input in every segment; a
simulation has no measurement noise, so γ² < 1 flags nonlinearity and the leakage of a
response cut by the segment boundaries. The segment settings per input are :data:`CHIRP` and
:data:`PULSE` (:class:`WelchSettings`, with the errors they were measured to reach).

**Stepped sine** (:func:`sine_fit`): for a sine input of frequency f, the least-squares fit
y(t) ≈ a sin ωt + b cos ωt + c over whole settled periods gives the output phasor Y = b - j a
(y = Re(Y e^{jωt}) + c); the input's phasor is fitted the same way, H(f) = Y/U. The fit's
coefficient of determination R² = 1 - Σ(residual²)/Σ((y - ȳ)²) plays the role of γ² (the
fraction of the output's variation that is the sinusoid at f).

Characteristic values
---------------------
:func:`characteristic_values` of a yaw-rate and a lateral-acceleration response on a grid.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .signals import refine_extremum


@dataclass(frozen=True)
class WelchSettings:
    """How a record is cut for the H1 estimate.

    Attributes
    ----------
    segments : int
        The segment length is the record length // ``segments`` (samples).
    overlap : float
        Fraction of a segment the next one overlaps.
    window : str
        ``scipy.signal.get_window`` name.
    lowest_periods : float
        Lowest frequency reported: ``lowest_periods`` periods per segment, f >= n / L (below
        it the estimate is biased by leakage: the segment holds too few periods).
    """

    segments: int
    overlap: float
    window: str
    lowest_periods: float

    def nperseg(self, samples: int) -> int:
        """Samples per segment for a record of ``samples``."""
        return max(8, samples // self.segments)


CHIRP = WelchSettings(segments=3, overlap=0.875, window="hann", lowest_periods=4.0)
"""A swept sine: Hann segments of a third of the record, 7/8 overlap, from 4 periods per
segment up. Measured on the study's three cars (0.05°, logarithmic 0.05-5 Hz over 80 s,
constant speed): H1 within 2.1 % and 0.95° of the theory from 0.14 to 3 Hz (r, β, a_y);
shorter segments bias the low frequencies, fewer overlapping segments the rest (a Hann
window that tapers the response of an input it no longer weights)."""
CHIRP_TOP = 0.9
"""A chirp's estimate is reported up to this fraction of its end frequency: the sweep ends
there, and the bins at its edge see half its power (measured: β phase 3.8° off at 4.5-5 Hz of
a 5-Hz sweep, 2° below 4.5 Hz)."""
PULSE = WelchSettings(segments=2, overlap=0.5, window="boxcar", lowest_periods=2.0)
"""A pulse: two rectangular half-record segments, overlapping by half: the first holds the
pulse and the whole response (the run must be long enough for it to die out), so the
estimate is the ratio of the transforms, without leakage; the coherence falls below 1 where
the response leaks past the segment. Measured on the study's cars (0.05°, 0.2 s pulse, 40 s
run): within 0.44 % and 0.22° of the theory from 0.1 to 3 Hz. A tapering window (Hann) is
wrong here: it weights the pulse, near a segment's start, by almost 0."""


@dataclass(frozen=True)
class Estimate:
    """An estimated frequency response.

    Attributes
    ----------
    frequency : numpy.ndarray
        f [Hz].
    response : dict
        output name -> complex H (output units per input unit).
    coherence : dict
        output name -> γ² (H1) or R² (stepped sine), in [0, 1].
    """

    frequency: np.ndarray
    response: dict
    coherence: dict


def h1_estimate(time, steer, outputs: dict, settings: WelchSettings,
                band: tuple[float, float] = (0.0, math.inf)) -> Estimate:
    """H1 estimate and coherence of each output against the steer (module docstring).

    Parameters
    ----------
    time : array_like
        Equally spaced sample times [s].
    steer : array_like
        Input u (e.g. road-wheel steer [rad]).
    outputs : dict
        name -> output samples y (same length).
    settings : WelchSettings
        Segment length, overlap and window.
    band : (float, float)
        Frequencies [Hz] kept (the input's band); further limited below by
        ``settings.lowest_periods`` periods per segment.

    Returns
    -------
    Estimate
    """
    from scipy.signal import csd, welch
    time = np.asarray(time, dtype=float)
    u = np.asarray(steer, dtype=float)
    fs = 1.0 / float(np.mean(np.diff(time)))
    nperseg = settings.nperseg(len(u))
    options = dict(fs=fs, nperseg=nperseg, noverlap=int(settings.overlap * nperseg),
                   window=settings.window, detrend=False)
    frequency, p_uu = welch(u, **options)
    lowest = max(band[0], settings.lowest_periods * fs / nperseg)
    keep = (frequency >= lowest) & (frequency <= band[1]) & (p_uu > 0.0)
    response, coherence = {}, {}
    for name, y in outputs.items():
        y = np.asarray(y, dtype=float)
        _, p_uy = csd(u, y, **options)
        _, p_yy = welch(y, **options)
        response[name] = p_uy[keep] / p_uu[keep]
        with np.errstate(divide="ignore", invalid="ignore"):
            coherence[name] = np.clip(np.abs(p_uy[keep]) ** 2 / (p_uu[keep] * p_yy[keep]), 0.0, 1.0)
    return Estimate(frequency[keep], response, coherence)


def settled_window(start: float, end: float, frequency: float) -> tuple[float, float]:
    """The whole periods of a sine in the second half of [start, end] [s], ending at ``end``:
    the first half lets the response settle (the stepped sine runs make it long)."""
    period = 1.0 / frequency
    periods = math.floor(0.5 * (end - start) / period + 1e-9)
    if periods < 1:
        raise ValueError(f"[{start:g}, {end:g}] s holds less than two periods at {frequency:g} Hz")
    return end - periods * period, end


def sine_fit(time, signal, frequency: float, window: tuple[float, float]) -> tuple[complex, float]:
    """(phasor Y, R²) of the least-squares fit y ≈ a sin ωt + b cos ωt + c over ``window``
    (module docstring; ``numpy.linalg.lstsq``)."""
    time, signal = np.asarray(time, dtype=float), np.asarray(signal, dtype=float)
    inside = (time >= window[0] - 1e-9) & (time <= window[1] + 1e-9)
    t, y = time[inside], signal[inside]
    omega = 2.0 * math.pi * frequency
    basis = np.column_stack([np.sin(omega * t), np.cos(omega * t), np.ones_like(t)])
    coefficients = np.linalg.lstsq(basis, y, rcond=None)[0]
    a, b = coefficients[:2]
    residual = y - basis @ coefficients
    spread = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(residual ** 2)) / spread if spread > 0.0 else math.nan
    return complex(float(b), -float(a)), r2


def stepped_point(time, steer, outputs: dict, frequency: float, window: tuple[float, float]) -> dict:
    """{name: (H, R²)} of a sine run: each output's fitted phasor over the steer's."""
    u, _ = sine_fit(time, steer, frequency, window)
    out = {}
    for name, y in outputs.items():
        phasor, r2 = sine_fit(time, y, frequency, window)
        out[name] = (phasor / u, r2)
    return out


def run_histories(result) -> tuple[np.ndarray, np.ndarray, dict]:
    """(time [s], steer δ [rad], {quantity: history}) of a Result in SI: yaw rate [rad/s],
    sideslip [rad], lateral acceleration [m/s²] (the frequency responses' quantities)."""
    return (np.asarray(result.time, dtype=float), np.radians(result["steer_deg"]),
            {"yaw_rate": np.radians(result["yaw_rate_deg_s"]),
             "sideslip": np.radians(result["sideslip_deg"]),
             "lateral_acceleration": np.asarray(result["lateral_acceleration_m_s2"], dtype=float)})


# --- characteristic values ----------------------------------------------------------------------

CHARACTERISTIC_VALUES = {
    "yaw_rate_resonance_frequency_hz": "Hz",
    "yaw_rate_resonance_gain_ratio": "-",
    "yaw_rate_bandwidth_hz": "Hz",
    "yaw_rate_phase_lag_1hz_deg": "deg",
    "yaw_rate_time_lag_1hz_s": "s",
    "lateral_acceleration_phase_lag_1hz_deg": "deg",
    "lateral_acceleration_time_lag_1hz_s": "s",
}
"""The frequency characteristic values and their units, in the order of the metrics CSV."""
HALF_POWER = 10.0 ** (-3.0 / 20.0)
"""-3 dB as a gain ratio (0.7079)."""
BANDWIDTH_BRACKET_RATIO = 1.25
"""Widest ratio of the two grid frequencies around the -3 dB crossing at which the bandwidth,
interpolated linearly in log f between them, is taken as found: measured on the linear theory
of the study's three cars, over every placement of the crossing in the bracket, the error is
at most 0.56 % at 1.25, 1.8 % at 1.5, 5.3 % at 2 and 15.5 % at 3.33 (0.3 and 1 Hz). A wider
bracket is reported as too coarse (:func:`bandwidth_bracket`)."""


def phase_deg(response) -> np.ndarray:
    """Phase [deg] of a complex response along a frequency grid, unwrapped (``numpy.unwrap``)
    so that it runs continuously from the first point."""
    return np.degrees(np.unwrap(np.angle(np.asarray(response, dtype=complex))))


def principal_branch(phase) -> np.ndarray:
    """An unwrapped phase curve [deg] shifted by the multiple of 360° that puts its first
    point in (-180, 180] (a choice of branch, not of value)."""
    phase = np.asarray(phase, dtype=float)
    return phase - 360.0 * np.ceil((phase[0] - 180.0) / 360.0) if phase.size else phase


def bandwidth_bracket(frequency, yaw_rate, steady_yaw_gain: float) -> tuple[float, float] | None:
    """The two grid frequencies [Hz] between which the yaw-rate gain falls below -3 dB of
    ``steady_yaw_gain`` (where :func:`characteristic_values` interpolates the bandwidth), or
    None if it does not cross on the grid. A bracket wider than
    :data:`BANDWIDTH_BRACKET_RATIO` is too coarse to give the bandwidth closely."""
    f = np.asarray(frequency, dtype=float)
    gain = np.abs(np.asarray(yaw_rate, dtype=complex))
    below = np.flatnonzero(gain < HALF_POWER * steady_yaw_gain)
    if not below.size or below[0] == 0:
        return None
    return float(f[below[0] - 1]), float(f[below[0]])


def coarse_bracket(bracket: tuple[float, float] | None) -> bool:
    """Whether a :func:`bandwidth_bracket` is wider than :data:`BANDWIDTH_BRACKET_RATIO`."""
    if bracket is None:
        return False
    low, high = bracket
    return not (low > 0.0 and high / low <= BANDWIDTH_BRACKET_RATIO)


def characteristic_values(frequency, yaw_rate, lateral_acceleration, steady_yaw_gain: float,
                          at_hz: float = 1.0) -> dict:
    """ISO 7401 frequency characteristic values of a response on a frequency grid.

    Parameters
    ----------
    frequency : array_like
        Increasing frequencies f [Hz].
    yaw_rate, lateral_acceleration : array_like of complex
        H_r(f) and H_ay(f) per unit steer.
    steady_yaw_gain : float
        |H_r| at 0 Hz, the reference of the ratio and of the bandwidth.
    at_hz : float
        Frequency of the phase lags (ISO 7401: 1 Hz).

    Returns
    -------
    dict
        :data:`CHARACTERISTIC_VALUES` -> value; NaN where it does not exist on the grid.

    Notes
    -----
    - ``yaw_rate_resonance_frequency_hz`` f_r: the frequency of the largest yaw-rate gain,
      if that gain exceeds the steady one at an interior grid point (parabolic refinement of
      the sampled peak); NaN when the gain only falls (ISO 7401:2011 characteristic values of
      the frequency response: resonance frequency).
    - ``yaw_rate_resonance_gain_ratio``: |H_r(f_r)| / |H_r(0)| (ISO 7401: the ratio of the
      yaw-velocity gain at resonance to the steady-state gain); NaN without a resonance.
    - ``yaw_rate_bandwidth_hz`` f_b: the first frequency where |H_r| falls below -3 dB of
      |H_r(0)| (0.7079 |H_r(0)|; the control-engineering bandwidth, as python-control's
      ``bandwidth`` and MATLAB's ``bandwidth`` define it; not an ISO 7401 value); the gain
      interpolated linearly in log f between grid points; NaN if it stays above on the grid
      or is already below at its first point.
    - ``*_phase_lag_1hz_deg``: -∠H(1 Hz) [deg], the phase unwrapped from the lowest grid
      frequency (ISO 7401: phase lags of yaw velocity and lateral acceleration at 1 Hz);
      linear interpolation; NaN if 1 Hz is outside the grid. ``*_time_lag_1hz_s``: the same
      lag as a time, lag/(360° · 1 Hz).
    """
    f = np.asarray(frequency, dtype=float)
    yaw = np.asarray(yaw_rate, dtype=complex)
    gain = np.abs(yaw)
    out = {name: math.nan for name in CHARACTERISTIC_VALUES}
    if f.size == 0:
        return out
    best = int(np.argmax(gain))
    if 0 < best < f.size - 1 and gain[best] > steady_yaw_gain:
        f_r, g_r = refine_extremum(f, gain, best, 0, f.size - 1)
        out["yaw_rate_resonance_frequency_hz"] = f_r
        out["yaw_rate_resonance_gain_ratio"] = g_r / steady_yaw_gain
    below = np.flatnonzero(gain < HALF_POWER * steady_yaw_gain)
    if below.size and below[0] > 0:
        i = int(below[0])
        level = HALF_POWER * steady_yaw_gain
        share = (level - gain[i - 1]) / (gain[i] - gain[i - 1])
        if f[i - 1] > 0.0:  # linear in log f (a roll-off is nearly straight there)
            out["yaw_rate_bandwidth_hz"] = float(f[i - 1] * (f[i] / f[i - 1]) ** share)
        else:
            out["yaw_rate_bandwidth_hz"] = float(f[i - 1] + share * (f[i] - f[i - 1]))
    if f[0] <= at_hz <= f[-1]:
        for prefix, response in (("yaw_rate", yaw), ("lateral_acceleration", lateral_acceleration)):
            lag = -float(np.interp(at_hz, f, phase_deg(response)))
            out[f"{prefix}_phase_lag_1hz_deg"] = lag
            out[f"{prefix}_time_lag_1hz_s"] = lag / (360.0 * at_hz)
    return out


__all__ = ["BANDWIDTH_BRACKET_RATIO", "CHARACTERISTIC_VALUES", "CHIRP", "CHIRP_TOP", "Estimate",
           "PULSE", "WelchSettings", "bandwidth_bracket", "characteristic_values", "coarse_bracket",
           "h1_estimate", "phase_deg", "principal_branch", "run_histories", "settled_window",
           "sine_fit", "stepped_point"]
