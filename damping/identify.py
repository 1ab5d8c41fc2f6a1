"""Damping identification from a free-decay record: modes, three estimators, the Rayleigh fit.

Pipeline of :func:`identify`:

1. **model order**: the stabilisation diagram (:mod:`chisel.damping.subspace`) on a window of
   the decay from the impact's end (clipped samples bridged by a spline, then, in a second
   pass, filled by the first pass's strong modes) gives the stable
   modes between ``f_min_hz`` and ``f_max_hz`` (Nyquist by default), however many there are;
2. **refinement**: one joint nonlinear least-squares fit of all stable modes over every sample
   from the impact's end until the modes have decayed into the noise (clipped samples
   masked, offset and hum projected out; :mod:`chisel.damping.timefit`), at most
   ``MAX_FIT_SAMPLES`` (a longer decay is analysed over that window, with a warning);
3. **pruning**: a mode is kept only if its amplitude is ``SIGNIFICANCE`` standard deviations
   from zero, 0 < ξ < ``MAX_XI``, f lies in the band and no stronger fitted mode lies within
   ``DUPLICATE_RESOLUTION``/T; the fit is repeated without the rejected ones;
4. the lowest ``n_modes`` modes are reported (all without ``n_modes``; fewer than asked is a
   warning, not an error); single-mode estimators (log decrement, Hilbert envelope) run on
   each of them for comparison. With one of them as ``method``, the modes below the first
   one it fails on are reported, with a warning.

**Default estimator: the time-domain fit** (``"fit"``). It uses every sample and all modes at
once, so neither a band-pass filter nor the choice of peaks enters; offset and hum are
modelled, clipped samples are masked, and its covariance is the Cramér–Rao bound scaled for
the residual's colour. The log decrement and the Hilbert envelope depend on a band-pass filter
and are biased for heavily damped or close modes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from chisel.damping.blas import one_blas_thread
from chisel.damping.decay import DecayEstimate, decay_estimates
from chisel.damping.rayleighfit import RayleighFit, fit_rayleigh
from chisel.damping.records import Record
from chisel.damping.spectrum import Peak, spectrum, spectrum_peaks
from chisel.damping.subspace import Stabilisation, stabilisation
from chisel.damping.systematic import window_segment, xi_systematic
from chisel.damping.timefit import (
    ModeFit,
    Segment,
    TimeFit,
    fit_segments,
    predict,
    significance,
)
from numpy.typing import NDArray

METHODS = ("fit", "hilbert", "logdec")  #: estimators; the first is the default
SIGNIFICANCE = 8.0  #: amplitude / its std for a fitted mode to count as real
MAX_XI = 0.5  #: larger fitted ξ is taken as noise, not a mode
MIN_PERIODS = 2.0  #: shortest record, in periods of the lowest mode
PRUNE_ROUNDS = 4  #: refits after dropping rejected modes
MAX_MODES = 16  #: most modes carried in the fit (the strongest stable ones)
MAX_FIT_SAMPLES = 2**18  #: memory bound of the fit: longer records are analysed over a window
DECAY_FLOOR = 0.01  #: the fit ends where every mode has decayed below this × the noise
MIN_FIT_SAMPLES = 1024  #: but it uses at least this many samples
DUPLICATE_RESOLUTION = 0.1  #: fitted modes closer than this × 1/T are one mode fitted twice
NYQUIST_MARGIN = 0.98  #: default f_max as a fraction of the Nyquist frequency
FILL_SIGNIFICANCE = 50.0  #: modes this many σ from zero fill a clipped record's flat tops

__all__ = ["METHODS", "Identification", "IdentifyOptions", "ModeEstimate", "RayleighFit",
           "fit_rayleigh", "identify", "single_mode_estimates", "summarize"]


@dataclass(frozen=True, kw_only=True)
class IdentifyOptions:
    """What to identify and how."""

    n_modes: int | None = None  #: report at most this many (the lowest); None: every one found
    method: str = "fit"  #: estimator whose ξ is reported, one of METHODS
    f_min_hz: float = 500.0  #: lowest mode frequency searched [Hz] (keeps hum and DC out)
    f_max_hz: float | None = None  #: highest mode searched [Hz]; None: 0.98 × Nyquist
    hum_hz: float | None = 50.0  #: mains frequency projected out [Hz]; None: none

    def __post_init__(self) -> None:
        if self.n_modes is not None and self.n_modes < 1:
            raise ValueError(f"n_modes (--modes) must be >= 1, got {self.n_modes}")
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(METHODS)}, got {self.method!r}")
        if not (math.isfinite(self.f_min_hz) and self.f_min_hz >= 0.0):
            raise ValueError(f"f_min_hz (--fmin) must be a number >= 0 Hz, got {self.f_min_hz}")
        if self.f_max_hz is not None and not (math.isfinite(self.f_max_hz)
                                              and self.f_max_hz > self.f_min_hz):
            raise ValueError(f"f_max_hz (--fmax) must be a number above f_min_hz "
                             f"({self.f_min_hz:g} Hz), got {self.f_max_hz}")
        if self.hum_hz is not None and not (math.isfinite(self.hum_hz) and self.hum_hz > 0.0):
            raise ValueError(f"hum_hz (--hum-hz) must be a number > 0 Hz (0 or None: no hum), "
                             f"got {self.hum_hz}")


@dataclass(frozen=True)
class ModeEstimate:
    """One identified mode by one estimator."""

    f_hz: float  #: damped frequency f* as observed [Hz]
    f_std_hz: float  #: [Hz] (NaN where the estimator gives none)
    fn_hz: float  #: undamped natural frequency f* / √(1 − ξ²) [Hz]
    xi: float  #: damping ratio [-]
    xi_std: float  #: [-] of the noise
    method: str  #: estimator name
    xi_sys: float = 0.0  #: systematic std of ξ [-] (:mod:`.systematic`); 0: none found/sought

    def to_dict(self) -> dict:
        """``{f_hz, f_std_hz, fn_hz, xi, xi_std, method, xi_sys}``."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class Identification:
    """Everything identified from one record."""

    record: Record  #: the prepared record
    modes: tuple[ModeEstimate, ...]  #: the reported modes by the chosen method
    estimators: dict[str, tuple[ModeEstimate | None, ...]]  #: every method, per mode
    peaks: tuple[Peak | None, ...]  #: each mode's spectral peak (None: no peak near it)
    fit: TimeFit  #: the time-domain fit of all modes found
    rayleigh: RayleighFit | None  #: None with one mode
    stabilisation: Stabilisation  #: the diagram the modes came from
    warnings: tuple[str, ...] = ()  #: fewer modes than asked, a window of a long record, ...

    def to_dict(self) -> dict:
        """The per-file object of ``chisel identify --json``."""
        modes = []
        for i, (m, pk) in enumerate(zip(self.modes, self.peaks, strict=True)):
            row = {"mode": i + 1, **m.to_dict(), "amplitude": self.fit.modes[i].amplitude,
                   "amplitude_std": self.fit.modes[i].amplitude_std,
                   "fft_f_hz": pk.frequency_hz if pk else None,
                   "fft_resolution_hz": pk.resolution_hz if pk else None,
                   "fft_height_db": pk.height_db if pk else None}
            row["estimators"] = {k: (v[i].to_dict() if v[i] else None)
                                 for k, v in self.estimators.items()}
            modes.append(row)
        st = self.stabilisation
        return {"file": self.record.source, "record": self.record.to_dict(), "modes": modes,
                "rayleigh": self.rayleigh.to_dict() if self.rayleigh else None,
                "fit": {"modes_in_fit": len(self.fit.modes),
                        "residual_rms": self.fit.residual_rms, "r2": self.fit.r2},
                "stabilisation": {"stable_modes": len(st.modes),
                                  "max_order": st.orders[-1].order if st.orders else 0,
                                  "window_samples": st.window_samples,
                                  "f_range_hz": list(st.f_range_hz)},
                "warnings": list(self.warnings)}


