r"""α, β of Rayleigh's law from identified modes, with covariance and a χ² test of the law.

ξ_i = α/(2ω_i) + βω_i/2 (ω_i the undamped natural frequencies) is linear in (α, β): weighted
least squares with weights 1/σ_i² gives them and their covariance (GᵀWG)⁻¹, where

.. math::

    \sigma_i^2 = \xi_{std,i}^2 + \xi_{sys,i}^2 + (\texttt{XI\_RESOLUTION\_REL}\,\xi_i)^2

holds the noise's standard error, the systematic one (a later window start moved ξ_i,
:mod:`chisel.damping.systematic`) and the time fit's resolution (its solver stops at steps of
``xtol`` = 1e-10 of each scaled parameter, × √(2·16) for sixteen modes: no ξ is known better
than ~1e-9 of itself, whatever a round-off residual makes of ξ_std). The test
(:class:`RayleighTest`): χ² = Σ (ξ_i − ξ(ω_i))²/σ_i² over n − 2 degrees of freedom, one law
rejected when P(χ²_{n−2} ≥ χ²) < ``CONSISTENT_P``. Two modes leave nothing to test (any two ξ
fit a two-parameter law exactly), nor does a mode without a standard error. Beside it, eq. 1.2
the paper's way: ξ₁ and the damped ω₁*, ω₂*, with ξ₂ assumed equal to ξ₁.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from chisel.damping.rayleigh import RayleighCoefficients, rayleigh_coefficients
from numpy.typing import NDArray

CONSISTENT_P = 0.01  #: a Rayleigh law is rejected below this chi² p-value
XI_RESOLUTION_REL = 1e-9  #: least σ_i/ξ_i: the time fit's solver tolerance (module docstring)
LAW = "xi = alpha/(2 omega) + beta omega/2"  #: the law tested, as the sentences spell it


def chi2_survival(x: float, dof: int) -> float:
    r"""P(χ²_k ≥ x) for k = ``dof`` ≥ 1 degrees of freedom, in closed form.

    With u = x/2, even k: e^{−u} Σ_{i<k/2} u^i/i!; odd k: erfc(√u) + e^{−u} Σ_{i<(k−1)/2}
    u^{i+½}/Γ(i + 3/2), the terms built by the ratio u/i resp. u/(i + ½).
    """
    if dof < 1:
        raise ValueError(f"dof must be >= 1, got {dof}")
    u = max(x, 0.0) / 2.0
    if dof % 2:
        total, term, start = math.erfc(math.sqrt(u)), 2.0 * math.sqrt(u / math.pi), 1.5
    else:
        total, term, start = 0.0, 1.0, 1.0
    for i in range((dof - 1) // 2 if dof % 2 else dof // 2):
        total += math.exp(-u) * term
        term *= u / (start + i)
    return min(total, 1.0)


class _Mode(Protocol):
    f_hz: float
    fn_hz: float
    xi: float
    xi_std: float
    xi_sys: float


def _modes(ks) -> str:
    return ", ".join(str(k + 1) for k in ks)


@dataclass(frozen=True)
class RayleighTest:
    """The χ² test of one Rayleigh law against the identified ξ_i, and its verdict."""

    statistic: float  #: χ² = Σ (ξ_i − ξ(ω_i))² / σ_i² (NaN: not tested)
    dof: int  #: n_modes − 2
    p_value: float  #: P(χ²_dof ≥ statistic) (NaN: not tested)
    threshold: float  #: the law is rejected for p_value below this (CONSISTENT_P)
    sigma: NDArray[np.float64]  #: σ_i the residuals were weighed by [-], (n_modes,)
    systematic_modes: tuple[int, ...]  #: 0-based modes whose σ_i hold a systematic term
    reason: str | None = None  #: why nothing was tested (None: tested)

    @property
    def consistent(self) -> bool | None:
        """True: one law explains every ξ_i; False: none does; None: not tested."""
        return None if self.reason else bool(self.p_value >= self.threshold)

    @property
    def sentence(self) -> str:
        """What was tested and the verdict, in one ASCII sentence."""
        if self.reason:
            return f"Rayleigh law not tested ({self.reason})"
        verdict = ("consistent with one Rayleigh law" if self.consistent
                   else "not explained by any one Rayleigh law")
        extra = (f" (sigma_i include a systematic term for mode(s) "
                 f"{_modes(self.systematic_modes)})" if self.systematic_modes else "")
        return (f"chi2 = {self.statistic:.3g} on {self.dof} dof of the xi residuals from {LAW} "
                f"over sigma_i{extra}, p = {self.p_value:.2g} "
                f"{'>=' if self.consistent else '<'} {self.threshold:g}: {verdict}")

    def to_dict(self) -> dict:
        """The ``rayleigh.test`` object of ``--json``."""
        return {"statistic": "chi2", "chi2": self.statistic, "dof": self.dof,
                "p_value": self.p_value, "threshold_p": self.threshold,
                "consistent": self.consistent, "sigma": self.sigma,
                "systematic_modes": [k + 1 for k in self.systematic_modes],
                "reason": self.reason, "sentence": self.sentence}


def rayleigh_test(residuals: NDArray[np.float64], sigma: NDArray[np.float64],
                  systematic: NDArray[np.float64]) -> RayleighTest:
    """The χ² test of ``residuals`` ξ_i − ξ(ω_i) over ``sigma`` (module docstring)."""
    n = len(residuals)
    sys_modes = tuple(int(k) for k in np.flatnonzero(systematic > 0))
    missing = np.flatnonzero(~(np.isfinite(sigma) & (sigma > 0)))
    reason = None
    if n == 2:
        reason = "two modes: a two-parameter law fits any two xi exactly, nothing to test"
    elif missing.size:
        reason = (f"mode(s) {_modes(missing)} have no xi standard error (this estimator gives "
                  f"none), so the residuals cannot be weighed")
    if reason:
        return RayleighTest(math.nan, n - 2, math.nan, CONSISTENT_P, sigma, sys_modes, reason)
    chi2 = float(np.sum((residuals / sigma) ** 2))
    p_value = chi2_survival(chi2, n - 2)
    return RayleighTest(chi2, n - 2, p_value, CONSISTENT_P, sigma, sys_modes)


@dataclass(frozen=True)
class RayleighFit:
    """α, β by least squares over all modes, and by eq. 1.2 from modes 1 and 2."""

    coefficients: RayleighCoefficients  #: weighted least squares over all modes
    alpha_std: float  #: [1/s]
    beta_std: float  #: [s]
    residuals: NDArray[np.float64]  #: ξ_i − ξ(ω_i), (n_modes,)
    chi2: float  #: Σ (residual / σ_i)² (NaN: not tested, ``test.reason``)
    dof: int  #: n_modes − 2
    paper: RayleighCoefficients  #: eq. 1.2 with ξ₁ and the damped ω₁*, ω₂* (the paper's way)
    equal_xi_z: float  #: (ξ₂ − ξ₁)/σ: how far the paper's equal-ξ assumption is off
    covariance: NDArray[np.float64]  #: of (α, β), [[1/s², 1], [1, s²]], (2, 2)
    test: RayleighTest  #: the χ² test of the law, with its verdict sentence

    @property
    def p_value(self) -> float:
        """P(χ² ≥ observed) for a Rayleigh law (NaN: not tested)."""
        return self.test.p_value

    @property
    def consistent(self) -> bool | None:
        """Whether one Rayleigh law explains all ξ_i (None: not tested, ``test.reason``)."""
        return self.test.consistent

    @property
    def correlation(self) -> float:
        """Correlation of α and β [-]."""
        return float(self.covariance[0, 1] / max(self.alpha_std * self.beta_std, 1e-300))

    def to_dict(self) -> dict:
        """The ``rayleigh`` object of ``--json``."""
        c, p = self.coefficients, self.paper
        return {"alpha": c.alpha, "beta": c.beta, "alpha_std": self.alpha_std,
                "beta_std": self.beta_std, "alpha_beta_correlation": self.correlation,
                "covariance": self.covariance,
                "method": "weighted least squares over all modes",
                "residuals": self.residuals, "chi2": self.chi2, "dof": self.dof,
                "p_value": self.p_value, "consistent": self.consistent,
                "test": self.test.to_dict(),
                "equal_xi_z": self.equal_xi_z, "eq_1_2": {"alpha": p.alpha, "beta": p.beta}}


def xi_sigma(modes: tuple[_Mode, ...] | list[_Mode]) -> tuple[NDArray[np.float64],
                                                              NDArray[np.float64]]:
    """(σ_i, the systematic parts) of the modes' ξ [-] (module docstring), (n_modes,) each."""
    xi = np.array([m.xi for m in modes])
    std = np.array([m.xi_std for m in modes])
    sys = np.array([m.xi_sys for m in modes])
    return np.sqrt(std**2 + sys**2 + (XI_RESOLUTION_REL * xi) ** 2), sys


