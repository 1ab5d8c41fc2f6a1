"""The result types of the 1D-vs-3D comparison (:func:`chisel.studies.compare.compare`).

Frozen, keyword-only, numbers and names only (no meshes or solver objects), so a study step can
keep them; each has one ``to_dict`` (the JSON of ``chisel compare --json`` and of
``results.json``). The schema is the same for every source: what a source cannot give is
``None`` (``null``) and the reason is the source's ``limits``, in one place. Relative
differences are ratios less one, f_a/f_b − 1 [-]; mode numbers are 1-based.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np
from chisel.damping import RayleighCoefficients, damped_modes
from chisel.fem1d.rod import Rod
from chisel.geometry.slicing import SlicedProfile
from chisel.geometry.source import SourceDescription
from chisel.studies.areas import AreaMeasurement
from chisel.studies.budget import BudgetRow
from chisel.studies.convergence.certified import CertifiedFrequencies
from chisel.studies.damping_law import DampingLaw
from chisel.studies.informed import InformedDesign
from numpy.typing import NDArray


class RodName(StrEnum):
    """The 1D rods set beside the 3D solid."""

    PAPER = "paper"  #: the paper's 15-element rod, nominal areas
    NOMINAL = "nominal"  #: converged rod (elements <= 1 mm), nominal areas
    SLICED = "sliced"  #: converged rod, areas sliced on the solid's B-rep
    #: the sliced rod with lateral inertia and the regions' static compliances
    #: (:mod:`chisel.studies.informed`)
    INFORMED = "informed"


@dataclass(frozen=True, kw_only=True)
class RodSummary:
    """One rod: its discretisation, mass and first axial frequencies."""

    elements: int  #: elements
    mass_kg: float  #: ρ Σ Ā_e l_e [kg]
    frequencies_hz: NDArray[np.float64]  #: first n axial frequencies [Hz], (n,)

    @classmethod
    def of(cls, name: RodName, rod: Rod | None, n: int) -> RodSummary | None:
        """The summary of ``rod`` (the rod ``name``) with its first ``n`` modes solved (None:
        no rod); ``ValueError`` if the rod has fewer DOFs."""
        from chisel.fem1d import rod_modes
        from chisel.fem1d.sliced import rod_mass_kg

        if rod is None:
            return None
        if n > rod.n_dofs:
            raise ValueError(f"n_axial must be <= {rod.n_dofs} for the {name} rod of "
                             f"{len(rod.lengths)} elements, got {n}")
        return cls(elements=len(rod.lengths), mass_kg=rod_mass_kg(rod),
                   frequencies_hz=rod_modes(rod, n).frequencies_hz)

    @classmethod
    def of_informed(cls, design: InformedDesign | None) -> RodSummary | None:
        """The summary of an informed rod already solved (None: none)."""
        from chisel.fem1d.sliced import rod_mass_kg

        if design is None:
            return None
        return cls(elements=len(design.rod.lengths), mass_kg=rod_mass_kg(design.rod),
                   frequencies_hz=design.informed_hz)

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"elements": self.elements, "mass_kg": self.mass_kg,
                "frequencies_hz": self.frequencies_hz.tolist()}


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
class AxialRow:
    """One axial mode: each rod beside the 3D solid."""

    mode: int  #: axial mode number
    f3d_hz: float  #: 3D (group) frequency [Hz]: the certified value, else one level's
    f3d_error_hz: float | None  #: its certified error bound ε [Hz] (None: not certified)
    rods_hz: dict[RodName, float | None]  #: each rod's frequency [Hz] (None: not defined)
    mac: float  #: MAC of the sliced rod's shape and the 3D averaged u_z [-]
    mode_index_3d: int  #: 3D mode representing it
    modes_3d: tuple[int, ...]  #: 3D modes sharing it (usually one)
    axial_energy_fraction: float  #: e_z summed over ``modes_3d`` [-]
    neighbours_3d: tuple[Neighbour | None, Neighbour | None]  #: 3D mode below / above

    def gap(self, rod: RodName) -> float | None:
        """f_3D / f_rod − 1 [-] (None where the rod is not defined)."""
        f = self.rods_hz[rod]
        return None if f is None else self.f3d_hz / f - 1.0

    def gap_error(self, rod: RodName) -> float | None:
        """ε / f_rod [-], the bound on the gap's error (None: no error bar or no rod)."""
        f = self.rods_hz[rod]
        return None if f is None or self.f3d_error_hz is None else self.f3d_error_hz / f

    def sign_resolved(self, rod: RodName) -> bool | None:
        """Whether the whole interval gap ± gap_error lies on one side of zero."""
        gap, error = self.gap(rod), self.gap_error(rod)
        return None if gap is None or error is None else abs(gap) > error

    def to_dict(self) -> dict[str, Any]:
        """JSON form (one row of ``axial``)."""
        rods = {str(r): {"f_hz": self.rods_hz[r], "gap": self.gap(r),
                         "gap_error": self.gap_error(r), "sign_resolved": self.sign_resolved(r)}
                for r in RodName}
        return {"mode": self.mode, "f3d_hz": self.f3d_hz, "f3d_error_hz": self.f3d_error_hz,
                "rods": rods, "mac": self.mac, "mode_index_3d": self.mode_index_3d,
                "modes_3d": list(self.modes_3d),
                "axial_energy_fraction": self.axial_energy_fraction,
                "neighbours_3d": [None if n is None else n.to_dict()
                                  for n in self.neighbours_3d]}


