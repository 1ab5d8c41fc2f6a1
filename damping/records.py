"""Measured strain records: validation, trigger, DC, noise, clipping and the impact's end.

Reading (:func:`read_record`, formats in :mod:`chisel.damping.readers`) gives a
:class:`RawRecord` (samples and sample rate, validated); :func:`prepare` turns it
into a :class:`Record` ready for identification:

* **trigger**: on the samples less their moving mean over 1/``TRIGGER_HIGHPASS_HZ`` (hum
  and drift are slow, so they do not trigger): a coarse onset where its moving RMS
  (``TRIGGER_WINDOW`` samples) first reaches half its maximum; the samples up to one window
  before it are the pre-trigger, and the trigger is the sample before the first later one
  that deviates from the pre-trigger's mean by more than ``TRIGGER_SIGMAS`` × their σ.
  Everything before the trigger is cut. A record starting at the impact has no pre-trigger
  (the trigger is sample 0).
* **DC offset**: the pre-trigger mean (the median of the record without a pre-trigger; the
  time-domain fit also carries a constant, so a residual offset does not bias it).
* **noise floor**: the pre-trigger's robust σ (1.4826 × MAD) about a quadratic fitted over
  each ``NOISE_CHUNK_S`` of it, so that mains hum, drift and glitches do not count as noise;
  NaN without ``MIN_PRETRIGGER`` samples (the identification then reports its fit residual).
* **clipping**: a run of ``CLIP_RUN`` or more equal samples at the record's maximum or minimum
  (the ADC's flat tops) marks that level as a rail; every sample at it (shorter touches
  included) and one either side are masked (``clip_mask``), and
  ``analysis_start`` is the first sample after the last clipped one (for estimators that need
  a contiguous decay).
* **impact end** (``fit_start``): a hammer's pulse lasts some samples, during which the record
  is no free decay. The fit starts at the first local maximum of |y| (3-sample mean) after the
  trigger that exceeds ``TRIGGER_SIGMAS`` × the noise and a tenth of the peak: the response
  turns there, so the force is over (for pulses shorter than half the highest mode's period);
  inside a clipped run, the first kept sample after it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

MIN_SAMPLES = 64  #: shortest record accepted [samples]
MIN_PRETRIGGER = 32  #: pre-trigger samples needed to measure the noise floor
TRIGGER_SIGMAS = 5.0  #: trigger threshold in pre-trigger noise σ
TRIGGER_HIGHPASS_HZ = 1000.0  #: the trigger's high-pass corner (moving mean) [Hz]
TRIGGER_WINDOW = 16  #: moving-RMS window of the coarse onset search [samples]
CLIP_RUN = 3  #: equal samples at an extreme that mark a clipped (saturated) peak
NOISE_CHUNK_S = 1e-3  #: pre-trigger chunk over which hum is a quadratic [s]
TIME_JITTER = 0.25  #: allowed |t_n − (t_0 + n Δt)| in units of Δt (CSV rounding)


@dataclass(frozen=True, kw_only=True)
class RawRecord:
    """Samples as read from a file, validated (finite, regularly sampled)."""

    source: str  #: file name (and group/channel for TDMS)
    samples: NDArray[np.float64]  #: strain [-], (n,)
    sample_rate: float  #: [Hz]
    start_time: float = 0.0  #: time of the first sample [s]
    notes: tuple[str, ...] = ()  #: choices the reader made (a TDMS channel picked, ...)


@dataclass(frozen=True, kw_only=True)
class Record:
    """A free-decay record cut at the impact, DC removed."""

    source: str  #: file name
    signal: NDArray[np.float64]  #: strain from the trigger on, DC removed [-], (n,)
    sample_rate: float  #: [Hz]
    trigger_time: float  #: time of the trigger sample in the file's time base [s]
    pretrigger_samples: int  #: samples cut before the trigger
    dc_offset: float  #: removed offset [strain]
    noise_rms: float  #: pre-trigger σ [strain], NaN if there was no pre-trigger
    clipped_samples: int  #: samples in clipped runs (0: not clipped)
    analysis_start: int  #: first sample after the last clipped one (contiguous estimators)
    fit_start: int = 0  #: first sample of the free decay (after the impact's pulse)
    clip_mask: NDArray[np.bool_] | None = None  #: True for masked (clipped) samples, (n,)
    notes: tuple[str, ...] = ()  #: the reader's choices, passed on

    def bridged(self) -> NDArray[np.float64]:
        """The signal with masked (clipped) samples replaced by a cubic spline through the kept
        ones: a contiguous record for the subspace step (the fit itself skips them)."""
        if self.clip_mask is None or not self.clip_mask.any():
            return self.signal
        from scipy.interpolate import CubicSpline

        k = np.flatnonzero(self.keep)
        out = self.signal.copy()
        out[self.clip_mask] = CubicSpline(k, self.signal[k])(np.flatnonzero(self.clip_mask))
        return out

    @property
    def keep(self) -> NDArray[np.bool_]:
        """Samples the fit uses: not clipped, (n,)."""
        return np.ones(len(self.signal), bool) if self.clip_mask is None else ~self.clip_mask

    @property
    def clipped(self) -> bool:
        """True if the ADC saturated somewhere in the record."""
        return self.clipped_samples > 0

    @property
    def length(self) -> float:
        """Record length after the trigger [s]."""
        return len(self.signal) / self.sample_rate

    @property
    def time(self) -> NDArray[np.float64]:
        """t [s] from the trigger, (n,)."""
        return np.arange(len(self.signal)) / self.sample_rate

    @property
    def peak(self) -> float:
        """max |signal| [strain]."""
        return float(np.max(np.abs(self.signal)))

    def to_dict(self) -> dict:
        """JSON-ready description (``record`` of ``chisel identify --json``)."""
        snr = 20 * math.log10(self.peak / self.noise_rms) if self.noise_rms > 0 else math.nan
        return {"samples": len(self.signal), "length_s": self.length,
                "sample_rate_hz": self.sample_rate, "trigger_time_s": self.trigger_time,
                "pretrigger_samples": self.pretrigger_samples, "dc_offset": self.dc_offset,
                "noise_rms": self.noise_rms,
                "noise_source": "pre-trigger" if math.isfinite(self.noise_rms) else None,
                "peak": self.peak, "snr_db": snr,
                "clipped": self.clipped, "clipped_samples": self.clipped_samples,
                "analysis_start_s": self.analysis_start / self.sample_rate,
                "fit_start_s": self.fit_start / self.sample_rate, "notes": list(self.notes)}


def fail(source: str, problem: str) -> ValueError:
    """``ValueError('<source>: <problem>')``: every refusal names the file."""
    return ValueError(f"{source}: {problem}")


def check_samples(source: str, samples: NDArray[np.float64], sample_rate: float) -> None:
    """Raise ``ValueError`` naming ``source`` for too few, non-finite or unusable samples."""
    if not (math.isfinite(sample_rate) and sample_rate > 0.0):
        raise fail(source, f"sample rate must be a finite number > 0 Hz, got {sample_rate}")
    if samples.size < MIN_SAMPLES:
        raise fail(source, f"{samples.size} samples; at least {MIN_SAMPLES} are needed")
    bad = np.flatnonzero(~np.isfinite(samples))
    if bad.size:
        raise fail(source, f"{bad.size} NaN/inf strain value(s), first at sample {bad[0]}")
    if np.ptp(samples) == 0.0:
        raise fail(source, "the strain is constant (no signal)")


def sample_rate_from_time(source: str, t: NDArray[np.float64]) -> float:
    """Δt from a time column; raise if it is not finite, increasing and regular."""
    if not np.all(np.isfinite(t)):
        row = np.flatnonzero(~np.isfinite(t))[0]
        raise fail(source, f"time column holds NaN/inf at data row {row + 1}")
    steps = np.diff(t)
    if np.any(steps <= 0.0):
        row = np.flatnonzero(steps <= 0)[0] + 1
        raise fail(source, f"time column is not increasing at row {row}")
    dt = (t[-1] - t[0]) / (len(t) - 1)
    jitter = np.abs(t - (t[0] + dt * np.arange(len(t)))) / dt
    if jitter.max() > TIME_JITTER:
        raise fail(source, f"time column is irregular (sample {int(jitter.argmax())} is "
                            f"{jitter.max():.2f} steps off a uniform grid); resample it first")
    return 1.0 / dt


def read_record(path: str | Path, *, sample_rate: float | None = None, group: str | None = None,
                channel: str | None = None, time_column: str | int | None = None,
                strain_column: str | int | None = None, units: str | None = None,
                encoding: str | None = None, skip_rows: int | None = None) -> RawRecord:
    """Read ``path`` by its suffix: ``.tdms`` through npTDMS, ``.uff``/``.unv`` as UFF dataset
    58, anything else as CSV text (:func:`chisel.damping.readers.read_csv`, which takes
    ``time_column``, ``strain_column``, ``units``, ``encoding`` and ``skip_rows``)."""
    from chisel.damping.readers import read_csv, read_tdms

    path = Path(path)
    if path.is_dir():
        raise fail(str(path), "is a directory, not a record file")
    if not path.is_file():
        raise fail(str(path), "no such file")
    csv_only = {"--time-column": time_column, "--strain-column": strain_column,
                "--units": units, "--encoding": encoding, "--skip-rows": skip_rows}
    given = [k for k, v in csv_only.items() if v is not None]
    if path.suffix.lower() in (".tdms", ".uff", ".unv") and given:
        raise fail(str(path), f"{'/'.join(given)} apply to CSV files only")
    if path.suffix.lower() == ".tdms":
        return read_tdms(path, group=group, channel=channel, sample_rate=sample_rate)
    if path.suffix.lower() in (".uff", ".unv"):  # dataset 58 (chisel.damping.uff)
        from chisel.damping.uff import read_uff

        return read_uff(path, sample_rate=sample_rate, group=group, channel=channel)
    if group is not None or channel is not None:
        raise fail(str(path), "--group/--channel apply to TDMS files only")
    return read_csv(path, sample_rate=sample_rate, time_column=time_column,
                    strain_column=strain_column, units=units, encoding=encoding,
                    skip_rows=skip_rows)


def _clipped_runs(x: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Every sample at a rail: the global maximum or minimum, where some run of ≥ CLIP_RUN
    equal samples shows that the ADC saturates there (a peak touching the rail for one or
    two samples is clipped too)."""
    mask = np.zeros(x.size, bool)
    for level in (x.max(), x.min()):
        at = np.concatenate([[False], x == level, [False]]).astype(int)
        starts, ends = np.flatnonzero(np.diff(at) == 1), np.flatnonzero(np.diff(at) == -1)
        if np.any(ends - starts >= CLIP_RUN):
            mask |= x == level
    return mask


