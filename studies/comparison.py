"""The result types of the 1D-vs-3D comparison (:mod:`chisel.studies.compare`).

Frozen, keyword-only, numbers only (no meshes or solver objects), so a study step can keep
them; each has one ``to_dict`` (the JSON of ``chisel compare --json`` and ``results.json``).
Relative differences are ratios less one, f_a/f_b − 1 [-]; mode numbers are 1-based.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from chisel.damping import RayleighCoefficients, damped_modes
from chisel.studies.budget import BudgetRow
from chisel.studies.damping_law import DampingLaw, paper_law
from numpy.typing import NDArray


@dataclass(frozen=True, kw_only=True)
class Neighbour:
    """The computed 3D mode next to an axial one."""

    mode: int  #: 3D mode number
    f_hz: float  #: its frequency [Hz]
    kind: str  #: its kind (:data:`chisel.fem3d.classify.KINDS`)

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"mode": self.mode, "f_hz": self.f_hz, "kind": self.kind}


@dataclass(frozen=True, kw_only=True)
class AxialPair:
    """One axial mode: the paper's rod, the converged rod and the 3D solid."""

    mode: int  #: axial mode number
    f1d_hz: float  #: paper's 15-element rod [Hz]
    f1d_fine_hz: float  #: converged rod, nominal areas [Hz]
    f3d_hz: float  #: 3D (group) frequency [Hz]
    mac: float  #: MAC of the rod shape and the 3D averaged u_z [-]
    mode_index_3d: int  #: 3D mode representing it
    modes_3d: tuple[int, ...]  #: 3D modes sharing it (usually one)
    axial_energy_fraction: float  #: e_z summed over ``modes_3d`` [-]
    neighbours_3d: tuple[Neighbour | None, Neighbour | None]  #: 3D mode below / above

    @property
    def rel_diff(self) -> float:
        """f3D / f1D(paper's rod) − 1 [-]."""
        return self.f3d_hz / self.f1d_hz - 1

    @property
    def rel_diff_fine(self) -> float:
        """f3D / f1D(converged rod) − 1 [-]."""
        return self.f3d_hz / self.f1d_fine_hz - 1

    def to_dict(self) -> dict[str, Any]:
        """JSON form (one row of ``axial``)."""
        return {"mode": self.mode, "f1d_hz": self.f1d_hz, "f3d_hz": self.f3d_hz,
                "rel_diff": self.rel_diff, "f1d_fine_hz": self.f1d_fine_hz,
                "rel_diff_fine": self.rel_diff_fine, "mac": self.mac,
                "mode_index_3d": self.mode_index_3d, "modes_3d": list(self.modes_3d),
                "axial_energy_fraction": self.axial_energy_fraction,
                "neighbours_3d": [None if n is None else n.to_dict()
                                  for n in self.neighbours_3d]}


@dataclass(frozen=True, kw_only=True)
class AreaCase:
    """The converged rod with some sections' areas sliced on the CAD solid."""

    measured_sections: str  #: a section name, or "all"
    paper_assumption: str  #: what the paper assumed there
    f1d_hz: NDArray[np.float64]  #: its frequencies [Hz], (n,)


@dataclass(frozen=True, kw_only=True)
class AreaAssumptions:
    """How much of the converged-rod-vs-3D gap each of the paper's area assumptions explains."""

    f1d_nominal_fine_hz: NDArray[np.float64]  #: converged rod, nominal areas [Hz], (n,)
    f3d_hz: NDArray[np.float64]  #: 3D axial frequencies [Hz], (n,)
    cases: tuple[AreaCase, ...]  #: one per assumption, then "all"

    @property
    def gap_rel(self) -> NDArray[np.float64]:
        """(f3D − f1D,nominal) / f1D,nominal [-], (n,)."""
        return (self.f3d_hz - self.f1d_nominal_fine_hz) / self.f1d_nominal_fine_hz

    def rel_diff_vs_nominal(self, case: AreaCase) -> NDArray[np.float64]:
        """f1D,case / f1D,nominal − 1 [-], (n,)."""
        return case.f1d_hz / self.f1d_nominal_fine_hz - 1

    def share_of_gap(self, case: AreaCase) -> NDArray[np.float64]:
        """(f1D,case − f1D,nominal) / (f3D − f1D,nominal) [-], (n,)."""
        base = self.f1d_nominal_fine_hz
        return (case.f1d_hz - base) / (self.f3d_hz - base)

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        cases = [{"measured_sections": c.measured_sections,
                  "paper_assumption": c.paper_assumption, "f1d_hz": c.f1d_hz.tolist(),
                  "rel_diff_vs_nominal": self.rel_diff_vs_nominal(c).tolist(),
                  "share_of_gap": self.share_of_gap(c).tolist()} for c in self.cases]
        return {"f1d_nominal_fine_hz": self.f1d_nominal_fine_hz.tolist(),
                "f3d_hz": self.f3d_hz.tolist(), "gap_rel": self.gap_rel.tolist(),
                "cases": cases}


