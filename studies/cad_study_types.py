"""The result types of ``chisel study --cad`` (:mod:`chisel.studies.cad_study`).

Frozen and keyword-only, numbers and strings only (no shape or solver objects beyond the
data-only rod and profile), so the study's step cache can keep them; each has one ``to_dict``
(``results.json``), and the report (:mod:`chisel.studies.report.markdown_cad`) reads the same objects.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from chisel.fem1d import Rod
from chisel.geometry.slicing import SlicedProfile
from chisel.geometry.step import CadSolid
from chisel.studies.comparison import MeshInfo, ModalDamping
from chisel.studies.convergence.nested import Convergence3DResult
from chisel.studies.convergence.richardson import ConvergenceResult
from chisel.studies.damping_law import DampingLaw
from chisel.studies.report.figures import Figures, RenderedModes
from chisel.studies.report.output import context
from chisel.studies.study import StudyMeta
from numpy.typing import NDArray

#: Steps of the default study not run on a STEP chisel, and why.
OMITTED = (
    ("the paper reproduced (Tables 1, 2, 4, eq. 5.3/5.4, Fig. 6)",
     "they are the paper's 15-element rod built from ChiselParams dimensions, which a STEP "
     "solid does not have; this chisel's rod is set beside Table 1 instead"),
    ("calibration", "it fits ChiselParams dimensions to Table 1; a STEP solid's dimensions are "
     "fixed by its file"),
    ("the area assumptions",
     "they compare the paper's nominal section areas with the sliced ones; this chisel's rod "
     "already has its sliced areas, so there is no assumption to measure"),
    ("the error budget on simpler solids",
     "the uniform and stepped cylinders are built from ChiselParams sections"),
    ("the 3D gauge records (Fig. 6 3D panel)",
     "the foil sits on the +y flat of the parametric hexagonal ram"),
    ("the 3D geometry (faceting) sweep",
     "it meshes the parametric solid at several base sizes; the full study's refinement "
     "sweep runs on this solid's own base mesh (--quick: the prism check)"),
)


@dataclass(frozen=True, kw_only=True)
class CadDescription:
    """A STEP chisel as read (:class:`~chisel.geometry.step.CadSolid` without its shape) [mm]."""

    file: str  #: the STEP file
    units: str  #: its length unit, or the one given
    units_from_file: bool  #: the file named its unit
    axis: str  #: axis option (principal, x, y, z)
    axis_direction: tuple[float, float, float]  #: the axis in the file's frame
    clamp_end: str  #: clamp end option (min, max)
    length_mm: float  #: clamp face to the far end [mm]
    volume_mm3: float  #: B-rep volume [mm^3]
    clamp_area_mm2: float  #: planar end face at the clamp [mm^2]
    impact_area_mm2: float  #: planar end face at the impact end [mm^2] (0: none)
    digest: str  #: SHA-256 of the file and the frame options

    @classmethod
    def of(cls, cad: CadSolid) -> CadDescription:
        """The description of ``cad``."""
        return cls(file=str(cad.path), units=cad.units, units_from_file=cad.units_from_file,
                   axis=cad.axis, axis_direction=cad.axis_direction, clamp_end=cad.clamp_end,
                   length_mm=cad.total_length_mm, volume_mm3=cad.volume_mm3,
                   clamp_area_mm2=cad.clamp_area_mm2, impact_area_mm2=cad.impact_area_mm2,
                   digest=cad.digest)


@dataclass(frozen=True, kw_only=True)
class SectionMM:
    """A section found on the sliced A(z), in the report's units [mm, mm^2]."""

    name: str  #: ``section1`` (at the clamp) upward
    z_bottom_mm: float  #: lower end [mm]
    z_top_mm: float  #: upper end [mm]
    constant: bool  #: the area is constant along it
    area_min_mm2: float  #: smallest sampled area [mm^2]
    area_max_mm2: float  #: largest sampled area [mm^2]
    mean_area_mm2: float  #: mean area [mm^2]


@dataclass(frozen=True, kw_only=True)
class BesidePaper:
    """One mode of this chisel's converged rod beside the paper's Table 1 (a design change)."""

    mode: int  #: axial mode number
    f1d_hz: float  #: this chisel's converged rod [Hz]
    paper_hz: float  #: the paper's Table 1 [Hz]

    @property
    def rel_diff(self) -> float:
        """f(this chisel) / f(paper) − 1 [-]."""
        return self.f1d_hz / self.paper_hz - 1.0

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return asdict(self) | {"rel_diff": self.rel_diff}


@dataclass(frozen=True, kw_only=True)
class CadProfile:
    """The solid's sliced A(z), its rod, and mass and length of both."""

    solid: CadDescription  #: the solid
    sliced: SlicedProfile  #: A(z) on the B-rep and the sections found on it
    rod: Rod  #: the converged rod (elements <= 1 mm), the gauge a node
    gauge_z_mm: float  #: gauge height above the clamp [mm]
    cad_mass_kg: float  #: ρ V of the B-rep [kg]
    rod_mass_kg: float  #: ρ Σ Ā l of the rod [kg]

    def sections_mm(self) -> tuple[SectionMM, ...]:
        """The sections found, in the units the report prints."""
        return tuple(SectionMM(name=x.name, z_bottom_mm=1e3 * x.z_bottom_m,
                               z_top_mm=1e3 * x.z_top_m, constant=x.constant,
                               area_min_mm2=1e6 * x.area_min_m2,
                               area_max_mm2=1e6 * x.area_max_m2,
                               mean_area_mm2=1e6 * x.mean_area_m2)
                     for x in self.sliced.sections)

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"solid": asdict(self.solid), "profile": self.sliced.to_dict(),
                "sections_mm": [asdict(x) for x in self.sections_mm()],
                "elements": len(self.rod.lengths), "gauge_z_mm": self.gauge_z_mm,
                "mass_kg": {"cad": self.cad_mass_kg, "rod": self.rod_mass_kg},
                "length_m": {"cad": self.solid.length_mm * 1e-3, "rod": self.rod.length}}


