r"""The error budget: the 3D model against the exact rod on solids of growing complexity.

For the uniform cylinder, the stepped cylinder and the chisel, each of the first n axial modes
is solved with the converged rod of the solid's exact A(z) (the cylinders' nominal laws are
exact; the chisel's is its sliced one) and with the 3D model, through the chisel's own 3D path
(certified graded levels at the budget's request, or one graded level), and

.. math::

    \delta_k = f_{3D,k} / f_{1D,k} - 1, \qquad \Delta_k = \delta_k - \delta_k^\text{simpler}

is what each added feature contributes. On the uniform cylinder the Rayleigh–Love lateral
inertia (:func:`chisel.fem1d.rayleigh_love_hz`, k = (2n−1)π/2L, r_p² = r²/2) predicts part of
δ; the rest is the clamp, which also stops the lateral (Poisson) motion of the clamped face,
and the mesh.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from chisel.fem1d import rayleigh_love_hz, rod_modes
from chisel.fem1d.rods import nominal_rod, source_sliced_rod
from chisel.geometry import MM, ChiselParams, si
from chisel.geometry.source import SolidSource, parametric_source
from chisel.studies.convergence.certified import CertifyOptions
from numpy.typing import NDArray

log = logging.getLogger(__name__)

CYLINDERS = ("uniform_cylinder", "stepped_cylinder")  #: the simpler solids, simplest first


@dataclass(frozen=True, kw_only=True)
class BudgetRow:
    """One solid of the budget: converged 1D and 3D frequencies of its first n axial modes."""

    solid: str  #: a cylinder kind, or the chisel's label
    f1d_hz: NDArray[np.float64]  #: converged rod of the exact A(z) [Hz], (n,)
    f3d_hz: NDArray[np.float64]  #: 3D axial frequencies [Hz], (n,)
    f3d_error_hz: NDArray[np.float64] | None  #: their certified error bounds [Hz] (None: none)
    increment: NDArray[np.float64]  #: rel_diff less the simpler solid's [-], (n,)
    rayleigh_love_rel: NDArray[np.float64] | None = None  #: f_RL/f − 1, uniform cylinder [-]

    @property
    def rel_diff(self) -> NDArray[np.float64]:
        """f3D/f1D − 1 [-], (n,)."""
        return self.f3d_hz / self.f1d_hz - 1

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"solid": self.solid, "f1d_hz": self.f1d_hz.tolist(),
                "f3d_hz": self.f3d_hz.tolist(),
                "f3d_error_hz": None if self.f3d_error_hz is None else self.f3d_error_hz.tolist(),
                "rel_diff": self.rel_diff.tolist(), "increment": self.increment.tolist(),
                "rayleigh_love_rel": None if self.rayleigh_love_rel is None
                else self.rayleigh_love_rel.tolist()}


def rayleigh_love_rel(p: ChiselParams, n: int) -> NDArray[np.float64]:
    """f_RL/f − 1 of the first ``n`` clamped–free modes of the uniform shank cylinder [-]."""
    r = si(p).shank_diameter / 2
    k = (2 * np.arange(1, n + 1) - 1) * math.pi / (2 * p.total_length_mm * MM)
    return np.array([rayleigh_love_hz(1.0, wavenumber=ki, polar_gyration_radius=r / math.sqrt(2),
                                      poisson_ratio=p.poisson_ratio) - 1 for ki in k])


def _cylinder_3d(source: SolidSource, n: int, estimates: NDArray[np.float64], *,
                 certify: CertifyOptions | None, h_mm: float | None,
                 cache_dir: str | Path | None
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """(3D axial frequencies [Hz], their error bounds or None) of a budget solid: certified
    with ``certify``, or one level of ``h_mm`` if it is None."""
    from chisel.studies.convergence.certified import certify_frequencies, single_level

    log.info("error budget: 3D %s", source.label)
    options = replace(certify or CertifyOptions(), n_axial=n)
    if certify is None:
        level = single_level(source, h_mm=h_mm, options=options, estimates_hz=estimates,
                             cache_dir=cache_dir)
        return level.axial.axial_frequencies_hz, None
    certified = certify_frequencies(source, options=options, estimates_hz=estimates,
                                    cache_dir=cache_dir)
    return certified.frequencies_hz, certified.errors_hz


def error_budget(source: SolidSource, f3d_hz: NDArray[np.float64], *,
                 f3d_error_hz: NDArray[np.float64] | None = None,
                 certify: CertifyOptions | None, h_mm: float | None = None,
                 cache_dir: str | Path | None = None) -> tuple[BudgetRow, ...]:
    """3D against the exact rod on the uniform cylinder, the stepped cylinder and ``source``.

    ``f3d_hz`` (and ``f3d_error_hz``) are the chisel's 3D axial values, already solved; the
    two cylinders are certified with ``certify`` or, if it is None, solved on one graded level
    of ``h_mm``.
    """
    p, n = source.params, len(f3d_hz)
    rows, previous = [], np.zeros(n)
    for kind in (*CYLINDERS, source.kind):
        if kind == source.kind:
            f1 = rod_modes(source_sliced_rod(source), n).frequencies_hz
            f3, e3 = np.asarray(f3d_hz, float), f3d_error_hz
        else:
            f1 = rod_modes(nominal_rod(p, kind), n).frequencies_hz
            f3, e3 = _cylinder_3d(parametric_source(p, kind), n, f1, certify=certify,
                                  h_mm=h_mm, cache_dir=cache_dir)
        rel = f3 / f1 - 1
        rows.append(BudgetRow(solid=kind, f1d_hz=f1, f3d_hz=f3, f3d_error_hz=e3,
                              increment=rel - previous,
                              rayleigh_love_rel=rayleigh_love_rel(p, n)
                              if kind == "uniform_cylinder" else None))
        previous = rel
    return tuple(rows)