@dataclass(frozen=True, kw_only=True)
class DampingRow:
    """One axial mode under the Rayleigh law: ξ = α/2ω + βω/2, f* = f√(1 − ξ²)."""

    mode: int  #: axial mode number
    f1d_hz: float  #: the sliced rod [Hz]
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

    law: DampingLaw  #: α [1/s], β [s], and where they come from
    rows: tuple[DampingRow, ...]  #: one per axial mode

    @classmethod
    def of(cls, law: DampingLaw, *, f1d_hz: NDArray[np.float64], omega3d: NDArray[np.float64],
           xi_3d_projected: NDArray[np.float64]) -> ModalDamping:
        """The law at the rod's ``f1d_hz`` [Hz] and the 3D ``omega3d`` [rad/s], (n,) each."""
        coefficients: RayleighCoefficients = law.coefficients
        d1 = damped_modes(coefficients, 2 * math.pi * f1d_hz)
        d3 = damped_modes(coefficients, omega3d)
        rows = tuple(DampingRow(
            mode=i + 1, f1d_hz=float(f1d_hz[i]), xi_1d=float(d1.damping_ratios[i]),
            damped_f1d_hz=float(d1.damped_frequencies_hz[i]),
            f3d_hz=float(omega3d[i] / (2 * math.pi)), xi_3d=float(d3.damping_ratios[i]),
            xi_3d_projected=float(xi_3d_projected[i]),
            damped_f3d_hz=float(d3.damped_frequencies_hz[i])) for i in range(len(omega3d)))
        return cls(law=law, rows=rows)

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"law": self.law.to_dict(), "rows": [r.to_dict() for r in self.rows]}


@dataclass(frozen=True, kw_only=True)
class MeshInfo:
    """The 3D discretisation of a solution."""

    nodes: int  #: mesh vertices
    tets: int  #: tetrahedra
    order: int  #: element order (1, 2)
    dofs: int  #: free DOFs
    h_mm: float | None  #: target mesh size [mm] (None: a given mesh)

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"nodes": self.nodes, "tets": self.tets, "order": self.order, "dofs": self.dofs,
                "h_mm": self.h_mm}


#: The term of a gap split that is what the informed rod leaves to 3D (3D / informed − 1).
REMAINDER = "remainder"


@dataclass(frozen=True, kw_only=True)
class GapTerm:
    """One step from a rod toward the 3D solid: f_after / f_before − 1 per mode."""

    #: ``discretisation``, ``areas``, then with the informed rod ``lateral inertia``, each
    #: region's name (``clamp end``, ``junction@173.5mm``...), ``clamp`` and ``remainder``;
    #: without it ``3d``
    name: str
    what: str  #: the step in words
    rel: NDArray[np.float64]  #: f_after / f_before − 1 [-], (n,)

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"name": self.name, "what": self.what, "rel": self.rel.tolist()}


