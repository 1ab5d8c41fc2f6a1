r"""Single-mode decay estimators on a band-passed mode: logarithmic decrement and Hilbert envelope.

Band-pass: a zero-phase 4th-order Butterworth (:mod:`chisel.damping.filters`) from f/(1+w) to
f(1+w), w the smaller of ``BAND_MAX`` and half the log-distance to the nearest other mode, but
at least 4ξ̂ + 2/(fT) so the filter does not narrow the mode. Its start-up transient is skipped:
samples before ``SKIP_TIME_CONSTANTS`` of the filter's ring-down time 1/(2πfw) are not used,
and samples below ``NOISE_SIGMAS`` × the band-passed noise are not used either.

* **Log decrement** (the paper's eq. 5.3 solved exactly, ``xi_from_log_decrement``): the
  extrema of the band-passed mode (parabolically interpolated) are a₁, a₂, ... at half-period
  steps. :func:`ratio_decrement` takes any a_i / a_{i+2k}; :func:`log_decrement` fits
  ln a_j = c − j δ/2 over all usable extrema, δ the decrement per period.
* **Hilbert envelope**: ln|analytic signal| fitted by a straight line −σt + c, weighted by the
  envelope² (the log's noise variance is ∝ 1/envelope²); ω from the unwrapped phase slope.

Uncertainties come from the regressions' standard errors, inflated by √(samples per
independent sample) of the band-passed noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from chisel.damping.filters import analytic_signal, zero_phase_band_pass
from chisel.damping.rayleigh import xi_from_log_decrement
from numpy.typing import NDArray

BAND_MAX = 0.35  #: largest relative half-band of the band-pass
SKIP_TIME_CONSTANTS = 4.0  #: filter ring-down time constants 1/(2πfw) skipped at the start
NOISE_SIGMAS = 6.0  #: use the decay only while it exceeds this × the band-passed noise σ
DYNAMIC_RANGE = 1e-5  #: noise floor assumed relative to the peak when the record has none
HILBERT_RANGE = 0.02  #: the envelope is fitted down to this fraction of its peak: below, the
#: 1/t tail of the abrupt start (the analytic signal of a causal record) outweighs the decay


@dataclass(frozen=True)
class DecayEstimate:
    """ξ and f of one mode from a single-mode estimator."""

    damped_hz: float  #: f* [Hz]
    xi: float  #: [-]
    xi_std: float  #: [-]
    n_used: int  #: extrema (log decrement) or samples (Hilbert) used


def band_pass(y: NDArray[np.float64], sample_rate: float, f_hz: float, others: list[float],
              xi_guess: float) -> tuple[NDArray[np.float64], float]:
    """(band-passed y, relative half-band w) around ``f_hz``, away from the ``others``."""
    w = BAND_MAX
    for g in others:
        w = min(w, 0.5 * abs(math.log(g / f_hz)))
    w = max(w, 4.0 * xi_guess + 2.0 * sample_rate / (f_hz * len(y)), 0.02)
    hi = min(f_hz * (1.0 + w), 0.49 * sample_rate)
    return zero_phase_band_pass(y, sample_rate, f_hz / (1.0 + w), hi), w


def _usable(x_env: NDArray[np.float64], noise: float, skip: int) -> slice:
    """Samples from ``skip`` to where the envelope first falls below NOISE_SIGMAS × noise."""
    low = np.flatnonzero(x_env[skip:] < NOISE_SIGMAS * noise)
    return slice(skip, skip + (int(low[0]) if low.size else len(x_env) - skip))


def extrema(x: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(positions [samples], |heights|) of alternating-sign extrema, parabolically refined.

    One extremum between each pair of consecutive sign changes: the first largest |x|.
    """
    s = np.sign(x)
    cross = np.flatnonzero(s[1:] * s[:-1] < 0)
    if len(cross) < 2:
        return np.array([]), np.array([])
    ax = np.abs(x)
    starts, stops = cross[:-1] + 1, cross[1:] + 1
    seg = np.repeat(np.arange(len(starts)), stops - starts)
    span = ax[starts[0]:stops[-1]]
    top = np.maximum.reduceat(span, starts - starts[0])
    hit = np.flatnonzero(span == top[seg])
    _, first = np.unique(seg[hit], return_index=True)
    k = starts[0] + hit[first]
    k = k[(k > 0) & (k < len(x) - 1)]
    ym, y0, yp = ax[k - 1], ax[k], ax[k + 1]
    den = ym - 2 * y0 + yp
    d = np.where(den < 0, 0.5 * (ym - yp) / np.where(den < 0, den, -1.0), 0.0)
    return k + d, y0 - 0.25 * (ym - yp) * d


def _skip(sample_rate: float, f_hz: float, w: float) -> float:
    """Samples of the band-pass start-up transient to skip."""
    return SKIP_TIME_CONSTANTS * sample_rate / (2.0 * math.pi * f_hz * w)


def _band_noise(x: NDArray[np.float64], noise: float, sample_rate: float, f_hz: float,
                w: float) -> float:
    """σ of white noise ``noise`` after the band-pass, at least DYNAMIC_RANGE × max|x|."""
    return max(noise * math.sqrt(4.0 * f_hz * w / sample_rate), DYNAMIC_RANGE * np.abs(x).max())


