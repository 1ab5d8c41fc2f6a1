r"""Synthetic free-decay strain records with known truth, for tests, benchmarks and demos.

Each mode k contributes, from the impact at t = 0 on,

.. math::

    s_k(t) = A_k\, e^{-\xi_k\omega_k t} \sin(\omega_k\sqrt{1-\xi_k^2}\, t + \varphi_k),

with ω_k = 2π f_k the undamped natural frequency. The record then receives a DC offset, 50 Hz
hum, white Gaussian noise and an ADC: quantisation to ``bits`` over ±``full_scale``, which also
clips anything beyond it. Samples before t = 0 (the pre-trigger) hold only offset, hum and noise.

SNR convention: ``snr_db`` = 20 log10(A_max / σ), the largest mode's initial amplitude over the
noise standard deviation; a mode of amplitude A_k then has SNR ``snr_db`` + 20 log10(A_k/A_max).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True, kw_only=True)
class SyntheticMode:
    """One damped mode of a synthetic record."""

    frequency_hz: float  #: undamped natural frequency f_n [Hz]
    xi: float  #: damping ratio [-], in [0, 1)
    amplitude: float  #: initial amplitude A [strain]
    phase: float = 0.0  #: φ [rad] of the sine: 0 starts from zero, as after an impulse

    def __post_init__(self) -> None:
        if not self.frequency_hz > 0.0:
            raise ValueError(f"frequency_hz must be > 0 Hz, got {self.frequency_hz}")
        if not 0.0 <= self.xi < 1.0:
            raise ValueError(f"xi must be in [0, 1), got {self.xi}")

    @property
    def damped_frequency_hz(self) -> float:
        """f* = f_n √(1 − ξ²) [Hz]."""
        return self.frequency_hz * math.sqrt(1.0 - self.xi**2)


@dataclass(frozen=True, kw_only=True)
class RecordSpec:
    """How to generate a record (all times [s], strains [-], rates [Hz])."""

    modes: tuple[SyntheticMode, ...]  #: the damped modes
    sample_rate: float = 250e3  #: samples per second [Hz] (NI USB-6211: 250 kS/s)
    duration: float = 20e-3  #: record length after the impact [s]
    pretrigger: float = 2e-3  #: record length before the impact [s]
    snr_db: float | None = 40.0  #: 20 log10(A_max/σ) [dB]; None: no noise
    bits: int | None = 16  #: ADC resolution; None: no quantisation
    full_scale: float | None = None  #: ADC range ±full_scale [strain]; None: 1.25 × peak
    dc_offset: float = 0.0  #: constant offset [strain]
    hum_amplitude: float = 0.0  #: mains hum amplitude [strain]
    hum_hz: float = 50.0  #: mains frequency [Hz]
    seed: int = 0  #: noise seed
    hum_phase: float = 0.3  #: hum phase [rad]

    def __post_init__(self) -> None:
        if not self.modes:
            raise ValueError("modes must hold at least one SyntheticMode")
        for name in ("sample_rate", "duration"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if self.pretrigger < 0.0:
            raise ValueError(f"pretrigger must be >= 0 s, got {self.pretrigger}")
        if self.bits is not None and not 2 <= self.bits <= 32:
            raise ValueError(f"bits must be in [2, 32], got {self.bits}")
        if self.full_scale is not None and not self.full_scale > 0.0:
            raise ValueError(f"full_scale must be > 0, got {self.full_scale}")

    @property
    def noise_std(self) -> float:
        """σ of the added white noise [strain]."""
        if self.snr_db is None:
            return 0.0
        return max(abs(m.amplitude) for m in self.modes) / 10.0 ** (self.snr_db / 20.0)


@dataclass(frozen=True)
class SyntheticRecord:
    """A generated record and the noiseless signal it came from."""

    time: NDArray[np.float64]  #: t [s], impact at 0, (n,)
    strain: NDArray[np.float64]  #: the record as an ADC would give it [-], (n,)
    clean: NDArray[np.float64]  #: modes only, no offset/hum/noise/ADC [-], (n,)
    spec: RecordSpec  #: what was generated
    clipped: bool  #: True if the ADC range was exceeded


def modal_signal(modes: tuple[SyntheticMode, ...], t: NDArray[np.float64]) -> NDArray[np.float64]:
    """Σ s_k(t) for t ≥ 0, zero before [strain]."""
    tp = np.maximum(t, 0.0)
    out = np.zeros_like(t)
    for m in modes:
        w = 2.0 * math.pi * m.frequency_hz
        out += m.amplitude * np.exp(-m.xi * w * tp) * np.sin(w * math.sqrt(1 - m.xi**2) * tp
                                                            + m.phase)
    return np.where(t >= 0.0, out, 0.0)


def _adc(x: NDArray[np.float64], spec: RecordSpec, peak: float) -> NDArray[np.float64]:
    full = spec.full_scale if spec.full_scale is not None else 1.25 * peak
    if spec.bits is None:
        return np.clip(x, -full, full)
    q = 2.0 * full / 2**spec.bits
    codes = np.clip(np.round(x / q), -(2 ** (spec.bits - 1)), 2 ** (spec.bits - 1) - 1)
    return codes * q


def generate(spec: RecordSpec) -> SyntheticRecord:
    """Generate the record described by ``spec`` (reproducible through ``spec.seed``).

    Returns
    -------
    SyntheticRecord
    """
    n_pre = round(spec.pretrigger * spec.sample_rate)
    n = n_pre + round(spec.duration * spec.sample_rate)
    t = (np.arange(n) - n_pre) / spec.sample_rate
    clean = modal_signal(spec.modes, t)
    rng = np.random.default_rng(spec.seed)
    hum = spec.hum_amplitude * np.sin(2.0 * math.pi * spec.hum_hz * t + spec.hum_phase)
    analog = clean + spec.dc_offset + hum + spec.noise_std * rng.standard_normal(n)
    peak = float(np.max(np.abs(clean + spec.dc_offset + hum)))
    full = spec.full_scale if spec.full_scale is not None else 1.25 * peak
    return SyntheticRecord(t, _adc(analog, spec, peak), clean, spec,
                           bool(np.max(np.abs(analog)) > full))


def write_csv(path: str | Path, record: SyntheticRecord) -> Path:
    """Write ``time [s],strain [m/m]`` columns (the layout :func:`.readers.read_csv` reads)."""
    rows = np.column_stack([record.time, record.strain])
    np.savetxt(path, rows, delimiter=",", header="time [s],strain [m/m]", comments="",
               fmt="%.10e")
    return Path(path)


def write_tdms(path: str | Path, record: SyntheticRecord, *, group: str = "Measurement",
               channel: str = "Strain") -> Path:
    """Write a LabVIEW TDMS file: one waveform channel with ``wf_increment`` and start offset."""
    from nptdms import ChannelObject, TdmsWriter

    props = {"wf_increment": 1.0 / record.spec.sample_rate,
             "wf_start_offset": float(record.time[0]), "unit_string": "strain",
             "wf_samples": len(record.strain)}
    with TdmsWriter(str(path)) as writer:
        writer.write_segment([ChannelObject(group, channel, record.strain, properties=props)])
    return Path(path)