@dataclass(frozen=True, kw_only=True)
class Comparison:
    """The 1D rods of one solid beside its 3D solid (see :mod:`chisel.studies.compare`)."""

    source: SourceDescription  #: the solid and what it cannot answer
    profile: SlicedProfile  #: A(z) sliced on the solid and the sections found on it
    cad_mass_kg: float  #: ρ V of the B-rep [kg]
    rods: dict[RodName, RodSummary | None]  #: the rods (None: not defined for the source)
    axial: tuple[AxialRow, ...]  #: one per axial mode
    mac_matrix: NDArray[np.float64]  #: MAC(sliced rod i, 3D axial j), (n, n)
    mesh: MeshInfo  #: the 3D discretisation the modes come from (the finest level)
    modes_below_cutoff: int  #: eigenvalues below the cutoff by the inertia count
    cutoff_hz: float  #: frequency below which every mode was found [Hz]
    damping: ModalDamping  #: the Rayleigh law on the sliced rod and the 3D modes
    certified: CertifiedFrequencies | None  #: the 3D levels and error bars (None: one level)
    areas: AreaMeasurement | None  #: the paper's area assumptions measured (parametric)
    error_budget: tuple[BudgetRow, ...] | None  #: the simpler solids (None: not run)
    #: the informed rod's terms and regions (None: not asked for)
    informed: InformedDesign | None = None

    @property
    def f3d_hz(self) -> NDArray[np.float64]:
        """3D axial frequencies [Hz], (n,)."""
        return np.array([a.f3d_hz for a in self.axial])

    def rod_hz(self, rod: RodName) -> NDArray[np.float64] | None:
        """A rod's axial frequencies [Hz], (n,) (None: not defined for the source)."""
        summary = self.rods[rod]
        return None if summary is None else summary.frequencies_hz

    def worst(self, rod: RodName) -> AxialRow | None:
        """The axial mode where ``rod`` is farthest from 3D (None: no such rod)."""
        if self.rods[rod] is None:
            return None
        return max(self.axial, key=lambda a: abs(a.gap(rod)))

    @property
    def split_start(self) -> RodName | None:
        """The rod :meth:`gap_split` starts from: the paper's, else (no paper rod) the sliced
        rod if the informed rod is there to split its gap; None: no split."""
        if self.rods[RodName.PAPER] is not None and self.rods[RodName.NOMINAL] is not None:
            return RodName.PAPER
        return RodName.SLICED if self.informed is not None else None

    def gap_split(self) -> tuple[GapTerm, ...] | None:
        """The gap of :attr:`split_start` to 3D, 1 + g = Π (1 + t), step by step: the paper's
        discretisation (paper → nominal rod), its area assumptions (nominal → sliced rod),
        then, with the informed rod, each of its terms (lateral inertia, each region with a
        sliding bottom, the clamp) and what remains (informed rod → 3D); without it one term,
        what a rod cannot see (sliced rod → 3D). None: no paper and no informed rod."""
        start = self.split_start
        if start is None:
            return None
        sliced = self.rod_hz(RodName.SLICED)
        terms = []
        if start is RodName.PAPER:
            paper, nominal = self.rod_hz(RodName.PAPER), self.rod_hz(RodName.NOMINAL)
            terms += [GapTerm(name="discretisation", what="the paper's 15 elements refined to "
                              "1 mm", rel=nominal / paper - 1.0),
                      GapTerm(name="areas", what="the nominal areas replaced by the sliced ones",
                              rel=sliced / nominal - 1.0)]
        if self.informed is None:
            return (*terms, GapTerm(name="3d", what="what a rod cannot see (lateral inertia, "
                                    "the clamp, the stress flow round the steps)",
                                    rel=self.f3d_hz / sliced - 1.0))
        steps = self.informed.terms
        terms += [GapTerm(name=t.name, what=t.what, rel=t.frequencies_hz / p.frequencies_hz - 1)
                  for p, t in itertools.pairwise(steps)]
        return (*terms, GapTerm(name=REMAINDER, what="what the informed rod leaves to 3D",
                                rel=self.f3d_hz / self.informed.informed_hz - 1.0))

    def to_dict(self) -> dict[str, Any]:
        """The ``chisel compare --json`` object (and ``compare`` of ``results.json``)."""
        split = self.gap_split()
        return {"source": self.source.to_dict(), "profile": self.profile.to_dict(),
                "cad_mass_kg": self.cad_mass_kg,
                "rods": {str(k): None if v is None else v.to_dict()
                         for k, v in self.rods.items()},
                "axial": [a.to_dict() for a in self.axial],
                "mac_matrix": self.mac_matrix.tolist(), "mesh": self.mesh.to_dict(),
                "modes_below_cutoff": self.modes_below_cutoff, "cutoff_hz": self.cutoff_hz,
                "damping": self.damping.to_dict(),
                "certified": None if self.certified is None else self.certified.to_dict(),
                "areas": None if self.areas is None else self.areas.to_dict(),
                "error_budget": None if self.error_budget is None
                else [b.to_dict() for b in self.error_budget],
                "gap_split": None if split is None else [g.to_dict() for g in split],
                "gap_split_from": None if self.split_start is None else str(self.split_start),
                "informed": None if self.informed is None else self.informed.to_dict()}