def _keep(m: ModeFit, f_lo: float, f_hi: float) -> bool:
    return (m.amplitude > SIGNIFICANCE * m.amplitude_std and 0.0 < m.xi < MAX_XI
            and f_lo < m.damped_hz < f_hi)


def _distinct(modes: list[ModeFit], df: float) -> list[ModeFit]:
    """Drop the weaker of two fitted modes closer than ``df`` [Hz] (one mode fitted twice)."""
    out: list[ModeFit] = []
    for m in sorted(modes, key=lambda m: -m.amplitude / max(m.amplitude_std, 1e-300)):
        if all(abs(m.damped_hz - o.damped_hz) > df for o in out):
            out.append(m)
    return sorted(out, key=lambda m: m.damped_hz)


def _pole(m: ModeFit) -> complex:
    return complex(-m.xi * 2 * math.pi * m.natural_hz, 2 * math.pi * m.damped_hz)


def f_band(record: Record, options: IdentifyOptions) -> tuple[float, float]:
    """(f_min, f_max) searched [Hz]; raise naming the file if f_max exceeds Nyquist."""
    nyquist = record.sample_rate / 2
    if options.f_max_hz is not None and options.f_max_hz > nyquist:
        raise ValueError(f"{record.source}: modes up to {options.f_max_hz:.6g} Hz (--fmax) need "
                         f"a sample rate above {2 * options.f_max_hz:.6g} Hz; this record's is "
                         f"{record.sample_rate:.6g} Hz (Nyquist {nyquist:.6g} Hz)")
    return options.f_min_hz, options.f_max_hz or NYQUIST_MARGIN * nyquist


