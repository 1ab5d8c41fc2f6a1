r"""An independent recipe for strain records, as a lab's signal chain would make them.

Written apart from ``chisel.damping.synthetic`` (which the tests use) and sharing none of its
code, so that the identification is measured on records nobody tuned it to.

Chain, simulated on a grid ``OVERSAMPLE`` times finer than the ADC's:

1. **structure**: modes k with natural frequency f_k, damping ratio ξ_k and gauge gain g_k;
   each mode's impulse response h_k(t) = g_k e^{−σ_k t} sin(ω_k t) with σ_k = ξ_k ω_{n,k},
   ω_k = ω_{n,k}√(1−ξ_k²);
2. **impact**: a half-sine force pulse of width ``pulse_s`` (a hammer on steel: 5–30 µs) at a
   time off the sample grid; the strain is Σ_k h_k ∗ F. After the pulse this is a free decay
   with exactly the modes' poles (the truth the benchmark scores against);
3. **full bridge** (four active gauges, axial with Poisson arms): V_b = V_ex·GF·ε(1+ν)/2,
   plus a bridge imbalance;
4. **amplifier**: gain ``GAIN``, input-referred white noise, mains hum at 50 Hz with its 3rd
   harmonic added at its input, then a 2nd-order Butterworth low-pass (anti-alias) at
   ``FILTER_HZ``, which colours the noise;
5. **ADC**: every ``OVERSAMPLE``-th sample, 16 bit over ±``ADC_RANGE_V``, clipping at the
   rails (a case can lower the range to clip the first peaks);
6. the lab's file: strain back from volts with the nominal chain constants, in µε, written
   as CSV (comma or semicolon with decimal commas, time in ms) or TDMS (channels
   ``Voltage`` and ``Strain``, unit µm/m).

SNR: 20 log10(g_max/σ_ε), the largest gauge gain over the noise σ referred to strain.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.signal import butter, sosfilt, sosfilt_zi

OVERSAMPLE = 8  #: simulation grid per ADC sample
FS = 250e3  #: ADC rate [Hz]
V_EX = 5.0  #: bridge excitation [V]
GAUGE_FACTOR = 2.05  #: [-]
POISSON = 0.29  #: steel
GAIN = 400.0  #: amplifier gain [-]
FILTER_HZ = 100e3  #: amplifier low-pass corner [Hz]
ADC_BITS = 16
ADC_RANGE_V = 10.0  #: ±range [V]
IMBALANCE_V = 2e-4  #: bridge output offset [V]


@dataclass(frozen=True, kw_only=True)
class LabMode:
    """One mode of the structure as the gauge sees it."""

    fn_hz: float  #: natural frequency [Hz]
    xi: float  #: damping ratio [-]
    gain: float  #: peak strain of its impulse response per unit pulse [strain]

    @property
    def damped_hz(self) -> float:
        """f* [Hz]."""
        return self.fn_hz * math.sqrt(1.0 - self.xi**2)


@dataclass(frozen=True, kw_only=True)
class LabCase:
    """One benchmark case: modes and chain settings."""

    name: str  #: what the case tests
    modes: tuple[LabMode, ...]  #: truth
    duration_s: float = 20e-3  #: after the impact [s]
    pretrigger_s: float = 2e-3  #: before it [s]
    snr_db: float = 40.0  #: 20 log10(max gain / σ strain) [dB]
    pulse_s: float = 12e-6  #: half-sine width [s]
    hum_strain: float = 0.0  #: hum amplitude referred to strain [strain]
    clip_fraction: float | None = None  #: ADC range as a fraction of the peak (< 1 clips)
    formats: tuple[str, ...] = field(default=("csv",))  #: how the lab writes it


def _chain_volts_per_strain() -> float:
    return V_EX * GAUGE_FACTOR * (1.0 + POISSON) / 2.0 * GAIN


def _structure(case: LabCase, t: NDArray[np.float64], pulse_s: float) -> NDArray[np.float64]:
    """Strain Σ h_k ∗ F on the fine grid (impact starting at t = 0, unit pulse area)."""
    dt = t[1] - t[0]
    tp = np.arange(0.0, pulse_s, dt)
    force = np.sin(math.pi * tp / pulse_s)
    force /= force.sum()
    tt = np.maximum(t, 0.0)
    out = np.zeros_like(t)
    for m in case.modes:
        wn = 2.0 * math.pi * m.fn_hz
        wd = wn * math.sqrt(1.0 - m.xi**2)
        h = m.gain * np.exp(-m.xi * wn * tt) * np.sin(wd * tt) * (t >= 0)
        out += np.convolve(h, force)[: len(t)]
    return out


def _shot(case: LabCase, rng: np.random.Generator) -> tuple[NDArray[np.float64], float]:
    """(fine-grid times from the impact [s], pulse width [s]): the shot's first two draws."""
    n = round((case.pretrigger_s + case.duration_s) * FS) * OVERSAMPLE
    jitter = rng.uniform(0.0, 1.0 / FS)
    t = np.arange(n) / (FS * OVERSAMPLE) - case.pretrigger_s - jitter
    return t, case.pulse_s * rng.uniform(0.8, 1.2)


