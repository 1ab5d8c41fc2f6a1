r"""Zero-phase Butterworth band-pass and analytic signal, by FFT.

**Band-pass** (:func:`zero_phase_band_pass`), the output of ``scipy.signal.sosfiltfilt`` with
``butter(order, (f_lo, f_hi), btype="bandpass", fs=fs, output="sos")``:

* design: the analog prototype poles p_k = −exp(iπ(2k − N − 1)/(2N)), k = 1..N, moved to the
  band by s → (s² + ω_lo ω_hi)/(B s), B = ω_hi − ω_lo, on the pre-warped edges
  ω = 4 tan(πf/f_s), then mapped by the bilinear transform z = (4 + s)/(4 − s):

  .. math::

      H(z) = g \frac{(z^2 - 1)^N}{\prod_{j=1}^{2N} (z - z_j)}, \qquad
      g = B^N \,\mathrm{Re} \frac{4^N}{\prod_j (4 - s_j)}

  (N zeros at z = 1 from s = 0, N at z = −1 from s = ∞);
* filtering: x extended at each end by the odd reflection 2x₀ − x_k of ``3(2N + 1)``
  samples, filtered forward from the steady state of its first sample and backward from that
  of the forward output's last, and cut back to its length. A filter started in the steady
  state of a constant c answers u with h ∗ (u − c) + c H(1), and H(1) = 0 for a band-pass; the
  convolution with the impulse response h is a product with H(e^{iω}) on an FFT grid
  ``IMPULSE_TAIL`` decays longer than the signal (|h[n]| ≈ max|h| · max|z_j|ⁿ), so the
  circular wrap stays below it.

**Analytic signal** (:func:`analytic_signal`), ``scipy.signal.hilbert``: x + i𝓗x from the FFT
of x with the negative frequencies zeroed, the positive ones doubled, DC and (even length)
Nyquist kept.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.fft import ifft, irfft, rfft
from numpy.typing import NDArray

IMPULSE_TAIL = 1e-18  #: the FFT grid outlasts the signal by h decaying to this × its peak


def next_fast_len(n: int) -> int:
    """The least 5-smooth integer 2^a·3^b·5^c ≥ ``n`` ≥ 1: a length the FFT handles fastest."""
    best = 1 << max(n - 1, 0).bit_length()
    p5 = 1
    while p5 < best:
        p35 = p5
        while p35 < best:
            m = p35 << max(-(-n // p35) - 1, 0).bit_length()  # least p35·2^a ≥ n
            best = min(best, m)
            p35 *= 3
        p5 *= 5
    return best


def butter_band_pass(order: int, f_lo: float, f_hi: float,
                     sample_rate: float) -> tuple[NDArray[np.complex128], float]:
    """(the 2·``order`` poles z_j, the gain g) of the digital Butterworth band-pass (module doc).

    Band edges ``f_lo`` < ``f_hi`` [Hz], 0 < f < ``sample_rate``/2.
    """
    if not 0.0 < f_lo < f_hi < sample_rate / 2:
        raise ValueError(f"band edges must satisfy 0 < f_lo < f_hi < {sample_rate / 2:g} Hz, "
                         f"got {f_lo:g}, {f_hi:g}")
    w_lo, w_hi = 4.0 * np.tan(np.pi * np.array([f_lo, f_hi]) / sample_rate)
    half = (w_hi - w_lo) / 2 * -np.exp(1j * np.pi * np.arange(1 - order, order, 2) / (2 * order))
    root = np.sqrt(half**2 - w_lo * w_hi)
    s = np.concatenate([half + root, half - root])
    gain = (w_hi - w_lo) ** order * float(np.real(4.0**order / np.prod(4.0 - s)))
    return (4.0 + s) / (4.0 - s), gain


def _response(poles: NDArray[np.complex128], gain: float, order: int,
              n_fft: int) -> NDArray[np.complex128]:
    """H(e^{iω}) at the ``n_fft // 2 + 1`` frequencies of a real FFT of length ``n_fft``."""
    z = np.exp(2j * np.pi * np.arange(n_fft // 2 + 1) / n_fft)
    h = gain * (z**2 - 1.0) ** order
    for p in poles:
        h /= z - p
    return h


def _from_rest(u: NDArray[np.float64], response: NDArray[np.complex128],
               n_fft: int) -> NDArray[np.float64]:
    """The band-pass of ``u`` started in the steady state of u[0]: h ∗ (u − u[0])."""
    return irfft(rfft(u - u[0], n_fft) * response, n_fft)[: len(u)]


def zero_phase_band_pass(x: NDArray[np.float64], sample_rate: float, f_lo: float, f_hi: float,
                         *, order: int = 4) -> NDArray[np.float64]:
    """``x`` filtered forward and backward by the ``order``-th Butterworth band-pass (module doc).

    Band edges ``f_lo``, ``f_hi`` [Hz]; raises ``ValueError`` for ``x`` not longer than the
    ``3(2·order + 1)`` samples of each end's extension.
    """
    x = np.asarray(x, float)
    edge = 3 * (2 * order + 1)
    if len(x) <= edge:
        raise ValueError(f"the band-pass needs more than {edge} samples, got {len(x)}")
    poles, gain = butter_band_pass(order, f_lo, f_hi, sample_rate)
    ext = np.concatenate([2 * x[0] - x[edge:0:-1], x, 2 * x[-1] - x[-2:-edge - 2:-1]])
    tail = math.log(IMPULSE_TAIL) / math.log(float(np.abs(poles).max()))
    n_fft = next_fast_len(len(ext) + math.ceil(tail))
    response = _response(poles, gain, order, n_fft)
    forward = _from_rest(ext, response, n_fft)
    return _from_rest(forward[::-1], response, n_fft)[::-1][edge:-edge]


def analytic_signal(x: NDArray[np.float64]) -> NDArray[np.complex128]:
    """x + i𝓗x of the real ``x`` (module doc)."""
    n = len(x)
    half = rfft(x)  # bins 0 … n//2, the negative ones stay zero
    half[1:(n + 1) // 2] *= 2.0
    spectrum = np.zeros(n, complex)
    spectrum[:len(half)] = half
    return ifft(spectrum)
