r"""Multi-mode, multi-record time-domain fit: variable-projection least squares over every sample.

Model of record r, for the samples it keeps (clipped ones masked), times t from its trigger,

.. math::

    y_r(t) = \sum_k e^{-\sigma_k t}(a_{rk}\cos\omega_k t + b_{rk}\sin\omega_k t)
             + c_{r0} + \sum_h (p_{rh}\cos 2\pi h f_{hum} t + q_{rh}\sin 2\pi h f_{hum} t),

with σ_k = ξ_k ω_{n,k} and ω_k = ω_{n,k}√(1−ξ_k²) shared by all records (one chisel) and the
amplitudes per record. Offset and hum harmonics are nuisance terms, projected out. Only θ =
(σ_k, ω_k) is iterated (variable projection, Golub–Pereyra): the amplitudes follow by linear
least squares at every step, and the Jacobian is Kaufman's, J = −P⊥ (∂Φ/∂θ) c with P⊥ the
projector off the span of the modal and nuisance columns. Each record is weighted by 1/σ_r,
its noise σ (pre-trigger) where known.

Uncertainties: cov θ = s² (JᵀJ)⁻¹ (s² = RSS/(N − P)), the marginal covariance of θ with the
amplitudes eliminated, i.e. the Cramér–Rao bound for white noise. A lab's noise is coloured
(amplifier filter, ADC dither), so each mode's rows and columns are scaled by √(S(f_k)/S̄),
the residual's spectrum at the mode's frequency over its mean, from the residual's first
autocorrelation lags: a mode's Jacobian columns are narrow-band, so that is the sandwich
estimator's value for them.
ξ and f_n follow by the delta method from (σ, ω).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from chisel.damping.blas import one_blas_thread
from chisel.damping.levenberg import levenberg_marquardt
from numpy.typing import NDArray

HUM_HARMONICS = 3  #: hum harmonics carried as nuisance terms
MAX_NFEV_PER_PARAMETER = 20  #: iteration budget (a mode at the noise makes LM wander)
COLOUR_LAGS = 4  #: autocorrelation lags of the noise-colour estimate
COLOUR_FLOOR = 0.1  #: least S(f)/S̄ it returns (a noise spectrum is positive)


@dataclass(frozen=True)
class Segment:
    """One record's samples as fitted: kept samples, their times, the nuisance basis."""

    t: NDArray[np.float64]  #: sample times from the trigger [s], (n,)
    y: NDArray[np.float64]  #: strain / σ_r, nuisance projected out, (n,)
    q: NDArray[np.float64]  #: orthonormal nuisance basis, (n, m)
    weight: float  #: 1/σ_r applied to y [1/strain]
    sample_rate: float  #: [Hz]


@dataclass(frozen=True)
class ModeFit:
    """One mode of the time-domain fit, with standard deviations."""

    damped_hz: float  #: f* = ω/2π [Hz]
    damped_hz_std: float  #: [Hz]
    natural_hz: float  #: f_n = √(σ² + ω²)/2π [Hz]
    natural_hz_std: float  #: [Hz]
    xi: float  #: ξ = σ/√(σ² + ω²) [-]
    xi_std: float  #: [-]
    amplitude: float  #: √(a² + b²) at t = 0 in the record where it is most significant
    amplitude_std: float  #: [strain]
    phase: float  #: φ of A sin(ωt + φ) in that record [rad]


@dataclass(frozen=True)
class TimeFit:
    """All modes of one fit, per-record amplitudes and the residual."""

    modes: tuple[ModeFit, ...]  #: ascending in frequency
    amplitudes: NDArray[np.float64]  #: √(a² + b²) per record and mode [strain], (R, K)
    amplitude_stds: NDArray[np.float64]  #: [strain], (R, K)
    residual: NDArray[np.float64]  #: y − model on the fitted samples [strain], (Σn,)
    residual_rms: float  #: √(RSS/(N − P)) [strain] (first record's scale)
    r2: float  #: 1 − RSS/Σy²
    chi2_per_dof: float  #: RSS/(N − P) in units of the given σ_r² (1: noise as stated)


def nuisance_columns(t: NDArray[np.float64], hum_hz: float | None) -> NDArray[np.float64]:
    """Offset and hum-harmonic columns, (n, 1 + 2·HUM_HARMONICS) or (n, 1)."""
    cols = [np.ones_like(t)]
    if hum_hz:
        for h in range(1, HUM_HARMONICS + 1):
            w = 2.0 * math.pi * h * hum_hz * t
            cols += [np.cos(w), np.sin(w)]
    return np.column_stack(cols)