def fit_rayleigh(modes: tuple[_Mode, ...] | list[_Mode]) -> RayleighFit:
    """α, β by weighted least squares on ξ_i = α/(2ω_i) + βω_i/2, and by eq. 1.2 (modes 1–2).

    Modes without a standard error weigh 1 (their α, β stand, untested: ``test.reason``).

    Returns
    -------
    RayleighFit
    """
    if len(modes) < 2:
        raise ValueError(f"a Rayleigh fit needs 2 modes or more, got {len(modes)}")
    omega = 2 * math.pi * np.array([m.fn_hz for m in modes])
    xi = np.array([m.xi for m in modes])
    sigma, sys = xi_sigma(modes)
    std = np.where(np.isfinite(sigma) & (sigma > 0), sigma, 1.0)
    g = np.column_stack([0.5 / omega, 0.5 * omega])
    gw = g / std[:, None]
    coef, *_ = np.linalg.lstsq(gw, xi / std, rcond=None)
    cov = np.linalg.inv(gw.T @ gw)
    resid = xi - g @ coef
    test = rayleigh_test(resid, sigma, sys)
    w1, w2 = (2 * math.pi * m.f_hz for m in modes[:2])
    return RayleighFit(
        coefficients=RayleighCoefficients(float(coef[0]), float(coef[1])),
        alpha_std=math.sqrt(max(cov[0, 0], 0.0)), beta_std=math.sqrt(max(cov[1, 1], 0.0)),
        residuals=resid, chi2=test.statistic, dof=len(modes) - 2,
        paper=rayleigh_coefficients(modes[0].xi, w1, w2),
        equal_xi_z=float((xi[1] - xi[0]) / math.hypot(std[0], std[1])), covariance=cov,
        test=test)
