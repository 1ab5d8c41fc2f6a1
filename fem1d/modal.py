"""Natural frequencies and modes of the rod (paper eq. 3.4), two independent ways.

* :func:`rod_modes`: the symmetric generalised eigenproblem K φ = ω² M φ. All modes, or many,
  by dense ``scipy.linalg.eigh``; a few lowest modes of a clamped rod (at most a quarter of its
  DOFs) by :func:`tridiagonal_modes`, O(n) per mode on the tridiagonal M and K.
* :func:`state_space_frequencies`: the paper's route, eigenvalues of the first-order matrix of
  eq. 3.5–3.7 by QR (``damping.state_space_eigenvalues``), undamped or with Rayleigh C.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from chisel.damping import RayleighCoefficients, state_space_eigenvalues
from chisel.damping.rayleigh import NaturalFrequencies
from chisel.fem1d.rod import Rod
from numpy.typing import NDArray

#: Relative margin below the lowest and above the highest refined eigenvalue of the Sturm
#: counts that certify them (rod eigenvalues are separated by far more).
STURM_WINDOW = 1e-9
_MAX_RQI = 20  #: Rayleigh-quotient iterations per mode (3–5 reach machine precision)


@dataclass(frozen=True)
class RodModes(NaturalFrequencies):
    """Undamped modes of a rod (``omega``, ``frequencies_hz``: :class:`NaturalFrequencies`)."""

    eigenvalues: NDArray[np.float64]  #: ω² [rad²/s²], ascending, (n_modes,)
    shapes: NDArray[np.float64]  #: (n_dofs, n_modes), M-orthonormal (φᵀMφ = I)


def rod_modes(rod: Rod, n_modes: int | None = None) -> RodModes:
    """The lowest ``n_modes`` (default: all) modes of ``rod``, M-orthonormal, first entry ≥ 0.

    Signs are fixed so that the free end (node 1) moves in +x, for reproducible shapes.
    """
    n = rod.n_dofs if n_modes is None else n_modes
    if not 1 <= n <= rod.n_dofs:
        raise ValueError(f"n_modes must be in [1, {rod.n_dofs}] for this rod, got {n_modes}")
    found = tridiagonal_modes(rod, n) if rod.clamped and 4 * n <= rod.n_dofs else None
    if found is None:
        M, K = rod.matrices()
        found = scipy.linalg.eigh(K, M, subset_by_index=[0, n - 1])
    w2, phi = found
    phi = phi * np.where(phi[0] < 0.0, -1.0, 1.0)
    return RodModes(eigenvalues=w2, shapes=phi)


def _element_quotient(coefficients: tuple[NDArray[np.float64], ...],
                      phi: NDArray[np.float64]) -> tuple[float, float]:
    """(φᵀKφ, φᵀMφ) summed element by element, the clamp's zero appended (no cancellation).

    ``coefficients``: (m_e, k_e, g_e) of :meth:`Rod.element_coefficients` and
    :meth:`Rod.lateral_coefficients`.
    """
    me, ke, ge = coefficients
    u = np.concatenate([phi, [0.0]])
    a, b = u[:-1], u[1:]
    return float(ke @ (b - a) ** 2), float(me @ (2.0 * (a * a + a * b + b * b))
                                           + ge @ (b - a) ** 2)


def _rayleigh_iteration(rod: Rod, bands: tuple[NDArray[np.float64], ...], sigma: float,
                        phi: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
    """Rayleigh-quotient iteration from (σ, φ): solve (K − σM) y = Mφ, σ ← yᵀKy / yᵀMy."""
    m_main, m_off, k_main, k_off = bands
    coefficients = (*rod.element_coefficients(), rod.lateral_coefficients())
    ab = np.zeros((3, len(m_main)))  # (K − σM) in solve_banded's layout
    for _ in range(_MAX_RQI):
        off = k_off - sigma * m_off
        ab[0, 1:], ab[1], ab[2, :-1] = off, k_main - sigma * m_main, off
        rhs = m_main * phi
        rhs[:-1] += m_off * phi[1:]
        rhs[1:] += m_off * phi[:-1]
        try:
            y = scipy.linalg.solve_banded((1, 1), ab, rhs, check_finite=False)
        except np.linalg.LinAlgError:  # σ is an eigenvalue to machine precision
            break
        k, m = _element_quotient(coefficients, y)
        phi, previous, sigma = y / math.sqrt(m), sigma, k / m
        if abs(sigma - previous) <= 4 * np.finfo(float).eps * sigma:
            break
    return sigma, phi


def _count_below(bands: tuple[NDArray[np.float64], ...], sigma: float) -> int:
    """Eigenvalues of (K, M) below σ: negative pivots of LDLᵀ of K − σM (Sylvester)."""
    m_main, m_off, k_main, k_off = bands
    main = (k_main - sigma * m_main).tolist()
    off2 = ((k_off - sigma * m_off) ** 2).tolist()
    count, d = 0, main[0]
    for a, b2 in zip(main[1:], off2, strict=True):
        count += d < 0.0
        d = a - b2 / (d if d != 0.0 else 1e-300)
    return count + (d < 0.0)


def tridiagonal_modes(rod: Rod, n_modes: int
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """The lowest ``n_modes`` (ω², φ) of a clamped rod from its tridiagonal M and K.

    Starting values are the lumped-mass modes (``scipy.linalg.eigh_tridiagonal`` of
    M_L^{-1/2} K M_L^{-1/2}, M_L the row sums of M); each is refined by Rayleigh-quotient
    iteration on the consistent M, the quotients summed over elements. The result is certified
    by Sturm counts (negative pivots of K − σM): none below ω²_1 (1 − τ), k below the midpoint
    of ω²_k and ω²_{k+1}, n_modes below ω²_n (1 + τ), τ = :data:`STURM_WINDOW`: each refined
    value, a converged Rayleigh quotient and so next to an eigenvalue, is alone in its interval,
    hence the k-th. Returns None when that check fails (the caller solves densely).
    φ is M-orthonormal, (n_dofs, n_modes).
    """
    bands = rod.bands()
    m_main, m_off, k_main, k_off = bands
    lumped = m_main.copy()
    lumped[:-1] += m_off
    lumped[1:] += m_off
    scale = 1.0 / np.sqrt(lumped)
    w0, v0 = scipy.linalg.eigh_tridiagonal(k_main * scale**2, k_off * scale[:-1] * scale[1:],
                                           select="i", select_range=(0, n_modes - 1))
    refined = [_rayleigh_iteration(rod, bands, s, v * scale) for s, v in zip(w0, v0.T,
                                                                              strict=True)]
    w2 = np.array([s for s, _ in refined])
    if np.any(np.diff(w2) <= 0.0):
        return None
    marks = [w2[0] * (1 - STURM_WINDOW), *(0.5 * (w2[:-1] + w2[1:])), w2[-1] * (1 + STURM_WINDOW)]
    if [_count_below(bands, s) for s in marks] != list(range(n_modes + 1)):
        return None
    return w2, np.column_stack([phi for _, phi in refined])


def state_space_frequencies(
    rod: Rod, n_modes: int, damping: RayleighCoefficients | None = None
) -> NDArray[np.complex128]:
    """The lowest ``n_modes`` eigenvalues λ of eq. 3.5–3.7 (Im λ ≥ 0) [1/s], by QR.

    Undamped, λ = iω; with Rayleigh ``damping``, λ = −ξω + iω√(1−ξ²).
    """
    M, K = rod.matrices()
    C = np.zeros_like(M) if damping is None else damping.matrix(M, K)
    return state_space_eigenvalues(M, K, C)[:n_modes]


def rayleigh_love_hz(f_rod_hz: float, *, wavenumber: float, polar_gyration_radius: float,
                     poisson_ratio: float) -> float:
    """Rayleigh–Love lateral-inertia correction of a rod frequency [Hz].

    f_RL = f / √(1 + ν²k²r_p²), with k [1/m] the mode's wavenumber and r_p² = J/A [m²]
    (r²/2 for a circle of radius r).
    """
    return f_rod_hz / math.sqrt(1.0 + (poisson_ratio * wavenumber * polar_gyration_radius) ** 2)