def nuisance_basis(t: NDArray[np.float64], hum_hz: float | None) -> NDArray[np.float64]:
    """Orthonormal basis Q of the nuisance columns (rank-truncated): project with x − Q(Qᵀx)."""
    u, s, _ = np.linalg.svd(nuisance_columns(t, hum_hz), full_matrices=False)
    return u[:, s > 1e-10 * s[0]]


def project(x: NDArray[np.float64], q: NDArray[np.float64]) -> NDArray[np.float64]:
    """x − Q(Qᵀx): ``x`` with the span of the orthonormal ``q`` removed."""
    return x - q @ (q.T @ x)


def segment(y: NDArray[np.float64], sample_rate: float, *, t0: float = 0.0,
            keep: NDArray[np.bool_] | None = None, hum_hz: float | None = None,
            noise: float | None = None) -> Segment:
    """The :class:`Segment` of ``y`` (first sample at ``t0`` [s]), ``keep`` masking samples."""
    t = t0 + np.arange(len(y)) / sample_rate
    if keep is not None:
        t, y = t[keep], y[keep]
    weight = 1.0 / noise if noise and math.isfinite(noise) and noise > 0 else 1.0
    q = nuisance_basis(t, hum_hz)
    return Segment(t, project(np.asarray(y, float) * weight, q), q, weight, sample_rate)


def _columns(theta: NDArray[np.float64], t: NDArray[np.float64]):
    sigma, omega = theta[0::2], theta[1::2]
    env = np.exp(np.clip(-np.outer(t, sigma), -700.0, 700.0))  # a trial σ < 0 must not overflow
    ph = np.outer(t, omega)
    return env * np.cos(ph), env * np.sin(ph)


def _solve(theta, seg: Segment):
    """(Φ projected, amplitudes (a, b) interleaved, residual, orthonormal basis of [Q, Φ])."""
    c, s = _columns(theta, seg.t)
    phi = np.empty((len(seg.t), 2 * c.shape[1]))
    phi[:, 0::2], phi[:, 1::2] = c, s
    phi = project(phi, seg.q)
    qp, rp = np.linalg.qr(phi)
    coef = np.linalg.lstsq(rp, qp.T @ seg.y, rcond=None)[0]
    return phi, coef, seg.y - phi @ coef, qp, (c, s)


def _residuals(theta, segs):
    return np.concatenate([_solve(theta, g)[2] for g in segs])


def _jacobian(theta, segs):
    """Kaufman's variable-projection Jacobian in (σ_k, ω_k), (Σn, 2K)."""
    blocks = []
    for g in segs:
        _, coef, _, qp, (c, s) = _solve(theta, g)
        a, b = coef[0::2], coef[1::2]
        jac = np.empty((len(g.t), len(theta)))
        jac[:, 0::2] = -g.t[:, None] * (a * c + b * s)
        jac[:, 1::2] = g.t[:, None] * (-a * s + b * c)
        jac = project(project(jac, g.q), qp)
        blocks.append(-jac)
    return np.vstack(blocks)


def _colour(segs: list[Segment], theta: NDArray[np.float64], f_hz: NDArray[np.float64]
            ) -> NDArray[np.float64]:
    """√(S(f)/S̄) of the residuals' noise at each of ``f_hz``, from their autocorrelation.

    The fit's residual e = P⊥n is the noise n with the model's span Q (N × p: nuisance and
    modal columns) projected out, which takes the noise's share along Q away and makes e
    correlate by −tr(QᵀS_kQ) (S_k: shift by k). Pooled over the records, with r_k = Σ e_n
    e_{n+k}, the noise's ρ_k = (r_k (N − p)/r_0 + tr(QᵀS_kQ)) / (N − k) for k = 1 …
    ``COLOUR_LAGS`` (first order in the colour), and S(f)/S̄ = 1 + 2 Σ_k ρ_k cos(2π f k/fs)
    (S̄ the mean power, which s² estimates), floored at ``COLOUR_FLOOR``. A few lags hold an
    amplifier filter's colour, each from every sample: a periodogram's band medians, from the
    few bins left beside the modes and the nuisance span, put ξ_std at 0.4–0.7 of the
    Cramér–Rao bound on some 2 ms records.
    """
    lags = np.arange(COLOUR_LAGS + 1)
    r, trace, n, p = np.zeros(COLOUR_LAGS + 1), np.zeros(COLOUR_LAGS + 1), 0, 0
    for g in segs:
        *_, e, qp, _ = _solve(theta, g)
        q = np.hstack([g.q, qp])
        r += [float(e[:len(e) - k] @ e[k:]) for k in lags]
        trace += [float(np.sum(q[:len(q) - k] * q[k:])) for k in lags]
        n, p = n + len(e), p + q.shape[1]
    if r[0] <= 0 or n <= p + COLOUR_LAGS:
        return np.ones(len(f_hz))
    rho = (r[1:] * (n - p) / r[0] + trace[1:]) / (n - lags[1:] * len(segs))
    ratio = 1 + 2 * np.cos(2 * np.pi * np.outer(f_hz / segs[0].sample_rate, lags[1:])) @ rho
    return np.sqrt(np.maximum(ratio, COLOUR_FLOOR))


