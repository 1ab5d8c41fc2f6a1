r"""Levenberg–Marquardt least squares with a trust region in scaled variables (Moré 1978).

Minimises ½‖f(x)‖² for a residual f: ℝⁿ → ℝᵐ (m ≥ n) with an analytic Jacobian J, as MINPACK's
``lmder`` does with a fixed scaling ``diag`` = D (its ``mode = 2``). Each step p solves

.. math::

    \min_p \|J p + f\| \quad\text{subject to}\quad \|D p\| \le \Delta,

i.e. (JᵀJ + λD²) p = −Jᵀf with the Levenberg parameter λ ≥ 0 found by Moré's safeguarded
Newton iteration on φ(λ) = ‖D p(λ)‖ − Δ (:func:`_lm_parameter`, at most 10 steps, accepted at
|φ| ≤ 0.1Δ). The radius Δ starts at 100‖Dx₀‖ (capped by the first step) and follows the ratio
ρ of actual to predicted reduction of ‖f‖²: shrunk for ρ ≤ ¼, doubled for ρ ≥ ¾ or λ = 0; a
step is taken if ρ ≥ 10⁻⁴. Stopping tests (those of ``lmder``):

* ``ftol``: actual and predicted relative reductions of ‖f‖² both ≤ ftol;
* ``xtol``: Δ ≤ xtol·‖Dx‖;
* ``gtol``: max_j |J_jᵀf| / (‖J_j‖ ‖f‖) ≤ gtol (the cosine of f with each column);
* ``max_nfev`` residual evaluations, or a tolerance below machine precision reached.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

EPS = float(np.finfo(float).eps)
TINY = float(np.finfo(float).tiny)
FACTOR = 100.0  #: initial radius Δ₀ = FACTOR·‖D x₀‖ (MINPACK's default)

Vector = NDArray[np.float64]


@dataclass(frozen=True)
class LeastSquaresResult:
    """Solution of :func:`levenberg_marquardt`."""

    x: Vector  #: the minimiser found, (n,)
    fun: Vector  #: f(x), (m,)
    nfev: int  #: residual evaluations
    status: int  #: 1 ftol, 2 xtol, 3 both, 4 gtol, 5 max_nfev, 6–8 a tolerance below ε


def _newton_direction(r: Vector, qtf: Vector) -> tuple[Vector, bool]:
    """(Gauss–Newton x solving R x = Qᵀf (least norm if singular), whether R is of full rank)."""
    x, _, rank, _ = np.linalg.lstsq(r, qtf, rcond=None)
    return x, rank == len(qtf)


def _damped_direction(r: Vector, qtf: Vector, d: Vector) -> tuple[Vector, Vector]:
    """(x minimising ‖R x − Qᵀf‖² + ‖D x‖², the triangular S with SᵀS = RᵀR + D²)."""
    n = len(qtf)
    q, s = np.linalg.qr(np.vstack([r, np.diag(d)]))
    return np.linalg.solve(s, q.T @ np.concatenate([qtf, np.zeros(n)])), s


def _lm_parameter(r: Vector, qtf: Vector, diag: Vector, delta: float,
                  par: float) -> tuple[float, Vector]:
    """(λ, x) with x = argmin ‖R x − Qᵀf‖² + λ‖D x‖² and ‖D x‖ within 10 % of Δ, or λ = 0
    if the Gauss–Newton x already has ‖D x‖ ≤ 1.1Δ (MINPACK ``lmpar``, bounds parl ≤ λ ≤ paru
    and the Newton correction of φ(λ) = ‖Dx‖ − Δ)."""
    x, full_rank = _newton_direction(r, qtf)
    dx = diag * x
    dxnorm = float(np.linalg.norm(dx))
    fp = dxnorm - delta
    if fp <= 0.1 * delta:
        return 0.0, x
    parl = 0.0
    if full_rank:
        w = np.linalg.solve(r.T, diag * (dx / dxnorm))
        parl = fp / delta / float(w @ w)
    gnorm = float(np.linalg.norm((r.T @ qtf) / diag))
    paru = gnorm / delta if gnorm else TINY / min(delta, 0.1)
    par = min(max(par, parl), paru) or gnorm / dxnorm
    for iteration in range(1, 11):
        if par == 0.0:
            par = max(TINY, 0.001 * paru)
        x, s = _damped_direction(r, qtf, math.sqrt(par) * diag)
        dx = diag * x
        dxnorm = float(np.linalg.norm(dx))
        fp_old, fp = fp, dxnorm - delta
        if (abs(fp) <= 0.1 * delta or (parl == 0.0 and fp <= fp_old < 0.0)
                or iteration == 10):
            break
        w = np.linalg.solve(s.T, diag * (dx / dxnorm))
        parc = fp / delta / float(w @ w)
        if fp > 0.0:
            parl = max(parl, par)
        elif fp < 0.0:
            paru = min(paru, par)
        par = max(parl, par + parc)
    return par, x


def _gradient_cosine(jac: Vector, f: Vector, fnorm: float) -> float:
    """max_j |J_jᵀf| / (‖J_j‖‖f‖) over the columns with ‖J_j‖ > 0 (0 if f = 0)."""
    norms = np.linalg.norm(jac, axis=0)
    if fnorm == 0.0 or not np.any(norms > 0):
        return 0.0
    cos = np.abs(jac.T @ f)[norms > 0] / (fnorm * norms[norms > 0])
    return float(cos.max())


def _radius_update(ratio: float, actred: float, dirder: float, fnorm1: float, fnorm: float,
                   par: float, delta: float, pnorm: float) -> tuple[float, float]:
    """(Δ, λ) after a step of ratio ρ = actred/prered and directional derivative ``dirder``
    of ‖f‖²/‖f₀‖² (``lmder``'s trust-region update)."""
    if ratio <= 0.25:
        temp = 0.5 if actred >= 0 else 0.5 * dirder / (dirder + 0.5 * actred)
        if 0.1 * fnorm1 >= fnorm or temp < 0.1:
            temp = 0.1
        return temp * min(delta, pnorm / 0.1), par / temp
    if par == 0.0 or ratio >= 0.75:
        return pnorm / 0.5, 0.5 * par
    return delta, par


def _status(actred: float, prered: float, ratio: float, delta: float, xnorm: float,
            gnorm: float, nfev: int, *, ftol: float, xtol: float, max_nfev: int) -> int:
    """``lmder``'s exit code after a trial step (0: go on), the convergence tests first."""
    f_ok = abs(actred) <= ftol and prered <= ftol and 0.5 * ratio <= 1.0
    x_ok = delta <= xtol * xnorm
    if f_ok or x_ok:
        return 1 * f_ok + 2 * x_ok
    if nfev >= max_nfev:
        return 5
    if abs(actred) <= EPS and prered <= EPS and 0.5 * ratio <= 1.0:
        return 6
    if delta <= EPS * xnorm:
        return 7
    if gnorm <= EPS:
        return 8
    return 0


def levenberg_marquardt(fun: Callable[[Vector], Vector], x0: Vector,
                        jac: Callable[[Vector], Vector], *, diag: Vector, ftol: float = 1e-8,
                        xtol: float = 1e-8, gtol: float = 1e-8,
                        max_nfev: int | None = None) -> LeastSquaresResult:
    """Minimise ½‖``fun``(x)‖² from ``x0`` (module docstring), ``jac`` its (m, n) Jacobian.

    Parameters
    ----------
    fun, jac
        Residual f(x), (m,), and its Jacobian ∂f/∂x, (m, n), m ≥ n.
    x0
        Starting point, (n,).
    diag
        Positive scales D of the variables, (n,): the trust region is ‖D p‖ ≤ Δ (D = 1/x_scale
        of ``scipy.optimize.least_squares``).
    ftol, xtol, gtol
        Tolerances of the stopping tests (module docstring).
    max_nfev
        Most residual evaluations, 100·n by default.

    Returns
    -------
    LeastSquaresResult
    """
    x = np.asarray(x0, float).copy()
    diag = np.asarray(diag, float)
    max_nfev = 100 * len(x) if max_nfev is None else max_nfev
    f = np.asarray(fun(x), float)
    fnorm, nfev, par = float(np.linalg.norm(f)), 1, 0.0
    xnorm = float(np.linalg.norm(diag * x))
    delta = FACTOR * xnorm or FACTOR
    first = True
    while True:
        jm = np.asarray(jac(x), float)
        q, r = np.linalg.qr(jm)
        qtf = q.T @ f
        gnorm = _gradient_cosine(jm, f, fnorm)
        if gnorm <= gtol:
            return LeastSquaresResult(x, f, nfev, 4)
        while True:
            par, step = _lm_parameter(r, qtf, diag, delta, par)
            step = -step
            pnorm = float(np.linalg.norm(diag * step))
            if first:
                delta = min(delta, pnorm)
            trial = x + step
            f1 = np.asarray(fun(trial), float)
            nfev += 1
            fnorm1 = float(np.linalg.norm(f1))
            actred = 1.0 - (fnorm1 / fnorm) ** 2 if 0.1 * fnorm1 < fnorm else -1.0
            t1 = float(np.linalg.norm(r @ step)) / fnorm
            t2 = math.sqrt(par) * pnorm / fnorm
            prered, dirder = t1**2 + t2**2 / 0.5, -(t1**2 + t2**2)
            ratio = actred / prered if prered else 0.0
            delta, par = _radius_update(ratio, actred, dirder, fnorm1, fnorm, par, delta, pnorm)
            if ratio >= 1e-4:
                x, f, fnorm, first = trial, f1, fnorm1, False
                xnorm = float(np.linalg.norm(diag * x))
            status = _status(actred, prered, ratio, delta, xnorm, gnorm, nfev, ftol=ftol,
                             xtol=xtol, max_nfev=max_nfev)
            if status:
                return LeastSquaresResult(x, f, nfev, status)
            if ratio >= 1e-4:
                break