def fit_window(record: Record, stab: Stabilisation) -> tuple[slice, list[str]]:
    """Samples of the fit: from the impact's end until every stable mode's envelope is below
    ``DECAY_FLOOR`` × the noise (the rest holds no information on them), at most
    ``MAX_FIT_SAMPLES`` (with a warning)."""
    fs, start, n = record.sample_rate, record.fit_start, len(record.signal)
    stop = n
    if math.isfinite(record.noise_rms) and record.noise_rms > 0 and stab.modes:
        life = max(math.log(max(m.amplitude / (DECAY_FLOOR * record.noise_rms), 1.0))
                   / (-m.pole.real) for m in stab.modes)
        stop = min(n, start + max(int(life * fs), MIN_FIT_SAMPLES))
    notes = []
    if stop - start > MAX_FIT_SAMPLES:
        stop = start + MAX_FIT_SAMPLES
        notes.append(f"record of {n} samples: the fit uses the first {MAX_FIT_SAMPLES} after "
                     f"the impact ({MAX_FIT_SAMPLES / fs * 1e3:.4g} ms; the memory bound)")
    return slice(start, stop), notes


def _above_noise(stab: Stabilisation, record: Record, samples: int) -> NDArray[np.complex128]:
    """Poles of the strongest stable modes whose amplitude stands SIGNIFICANCE σ over the noise.

    σ of the amplitude as the fit would give it for white noise at the pre-trigger level (all
    stable modes if the record has no pre-trigger: the fit's own test then decides).
    """
    noise = record.noise_rms
    modes = [m for m in stab.modes if not math.isfinite(noise)
             or m.amplitude > SIGNIFICANCE * m.amplitude_std(noise, record.sample_rate, samples)]
    strongest = sorted(modes or stab.modes, key=lambda m: -m.amplitude)[:MAX_MODES]
    return np.array([m.pole for m in strongest])


def _significant(seg: Segment, poles: NDArray[np.complex128]) -> NDArray[np.complex128]:
    """Backward elimination: drop the least significant pole (:func:`significance`, amplitudes
    fitted with all the others) until every one stands ``SIGNIFICANCE`` σ; one at a time, so
    that a noise pole beside a weak real mode does not take the real one down with it."""
    while len(poles) > 1:
        sig = significance(seg, poles)
        if sig.min() > SIGNIFICANCE:
            break
        poles = np.delete(poles, int(np.argmin(sig)))
    return poles