def _noise_factor(sample_rate: float, f_hz: float, w: float) -> float:
    """√(samples per independent sample) of noise band-limited to the half-band ``w``."""
    return math.sqrt(max(sample_rate / (2.0 * 2.0 * f_hz * w), 1.0))


def log_decrement(y: NDArray[np.float64], sample_rate: float, f_hz: float, *, noise: float,
                  others: list[float], xi_guess: float = 0.01) -> DecayEstimate:
    """ξ from a straight-line fit of ln a_j over all usable extrema of the band-passed mode."""
    x, w = band_pass(y, sample_rate, f_hz, others, xi_guess)
    return _log_decrement(x, w, sample_rate, f_hz, noise)


def _log_decrement(x: NDArray[np.float64], w: float, sample_rate: float, f_hz: float,
                   noise: float) -> DecayEstimate:
    """:func:`log_decrement` of the band-passed ``x`` (half-band ``w``)."""
    pos, amp = extrema(x)
    skip = _skip(sample_rate, f_hz, w)
    noise_bp = _band_noise(x, noise, sample_rate, f_hz, w)
    keep = (pos > skip) & (amp > NOISE_SIGMAS * noise_bp)
    keep &= np.cumprod(keep | (pos <= skip)).astype(bool)
    pos, amp = pos[keep], amp[keep]
    if len(amp) < 4:
        raise ValueError(f"log decrement at {f_hz:.6g} Hz: {len(amp)} usable extrema, need 4")
    j = np.arange(len(amp))
    (slope, _), cov = np.polyfit(j, np.log(amp), 1, cov=True)
    delta = -2.0 * slope
    period = 2.0 * np.mean(np.diff(pos)) / sample_rate
    xi = xi_from_log_decrement(math.exp(delta), 1.0) if delta > 0 else math.nan
    dxi = 1.0 / (4 * math.pi**2 + delta**2) ** 1.5 * 4 * math.pi**2  # dξ/dδ
    return DecayEstimate(1.0 / period, xi, dxi * 2.0 * math.sqrt(cov[0, 0]), len(amp))


def ratio_decrement(y: NDArray[np.float64], *, i: int = 1, k: int = 3) -> float:
    """The paper's reading: ξ from a_i / a_{i+2k} of the extrema of ``y`` (eq. 5.3, exact).

    On a raw record (not band-passed) this is what the paper did with a1/a7 (i = 1, k = 3).
    """
    _, amp = extrema(y)
    if len(amp) < i + 2 * k:
        raise ValueError(f"a{i}/a{i + 2 * k}: only {len(amp)} extrema in the record")
    return xi_from_log_decrement(amp[i - 1] / amp[i - 1 + 2 * k], k)


def hilbert_envelope(y: NDArray[np.float64], sample_rate: float, f_hz: float, *, noise: float,
                     others: list[float], xi_guess: float = 0.01) -> DecayEstimate:
    """ξ from a weighted straight-line fit of the log Hilbert envelope of the band-passed mode."""
    x, w = band_pass(y, sample_rate, f_hz, others, xi_guess)
    return _hilbert_envelope(x, w, sample_rate, f_hz, noise)


def _hilbert_envelope(x: NDArray[np.float64], w: float, sample_rate: float, f_hz: float,
                      noise: float) -> DecayEstimate:
    """:func:`hilbert_envelope` of the band-passed ``x`` (half-band ``w``)."""
    z = analytic_signal(x)
    env = np.abs(z)
    skip = int(_skip(sample_rate, f_hz, w))
    noise_bp = _band_noise(x, noise, sample_rate, f_hz, w)
    use = _usable(env, max(noise_bp, HILBERT_RANGE * env[skip:].max() / NOISE_SIGMAS), skip)
    end_trim = int(1.0 / (f_hz * w) * sample_rate)  # the Hilbert transform's end effect
    t = np.arange(len(x))[use][: max(len(env[use]) - end_trim, 0)] / sample_rate
    if len(t) < 8:
        raise ValueError(f"Hilbert envelope at {f_hz:.6g} Hz: {len(t)} usable samples, need 8")
    e = env[use][: len(t)]
    (slope, _), cov = np.polyfit(t, np.log(e), 1, w=e, cov="unscaled")
    omega, _ = np.polyfit(t, np.unwrap(np.angle(z[use][: len(t)])), 1)
    sigma = -slope
    wn = math.hypot(sigma, omega)
    sigma_std = math.sqrt(cov[0, 0]) * noise_bp * _noise_factor(sample_rate, f_hz, w)
    return DecayEstimate(omega / (2 * math.pi), sigma / wn, sigma_std * omega**2 / wn**3,
                         len(t))


def decay_estimates(y: NDArray[np.float64], sample_rate: float, f_hz: float, *, noise: float,
                    others: list[float], xi_guess: float = 0.01) -> dict[str, DecayEstimate | None]:
    """``{"hilbert": ..., "logdec": ...}``: both estimators on one band-pass of ``y`` (None: that
    estimator failed)."""
    estimators = {"hilbert": _hilbert_envelope, "logdec": _log_decrement}
    try:
        x, w = band_pass(y, sample_rate, f_hz, others, xi_guess)
    except ValueError:
        return dict.fromkeys(estimators)
    out: dict[str, DecayEstimate | None] = {}
    for name, estimate in estimators.items():
        try:
            out[name] = estimate(x, w, sample_rate, f_hz, noise)
        except ValueError:
            out[name] = None
    return out
