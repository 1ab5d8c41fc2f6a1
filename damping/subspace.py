r"""Automatic model order: ESPRIT poles over a range of orders and a stabilisation diagram.

Estimator (ESPRIT on a Hankel matrix, Roy–Kailath). The first ``N_w`` analysed samples y_0..
form the Hankel matrix H (``L`` rows, ``N_w − L + 1`` columns, L a few hundred: the issue's
speed note). Its ``n`` leading left singular vectors U_n, the eigenvectors of the L × L matrix
HHᵀ (one truncated eigen-decomposition, the leading ``max_order`` only, serves every order),
span the signal subspace; with U↑, U↓ the rows without the last / first, the discrete poles
are the eigenvalues z of U↑⁺U↓ and s = fs·ln z = −σ + iω. Modal amplitudes at each order
follow by linear least squares on the Vandermonde matrix z^k of the first
``AMPLITUDE_SAMPLES``.

Stabilisation criterion (stated once). Orders n = 2, 4, …, ``max_order``. A pole with Im s > 0
is *admissible* if 0 < ξ < ``MAX_XI`` and its damped frequency lies in (f_min, f_max). Poles are
chained from order to order: a pole continues the chain whose last pole (at the previous
order) is nearest in frequency, if

* |Δf| ≤ ``STAB_F`` · f + ``STAB_F_BAND`` · ξf  (frequency: a heavily damped mode's pole
  scatters across orders by a fraction of its half-power band 2ξf),
* |Δξ| ≤ ``STAB_XI`` · ξ + ``STAB_XI_ABS``  (damping),
* |ΔA| ≤ ``STAB_A`` · A  (amplitude),

otherwise it starts a new chain. A chain of ``MIN_CHAIN`` poles or more is a *stable mode*;
its pole is the median f and ξ of its poles at the highest orders (the last ``MIN_CHAIN``).
Most noise poles move from order to order and form no chain that long; those that persist (at
high orders the estimator fits the noise realisation itself) are weak, and the identification's
significance test drops them. Two stable chains closer
than ``STAB_F``·f or ``MERGE_BANDWIDTHS`` half-power bandwidths 2ξf in frequency are one mode
(the chain broke once, or a heavily damped mode split): the longer one is kept. Two lightly
damped modes a few bandwidths apart stay two modes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from chisel.damping.blas import one_blas_thread
from numpy.typing import NDArray

WINDOW_SAMPLES = 4096  #: most samples given to the subspace step (a window, not the record)
SHORT_WINDOW_SAMPLES = 512  #: the second, short window (heavily damped weak modes)
SHORT_MAX_ORDER = 30  #: its highest order (a short window holds fewer noise poles)
SHORT_DOMINANCE = 2.0  #: a short-window mode replaces long-window ones this many times weaker
HANKEL_ROWS = 320  #: rows L of the Hankel matrix
AMPLITUDE_SAMPLES = 512  #: window samples of the amplitude fit at each order
MAX_ORDER = 60  #: highest model order tried (30 pole pairs, noise poles included)
STAB_F = 0.01  #: relative frequency change allowed between orders
STAB_F_BAND = 0.5  #: and this × ξf, a quarter of the half-power band 2ξf
STAB_XI = 0.2  #: relative ξ change allowed between orders
STAB_XI_ABS = 0.002  #: absolute ξ change allowed (noise on light damping)
STAB_A = 0.3  #: relative amplitude change allowed between orders
MERGE_BANDWIDTHS = 0.5  #: stable modes closer than this × 2ξf (half-power band) are one
MIN_CHAIN = 6  #: consecutive orders a stable mode must persist
MAX_XI = 0.5  #: larger ξ is noise, not a mode


@dataclass(frozen=True)
class OrderPoles:
    """The admissible poles of one model order."""

    order: int  #: model order n (real signal: n/2 pole pairs)
    damped_hz: NDArray[np.float64]  #: f* = ω/2π [Hz], (m,)
    xi: NDArray[np.float64]  #: ξ = σ/|s| [-], (m,)
    amplitude: NDArray[np.float64]  #: real-mode amplitude 2|c| at the window start, (m,)
    stable: NDArray[np.bool_]  #: pole belongs to a stable mode's chain, (m,)


@dataclass(frozen=True)
class StableMode:
    """A mode that persists over ``MIN_CHAIN`` orders or more."""

    damped_hz: float  #: median f* of its last poles [Hz]
    xi: float  #: median ξ of its last poles [-]
    amplitude: float  #: median amplitude of its last poles [strain]
    orders: int  #: length of its chain
    first_order: int  #: the order it first appears at

    def amplitude_std(self, noise: float, sample_rate: float, samples: int) -> float:
        """Expected std of the amplitude for white noise σ = ``noise``: σ √(2 / N_eff).

        N_eff = Σ_k e^{−2σ_k k/fs}, the samples the mode lives in, over ``samples`` samples.
        """
        rate = 2.0 * self.xi * 2.0 * math.pi * self.damped_hz / sample_rate
        n_eff = -math.expm1(-rate * samples) / -math.expm1(-rate) if rate > 0 else samples
        return noise * math.sqrt(2.0 / n_eff)

    @property
    def pole(self) -> complex:
        """s = −ξω_n + iω [1/s]."""
        w = 2.0 * math.pi * self.damped_hz
        return complex(-self.xi * w / math.sqrt(1.0 - self.xi**2), w)


@dataclass(frozen=True)
class Stabilisation:
    """The stabilisation diagram of one record and the stable modes read from it."""

    orders: tuple[OrderPoles, ...]  #: ascending model order
    modes: tuple[StableMode, ...]  #: ascending in frequency
    window_samples: int  #: samples used
    f_range_hz: tuple[float, float]  #: (f_min, f_max) searched [Hz]


def esprit_orders(y: NDArray[np.float64], sample_rate: float, orders: range,
                  rows: int = HANKEL_ROWS) -> list[NDArray[np.complex128]]:
    """Continuous poles s [1/s] of ``y`` at each model order in ``orders`` (one SVD)."""
    import scipy.linalg  # dsyevr's subset: numpy's dsyevd picks other round-off eigenvectors

    rows = min(rows, len(y) // 3)
    hankel = scipy.linalg.hankel(y[:rows], y[rows - 1:])
    lead = min(max(orders), rows - 1)  # truncated: only the leading singular vectors
    _, u = scipy.linalg.eigh(hankel @ hankel.T, subset_by_index=[rows - lead, rows - 1])
    u = u[:, ::-1]  # left singular vectors of H (eigenvectors of HHᵀ: cheaper), descending
    out = []
    for n in orders:
        un = u[:, :min(n, rows - 1)]
        z = np.linalg.eigvals(np.linalg.lstsq(un[:-1], un[1:], rcond=None)[0])
        out.append(np.log(z[np.abs(z) > 1e-12].astype(complex)) * sample_rate)
    return out


def _amplitudes(y: NDArray[np.float64], poles: NDArray[np.complex128],
                sample_rate: float) -> NDArray[np.float64]:
    """2|c| of each pole from y ≈ Σ c_j z_j^k (least squares, first ``AMPLITUDE_SAMPLES``)."""
    y = y[:AMPLITUDE_SAMPLES]
    k = np.arange(len(y))[:, None] / sample_rate
    vander = np.exp(k * poles[None, :])
    coef, *_ = np.linalg.lstsq(vander, y.astype(complex), rcond=None)
    return 2.0 * np.abs(coef)


def _admissible(y, sample_rate, s, f_lo, f_hi, order) -> OrderPoles:
    s = s[s.imag > 0]
    amp = _amplitudes(y, np.concatenate([s, s.conj()]), sample_rate)[:len(s)] if len(s) else s
    f = s.imag / (2 * math.pi)
    xi = -s.real / np.abs(s)
    ok = (xi > 0) & (xi < MAX_XI) & (f > f_lo) & (f < f_hi)
    idx = np.argsort(f[ok])
    return OrderPoles(order, f[ok][idx], xi[ok][idx], np.abs(amp[ok][idx]),
                      np.zeros(int(ok.sum()), bool))


def _matches(a: tuple[float, float, float], b: tuple[float, float, float]) -> bool:
    (fa, xa, aa), (fb, xb, ab) = a, b
    return (abs(fa - fb) <= (STAB_F + STAB_F_BAND * min(xa, xb)) * fa
            and abs(xa - xb) <= STAB_XI * xa + STAB_XI_ABS
            and abs(aa - ab) <= STAB_A * max(aa, ab))


def _chains(orders: list[OrderPoles]) -> list[list[tuple[int, int]]]:
    """Chains of (order index, pole index) linked by :func:`_matches` between orders.

    Each pole of the previous order continues one chain at most; a pole takes the nearest
    matching one (in f) still free.
    """
    chains: list[list[tuple[int, int]]] = []
    ends: dict[int, int] = {}  # pole index at the previous order -> its chain's index
    for i, op in enumerate(orders):
        prev, now, used = (orders[i - 1] if i else None), {}, set()
        for j in range(len(op.damped_hz)):
            here = (op.damped_hz[j], op.xi[j], op.amplitude[j])
            cands = [] if prev is None else [
                p for p in ends if p not in used
                and _matches((prev.damped_hz[p], prev.xi[p], prev.amplitude[p]), here)]
            if cands:
                p = min(cands, key=lambda p: abs(prev.damped_hz[p] - here[0]))
                used.add(p)
                chains[ends[p]].append((i, j))
                now[j] = ends[p]
            else:
                chains.append([(i, j)])
                now[j] = len(chains) - 1
        ends = now
    return chains


def _mode(orders: list[OrderPoles], chain: list[tuple[int, int]]) -> StableMode:
    last = chain[-MIN_CHAIN:]
    pick = np.array([[orders[i].damped_hz[j], orders[i].xi[j], orders[i].amplitude[j]]
                     for i, j in last])
    f, xi, amp = np.median(pick, axis=0)
    return StableMode(float(f), float(xi), float(amp), len(chain), orders[chain[0][0]].order)


def _same(a: StableMode, b: StableMode) -> bool:
    """One mode twice: closer than STAB_F·f or ``MERGE_BANDWIDTHS`` of their half-power band."""
    band = MERGE_BANDWIDTHS * 2.0 * min(a.xi, b.xi) * b.damped_hz
    return abs(a.damped_hz - b.damped_hz) <= max(STAB_F * b.damped_hz, band)


def _stable(y: NDArray[np.float64], sample_rate: float, f_min: float, f_max: float,
            max_order: int) -> tuple[list[OrderPoles], list[StableMode]]:
    """The diagram's orders and the stable modes (distinct, longest chains first) of ``y``."""
    max_order = min(max_order, 2 * ((min(HANKEL_ROWS, len(y) // 3) - 2) // 2))
    order_range = range(2, max_order + 1, 2)
    poles = esprit_orders(y, sample_rate, order_range)
    orders = [_admissible(y, sample_rate, s, f_min, f_max, n)
              for s, n in zip(poles, order_range, strict=True)]
    stable_chains = [c for c in _chains(orders) if len(c) >= MIN_CHAIN]
    for c in stable_chains:
        for i, j in c:
            orders[i].stable[j] = True
    modes: list[StableMode] = []
    for m in sorted((_mode(orders, c) for c in stable_chains), key=lambda m: -m.orders):
        if all(not _same(m, o) for o in modes):
            modes.append(m)
    return orders, modes


@one_blas_thread
def stabilisation(y: NDArray[np.float64], sample_rate: float, *, f_min: float, f_max: float,
                  max_order: int = MAX_ORDER) -> Stabilisation:
    """The stabilisation diagram of the free decay ``y`` and its stable modes (module doc).

    Two windows: the first ``WINDOW_SAMPLES`` (the diagram; it resolves close, light modes)
    and the first ``SHORT_WINDOW_SAMPLES``. A heavily damped weak mode lives a few dozen
    samples: over the long window the noise's singular values (σ(√L + √K)) grow past its
    own (A·N_eff), over the short one they do not. A short window's stable mode is added if
    no long window's mode is the same (:func:`_same`), and replaces those that are if it is
    ``SHORT_DOMINANCE`` times stronger than they are together (the long window then saw
    noise poles there; a close pair it resolved is not replaced by their blend).

    Parameters
    ----------
    y
        Free-decay samples [strain] from the impact on, offset removed.
    sample_rate
        [Hz].
    f_min, f_max
        Band of damped frequencies searched [Hz].

    Returns
    -------
    Stabilisation
    """
    y = np.asarray(y[:WINDOW_SAMPLES], float)
    y = y - y.mean()
    orders, modes = _stable(y, sample_rate, f_min, f_max, max_order)
    if len(y) >= 2 * SHORT_WINDOW_SAMPLES:
        short = y[:SHORT_WINDOW_SAMPLES] - y[:SHORT_WINDOW_SAMPLES].mean()
        for m in _stable(short, sample_rate, f_min, f_max, SHORT_MAX_ORDER)[1]:
            same = [o for o in modes if _same(m, o)]
            if sum(o.amplitude for o in same) * SHORT_DOMINANCE < m.amplitude:
                modes = [o for o in modes if o not in same] + [m]
    return Stabilisation(tuple(orders), tuple(sorted(modes, key=lambda m: m.damped_hz)),
                         len(y), (f_min, f_max))