def time_domain_fit(record: Record, options: IdentifyOptions
                    ) -> tuple[TimeFit, Stabilisation, list[str], slice]:
    """Steps 1–3 of the pipeline: stable modes, the pruned joint fit, warnings, the window.

    A clipped record is done twice: with its flat tops bridged by a spline, then filled by
    the first pass's modes that stand ``FILL_SIGNIFICANCE`` σ (a spline across a flat top is
    no decay: its poles can hide a weak mode and add spurious ones; the weak modes of the
    first pass may be such spurious ones, so they do not fill).
    """
    first = _one_pass(record, options, record.bridged())
    strong = [m for m in first[0].modes if m.amplitude > FILL_SIGNIFICANCE * m.amplitude_std]
    if not record.clipped or not strong:
        return first
    s = record.fit_start
    model = predict(record.signal[s:], record.sample_rate, np.array([_pole(m) for m in strong]),
                    keep=record.keep[s:], hum_hz=options.hum_hz)
    filled = record.signal.copy()
    filled[s:] = np.where(record.keep[s:], filled[s:], model)
    try:
        return _one_pass(record, options, filled)
    except ValueError:  # the fill lost every mode: keep the spline's result
        return first


def _one_pass(record: Record, options: IdentifyOptions, decay: NDArray[np.float64]
              ) -> tuple[TimeFit, Stabilisation, list[str], slice]:
    """Stable modes of ``decay`` (the signal with clipped samples filled), the pruned fit."""
    fs = record.sample_rate
    f_lo, f_hi = f_band(record, options)
    stab = stabilisation(decay[record.fit_start:], fs, f_min=f_lo, f_max=f_hi)
    if not stab.modes:
        raise ValueError(f"{record.source}: no stable mode between {f_lo:g} and {f_hi:.6g} Hz "
                         f"(stabilisation diagram up to order {stab.orders[-1].order})")
    win, notes = fit_window(record, stab)
    poles = _above_noise(stab, record, win.stop - win.start)
    y = record.signal[win]
    seg = window_segment(record, win, hum_hz=options.hum_hz)
    poles = _significant(seg, poles)
    fit = None
    for _ in range(PRUNE_ROUNDS):
        if not len(poles):
            break
        fit = fit_segments([seg], poles)
        kept = _distinct([m for m in fit.modes if _keep(m, f_lo, f_hi)],
                         DUPLICATE_RESOLUTION * fs / len(y))
        if len(kept) == len(fit.modes) or not kept:
            break
        poles = np.array([_pole(m) for m in kept])
    if fit is None or not any(_keep(m, f_lo, f_hi) for m in fit.modes):
        raise ValueError(f"{record.source}: no stable pole fits as a significant damped mode")
    return fit, stab, notes, win


def _nearest_peak(peaks: list[Peak], f_hz: float) -> Peak | None:
    """The spectral peak within 3 resolutions of ``f_hz`` (None: none there)."""
    if not peaks:
        return None
    best = min(peaks, key=lambda p: abs(p.frequency_hz - f_hz))
    return best if abs(best.frequency_hz - f_hz) <= 3 * best.resolution_hz else None


def _from_fit(m: ModeFit, xi_sys: float) -> ModeEstimate:
    return ModeEstimate(m.damped_hz, m.damped_hz_std, m.natural_hz, m.xi, m.xi_std, "fit",
                        xi_sys)


def _from_decay(d: DecayEstimate, method: str) -> ModeEstimate:
    return ModeEstimate(d.damped_hz, math.nan, d.damped_hz / math.sqrt(1 - d.xi**2), d.xi,
                        d.xi_std, method)


def single_mode_estimates(record: Record, fit: TimeFit, n: int, noise: float,
                          stop: int | None = None) -> dict[str, tuple[ModeEstimate | None, ...]]:
    """Log decrement and Hilbert envelope of the first ``n`` fitted modes (None if they fail),
    on the record after its last clipped sample, up to ``stop``."""
    y = record.signal[record.analysis_start:stop]
    out: dict[str, list[ModeEstimate | None]] = {"hilbert": [], "logdec": []}
    for m in fit.modes[:n]:
        others = [o.damped_hz for o in fit.modes if o is not m]
        found = decay_estimates(y, record.sample_rate, m.damped_hz, noise=noise, others=others,
                                xi_guess=m.xi)
        for name, est in found.items():
            out[name].append(_from_decay(est, name)
                             if est is not None and math.isfinite(est.xi) else None)
    return {k: tuple(v) for k, v in out.items()}


