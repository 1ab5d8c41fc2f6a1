r"""The cases of a sweep: design points in the parameter space, from :class:`.SweepSpec`.

* ``grid``: every combination of the listed values (``itertools.product``, first axis slowest);
* ``lhs``: ``scipy.stats.qmc.LatinHypercube(d, seed)`` with ``samples`` points;
* ``sobol``: Saltelli's scheme for first-order and total Sobol indices: a scrambled Sobol'
  sequence ``scipy.stats.qmc.Sobol(2d, seed)`` of N = ``samples`` points gives two N × d matrices
  A and B, and each base point j contributes d + 2 cases in SALib's order

  .. math:: A_j,\; A_B^{(1)}{}_j,\; \dots,\; A_B^{(d)}{}_j,\; B_j,

  where :math:`A_B^{(i)}` is A with its column i taken from B (N (d + 2) cases in all).

A unit coordinate u maps to a range as low + u (high − low) and to one of n categorical
levels as level ⌊u n⌋. Numbers are JSON-exact floats, so a case's values are its identity.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from chisel.geometry import ChiselParams
from chisel.studies.sweep.spec import Axis, Design, SweepSpec
from numpy.typing import NDArray


@dataclass(frozen=True, kw_only=True)
class Case:
    """One design point: its index in the design and the swept values."""

    index: int  #: position in the design (0-based)
    values: Mapping[str, Any]  #: swept parameter -> value (float, or a kind name)


def base_dict(base: ChiselParams) -> dict[str, float]:
    """Every field of the base chisel, as JSON data."""
    return {f.name: getattr(base, f.name) for f in fields(base)}


def unit_points(spec: SweepSpec) -> NDArray[np.float64]:
    """The design in the unit cube, (n_cases, d); not defined for ``grid``."""
    from scipy.stats import qmc

    d = len(spec.axes)
    if spec.design is Design.LHS:
        return qmc.LatinHypercube(d=d, seed=spec.seed).random(spec.samples)
    both = qmc.Sobol(d=2 * d, scramble=True, seed=spec.seed).random(spec.samples)
    a, b = both[:, :d], both[:, d:]
    rows = []
    for j in range(spec.samples):
        rows.append(a[j])
        for i in range(d):
            ab = a[j].copy()
            ab[i] = b[j, i]
            rows.append(ab)
        rows.append(b[j])
    return np.array(rows)


def _scaled(axis: Axis, u: float) -> Any:
    """The value of ``axis`` at unit coordinate ``u``."""
    if axis.is_range:
        return float(axis.low + u * (axis.high - axis.low))
    return axis.values[min(int(u * len(axis.values)), len(axis.values) - 1)]


def design_cases(spec: SweepSpec) -> list[Case]:
    """Every case of ``spec``, in design order."""
    if spec.design is Design.GRID:
        combos = itertools.product(*(a.values for a in spec.axes))
        return [Case(index=i, values=dict(zip(spec.names, c, strict=True)))
                for i, c in enumerate(combos)]
    return [Case(index=i, values={a.name: _scaled(a, u) for a, u in zip(spec.axes, row,
                                                                         strict=True)})
            for i, row in enumerate(unit_points(spec))]


def salib_problem(spec: SweepSpec) -> dict[str, Any]:
    """The SALib problem of ``spec``: names and unit bounds (cases are analysed in unit space)."""
    return {"num_vars": len(spec.axes), "names": list(spec.names),
            "bounds": [[0.0, 1.0]] * len(spec.axes)}


def unit_coordinates(spec: SweepSpec, cases: list[Case]) -> NDArray[np.float64]:
    """Each case's position in the unit cube (levels at their bins' centres), (n, d)."""
    out = np.empty((len(cases), len(spec.axes)))
    for j, axis in enumerate(spec.axes):
        v = [c.values[axis.name] for c in cases]
        if axis.is_range:
            out[:, j] = (np.asarray(v, float) - axis.low) / (axis.high - axis.low)
        else:
            out[:, j] = [(axis.values.index(x) + 0.5) / len(axis.values) for x in v]
    return out
