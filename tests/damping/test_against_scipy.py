"""numpy versions of scipy in the damping package (signal, stats, special, fft), against it."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.fft
from chisel.damping.filters import (
    analytic_signal,
    butter_band_pass,
    next_fast_len,
    zero_phase_band_pass,
)
from chisel.damping.rayleighfit import chi2_survival, rayleigh_test
from chisel.damping.spectrum import PAD, PROMINENCE_DB, THRESHOLD_DB, find_peaks, spectrum
from scipy.signal import butter, hilbert, sosfiltfilt
from scipy.signal import find_peaks as scipy_find_peaks
from scipy.special import chdtrc
from scipy.stats import chi2
from tolerances import BAND_PASS_VS_SCIPY_REL

FS = 250e3  #: sample rate of the records [Hz]
#: (centre [Hz], relative half-band): the narrowest and widest bands band_pass uses, low to high
BANDS = ((600.0, 0.02), (5600.0, 0.02), (5600.0, 0.35), (15800.0, 0.1), (100e3, 0.22))


def _decay(n: int) -> np.ndarray:
    """Two decaying modes, an offset and noise: what the single-mode estimators band-pass."""
    t = np.arange(n) / FS
    rng = np.random.default_rng(n)
    return (np.exp(-300 * t) * np.sin(2 * np.pi * 5600 * t)
            + 0.3 * np.exp(-900 * t) * np.sin(2 * np.pi * 15800 * t + 1.0)
            + 1e-3 * rng.standard_normal(n) + 0.01)


def test_rayleigh_p_value_is_the_chi2_survival_function():
    residuals, sigma = np.array([1.0, -2.0, 0.5, 3.0]), np.full(4, 0.7)
    test = rayleigh_test(residuals, sigma, np.zeros(4))
    assert test.p_value == pytest.approx(chi2.sf(test.statistic, 2), rel=1e-14)


@pytest.mark.parametrize("dof", range(1, 21))
def test_chi2_survival_is_chdtrc(dof):
    x = np.geomspace(1e-3, 200.0, 120)
    ours = [chi2_survival(v, dof) for v in x]
    np.testing.assert_allclose(ours, chdtrc(dof, x), rtol=1e-12)


def test_next_fast_len_is_scipys_for_real_transforms():
    n = np.r_[1:3000, 249_990:250_100, 262_100:262_200]
    assert [next_fast_len(int(k)) for k in n] == [scipy.fft.next_fast_len(int(k), real=True)
                                                  for k in n]


@pytest.mark.parametrize(("f_hz", "w"), BANDS)
def test_butter_band_pass_is_scipys_design(f_hz, w):
    lo, hi = f_hz / (1 + w), min(f_hz * (1 + w), 0.49 * FS)
    _, poles, gain = butter(4, [lo, hi], btype="bandpass", fs=FS, output="zpk")
    ours, our_gain = butter_band_pass(4, lo, hi, FS)
    np.testing.assert_allclose(np.sort_complex(ours), np.sort_complex(poles), rtol=1e-14)
    assert our_gain == pytest.approx(gain, rel=1e-12)


@pytest.mark.parametrize("n", [100, 1001, 5000])
@pytest.mark.parametrize(("f_hz", "w"), BANDS)
def test_zero_phase_band_pass_is_sosfiltfilt(n, f_hz, w):
    x = _decay(n)
    lo, hi = f_hz / (1 + w), min(f_hz * (1 + w), 0.49 * FS)
    sos = butter(4, [lo, hi], btype="bandpass", fs=FS, output="sos")
    expected = sosfiltfilt(sos, x)
    error = np.abs(zero_phase_band_pass(x, FS, lo, hi) - expected).max()
    assert error <= BAND_PASS_VS_SCIPY_REL * np.abs(expected).max()


def test_zero_phase_band_pass_needs_more_than_its_extension():
    with pytest.raises(ValueError, match="more than 27 samples"):
        zero_phase_band_pass(np.ones(27), FS, 5e3, 6e3)


@pytest.mark.parametrize("n", [1000, 1001])
def test_analytic_signal_is_hilbert(n):
    x = _decay(n)
    np.testing.assert_allclose(analytic_signal(x), hilbert(x), rtol=0, atol=1e-15)


def _peak_inputs() -> list[np.ndarray]:
    """A decay's spectrum in dB with -inf outside its band (as spectrum_peaks searches it),
    random sequences with flat tops, -inf runs and NaN, and a random walk (peaks whose bases
    lie far away)."""
    spec = spectrum(_decay(5000), FS)
    level = 20 * np.log10(spec.magnitude / np.median(spec.magnitude))
    inputs = [np.where((spec.frequency_hz > 500) & (spec.frequency_hz < 120e3), level, -np.inf)]
    rng = np.random.default_rng(0)
    for n in (50, 200, 1000):
        steps = rng.integers(0, 6, n).astype(float)
        inputs += [steps, np.where(rng.random(n) < 0.3, -np.inf, steps),
                   np.where(rng.random(n) < 0.05, np.nan, steps), rng.standard_normal(n)]
    return [*inputs, np.cumsum(rng.standard_normal(20000))]


@pytest.mark.parametrize("x", _peak_inputs())
@pytest.mark.parametrize(("height", "prominence", "distance"),
                         [(THRESHOLD_DB, PROMINENCE_DB, 2 * PAD), (1.0, 0.5, 1), (0.0, 2.0, 3.5)])
def test_find_peaks_is_scipys(x, height, prominence, distance):
    expected, _ = scipy_find_peaks(x, height=height, prominence=prominence, distance=distance)
    np.testing.assert_array_equal(find_peaks(x, height=height, prominence=prominence,
                                             distance=distance), expected)