def _check_periods(record: Record, fit: TimeFit) -> None:
    periods = record.length * fit.modes[0].damped_hz
    if periods < MIN_PERIODS:
        raise ValueError(f"{record.source}: the record ({record.length * 1e3:.4g} ms) holds "
                         f"{periods:.2g} periods of its lowest mode ({fit.modes[0].damped_hz:.6g}"
                         f" Hz); at least {MIN_PERIODS:g} are needed")


def _count_note(found: int, asked: int | None, f_hi: float) -> list[str]:
    if asked is None or found >= asked:
        return []
    missing = ", ".join(str(i) for i in range(found + 1, asked + 1))
    return [f"{asked} modes asked (--modes), {found} found below {f_hi:.6g} Hz: mode(s) "
            f"{missing} not found (below the noise, unresolved, or above the band)"]


@one_blas_thread
def identify(record: Record, options: IdentifyOptions | None = None) -> Identification:
    """Identify f and ξ of the modes of ``record`` (at most ``options.n_modes``), and α, β.

    Returns
    -------
    Identification
        Raises ``ValueError`` naming the record if ``f_max_hz`` exceeds its Nyquist frequency,
        no stable mode is found, or it is shorter than ``MIN_PERIODS`` periods of its lowest
        mode. Fewer modes than ``n_modes`` is a warning in the result.
    """
    options = options or IdentifyOptions()
    fit, stab, notes, win = time_domain_fit(record, options)
    _check_periods(record, fit)
    n = min(len(fit.modes), options.n_modes or len(fit.modes))
    notes += _count_note(len(fit.modes), options.n_modes, stab.f_range_hz[1])
    noise = record.noise_rms if math.isfinite(record.noise_rms) else fit.residual_rms
    stop = max(win.stop, record.analysis_start + MIN_FIT_SAMPLES)  # contiguous, after clipping
    sys = xi_systematic([record], [win], fit, hum_hz=options.hum_hz)
    estimators = {"fit": tuple(_from_fit(fit.modes[i], float(sys[i])) for i in range(n)),
                  **single_mode_estimates(record, fit, n, noise, stop)}
    chosen = estimators[options.method]
    k = next((i for i, m in enumerate(chosen) if m is None), len(chosen))
    if k == 0:
        raise ValueError(f"{record.source}: the {options.method} estimator failed on mode 1; "
                         f"try --method fit")
    if k < len(chosen):  # report the modes below the first failure (a prefix of the fit's)
        notes.append(f"the {options.method} estimator failed on mode {k + 1}: modes "
                     f"{k + 1}-{len(chosen)} not reported (--method fit reports them)")
    modes = tuple(m for m in chosen[:k] if m is not None)
    n = len(modes)
    y = record.signal[record.analysis_start:stop]
    peaks = spectrum_peaks(spectrum(y, record.sample_rate), f_min=stab.f_range_hz[0],
                           f_max=stab.f_range_hz[1])
    nearest = tuple(_nearest_peak(peaks, m.f_hz) for m in modes)
    return Identification(record=record, modes=modes, estimators=estimators, peaks=nearest,
                          fit=fit, rayleigh=fit_rayleigh(modes) if n >= 2 else None,
                          stabilisation=stab, warnings=tuple(notes))


def summarize(results: list[Identification]) -> dict:
    """Mean and spread (sample std) of f_i, ξ_i, α, β over several records (``summary``)."""
    def stats(values: list[float]) -> dict:
        v = np.array(values, float)
        return {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if v.size > 1 else math.nan,
                "n": int(v.size)}

    n = min((len(r.modes) for r in results), default=0)
    modes = [{"mode": i + 1, "f_hz": stats([r.modes[i].f_hz for r in results]),
              "fn_hz": stats([r.modes[i].fn_hz for r in results]),
              "xi": stats([r.modes[i].xi for r in results])} for i in range(n)]
    fits = [r.rayleigh for r in results if r.rayleigh is not None]
    ray = {"alpha": stats([f.coefficients.alpha for f in fits]),
           "beta": stats([f.coefficients.beta for f in fits]),
           "eq_1_2_alpha": stats([f.paper.alpha for f in fits]),
           "eq_1_2_beta": stats([f.paper.beta for f in fits])} if fits else None
    return {"records": len(results), "modes": modes, "rayleigh": ray}