def _input_noise(case: LabCase) -> float:
    """σ of the white strain noise at the amplifier's input, before its filter [strain]."""
    sigma = max(m.gain for m in case.modes) / 10 ** (case.snr_db / 20)
    return sigma * math.sqrt(OVERSAMPLE * FS / 2 / FILTER_HZ)


def _filter():
    return butter(2, FILTER_HZ, fs=FS * OVERSAMPLE, output="sos")


def simulate(case: LabCase, seed: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(time [s] from the first sample, strain as the lab computes it [strain]) of one shot."""
    rng = np.random.default_rng(seed)
    t, pulse = _shot(case, rng)
    n = len(t)
    strain = _structure(case, t, pulse)
    k = _chain_volts_per_strain()
    noise_in = _input_noise(case)
    phase = rng.uniform(0, 2 * math.pi)
    hum = case.hum_strain * (np.sin(2 * math.pi * 50.0 * t + phase)
                             + 0.3 * np.sin(2 * math.pi * 150.0 * t + 2 * phase))
    volts = k * (strain + hum + noise_in * rng.standard_normal(n)) + GAIN * IMBALANCE_V
    sos = _filter()
    volts = sosfilt(sos, volts, zi=sosfilt_zi(sos) * volts[0])[0]  # running before the shot
    volts = volts[::OVERSAMPLE]
    rng_v = ADC_RANGE_V if case.clip_fraction is None else (
        case.clip_fraction * float(np.max(np.abs(volts - GAIN * IMBALANCE_V))))
    q = 2 * rng_v / 2**ADC_BITS
    codes = np.clip(np.round(volts / q), -(2 ** (ADC_BITS - 1)), 2 ** (ADC_BITS - 1) - 1)
    time = np.arange(len(codes)) / FS
    return time, codes * q / k


@dataclass(frozen=True)
class Truth:
    """What the shot's chain makes of the structure, noise-free: the Cramér–Rao yardstick."""

    time: NDArray[np.float64]  #: each ADC sample's time from the impact's start [s], (n,)
    strain: NDArray[np.float64]  #: the filtered structural strain, no noise or hum, (n,)
    pulse_s: float  #: the hammer pulse's width [s]
    noise_acov: NDArray[np.float64]  #: noise autocovariance at ADC lags 0, 1, ... [strain²]


def truth(case: LabCase, seed: int, lags: int = 8) -> Truth:
    """The noise-free record of :func:`simulate` (same draws) and its noise's autocovariance.

    Noise: the input's white noise through the amplifier filter, taken every ``OVERSAMPLE``-th
    sample (lags from the filter's impulse response), plus the ADC's quantisation, white with
    variance q²/12 (q of a clipped case from the noise-free peak).
    """
    t, pulse = _shot(case, np.random.default_rng(seed))
    sos = _filter()
    strain = sosfilt(sos, _structure(case, t, pulse))[::OVERSAMPLE]
    impulse = sosfilt(sos, np.r_[1.0, np.zeros(OVERSAMPLE * 400)])
    acov = np.array([impulse[:len(impulse) - OVERSAMPLE * j] @ impulse[OVERSAMPLE * j:]
                     for j in range(lags)]) * _input_noise(case) ** 2
    k = _chain_volts_per_strain()
    rng_v = ADC_RANGE_V if case.clip_fraction is None else (
        case.clip_fraction * float(np.max(np.abs(strain))) * k)
    acov[0] += (2 * rng_v / 2**ADC_BITS / k) ** 2 / 12
    return Truth(t[::OVERSAMPLE], strain, pulse, acov)


def write(path: Path, time: NDArray[np.float64], strain: NDArray[np.float64], fmt: str) -> Path:
    """The lab's file: ``csv`` (comma), ``csv-eu`` (semicolon, decimal comma) or ``tdms``."""
    if fmt == "tdms":
        from nptdms import ChannelObject, TdmsWriter

        props = {"wf_increment": 1.0 / FS, "wf_start_offset": 0.0}
        with TdmsWriter(str(path)) as w:
            w.write_segment([
                ChannelObject("Shot", "Voltage", strain * _chain_volts_per_strain(),
                              properties={**props, "unit_string": "V"}),
                ChannelObject("Shot", "Strain", strain * 1e6,
                              properties={**props, "unit_string": "µm/m"})])
        return path
    sep = ";" if fmt == "csv-eu" else ","
    lines = [f"Time [ms]{sep}Strain [µε]"]
    for a, b in zip(time, strain, strict=True):
        row = f"{a * 1e3:.6f}{sep}{b * 1e6:.5f}"
        lines.append(row.replace(".", ",") if fmt == "csv-eu" else row)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _rayleigh(alpha: float, beta: float, fn: float) -> float:
    w = 2 * math.pi * fn
    return alpha / (2 * w) + beta * w / 2


def cases() -> tuple[LabCase, ...]:
    """The benchmark's cases (close pairs, weak, heavy, 20 dB, clipping, hum, 2–50 ms,
    non-Rayleigh)."""
    a, b = 3153.7, 8.86e-7  # the paper's eq. 5.4 values
    ray = tuple(LabMode(fn_hz=f, xi=_rayleigh(a, b, f), gain=g)
                for f, g in ((5690.0, 1e-4), (15900.0, 4e-5), (26800.0, 2e-5)))
    m = LabMode
    return (
        LabCase(name="Rayleigh, 3 modes", modes=ray, duration_s=10e-3),
        LabCase(name="close pair 3 %", modes=(m(fn_hz=5690, xi=0.004, gain=1e-4),
                                              m(fn_hz=5861, xi=0.006, gain=6e-5))),
        LabCase(name="close pair + mode 3, 30 dB", snr_db=30.0, duration_s=30e-3,
                modes=(m(fn_hz=5690, xi=0.003, gain=1e-4), m(fn_hz=5861, xi=0.004, gain=8e-5),
                       m(fn_hz=15900, xi=0.01, gain=3e-5))),
        LabCase(name="weak mode -30 dB", snr_db=60.0, duration_s=50e-3,
                modes=(m(fn_hz=5690, xi=0.003, gain=1e-4), m(fn_hz=15900, xi=0.006, gain=2e-5),
                       m(fn_hz=26800, xi=0.01, gain=3.2e-6))),
        LabCase(name="heavy, xi to 0.15", snr_db=50.0, duration_s=5e-3,
                modes=(m(fn_hz=5690, xi=0.01, gain=1e-4), m(fn_hz=15900, xi=0.03, gain=6e-5),
                       m(fn_hz=26800, xi=0.08, gain=5e-5), m(fn_hz=37700, xi=0.15, gain=5e-5))),
        LabCase(name="20 dB SNR", snr_db=20.0, duration_s=20e-3,
                modes=(m(fn_hz=5690, xi=0.01, gain=1e-4), m(fn_hz=15900, xi=0.02, gain=7e-5))),
        LabCase(name="clipped + hum", snr_db=45.0, hum_strain=3e-5, clip_fraction=0.7,
                modes=(m(fn_hz=5690, xi=0.02, gain=1e-4), m(fn_hz=15900, xi=0.03, gain=4e-5),
                       m(fn_hz=26800, xi=0.04, gain=2e-5)), formats=("csv-eu",)),
        LabCase(name="2 ms record", duration_s=2e-3, snr_db=45.0,
                modes=(m(fn_hz=5690, xi=0.03, gain=1e-4), m(fn_hz=15900, xi=0.05, gain=5e-5))),
        LabCase(name="50 ms, light", duration_s=50e-3, snr_db=40.0,
                modes=(m(fn_hz=5690, xi=0.002, gain=1e-4), m(fn_hz=15900, xi=0.004, gain=5e-5),
                       m(fn_hz=26800, xi=0.006, gain=3e-5))),
        LabCase(name="non-Rayleigh, equal xi", snr_db=35.0, duration_s=15e-3,
                modes=tuple(m(fn_hz=f, xi=0.02, gain=g) for f, g in
                            ((5690, 1e-4), (15900, 6e-5), (26800, 4e-5), (37700, 3e-5)))),
        LabCase(name="TDMS, 2 channels", snr_db=40.0, formats=("tdms",),
                modes=(m(fn_hz=5690, xi=0.06, gain=1e-4), m(fn_hz=15900, xi=0.06, gain=5e-5))),
    )


def file_name(case: LabCase, seed: int, fmt: str) -> str:
    """``<case name with _>-<seed>.<csv|tdms>``."""
    stem = re.sub(r"[^0-9A-Za-z]+", "_", case.name).strip("_")
    return f"{stem}-{seed}.{fmt.split('-')[0]}"


def main() -> None:
    """Write every case's record (one seed) into a folder: ``labrecords.py OUT_DIR [--seed N]``."""
    import argparse

    ap = argparse.ArgumentParser(description="write the benchmark's lab records")
    ap.add_argument("out", type=Path)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for c in cases():
        fmt = c.formats[args.seed % len(c.formats)]
        t, y = simulate(c, args.seed)
        print(write(args.out / file_name(c, args.seed, fmt), t, y, fmt))


if __name__ == "__main__":
    main()
