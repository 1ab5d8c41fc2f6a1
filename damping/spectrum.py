r"""Spectral peaks of a free decay: the frequencies of Table 3, and the modes to fit.

Method, stated once:

* **window**: the falling half of a Hann window, w_n = cos²(πn/2N): 1 at the impact, where a
  free decay holds its energy, 0 at the record's end, which removes the truncation leakage of a
  record that has not decayed (a full Hann window would suppress the decay's start).
* **zero padding** to ``PAD`` × the record length, then **Gaussian (log-parabolic)
  interpolation** of the three bins around each maximum,
  δ = ½ (ln X₋ − ln X₊) / (ln X₋ − 2 ln X₀ + ln X₊), which is exact for a Gaussian peak and
  leaves a bias far below the padded bin.
* **resolution**: the Rayleigh resolution 1/T of the analysed length T; two modes closer than
  that are not separated by this step (the time-domain fit can still separate them).
* **multi-resolution detection**: spectra of the first N, N/2, N/4, ... samples (down to
  ``MIN_SEGMENT``), so that a mode which decays within a fraction of a long record still
  stands above the noise of a shorter spectrum. A peak counts if it exceeds the spectrum's
  median (a robust noise floor) by ``threshold_db`` and stands ``PROMINENCE_DB`` over the higher
  of the valleys either side (so noise ripple on a strong mode's skirt is not a peak).
  Peaks closer than ``2 PAD`` bins are one, the higher (:func:`find_peaks`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

PAD = 4  #: zero-padding factor
MIN_SEGMENT = 256  #: shortest spectrum of the multi-resolution detection [samples]
THRESHOLD_DB = 15.0  #: peak height over the median floor for a candidate [dB]
PROMINENCE_DB = 6.0  #: peak height over the higher of its two bounding valleys [dB]
WINDOW_CELLS = 2**20  #: samples the prominence test's windows grow to hold, all peaks together


@dataclass(frozen=True)
class Peak:
    """One spectral peak."""

    frequency_hz: float  #: interpolated peak frequency [Hz]
    amplitude: float  #: window-corrected peak amplitude [strain·s] (spectral density scale)
    resolution_hz: float  #: Rayleigh resolution 1/T of the spectrum it came from [Hz]
    height_db: float  #: peak over the spectrum's median floor [dB]


@dataclass(frozen=True)
class Spectrum:
    """A windowed, zero-padded amplitude spectrum."""

    frequency_hz: NDArray[np.float64]  #: [Hz], (n_bins,)
    magnitude: NDArray[np.float64]  #: |X(f)|/fs [strain·s], (n_bins,)
    resolution_hz: float  #: 1/T [Hz]


def decay_window(n: int) -> NDArray[np.float64]:
    """The falling half of a Hann window, cos²(πk/2n), k = 0..n−1."""
    return np.cos(0.5 * math.pi * np.arange(n) / n) ** 2


def spectrum(signal: NDArray[np.float64], sample_rate: float, *, pad: int = PAD) -> Spectrum:
    """Amplitude spectrum of ``signal`` with :func:`decay_window` and ``pad``-fold padding."""
    n = len(signal)
    x = (signal - signal.mean()) * decay_window(n)
    mag = np.abs(np.fft.rfft(x, pad * n)) / sample_rate
    return Spectrum(np.fft.rfftfreq(pad * n, 1.0 / sample_rate), mag, sample_rate / n)


def _local_maxima(x: NDArray[np.float64]) -> NDArray[np.intp]:
    """Samples higher than both neighbours; a flat top counts once, at its middle (rounded
    down). Not at either end of ``x``."""
    change = np.flatnonzero(x[1:] != x[:-1]) + 1
    first = np.concatenate([[0], change])
    last = np.concatenate([change, [len(x)]]) - 1
    v = x[first]
    top = (v[1:-1] > v[:-2]) & (v[1:-1] > v[2:])
    return (first[1:-1][top] + last[1:-1][top]) // 2


def _apart(peaks: NDArray[np.intp], heights: NDArray[np.float64],
           distance: float) -> NDArray[np.bool_]:
    """Which ``peaks`` (ascending) stay when, highest first, each drops the others nearer than
    ``distance`` samples (rounded up)."""
    d = math.ceil(distance)
    lo = np.searchsorted(peaks, peaks - d, side="right")
    hi = np.searchsorted(peaks, peaks + d, side="left")
    keep = np.ones(len(peaks), bool)
    for j in np.argsort(heights)[::-1]:
        if keep[j]:
            keep[lo[j]:j] = False
            keep[j + 1:hi[j]] = False
    return keep


def _falls(x: NDArray[np.float64], peaks: NDArray[np.intp], prominence: float,
           side: int) -> NDArray[np.bool_]:
    """Whether ``x``, from each peak towards ``side`` (−1 or +1), falls ``prominence`` below the
    peak before it rises above it (or ends).

    All peaks at once, in windows that double (up to ``WINDOW_CELLS`` samples in all) until
    each peak's question is settled.
    """
    out = np.zeros(len(peaks), bool)
    todo, start, width = np.arange(len(peaks)), 0, 16
    while todo.size:
        k = peaks[todo, None] + side * np.arange(start, start + width)
        inside = (k >= 0) & (k < len(x))
        v = x[np.where(inside, k, 0)]
        top = x[peaks[todo], None]
        fall = inside & (top - v >= prominence)
        settled = fall | ~inside | ~(v <= top)  # ~(v <= top): above the peak, or NaN
        rows, first = np.arange(len(todo)), settled.argmax(axis=1)
        done = settled[rows, first]
        out[todo[done]] = fall[rows, first][done]
        todo = todo[~done]
        start, width = start + width, max(16, min(2 * width, WINDOW_CELLS // max(todo.size, 1)))
    return out


def find_peaks(x: NDArray[np.float64], *, height: float, prominence: float,
               distance: float) -> NDArray[np.intp]:
    """Indices of the peaks of ``x``, as ``scipy.signal.find_peaks`` with these three conditions.

    The local maxima (:func:`_local_maxima`) at least ``height``; of those closer than
    ``distance`` samples, the highest (:func:`_apart`); of those, the ones whose prominence is
    at least ``prominence``: on each side, x falls that far below the peak before it rises above
    it or ends (:func:`_falls`). (The prominence is the peak's height over the higher of the two
    lowest points so reached.)
    """
    x = np.asarray(x, float)
    peaks = _local_maxima(x)
    peaks = peaks[x[peaks] >= height]
    peaks = peaks[_apart(peaks, x[peaks], distance)]
    return peaks[_falls(x, peaks, prominence, -1) & _falls(x, peaks, prominence, 1)]


def interpolate_peak(spec: Spectrum, k: int) -> tuple[float, float]:
    """(frequency [Hz], magnitude) of the maximum at bin ``k`` by Gaussian interpolation."""
    if k <= 0 or k >= len(spec.magnitude) - 1:
        return float(spec.frequency_hz[k]), float(spec.magnitude[k])
    lm, l0, lp = np.log(np.maximum(spec.magnitude[k - 1:k + 2], 1e-300))
    denom = lm - 2.0 * l0 + lp
    delta = 0.5 * (lm - lp) / denom if denom < 0.0 else 0.0
    df = spec.frequency_hz[1] - spec.frequency_hz[0]
    return float(spec.frequency_hz[k] + delta * df), float(np.exp(l0 - 0.25 * (lm - lp) * delta))


def spectrum_peaks(spec: Spectrum, *, f_min: float, f_max: float,
                   threshold_db: float = THRESHOLD_DB) -> list[Peak]:
    """Peaks of ``spec`` in (f_min, f_max) standing ``threshold_db`` over its median floor."""
    band = (spec.frequency_hz > f_min) & (spec.frequency_hz < f_max)
    if not band.any():
        return []
    floor = float(np.median(spec.magnitude[band]))
    level_db = 20.0 * np.log10(np.maximum(spec.magnitude, 1e-300) / floor)
    idx = find_peaks(np.where(band, level_db, -np.inf), height=threshold_db,
                     prominence=PROMINENCE_DB, distance=2 * PAD)
    peaks = []
    for k in idx:
        f, mag = interpolate_peak(spec, int(k))
        peaks.append(Peak(f, mag, spec.resolution_hz, 20.0 * math.log10(mag / floor)))
    return peaks


def detect_peaks(signal: NDArray[np.float64], sample_rate: float, *, f_min: float,
                 f_max: float | None = None, threshold_db: float = THRESHOLD_DB) -> list[Peak]:
    """Modes found in spectra of the first N, N/2, N/4, ... samples, merged, ascending in f.

    A peak from a shorter spectrum is added only if no peak already kept lies within its
    resolution; kept peaks carry the finest resolution that found them.
    """
    f_max = 0.98 * sample_rate / 2.0 if f_max is None else f_max
    kept: list[Peak] = []
    n = len(signal)
    while n >= MIN_SEGMENT or (not kept and n == len(signal)):
        for p in spectrum_peaks(spectrum(signal[:n], sample_rate), f_min=f_min, f_max=f_max,
                                threshold_db=threshold_db):
            if all(abs(p.frequency_hz - q.frequency_hz) > p.resolution_hz for q in kept):
                kept.append(p)
        n //= 2
    return sorted(kept, key=lambda p: p.frequency_hz)
