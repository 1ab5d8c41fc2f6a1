r"""Rayleigh damping C = αM + βK, for any mass and stiffness matrices (1D rod or 3D solid).

Formulas (the paper's eq. 1.1, 1.2, 5.2, 5.3):

.. math::

    \alpha = \xi \frac{2\omega_1\omega_2}{\omega_1 + \omega_2}, \qquad
    \beta = \xi \frac{2}{\omega_1 + \omega_2}, \qquad
    \xi_i = \frac{\alpha}{2\omega_i} + \frac{\beta\omega_i}{2}, \qquad
    \omega_i^* = \omega_i\sqrt{1 - \xi_i^2}

and the logarithmic decrement over ``k`` periods, a_i / a_{i+2k} = exp(k ξ ω τ*) with
ω = ω*/√(1−ξ²) and τ* = 2π/ω*, i.e. ln(a_i/a_{i+2k}) = 2πkξ/√(1−ξ²), solved exactly for ξ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray


class NaturalFrequencies:
    """ω and f of modes whose ``eigenvalues`` are ω² [rad²/s²]: the 1D and the 3D modal
    results share it (a mixin of their frozen dataclasses)."""

    eigenvalues: NDArray[np.float64]  #: ω² [rad²/s²], ascending, (n_modes,)

    @property
    def omega(self) -> NDArray[np.float64]:
        """Natural circular frequencies ω [rad/s]."""
        return np.sqrt(self.eigenvalues)

    @property
    def frequencies_hz(self) -> NDArray[np.float64]:
        """Natural frequencies f = ω/2π [Hz]."""
        return self.omega / (2.0 * math.pi)


@dataclass(frozen=True)
class RayleighCoefficients:
    """α [1/s] and β [s] of C = αM + βK."""

    alpha: float  #: mass-proportional coefficient [1/s]
    beta: float  #: stiffness-proportional coefficient [s]

    def damping_ratios(self, omega: ArrayLike) -> NDArray[np.float64]:
        """Modal damping ratios ξ(ω) = α/(2ω) + βω/2 [-] at natural frequencies ω [rad/s]."""
        omega = np.asarray(omega, float)
        return self.alpha / (2.0 * omega) + self.beta * omega / 2.0

    def matrix(self, M, K):
        """C = αM + βK (dense or sparse, as given)."""
        return self.alpha * M + self.beta * K


def rayleigh_coefficients(xi: float, omega1: float, omega2: float) -> RayleighCoefficients:
    """α, β giving damping ratio ``xi`` at both ``omega1`` and ``omega2`` [rad/s] (eq. 1.2)."""
    if not 0.0 <= xi < 1.0:
        raise ValueError(f"xi must be in [0, 1) (an underdamped structure), got {xi}")
    if not (omega1 > 0.0 and omega2 > 0.0) or omega1 == omega2:
        raise ValueError(
            f"omega1, omega2 must be distinct and > 0 rad/s, got {omega1}, {omega2}"
        )
    s = omega1 + omega2
    return RayleighCoefficients(alpha=xi * 2.0 * omega1 * omega2 / s, beta=xi * 2.0 / s)


@dataclass(frozen=True)
class DampedModes:
    """Damped modal properties of M q'' + C q' + K q = 0 with Rayleigh C."""

    natural_omega: NDArray[np.float64]  #: undamped ω_i [rad/s], (n,)
    damping_ratios: NDArray[np.float64]  #: ξ_i [-], (n,)
    eigenvalues: NDArray[np.complex128]  #: λ_i = −ξω + iω√(1−ξ²) [1/s], (n,)

    @property
    def damped_omega(self) -> NDArray[np.float64]:
        """ω*_i = Im λ_i [rad/s] (zero for an overdamped mode)."""
        return self.eigenvalues.imag

    @property
    def damped_frequencies_hz(self) -> NDArray[np.float64]:
        """f*_i = ω*_i / 2π [Hz]."""
        return self.damped_omega / (2.0 * math.pi)


def damped_modes(coefficients: RayleighCoefficients, natural_omega: ArrayLike) -> DampedModes:
    """Damped eigenvalues from undamped ω_i: exact, since Rayleigh damping keeps modes uncoupled.

    An overdamped mode (ξ ≥ 1) gets the slower real root, λ = −ω(ξ − √(ξ²−1)).
    """
    omega = np.asarray(natural_omega, float)
    xi = coefficients.damping_ratios(omega)
    root = np.sqrt((1.0 - xi**2).astype(complex))
    lam = -xi * omega + 1j * omega * root
    lam = np.where(xi >= 1.0, -omega * (xi - np.sqrt(np.maximum(xi**2 - 1.0, 0.0))), lam)
    return DampedModes(natural_omega=omega, damping_ratios=xi, eigenvalues=lam.astype(complex))


def state_space_eigenvalues(M, K, C) -> NDArray[np.complex128]:
    """Eigenvalues of the first-order form (paper eq. 3.5–3.7) by dense QR (LAPACK ``geev``).

    A = [[0, I], [−M⁻¹K, −M⁻¹C]]; returned with Im λ ≥ 0, sorted by |λ|. Dense: for the rod
    or a small mesh, as an independent check of :func:`damped_modes`.
    """
    import scipy.linalg
    import scipy.sparse as sp

    M, K, C = (np.asarray(X.toarray() if sp.issparse(X) else X, float) for X in (M, K, C))
    n = M.shape[0]
    MinvK = scipy.linalg.solve(M, K, assume_a="pos")
    MinvC = scipy.linalg.solve(M, C, assume_a="pos")
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-MinvK, -MinvC]])
    lam = scipy.linalg.eigvals(A)
    lam = lam[lam.imag >= -1e-9 * np.abs(lam)]
    return lam[np.argsort(np.abs(lam))]


def xi_from_log_decrement(ratio: float, k: float) -> float:
    """Exact ξ from a_i / a_{i+2k} = ``ratio`` over ``k`` periods (eq. 5.3 with eq. 5.2).

    ln(ratio) = 2πkξ/√(1−ξ²)  ⇒  ξ = δ / √(4π² + δ²),  δ = ln(ratio)/k.
    """
    if not ratio > 1.0:
        raise ValueError(f"amplitude ratio must be > 1 for a decaying record, got {ratio}")
    if not k > 0:
        raise ValueError(f"k (number of periods) must be > 0, got {k}")
    delta = math.log(ratio) / k
    return delta / math.sqrt(4.0 * math.pi**2 + delta**2)


def log_decrement_ratio(xi: float, k: float) -> float:
    """The inverse of :func:`xi_from_log_decrement`: a_i / a_{i+2k} for damping ratio ``xi``."""
    return math.exp(2.0 * math.pi * k * xi / math.sqrt(1.0 - xi**2))
