r"""What a sweep tells: sensitivity indices with confidence intervals, and where the rod is good.

Sensitivity (SALib, in the unit cube of the design, 95 % bootstrap intervals):

* ``sobol`` design: Saltelli's estimators of the first-order and total Sobol indices
  S_i = V[E(Y|X_i)] / V(Y) and S_Ti = E[V(Y|X_~i)] / V(Y) (``SALib.analyze.sobol``); a base
  point whose d + 2 cases are not all ``ok`` is dropped whole;
* ``lhs`` design: the first-order Sobol index S_i by random-balance-design FAST on the same
  sample (``SALib.analyze.rbd_fast``; Tarantola et al. 2006), failed cases dropped;
* ``grid``: no indices (a grid is not a random sample); the plots and the map remain.

Outputs: every model's frequencies f15_hz_k, f1d_hz_k (and f_informed_hz_k with the informed
rod) and, when every case ran 3D, f3d_hz_k and the gaps gap15_rel_k = f_15/f_3D − 1,
gap1d_rel_k = f_conv/f_3D − 1 (and gap_informed_rel_k = f_informed/f_3D − 1).

"Good enough": a case is good for mode k when |f_rod/f_ref − 1| ≤ threshold, for the paper's
15-element rod and (when the sweep ran it) the informed rod, side by side; f_ref is the 3D
frequency where the cases ran 3D, else the informed rod's (for the paper's rod), else the
converged rod's.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from chisel.studies.sweep.case import CaseResult
from chisel.studies.sweep.design import Case, salib_problem, unit_coordinates
from chisel.studies.sweep.spec import Design, SweepSpec
from numpy.typing import NDArray

#: Fewest cases for RBD-FAST: it resolves the first M = 10 harmonics of the reordered output,
#: which needs well over 2M points.
MIN_RBD_CASES = 50


@dataclass(frozen=True, kw_only=True)
class Indices:
    """Sensitivity indices of one output over the swept parameters."""

    output: str  #: column name, e.g. ``f3d_hz_2``
    method: str  #: ``sobol`` (S1 and ST) or ``rbd_fast`` (S1 only)
    names: tuple[str, ...]  #: swept parameters
    first: tuple[float, ...]  #: first-order index S_i
    first_conf: tuple[float, ...]  #: its 95 % half-width
    total: tuple[float, ...] = ()  #: total index S_Ti (sobol only)
    total_conf: tuple[float, ...] = ()  #: its 95 % half-width
    cases: int  #: cases used

    def to_dict(self) -> dict[str, Any]:
        """JSON data: per parameter S1, S1_conf and (sobol) ST, ST_conf."""
        rows = []
        for i, name in enumerate(self.names):
            row = {"name": name, "S1": self.first[i], "S1_conf": self.first_conf[i]}
            if self.total:
                row |= {"ST": self.total[i], "ST_conf": self.total_conf[i]}
            rows.append(row)
        return {"output": self.output, "method": self.method, "cases": self.cases,
                "parameters": rows}


def column(results: Sequence[CaseResult], name: str, k: int) -> NDArray[np.float64]:
    """Mode ``k`` (0-based) of vector field ``name`` per case; NaN where missing or failed."""
    out = np.full(len(results), math.nan)
    for i, r in enumerate(results):
        vec = getattr(r, name)
        if r.status == "ok" and k < len(vec):
            out[i] = vec[k]
    return out


def outputs(spec: SweepSpec, results: Sequence[CaseResult]) -> list[tuple[str, int]]:
    """The (field, mode) pairs to analyse: 1D always, 3D fields if every ok case has them."""
    names = ["f15_hz", "f1d_hz"]
    ok = [r for r in results if r.status == "ok"]
    informed = bool(ok) and all(r.f_informed_hz for r in ok)
    if informed:
        names.append("f_informed_hz")
    if ok and all(r.f3d_hz for r in ok):
        names += ["f3d_hz", "gap15_rel", "gap1d_rel"] + (["gap_informed_rel"] if informed else [])
    return [(n, k) for n in names for k in range(spec.n_axial)]


def _sobol(spec: SweepSpec, y: NDArray[np.float64], name: str) -> Indices | None:
    from SALib.analyze import sobol

    d = len(spec.axes)
    groups = y.reshape(-1, d + 2)
    keep = groups[np.all(np.isfinite(groups), axis=1)]
    if len(keep) < 2 or np.ptp(keep) == 0:
        return None
    s = sobol.analyze(salib_problem(spec), keep.ravel(), calc_second_order=False,
                      seed=spec.seed)
    return Indices(output=name, method="sobol", names=spec.names, first=_t(s["S1"]),
                   first_conf=_t(s["S1_conf"]), total=_t(s["ST"]),
                   total_conf=_t(s["ST_conf"]), cases=int(keep.size))


def _rbd_fast(spec: SweepSpec, x: NDArray[np.float64], y: NDArray[np.float64],
              name: str) -> Indices | None:
    from SALib.analyze import rbd_fast

    keep = np.isfinite(y)
    if keep.sum() < MIN_RBD_CASES or np.ptp(y[keep]) == 0:
        return None
    s = rbd_fast.analyze(salib_problem(spec), x[keep], y[keep], seed=spec.seed)
    return Indices(output=name, method="rbd_fast", names=spec.names, first=_t(s["S1"]),
                   first_conf=_t(s["S1_conf"]), cases=int(keep.sum()))


def _t(values: Any) -> tuple[float, ...]:
    return tuple(float(v) for v in np.asarray(values, float))


def sensitivity(spec: SweepSpec, cases: Sequence[Case],
                results: Sequence[CaseResult]) -> list[Indices]:
    """Indices of every output of :func:`outputs` (empty for a grid)."""
    if spec.design is Design.GRID:
        return []
    x = unit_coordinates(spec, list(cases))
    found = [indices_of(spec, x, column(results, name, k), f"{name}_{k + 1}")
             for name, k in outputs(spec, results)]
    return [i for i in found if i is not None]


def indices_of(spec: SweepSpec, x: NDArray[np.float64], y: NDArray[np.float64],
               name: str) -> Indices | None:
    """Indices of output ``y`` (n_cases,) at unit points ``x`` (n_cases, d), NaN = failed.

    None for a grid, or when too few cases are left or ``y`` is constant.
    """
    if spec.design is Design.SOBOL:
        return _sobol(spec, y, name)
    if spec.design is Design.LHS:
        return _rbd_fast(spec, x, y, name)
    return None


#: The rods of the good-enough map: (column of :class:`CaseResult`, name in the summary)
MAP_RODS = (("f15_hz", "paper"), ("f_informed_hz", "informed"))


def map_rods(results: Sequence[CaseResult]) -> list[tuple[str, str]]:
    """The rods of :data:`MAP_RODS` some case has, and which have a reference."""
    out = [MAP_RODS[0]]
    three = any(r.f3d_hz for r in results if r.status == "ok")
    if three and any(r.f_informed_hz for r in results if r.status == "ok"):
        out.append(MAP_RODS[1])
    return out


def rod_error(results: Sequence[CaseResult], k: int, rod: str = "f15_hz"
              ) -> tuple[NDArray[np.float64], str]:
    """|f_rod/f_ref − 1| of mode ``k`` per case, and the reference: ``3d``, else (for the
    paper's rod) ``informed``, else ``converged``."""
    f = column(results, rod, k)
    for field_, name in (("f3d_hz", "3d"), ("f_informed_hz", "informed")):
        if field_ == rod:
            continue
        ref = column(results, field_, k)
        if np.isfinite(ref).any():
            return np.abs(f / ref - 1), name
    return np.abs(f / column(results, "f1d_hz", k) - 1), "converged"


def good_enough(spec: SweepSpec, results: Sequence[CaseResult]) -> list[dict[str, Any]]:
    """Per rod (:func:`map_rods`) and mode: the reference, cases compared, and the share
    within ``spec.threshold``."""
    rows = []
    for column_name, rod in map_rods(results):
        for k in range(spec.n_axial):
            err, ref = rod_error(results, k, column_name)
            valid = np.isfinite(err)
            rows.append({"rod": rod, "mode": k + 1, "reference": ref,
                         "cases": int(valid.sum()),
                         "good_share": float(np.mean(err[valid] <= spec.threshold))
                         if valid.any() else None,
                         "max_error": float(err[valid].max()) if valid.any() else None,
                         "min_error": float(err[valid].min()) if valid.any() else None})
    return rows
