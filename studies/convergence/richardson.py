r"""Convergence studies: frequency per refinement level, observed order, Richardson extrapolation.

For a sequence of discretisations refined by a constant ratio r (h_{i+1} = h_i / r) the
observed order of convergence from the three finest levels is

.. math::

    p = \frac{\ln\left|(f_{n-2} - f_{n-1}) / (f_{n-1} - f_n)\right|}{\ln r}, \qquad
    f_\infty = f_n + \frac{f_n - f_{n-1}}{r^p - 1}

and the error of the extrapolated value :math:`f_\infty` is estimated as the difference between
the extrapolations from the finest and the next-finest triplet (with three levels only: the
Richardson correction :math:`|f_\infty - f_n|` itself, an upper bound when the sequence is in its
asymptotic range; with two levels, where p is assumed to be the theory order, the whole last
change :math:`|f_n - f_{n-1}|`, which bounds the error for any order ≥ 1). If the differences
change sign the sequence is not monotone: p is NaN and :math:`f_\infty = f_n` with error
:math:`|f_n - f_{n-1}|`.

Theory. Linear rod elements and P1 tetrahedra have eigenvalue (and frequency) errors O(h²);
P2 tetrahedra O(h⁴): for a smooth mode the eigenvalue error of degree-p Lagrange elements is
O(h^{2p}) (Strang & Fix; Babuška & Osborn), twice the order of the energy-norm error.

The 1D sweep doubles the paper's 4/4/4/3 elements per section; the level where the error
first falls below :data:`CONVERGED_REL` and the paper's own discretisation error (level 0
against the extrapolated value) are reported per mode. The 3D sweeps live in
:mod:`chisel.studies.convergence.nested`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
from chisel.fem1d import PAPER_ELEMENTS, Rod, chisel_rod, rod_modes
from chisel.geometry import ChiselParams
from numpy.typing import NDArray

log = logging.getLogger(__name__)

CONVERGED_REL = 1e-3  #: "converged": |f − f∞| / f∞ below 0.1 %
ORDER_1D = 2.0  #: linear rod elements: frequency error O(h²)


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


def observed_order(
    coarse: NDArray[np.float64], mid: NDArray[np.float64], fine: NDArray[np.float64], ratio: float
) -> NDArray[np.float64]:
    """p = ln|(f_c − f_m)/(f_m − f_f)| / ln r per mode; NaN where the sequence is not monotone."""
    d1, d2 = np.asarray(coarse) - mid, np.asarray(mid) - fine
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.log(np.abs(d1 / d2)) / math.log(ratio)
    return np.where((d1 * d2 > 0.0) & np.isfinite(p), p, np.nan)


def richardson(
    mid: NDArray[np.float64], fine: NDArray[np.float64], order: NDArray[np.float64], ratio: float
) -> NDArray[np.float64]:
    """f∞ = f_f + (f_f − f_m)/(r^p − 1); the finest value where p is NaN or ≤ 0."""
    order = np.asarray(order, float)
    good = np.isfinite(order) & (order > 0.0)
    safe = np.where(good, order, 1.0)
    return np.where(good, fine + (fine - mid) / (ratio**safe - 1.0), fine)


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
    ratio = float(h[-2] / h[-1])
    if len(f) >= 3:
        p = observed_order(f[-3], f[-2], f[-1], ratio)
        f_inf = richardson(f[-2], f[-1], p, ratio)
    else:
        p = np.full(f.shape[1], np.nan)
        p_assumed = np.full(f.shape[1], theory_order) if assumed_order is None else np.where(
            np.isfinite(assumed_order), assumed_order, theory_order)
        f_inf = richardson(f[-2], f[-1], p_assumed, ratio)
    if len(f) >= 4:
        previous = richardson(f[-3], f[-2], observed_order(f[-4], f[-3], f[-2], ratio), ratio)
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


def convergence_1d(
    params: ChiselParams,
    *,
    levels: int = 7,
    n_modes: int = 4,
    base: Sequence[int] = PAPER_ELEMENTS,
) -> ConvergenceResult:
    """The rod with ``base`` × 2^k elements per section, k = 0 … levels−1.

    Level 0 is the paper's 15-element rod (for the default ``base``), so
    ``result.relative_errors[0]`` is the paper's own discretisation error per mode.

    Returns
    -------
    ConvergenceResult
    """
    if levels < 3:
        raise ValueError(f"levels must be >= 3 (an observed order needs three), got {levels}")
    if n_modes < 1:
        raise ValueError(f"n_modes must be >= 1, got {n_modes}")
    def rods() -> Iterator[tuple[str, Rod]]:
        for k in range(levels):
            counts = [n * 2**k for n in base]
            yield f"x{2**k} ({sum(counts)} el.)", chisel_rod(params, elements_per_section=counts)

    paper = "/".join(map(str, base))
    return rod_sequence_convergence(
        rods(), levels=levels, n_modes=n_modes, option="n_modes",
        notes=(f"level 0 is the paper's {sum(base)}-element rod ({paper} per section); its "
               "relative error against the extrapolated value is inside every 1D-vs-3D "
               "comparison made with it",),
    )


def rod_sequence_convergence(rods: Iterable[tuple[str, Rod]], *, levels: int, n_modes: int,
                             option: str, notes: tuple[str, ...]) -> ConvergenceResult:
    """The lowest ``n_modes`` of each (label, rod) of a refinement sequence, coarsest first,
    analysed by :func:`analyse` (``option`` names ``n_modes`` in the error of a rod too small).
    """
    freqs, dofs, hs, labels = [], [], [], []
    for k, (label, rod) in enumerate(rods):
        if n_modes > rod.n_dofs:
            raise ValueError(f"{option} must be <= {rod.n_dofs} (the coarsest rod), got {n_modes}")
        freqs.append(rod_modes(rod, n_modes).frequencies_hz)
        dofs.append(rod.n_dofs)
        hs.append(float(rod.lengths.max()))
        labels.append(label)
        log.info("level %d/%d: %d elements", k + 1, levels, len(rod.lengths),
                 extra={"progress": ("1D convergence", k + 1, levels)})
    return analyse(model="1d", level_labels=labels, dofs=dofs, h=hs,
                   frequencies_hz=np.array(freqs), theory_order=ORDER_1D, notes=notes)


def error_figure(results: Sequence[ConvergenceResult], *, title: str):
    """Log-log |f − f∞|/f∞ against DOFs, one line per (sweep, mode), with the theory slope.

    The theory line for DOFs ∝ h^{-d} (d = 1 for the rod, 3 for tets) has slope −p/d.
    Returns an unsaved matplotlib figure.
    """
    import chisel.studies.report.plots  # noqa: F401  (selects the Agg backend)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.8))
    for res in results:
        dim = 1.0 if res.model == "1d" else 3.0
        err = np.abs(res.relative_errors)
        for k in range(res.n_modes):
            keep = err[:, k] > 0.0
            ax.loglog(res.dofs[keep], err[keep, k], "o-", ms=4,
                      label=f"{res.model} mode {k + 1}")
        slope = -res.theory_order / dim
        x = res.dofs.astype(float)
        y0 = np.nanmax(err[0]) if np.any(err[0] > 0) else 1e-3
        ax.loglog(x, y0 * (x / x[0]) ** slope, "k--", lw=0.8,
                  label=f"{res.model}: theory DOFs^{slope:.2g}")
    ax.axhline(CONVERGED_REL, color="grey", lw=0.8, ls=":", label="0.1 %")
    ax.set_xlabel("degrees of freedom")
    ax.set_ylabel("|f − f∞| / f∞")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig
