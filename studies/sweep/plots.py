"""Figures of a sweep (Agg backend), each returned unsaved to the caller.

* :func:`frequency_figure`: every model's axial frequencies against each swept parameter;
* :func:`map_figure`: the 15-element rod's error |f_15/f_ref − 1| over two parameters, one
  panel per axial mode, with the ``threshold`` contour ("where the paper's rod is good
  enough"); the reference is 3D where the cases ran it, else the informed rod, else the
  converged rod. With the informed rod and 3D, a second row beside it: the informed rod's
  error against 3D, on the same colour scale.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from chisel.studies.sweep.analysis import column, map_rods, rod_error
from chisel.studies.sweep.case import CaseResult
from chisel.studies.sweep.spec import CATEGORICAL, SweepSpec
from matplotlib.figure import Figure

_MODELS = (("f15_hz", "15-element rod", "x"), ("f1d_hz", "converged rod", "."),
           ("f_informed_hz", "informed rod", "+"), ("f3d_hz", "3D", "s"))
_ROD_TITLES = {"paper": "paper's 15-element rod", "informed": "informed rod"}


def _values(results: Sequence[CaseResult], name: str) -> np.ndarray:
    """The swept value ``name`` per case (a categorical level as its position)."""
    raw = [r.values[name] for r in results]
    if name in CATEGORICAL:
        levels = list(CATEGORICAL[name])
        return np.array([levels.index(v) for v in raw], float)
    return np.asarray(raw, float)


def frequency_figure(spec: SweepSpec, results: Sequence[CaseResult]) -> Figure:
    """Axial frequencies [kHz] against each parameter, one panel per parameter."""
    n = len(spec.axes)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 4.0), squeeze=False, sharey=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, axis in zip(axes[0], spec.axes, strict=True):
        x = _values(results, axis.name)
        for field, label, marker in _MODELS:
            for k in range(spec.n_axial):
                y = column(results, field, k) / 1e3
                if np.isfinite(y).any():
                    ax.plot(x, y, marker, ms=4 if marker != "s" else 5, ls="none",
                            mfc="none" if marker == "s" else None,
                            color=colours[k % len(colours)],
                            label=f"{label}, mode {k + 1}" if ax is axes[0, 0] else None)
        if axis.name in CATEGORICAL:
            ax.set_xticks(range(len(CATEGORICAL[axis.name])), CATEGORICAL[axis.name],
                          rotation=20)
        ax.set_xlabel(axis.name)
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("axial frequency [kHz]")
    fig.legend(loc="lower center", ncol=min(4, 3 * spec.n_axial), fontsize=7, frameon=False)
    fig.suptitle("Axial frequencies across the sweep", fontsize=10)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    return fig


def map_figure(spec: SweepSpec, results: Sequence[CaseResult]) -> Figure | None:
    """The good-enough map over ``spec.map_axes``, a row per rod of
    :func:`~chisel.studies.sweep.analysis.map_rods` (None without two axes or enough cases)."""
    if spec.map_axes is None:
        return None
    xa, ya = spec.map_axes
    x, y = _values(results, xa), _values(results, ya)
    rods = map_rods(results)
    fig, axes = plt.subplots(len(rods), spec.n_axial, figsize=(3.6 * spec.n_axial,
                                                                3.6 * len(rods)),
                             squeeze=False, sharey=True)
    errors = {(r, k): rod_error(results, k, c) for c, r in rods for k in range(spec.n_axial)}
    top = [100 * np.nanmax(e) for e, _ in errors.values() if np.isfinite(e).any()]
    drawn = False
    for row, (_, rod) in enumerate(rods):
        for k, ax in enumerate(axes[row]):
            err, ref = errors[(rod, k)]
            drawn |= _panel(fig, ax, x, y, err, ref, rod, spec.threshold,
                            vmax=max(top) if top else None)
            ax.set_title(f"{_ROD_TITLES[rod]}, mode {k + 1}", fontsize=9)
            ax.set_xlabel(xa)
        axes[row, 0].set_ylabel(ya)
    fig.suptitle(f"Where each rod is within {100 * spec.threshold:g} %", fontsize=10)
    fig.tight_layout()
    if not drawn:
        plt.close(fig)
        return None
    return fig


def _panel(fig: Figure, ax: object, x: np.ndarray, y: np.ndarray, err: np.ndarray, ref: str,
           rod: str, threshold: float, *, vmax: float | None) -> bool:
    """One mode's map of ``err`` [-] on ``ax`` with the ``threshold`` contour; False (panel
    hidden) with too few cases."""
    ok = np.isfinite(err)
    if ok.sum() < 3 or np.ptp(x[ok]) == 0 or np.ptp(y[ok]) == 0:
        ax.set_visible(False)
        return False
    pct = 100 * err[ok]
    levels = np.linspace(0.0, vmax, 13) if vmax and vmax > 0 else 12
    filled = ax.tricontourf(x[ok], y[ok], pct, levels=levels, cmap="viridis", extend="max")
    label = "f15" if rod == "paper" else "f_informed"
    fig.colorbar(filled, ax=ax, label=f"|{label} / f_{ref} − 1| [%]", shrink=0.85)
    if pct.min() < 100 * threshold < pct.max():
        lines = ax.tricontour(x[ok], y[ok], pct, levels=[100 * threshold], colors="w",
                              linewidths=1.5)
        ax.clabel(lines, fmt=lambda v: f"{v:g} %", fontsize=8)
    ax.plot(x[ok], y[ok], "k.", ms=2)
    return True