def _mode(theta_k, cov, amp, amp_std, phase) -> ModeFit:
    """(σ, ω) with their 2×2 covariance to a ModeFit (delta method)."""
    sigma, omega = theta_k
    wn = math.hypot(sigma, omega)
    grads = {"xi": np.array([omega**2, -sigma * omega]) / wn**3,
             "wn": np.array([sigma, omega]) / wn, "w": np.array([0.0, 1.0])}
    std = {k: math.sqrt(max(float(g @ cov @ g), 0.0)) for k, g in grads.items()}
    two_pi = 2.0 * math.pi
    return ModeFit(damped_hz=omega / two_pi, damped_hz_std=std["w"] / two_pi,
                   natural_hz=wn / two_pi, natural_hz_std=std["wn"] / two_pi,
                   xi=sigma / wn, xi_std=std["xi"], amplitude=amp, amplitude_std=amp_std,
                   phase=phase)


def _amplitudes(theta, segs, s2):
    """Per-record amplitude, its std (amplitudes' own covariance) and phase, (R, K) each."""
    out = []
    for g in segs:
        phi, coef, *_ = _solve(theta, g)
        cov = s2 * np.linalg.pinv(phi.T @ phi) / g.weight**2
        a, b = coef[0::2] / g.weight, coef[1::2] / g.weight
        amp = np.hypot(a, b)
        grad = np.column_stack([a, b]) / np.maximum(amp, 1e-300)[:, None]
        var = [grad[k] @ cov[2 * k:2 * k + 2, 2 * k:2 * k + 2] @ grad[k] for k in range(len(a))]
        out.append((amp, np.sqrt(np.maximum(var, 0.0)), np.arctan2(a, b)))
    return [np.array(x) for x in zip(*out, strict=True)]


def significance(seg: Segment, poles: NDArray[np.complex128]) -> NDArray[np.float64]:
    """Amplitude / its std of each pole's mode by linear least squares, the poles held fixed.

    A cheap test before the nonlinear fit: a pole whose mode is not in the data gets a small
    value and is dropped (a mode at the noise makes Levenberg–Marquardt wander).
    """
    theta = np.column_stack([np.maximum(-poles.real, 1.0), poles.imag]).ravel()
    resid = _solve(theta, seg)[2]
    s2 = float(resid @ resid) / max(len(resid) - 2 * len(poles) - seg.q.shape[1], 1)
    amp, std, _ = _amplitudes(theta, [seg], s2)
    return amp[0] / np.maximum(std[0], 1e-300)


def _covariance(theta, segs, resid, jac) -> tuple[float, NDArray[np.float64]]:
    """(s², cov θ): s²(JᵀJ)⁻¹ scaled by the noise colour at each mode (module docstring)."""
    n_lin = sum(len(theta) + g.q.shape[1] for g in segs)
    dof = max(len(resid) - len(theta) - n_lin, 1)
    s2 = float(resid @ resid) / dof
    colour = _colour(segs, theta, theta[1::2] / (2 * math.pi))
    scale = 1.0 / np.maximum(np.linalg.norm(jac, axis=0), 1e-300)
    cov = s2 * scale[:, None] * np.linalg.pinv((jac * scale).T @ (jac * scale)) * scale
    d = np.repeat(colour, 2)
    return s2, d[:, None] * cov * d


def _theta(fit: TimeFit) -> NDArray[np.float64]:
    """(σ_k, ω_k) interleaved [1/s, rad/s] of ``fit``'s modes, in their order."""
    return np.array([(m.xi * 2 * math.pi * m.natural_hz, 2 * math.pi * m.damped_hz)
                     for m in fit.modes]).ravel()