@dataclass(frozen=True, kw_only=True)
class CadAxialPair:
    """One axial mode: the converged sliced rod and the 3D solid."""

    mode: int  #: axial mode number
    f1d_coarse_hz: float  #: the coarsest rod of the 1D convergence [Hz]
    f1d_hz: float  #: the converged rod [Hz]
    f3d_hz: float  #: 3D (group) frequency [Hz]
    mac: float  #: MAC of the rod shape and the 3D averaged u_z [-]
    mode_index_3d: int  #: 3D mode representing it (1-based)
    axial_energy_fraction: float  #: e_z of its 3D modes [-]

    @property
    def rel_diff(self) -> float:
        """f3D / f1D(converged rod) − 1 [-]."""
        return self.f3d_hz / self.f1d_hz - 1

    def to_dict(self) -> dict[str, Any]:
        """JSON form (one row of ``axial``)."""
        return {"mode": self.mode, "f1d_coarse_hz": self.f1d_coarse_hz, "f1d_hz": self.f1d_hz,
                "f3d_hz": self.f3d_hz, "rel_diff": self.rel_diff, "mac": self.mac,
                "mode_index_3d": self.mode_index_3d,
                "axial_energy_fraction": self.axial_energy_fraction}


@dataclass(frozen=True, kw_only=True)
class CadComparison:
    """The converged sliced rod of a STEP chisel against its 3D solid."""

    axial: tuple[CadAxialPair, ...]  #: one per axial mode
    mac_matrix: NDArray[np.float64]  #: MAC(1D i, 3D axial j), (n, n)
    damping: ModalDamping  #: the Rayleigh law on both models
    damping_law: DampingLaw  #: which law, from where
    mesh: MeshInfo  #: the 3D discretisation
    modes_below_cutoff: int  #: eigenvalues below the cutoff by the inertia count
    cutoff_hz: float  #: frequency below which every mode was found [Hz]

    @property
    def f3d_hz(self) -> NDArray[np.float64]:
        """3D axial frequencies [Hz], (n,)."""
        return np.array([a.f3d_hz for a in self.axial])

    def to_dict(self) -> dict[str, Any]:
        """JSON form (``compare`` of ``results.json``)."""
        return {"axial": [a.to_dict() for a in self.axial],
                "mac_matrix": self.mac_matrix.tolist(),
                "damping": [r.to_dict() for r in self.damping.rows],
                "damping_law": self.damping_law.to_dict(), "mesh": self.mesh.to_dict(),
                "modes_below_cutoff": self.modes_below_cutoff, "cutoff_hz": self.cutoff_hz}


@dataclass(frozen=True, kw_only=True)
class CadStudyResult:
    """Everything ``chisel study --cad`` computed and wrote (results.json and the report)."""

    meta: StudyMeta  #: settings, material, timing, cache use
    solid: CadProfile  #: the chisel: its solid, A(z), rod
    convergence_1d: ConvergenceResult  #: the sliced rod refined
    compare: CadComparison  #: 1D vs 3D
    convergence_3d: Convergence3DResult  #: 3D refinement (the prism check with ``--quick``)
    renders: RenderedModes  #: the mode pictures written
    figures: Figures  #: the matplotlib figures written
    omitted: tuple[tuple[str, str], ...] = OMITTED  #: default-study steps not run, and why
    gauge_3d: tuple = ()  #: no 3D gauge records on a STEP chisel
    #: :class:`~chisel.studies.convergence.certified.CertifiedComparison` against the sliced rod (None with
    #: ``--quick``)
    certified: Any = None

    def beside_paper(self) -> tuple[BesidePaper, ...]:
        """This chisel's converged rod beside the paper's Table 1: a design change, no error."""
        from chisel.studies.paper import PAPER

        return tuple(BesidePaper(mode=a.mode, f1d_hz=a.f1d_hz, paper_hz=float(f))
                     for a, f in zip(self.compare.axial, PAPER["table1_hz"], strict=False))

    def to_dict(self) -> dict[str, Any]:
        """The ``results.json`` object, after the context block."""
        return context(self.meta.params, self.meta.options) | {
            "meta": self.meta.to_dict(), "cad": self.solid.to_dict(),
            "convergence_1d": self.convergence_1d.to_dict(), "compare": self.compare.to_dict(),
            "convergence_3d": self.convergence_3d.to_dict(), "renders": self.renders.to_dict(),
            "figures": self.figures.to_dict(),
            "beside_paper": [x.to_dict() for x in self.beside_paper()],
            "certified": None if self.certified is None else self.certified.to_dict(),
            "omitted": [{"step": s, "why": w} for s, w in self.omitted]}