def pretrigger_noise(pre: NDArray[np.float64], sample_rate: float) -> float:
    """σ of the pre-trigger about a quadratic per ``NOISE_CHUNK_S`` chunk.

    Robust: 1.4826 × the median absolute deviation of the detrended samples, so that a
    glitch or an amplifier's start-up step does not count as noise.
    """
    n = max(MIN_PRETRIGGER, round(NOISE_CHUNK_S * sample_rate))
    chunks = [pre[i:i + n] for i in range(0, len(pre) - n + 1, n)] or [pre]
    resid = []
    for c in chunks:
        k = np.arange(len(c), dtype=float)
        resid.append(c - np.polyval(np.polyfit(k, c, 2), k))
    r = np.concatenate(resid)
    return float(1.4826 * np.median(np.abs(r - np.median(r))))


def _high_pass(x: NDArray[np.float64], sample_rate: float) -> NDArray[np.float64]:
    """x less its centred moving mean over 1/``TRIGGER_HIGHPASS_HZ`` (hum and drift go)."""
    w = max(8, round(sample_rate / TRIGGER_HIGHPASS_HZ))
    c = np.concatenate([[0.0], np.cumsum(x)])
    lo = np.clip(np.arange(x.size) - w // 2, 0, x.size)
    hi = np.clip(np.arange(x.size) + w // 2 + 1, 0, x.size)
    return x - (c[hi] - c[lo]) / (hi - lo)


def _trigger(x: NDArray[np.float64], sample_rate: float) -> tuple[int, float, float]:
    """(trigger index, DC offset, pre-trigger σ of the high-passed x) of a free decay.

    Both steps look at x high-passed (:func:`_high_pass`): hum as large as the decay must
    not trigger, and a first difference would cost 20 dB of SNR at 5 kHz.
    """
    d = _high_pass(x, sample_rate)
    power = np.convolve(d**2, np.ones(TRIGGER_WINDOW) / TRIGGER_WINDOW)[: x.size]
    first = int(np.argmax(power > 0.25 * power.max()))  # the moving RMS at half its peak
    pre = slice(0, max(first - TRIGGER_WINDOW - 2, 0))
    if pre.stop < MIN_PRETRIGGER:
        return 0, float(np.median(x)), math.nan
    mean, sigma = float(d[pre].mean()), float(d[pre].std())
    above = np.flatnonzero(np.abs(d[pre.stop:] - mean) > max(TRIGGER_SIGMAS * sigma, 1e-300))
    start = pre.stop + int(above[0]) - 1 if above.size else 0
    return max(start, 0), float(x[:max(start, 1)].mean()), sigma


def impact_end(y: NDArray[np.float64], noise: float) -> int:
    """Index of the first local maximum of |y| (3-sample mean) above the noise and peak/10."""
    a = np.convolve(np.abs(y), np.ones(3) / 3, mode="same")
    floor = max(TRIGGER_SIGMAS * noise if math.isfinite(noise) else 0.0, 0.1 * a.max())
    turn = np.flatnonzero((a[1:-1] >= a[:-2]) & (a[1:-1] > a[2:]) & (a[1:-1] > floor))
    return int(turn[0]) + 1 if turn.size else 0


def prepare(raw: RawRecord) -> Record:
    """Cut the pre-trigger, remove the DC offset, measure the noise, flag clipping.

    Returns
    -------
    Record
    """
    start, dc, sigma = _trigger(raw.samples, raw.sample_rate)
    if math.isfinite(sigma):
        sigma = pretrigger_noise(raw.samples[:start], raw.sample_rate)
    clip = _clipped_runs(raw.samples)[start:]
    signal = raw.samples[start:] - dc
    check_samples(raw.source, signal, raw.sample_rate)
    after = int(np.flatnonzero(clip)[-1]) + 2 if clip.any() else 0
    if signal.size - after < MIN_SAMPLES:
        raise fail(raw.source, f"only {signal.size - after} samples after the last clipped one;"
                                f" at least {MIN_SAMPLES} are needed")
    masked = clip | np.roll(clip, 1) | np.roll(clip, -1)
    start_fit = impact_end(signal, sigma)
    while start_fit < signal.size - 1 and masked[start_fit]:
        start_fit += 1  # the decay starts at a kept sample, not inside a flat top
    return Record(source=raw.source, signal=signal, sample_rate=raw.sample_rate,
                  trigger_time=raw.start_time + start / raw.sample_rate,
                  pretrigger_samples=start, dc_offset=dc, noise_rms=sigma,
                  clipped_samples=int(clip.sum()), analysis_start=after,
                  fit_start=start_fit, clip_mask=masked, notes=raw.notes)


def load_record(path: str | Path, *, sample_rate: float | None = None,
                group: str | None = None, channel: str | None = None,
                time_column: str | int | None = None, strain_column: str | int | None = None,
                units: str | None = None, encoding: str | None = None,
                skip_rows: int | None = None) -> Record:
    """:func:`read_record` then :func:`prepare`."""
    return prepare(read_record(path, sample_rate=sample_rate, group=group, channel=channel,
                               time_column=time_column, strain_column=strain_column,
                               units=units, encoding=encoding, skip_rows=skip_rows))