@one_blas_thread
def one_step(segs: list[Segment], fit: TimeFit) -> tuple[NDArray[np.float64],
                                                        NDArray[np.float64]]:
    """(ξ, ξ_std) of ``fit``'s modes on other ``segs``, after one Gauss–Newton step from its
    (σ, ω): the one-step estimator, as good as the full refit to first order in the move.
    ξ_std as :func:`fit_segments` gives it, from the Jacobian at the start and the residual
    after the step.

    Returns
    -------
    tuple of numpy.ndarray
        ξ [-] and ξ_std [-], (n_modes,) each, in ``fit.modes`` order.
    """
    theta = _theta(fit)
    jac = _jacobian(theta, segs)
    scale = 1.0 / np.maximum(np.linalg.norm(jac, axis=0), 1e-300)
    theta = theta + np.linalg.lstsq(jac * scale, -_residuals(theta, segs), rcond=None)[0] * scale
    _, cov = _covariance(theta, segs, _residuals(theta, segs), jac)
    modes = [_mode(theta[2 * k:2 * k + 2], cov[2 * k:2 * k + 2, 2 * k:2 * k + 2], math.nan,
                   math.nan, math.nan) for k in range(len(fit.modes))]
    return np.array([m.xi for m in modes]), np.array([m.xi_std for m in modes])


@one_blas_thread
def fit_segments(segs: list[Segment], poles: NDArray[np.complex128]) -> TimeFit:
    """Least-squares fit of damped sinusoids started at ``poles`` (s = −σ + iω, Im s > 0).

    Parameters
    ----------
    segs
        The records (:func:`segment`), sharing f and ξ of every mode.
    poles
        Starting poles [1/s], one per mode.

    Returns
    -------
    TimeFit
    """
    theta0 = np.column_stack([np.maximum(-poles.real, 1.0), poles.imag]).ravel()
    theta = levenberg_marquardt(lambda x: _residuals(x, segs), theta0,
                                lambda x: _jacobian(x, segs), diag=1.0 / (np.abs(theta0) + 1.0),
                                xtol=1e-10, ftol=1e-12,
                                max_nfev=MAX_NFEV_PER_PARAMETER * len(theta0)).x
    resid = _residuals(theta, segs)
    s2, cov = _covariance(theta, segs, resid, _jacobian(theta, segs))
    amp, amp_std, phase = _amplitudes(theta, segs, s2)
    best = np.argmax(amp / np.maximum(amp_std, 1e-300), axis=0)
    modes = [_mode(theta[2 * k:2 * k + 2], cov[2 * k:2 * k + 2, 2 * k:2 * k + 2],
                   amp[best[k], k], amp_std[best[k], k], phase[best[k], k])
             for k in range(len(poles))]
    order = np.argsort([m.damped_hz for m in modes])
    y2 = sum(float(g.y @ g.y) for g in segs)
    w0 = segs[0].weight
    return TimeFit(tuple(modes[k] for k in order), amp[:, order], amp_std[:, order],
                   resid / w0, math.sqrt(s2) / w0, 1.0 - float(resid @ resid) / y2, s2)


def predict(y: NDArray[np.float64], sample_rate: float, poles: NDArray[np.complex128], *,
            keep: NDArray[np.bool_], hum_hz: float | None = None) -> NDArray[np.float64]:
    """The model at every sample of ``y``: modes of the given ``poles`` [1/s] held fixed, their
    amplitudes, the offset and the hum by linear least squares on the ``keep`` samples."""
    t = np.arange(len(y)) / sample_rate
    theta = np.column_stack([-poles.real, poles.imag]).ravel()
    cols = np.hstack([*_columns(theta, t), nuisance_columns(t, hum_hz)])
    return cols @ np.linalg.lstsq(cols[keep], y[keep], rcond=None)[0]


def fit_modes(y: NDArray[np.float64], sample_rate: float, poles: NDArray[np.complex128], *,
              t0: float = 0.0, hum_hz: float | None = None,
              keep: NDArray[np.bool_] | None = None) -> TimeFit:
    """:func:`fit_segments` of one record ``y`` [strain] (first sample at ``t0`` [s])."""
    return fit_segments([segment(y, sample_rate, t0=t0, keep=keep, hum_hz=hum_hz)], poles)
