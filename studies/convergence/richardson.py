r"""The one Richardson estimator: observed order, extrapolated value and error bounds.

A sequence of discretisations with sizes h_0 > h_1 > … (any ratios) and values f_i
converging as f_i − f ≈ C h_i^p gives, from its three finest levels, the observed order p
(:func:`observed_order`) and from its two finest the extrapolated value (:func:`extrapolated`)

.. math::

    f_\infty = f_n + \frac{f_n - f_{n-1}}{r^p - 1}, \qquad r = h_{n-1} / h_n .

Two uses of it (the same three functions):

* :func:`analyse` (the rod sequences and the nested 3D refinement; constant ratio r):
  f∞ with the error of f∞ estimated as the difference between the extrapolations from the
  finest and the next-finest triplet (with three levels only: the Richardson correction
  |f∞ − f_n| itself, an upper bound in the asymptotic range; with two levels, where p is
  assumed to be the theory order, the whole last change |f_n − f_{n−1}|, which bounds the error
  for any order ≥ 1). If the differences change sign the sequence is not monotone: p is NaN
  and f∞ = f_n with error |f_n − f_{n−1}|.
* :mod:`chisel.studies.convergence.certified` (graded levels, ratio √2): a bound on the error of
  the finest value, S·|f∞ − f_n| with p capped and a safety factor S.

Theory. Linear rod elements and P1 tetrahedra have eigenvalue (and frequency) errors O(h²);
P2 tetrahedra O(h⁴): for a smooth mode the eigenvalue error of degree-p Lagrange elements is
O(h^{2p}) (Strang & Fix; Babuška & Osborn), twice the order of the energy-norm error. The
level where the error first falls below :data:`CONVERGED_REL` is reported per mode.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

CONVERGED_REL = 1e-3  #: "converged": |f − f∞| / f∞ below 0.1 %
#: Orders :func:`analyse` accepts from levels refined by unequal ratios (a sliced rod's longest
#: elements do not halve exactly): any a sequence can show [-]
ANALYSE_BRACKET = (1e-3, 50.0)


@dataclass(frozen=True, kw_only=True)
class ConvergenceResult:
    """Frequencies of the axial modes over a refinement sweep, and what they converge to."""

    model: str  #: "1d", "3d-p1", "3d-p2", ...
    level_labels: tuple[str, ...]  #: one label per level, coarse to fine (e.g. "x2", "h/4")
    dofs: NDArray[np.int64]  #: free degrees of freedom per level, (n_levels,)
    h: NDArray[np.float64]  #: characteristic (largest) element size per level [m], (n_levels,)
    frequencies_hz: NDArray[np.float64]  #: axial mode frequencies [Hz], (n_levels, n_modes)
    theory_order: float  #: expected order of the frequency error in h [-]
    observed_order: NDArray[np.float64]  #: from the three finest levels (NaN: n/a), (n_modes,)
    extrapolated_hz: NDArray[np.float64]  #: Richardson value f∞ [Hz], (n_modes,)
    extrapolation_error_hz: NDArray[np.float64]  #: estimated |f∞ − f_exact| [Hz], (n_modes,)
    stopped: str = ""  #: why the sweep ended early ("" if it ran all levels)
    notes: tuple[str, ...] = field(default_factory=tuple)  #: statements for the report

    @property
    def n_modes(self) -> int:
        """Number of axial modes followed."""
        return self.frequencies_hz.shape[1]

    @property
    def relative_errors(self) -> NDArray[np.float64]:
        """(f − f∞) / f∞ per level and mode [-], (n_levels, n_modes)."""
        return self.frequencies_hz / self.extrapolated_hz - 1.0

    @property
    def first_converged_level(self) -> NDArray[np.int64]:
        """Index of the first level with |f − f∞|/f∞ < :data:`CONVERGED_REL` (−1: none)."""
        ok = np.abs(self.relative_errors) < CONVERGED_REL
        return np.where(ok.any(axis=0), ok.argmax(axis=0), -1)

    @property
    def first_converged_labels(self) -> tuple[str | None, ...]:
        """Label of the first converged level per mode (None: not reached), (n_modes,)."""
        return tuple(self.level_labels[k] if k >= 0 else None
                     for k in self.first_converged_level)

    def to_dict(self) -> dict:
        """JSON-ready form (``chisel converge --json``; the study's results.json)."""
        err = self.relative_errors
        first = self.first_converged_level
        labels = self.first_converged_labels
        modes = [
            {
                "mode": k + 1,
                "frequencies_hz": self.frequencies_hz[:, k],
                "relative_errors": err[:, k],
                "observed_order": self.observed_order[k],
                "extrapolated_hz": self.extrapolated_hz[k],
                "extrapolation_error_hz": self.extrapolation_error_hz[k],
                "first_converged_level": int(first[k]),
                "first_converged_label": labels[k],
                "coarsest_rel_error": err[0, k],
            }
            for k in range(self.n_modes)
        ]
        return {
            "model": self.model,
            "theory_order": self.theory_order,
            "converged_rel": CONVERGED_REL,
            "levels": [
                {"label": lab, "dofs": int(d), "h_m": float(h)}
                for lab, d, h in zip(self.level_labels, self.dofs, self.h, strict=True)
            ],
            "modes": modes,
            "stopped": self.stopped,
            "notes": list(self.notes),
        }

    def to_rows(self) -> tuple[list[str], list[list]]:
        """CSV header and rows: one row per (level, mode)."""
        header = ["model", "level", "dofs", "h_m", "mode", "f_hz", "rel_error",
                  "observed_order", "extrapolated_hz", "extrapolation_error_hz"]
        err = self.relative_errors
        rows = [
            [self.model, lab, int(self.dofs[i]), f"{self.h[i]:.6e}", k + 1,
             f"{self.frequencies_hz[i, k]:.6f}", f"{err[i, k]:.6e}",
             f"{self.observed_order[k]:.4f}", f"{self.extrapolated_hz[k]:.6f}",
             f"{self.extrapolation_error_hz[k]:.6e}"]
            for i, lab in enumerate(self.level_labels)
            for k in range(self.n_modes)
        ]
        return header, rows


def observed_order(h: ArrayLike, f: ArrayLike, *,
                   bracket: tuple[float, float] | None = None) -> NDArray[np.float64]:
    r"""The order p of e_i ≈ C h_i^p through the last three levels, per mode [-].

    p solves

    .. math::

        \frac{f_{n-2} - f_{n-1}}{f_{n-1} - f_n}
          = \frac{h_{n-2}^{p} - h_{n-1}^{p}}{h_{n-1}^{p} - h_n^{p}},

    exactly p = ln|d₁/d₂| / ln r for a constant refinement ratio r, else by bisection on
    ``bracket`` (needed then). NaN where the sequence is not asymptotic: the two differences
    vanish or change sign, or the root lies outside ``bracket``.

    ``h`` (n_levels,) [any length unit], ``f`` (n_levels,) or (n_levels, n_modes).
    """
    h3 = np.asarray(h, float)[-3:]
    f3 = np.asarray(f, float)[-3:].reshape(3, -1)
    d1, d2 = f3[0] - f3[1], f3[1] - f3[2]
    monotone = d1 * d2 > 0.0
    r1, r2 = h3[0] / h3[1], h3[1] / h3[2]
    if math.isclose(r1, r2, rel_tol=1e-12):
        with np.errstate(divide="ignore", invalid="ignore"):
            p = np.log(np.abs(d1 / d2)) / math.log(r2)
        if bracket is not None:
            monotone &= (p >= bracket[0]) & (p <= bracket[1])
        return np.where(monotone & np.isfinite(p), p, np.nan)
    if bracket is None:
        raise ValueError("observed_order: levels refined by unequal ratios need a bracket")
    with np.errstate(divide="ignore", invalid="ignore"):
        target = np.where(monotone, d1 / d2, np.nan)
    return np.array([_bisect_order(h3, t, bracket) for t in target])


def _difference_ratio(h: NDArray[np.float64], p: float) -> float:
    a, b, c = h**p
    return (a - b) / (b - c)


def _bisect_order(h: NDArray[np.float64], target: float, bracket: tuple[float, float]) -> float:
    """The root p in ``bracket`` of (h₀^p − h₁^p)/(h₁^p − h₂^p) = ``target``, or NaN."""
    lo, hi = bracket
    g_lo = _difference_ratio(h, lo) - target
    if not math.isfinite(target) or g_lo * (_difference_ratio(h, hi) - target) > 0:
        return math.nan
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        g = _difference_ratio(h, mid) - target
        lo, hi, g_lo = (mid, hi, g) if g * g_lo > 0 else (lo, mid, g_lo)
    return 0.5 * (lo + hi)


def extrapolated(h: ArrayLike, f: ArrayLike, order: ArrayLike) -> NDArray[np.float64]:
    """Richardson's f∞ = f_n + (f_n − f_{n−1}) / (r^p − 1) from the two finest levels
    (r = h_{n−1}/h_n, p = ``order`` per mode); the finest value where p is NaN or ≤ 0."""
    ratio = float(np.asarray(h, float)[-2] / np.asarray(h, float)[-1])
    f2 = np.asarray(f, float)[-2:].reshape(2, -1)
    order = np.broadcast_to(np.asarray(order, float), f2[0].shape)
    good = np.isfinite(order) & (order > 0.0)
    safe = np.where(good, order, 1.0)
    return np.where(good, f2[1] + (f2[1] - f2[0]) / (ratio**safe - 1.0), f2[1])


def analyse(
    *,
    model: str,
    level_labels: Sequence[str],
    dofs: Sequence[int],
    h: Sequence[float],
    frequencies_hz: NDArray[np.float64],
    theory_order: float,
    stopped: str = "",
    notes: Sequence[str] = (),
    assumed_order: NDArray[np.float64] | None = None,
) -> ConvergenceResult:
    """Observed order, Richardson value and its error estimate from a finished sweep.

    Needs at least two levels; with two, ``assumed_order`` (per mode; default and where NaN:
    the theory order) is used for the extrapolation and the observed order is NaN. The
    refinement ratio is that of the two finest levels.
    """
    f = np.atleast_2d(np.asarray(frequencies_hz, float))
    h = np.asarray(h, float)
    if len(f) < 2:
        raise ValueError(f"a convergence analysis needs >= 2 levels, got {len(f)}")
    if len(f) >= 3:
        p = observed_order(h, f, bracket=ANALYSE_BRACKET)
        f_inf = extrapolated(h, f, p)
    else:
        p = np.full(f.shape[1], np.nan)
        p_assumed = np.full(f.shape[1], theory_order) if assumed_order is None else np.where(
            np.isfinite(assumed_order), assumed_order, theory_order)
        f_inf = extrapolated(h, f, p_assumed)
    if len(f) >= 4:
        previous = extrapolated(h[:-1], f[:-1],
                                observed_order(h[:-1], f[:-1], bracket=ANALYSE_BRACKET))
        error = np.abs(f_inf - previous)
    elif len(f) == 3:
        error = np.abs(f_inf - f[-1])
    else:  # the order is assumed, not observed: the whole last change, whatever the order
        error = np.abs(f[-1] - f[-2])
    error = np.where(np.isfinite(p) | (len(f) < 3), error, np.abs(f[-1] - f[-2]))
    return ConvergenceResult(
        model=model, level_labels=tuple(level_labels), dofs=np.asarray(dofs, np.int64), h=h,
        frequencies_hz=f, theory_order=theory_order, observed_order=p, extrapolated_hz=f_inf,
        extrapolation_error_hz=error, stopped=stopped, notes=tuple(notes),
    )