@dataclass(frozen=True, kw_only=True)
class DampingRow:
    """One axial mode under the Rayleigh law: ξ = α/2ω + βω/2, f* = f√(1 − ξ²)."""

    mode: int  #: axial mode number
    f1d_hz: float  #: paper's rod [Hz]
    xi_1d: float  #: its damping ratio [-]
    damped_f1d_hz: float  #: its damped frequency [Hz]
    f3d_hz: float  #: 3D [Hz]
    xi_3d: float  #: its damping ratio [-]
    xi_3d_projected: float  #: φᵀCφ / 2ω with the assembled C = αM + βK [-]
    damped_f3d_hz: float  #: its damped frequency [Hz]

    def to_dict(self) -> dict[str, Any]:
        """JSON form (one row of ``damping``)."""
        return {"mode": self.mode, "f1d_hz": self.f1d_hz, "xi_1d": self.xi_1d,
                "damped_f1d_hz": self.damped_f1d_hz, "f3d_hz": self.f3d_hz,
                "xi_3d": self.xi_3d, "xi_3d_projected": self.xi_3d_projected,
                "damped_f3d_hz": self.damped_f3d_hz}


@dataclass(frozen=True, kw_only=True)
class ModalDamping:
    """The Rayleigh law applied to the 1D and 3D axial modes."""

    coefficients: RayleighCoefficients  #: α [1/s], β [s]
    rows: tuple[DampingRow, ...]  #: one per axial mode

    @classmethod
    def of(cls, coefficients: RayleighCoefficients, *, f1d_hz: NDArray[np.float64],
           omega3d: NDArray[np.float64], xi_3d_projected: NDArray[np.float64]) -> ModalDamping:
        """The law at the rod's ``f1d_hz`` [Hz] and the 3D ``omega3d`` [rad/s], (n,) each."""
        d1 = damped_modes(coefficients, 2 * math.pi * f1d_hz)
        d3 = damped_modes(coefficients, omega3d)
        rows = tuple(DampingRow(
            mode=i + 1, f1d_hz=float(f1d_hz[i]), xi_1d=float(d1.damping_ratios[i]),
            damped_f1d_hz=float(d1.damped_frequencies_hz[i]),
            f3d_hz=float(omega3d[i] / (2 * math.pi)), xi_3d=float(d3.damping_ratios[i]),
            xi_3d_projected=float(xi_3d_projected[i]),
            damped_f3d_hz=float(d3.damped_frequencies_hz[i])) for i in range(len(omega3d)))
        return cls(coefficients=coefficients, rows=rows)


@dataclass(frozen=True, kw_only=True)
class MeshInfo:
    """The 3D discretisation of a solution."""

    nodes: int  #: mesh vertices
    tets: int  #: tetrahedra
    order: int  #: element order (1, 2)
    dofs: int  #: free DOFs
    h_mm: float | None  #: target mesh size [mm] (None: a given mesh)
    digest: str | None = None  #: :func:`chisel.geometry.refine.mesh_digest`, when kept

    def to_dict(self) -> dict[str, Any]:
        """JSON form (``digest`` only when set)."""
        out = {"nodes": self.nodes, "tets": self.tets, "order": self.order, "dofs": self.dofs,
               "h_mm": self.h_mm}
        return out if self.digest is None else {**out, "digest": self.digest}


@dataclass(frozen=True, kw_only=True)
class Comparison:
    """The 1D-vs-3D comparison of one chisel (see :mod:`chisel.studies.compare`)."""

    axial: tuple[AxialPair, ...]  #: one per axial mode
    mac_matrix: NDArray[np.float64]  #: MAC(1D i, 3D axial j), (n, n)
    area_assumptions: AreaAssumptions  #: the paper's area assumptions on the converged rod
    damping: ModalDamping  #: the Rayleigh law on both models
    damping_law: DampingLaw = field(default_factory=paper_law)  #: which law, from where
    mesh: MeshInfo  #: the 3D discretisation
    error_budget: tuple[BudgetRow, ...] = ()  #: simpler solids (empty: not run)
    modes_below_cutoff: int  #: eigenvalues below the cutoff by the inertia count
    cutoff_hz: float  #: frequency below which every mode was found [Hz]
    #: the area assumptions measured on the drawing solid's B-rep (None: a profile was given)
    area_measurement: Any = None

    @property
    def f1d_hz(self) -> NDArray[np.float64]:
        """Paper's rod [Hz], (n,)."""
        return np.array([a.f1d_hz for a in self.axial])

    @property
    def f3d_hz(self) -> NDArray[np.float64]:
        """3D axial frequencies [Hz], (n,)."""
        return np.array([a.f3d_hz for a in self.axial])

    def to_dict(self) -> dict[str, Any]:
        """The ``chisel compare --json`` object (and ``compare`` of ``results.json``)."""
        return {"axial": [a.to_dict() for a in self.axial],
                "mac_matrix": self.mac_matrix.tolist(),
                "area_assumptions": self.area_assumptions.to_dict(),
                "damping": [r.to_dict() for r in self.damping.rows],
                "damping_law": self.damping_law.to_dict(),
                "error_budget": [b.to_dict() for b in self.error_budget],
                "mesh": self.mesh.to_dict(),
                "modes_below_cutoff": self.modes_below_cutoff, "cutoff_hz": self.cutoff_hz,
                "area_measurement": None if self.area_measurement is None
                else self.area_measurement.to_dict()}
