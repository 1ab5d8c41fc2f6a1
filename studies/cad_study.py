"""The study of a chisel read from STEP (``chisel study --cad FILE.step``).

The same cross-check as the default study (:mod:`chisel.studies.study`), on that solid, each
step cached by :class:`chisel.studies.steps.StepCache` under the file's digest and frame
(:attr:`chisel.geometry.step.CadSolid.digest`), the material, the gauge and the options:

1. ``cad-rod``: A(z) sliced on the B-rep (:func:`chisel.geometry.slicing.sliced_profile`), the
   sections found on it, the converged rod (elements of at most 1 mm, the gauge a node), and
   the rod from :data:`COARSE_ELEMENT_MM` elements halved ``levels_1d − 1`` times (1D
   convergence, :func:`chisel.studies.convergence.analyse`);
2. ``cad-compare``: the 3D solid (P2) against the converged rod: axial frequencies, MAC of the
   rod shape with the cross-section-averaged 3D u_z, the damping law on both;
3. 3D convergence: nested refinement (P1, P2) of the solid's base mesh; with ``--quick`` the
   order check on a clamped square prism of the solid's length and mean area;
4. renders of the axial and first bending modes, A(z), the convergence plots and the gauge
   strain of the rod after an impact.

What the default study does and this one cannot (no :class:`~chisel.geometry.ChiselParams`
dimensions describe a STEP solid) is listed in :data:`OMITTED`, and the report says why.
"""

from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from chisel.fem1d import Rod
from chisel.geometry import ChiselParams
from chisel.geometry.slicing import SlicedProfile
from chisel.geometry.step import CadSolid
from chisel.studies.compare_types import MeshInfo, ModalDamping
from chisel.studies.convergence import ConvergenceResult
from chisel.studies.convergence3d import Convergence3DResult
from chisel.studies.damping_law import DampingLaw
from chisel.studies.output import context
from chisel.studies.pictures import Figures, RenderedModes
from chisel.studies.render import RenderSet
from chisel.studies.steps import MATERIAL_FIELDS, StepCache
from chisel.studies.study import StudyMeta, StudyOptions
from numpy.typing import NDArray

log = logging.getLogger(__name__)

COARSE_ELEMENT_MM = 16.0  #: element length of the coarsest rod of the 1D convergence [mm]
CODE = ("chisel.geometry", "chisel.fem1d", "chisel.fem3d", "chisel.damping",
        "chisel.studies.cad_input", "chisel.studies.cad_study", "chisel.studies.compare",
        "chisel.studies.convergence", "chisel.studies.mac", "chisel.studies.render",
        "chisel.studies.modeset", "chisel.studies.damping_law")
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
class CadProfile:
    """The solid's sliced A(z), its rod, and mass and length of both."""

    solid: CadDescription  #: the solid
    sliced: SlicedProfile  #: A(z) on the B-rep and the sections found on it
    rod: Rod  #: the converged rod (elements <= 1 mm), the gauge a node
    gauge_z_mm: float  #: gauge height above the clamp [mm]
    cad_mass_kg: float  #: ρ V of the B-rep [kg]
    rod_mass_kg: float  #: ρ Σ Ā l of the rod [kg]

    def sections_mm(self) -> list[dict[str, Any]]:
        """The sections found, in the units the report prints: z [mm], areas [mm^2]."""
        return [{"name": x.name, "z_bottom_mm": 1e3 * x.z_bottom_m, "z_top_mm": 1e3 * x.z_top_m,
                 "constant": x.constant, "area_min_mm2": 1e6 * x.area_min_m2,
                 "area_max_mm2": 1e6 * x.area_max_m2, "mean_area_mm2": 1e6 * x.mean_area_m2}
                for x in self.sliced.sections]

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"solid": asdict(self.solid), "profile": self.sliced.to_dict(),
                "sections_mm": self.sections_mm(),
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

    def beside_paper(self) -> list[dict[str, Any]]:
        """This chisel's converged rod beside the paper's Table 1: a design change, no error."""
        from chisel.studies.paper import PAPER

        return [{"mode": a.mode, "f1d_hz": a.f1d_hz, "paper_hz": float(f),
                 "rel_diff": a.f1d_hz / f - 1.0}
                for a, f in zip(self.compare.axial, PAPER["table1_hz"], strict=False)]

    def to_dict(self) -> dict[str, Any]:
        """The ``results.json`` object, after the context block."""
        return context(self.meta.params, self.meta.options) | {
            "meta": self.meta.to_dict(), "cad": self.solid.to_dict(),
            "convergence_1d": self.convergence_1d.to_dict(), "compare": self.compare.to_dict(),
            "convergence_3d": self.convergence_3d.to_dict(), "renders": self.renders.to_dict(),
            "figures": self.figures.to_dict(), "beside_paper": self.beside_paper(),
            "omitted": [{"step": s, "why": w} for s, w in self.omitted]}


def cad_profile(cad: CadSolid, params: ChiselParams) -> CadProfile:
    """Slice ``cad`` and build its converged rod."""
    from chisel.fem1d.sliced import rod_mass_kg
    from chisel.studies.cad_input import cad_gauge_z_mm, cad_rod

    built = cad_rod(cad, params)
    return CadProfile(solid=CadDescription.of(cad), sliced=built.sliced, rod=built.rod,
                      gauge_z_mm=cad_gauge_z_mm(cad, params),
                      cad_mass_kg=params.density_kg_m3 * cad.volume_mm3 * 1e-9,
                      rod_mass_kg=rod_mass_kg(built.rod))


def rod_convergence(sliced: SlicedProfile, params: ChiselParams, *, gauge_z_mm: float,
                    levels: int, n_modes: int) -> ConvergenceResult:
    """The sliced rod with elements of :data:`COARSE_ELEMENT_MM` / 2^k, k = 0 … levels−1."""
    from chisel.fem1d import rod_modes
    from chisel.fem1d.sliced import sliced_rod
    from chisel.studies.convergence import ORDER_1D, analyse

    freqs, dofs, hs, labels = [], [], [], []
    for k in range(levels):
        size = COARSE_ELEMENT_MM / 2**k
        rod = sliced_rod(sliced, youngs_modulus=params.youngs_modulus_pa,
                         density=params.density_kg_m3, element_length=size * 1e-3,
                         gauge=gauge_z_mm * 1e-3)
        if n_modes > rod.n_dofs:
            raise ValueError(f"n_axial must be <= {rod.n_dofs} (the coarsest rod), got {n_modes}")
        freqs.append(rod_modes(rod, n_modes).frequencies_hz)
        dofs.append(rod.n_dofs)
        hs.append(float(rod.lengths.max()))
        labels.append(f"{size:g} mm ({len(rod.lengths)} el.)")
        log.info("level %d/%d: %d elements", k + 1, levels, len(rod.lengths),
                 extra={"progress": ("1D convergence", k + 1, levels)})
    return analyse(model="1d", level_labels=labels, dofs=dofs, h=hs,
                   frequencies_hz=np.array(freqs), theory_order=ORDER_1D,
                   notes=("elements of at most the stated length on every section found on "
                          "the sliced profile (no element straddles an area jump)",))


def _compare(cad: CadSolid, profile: CadProfile, coarse_hz: NDArray, params: ChiselParams,
             options: StudyOptions) -> tuple[CadComparison, RenderSet]:
    from chisel.fem1d import rod_modes
    from chisel.fem3d import Material, find_axial_modes
    from chisel.studies.cad_input import mesh_cad
    from chisel.studies.compare import N_SLABS, mesh_info, modal_damping, rod_shapes_at
    from chisel.studies.damping_law import resolve_damping
    from chisel.studies.mac import mac_matrix
    from chisel.studies.refine import mesh_digest
    from chisel.studies.render import pick_modes

    r1 = rod_modes(profile.rod, options.n_axial)
    log.info("meshing %s at h = %g mm", cad.path.name, options.h_mm,
             extra={"progress": ("1D vs 3D", 0, 2)})
    mesh = mesh_cad(cad, params, h_mm=options.h_mm, cache_dir=options.mesh_cache)
    log.info("3D modes and the comparison", extra={"progress": ("1D vs 3D", 1, 2)})
    ax = find_axial_modes(mesh, Material.from_params(params), n_axial=options.n_axial,
                          estimates_hz=r1.frequencies_hz)
    profiles = ax.modes.axial_profiles(N_SLABS)
    macs = mac_matrix(rod_shapes_at(profile.rod, r1.shapes, profiles.z),
                      profiles.values[:, list(ax.axial)])
    law = resolve_damping(options.damping, lambda: tuple(r1.omega[:2]))
    f3 = ax.axial_frequencies_hz
    pairs = tuple(CadAxialPair(
        mode=i + 1, f1d_coarse_hz=float(coarse_hz[i]), f1d_hz=float(r1.frequencies_hz[i]),
        f3d_hz=float(f3[i]), mac=float(macs[i, i]), mode_index_3d=ax.axial[i] + 1,
        axial_energy_fraction=float(ax.axial_energy_fraction[list(ax.groups[i])].sum()))
        for i in range(len(f3)))
    comparison = CadComparison(
        axial=pairs, mac_matrix=macs, damping=modal_damping(law.coefficients, r1.frequencies_hz,
                                                            ax),
        damping_law=law, mesh=replace(mesh_info(ax, options.h_mm), digest=mesh_digest(mesh)),
        modes_below_cutoff=ax.count_below_cutoff, cutoff_hz=ax.cutoff_hz)
    log.info("comparison done", extra={"progress": ("1D vs 3D", 2, 2)})
    return comparison, pick_modes(mesh, ax, n_axial=options.n_axial,
                                  n_bending=options.n_bending)


def _converge_3d(cad: CadSolid, params: ChiselParams, options: StudyOptions, cache: StepCache,
                 inputs: dict[str, Any]) -> Convergence3DResult:
    """The prism check (``--quick``) or the nested refinement of the solid's base mesh."""
    from chisel.fem3d.forms import Material
    from chisel.studies.cad_input import mesh_cad
    from chisel.studies.convergence3d import check_memory, refinement_sweep
    from chisel.studies.refine import mesh_digest
    from chisel.studies.study import prism_check

    material = Material.from_params(params)
    if options.quick:
        side = float(np.sqrt(cad.volume_mm3 / cad.total_length_mm))
        return prism_check(side_mm=side, length_mm=cad.total_length_mm, material=material,
                           options=options, cache=cache)
    base = mesh_cad(cad, params, h_mm=options.conv_h_mm, cache_dir=options.mesh_cache)
    levels = {1: options.conv_levels + 1, 2: options.conv_levels}
    for order, n in levels.items():  # fail before any solve if the bound is too tight
        check_memory(base, order=order, levels=n, max_memory_gb=options.max_memory_gb)
    step = {**inputs, "h_mm": options.conv_h_mm, "base_mesh": mesh_digest(base)}
    sweeps: list[ConvergenceResult] = []
    for order, n in levels.items():  # P1 first: its observed order extrapolates P2's
        sweeps.append(refinement_sweep(
            base, material, order=order, levels=n, n_axial=options.n_axial,
            max_memory_gb=options.max_memory_gb, cache=cache, inputs=step,
            assumed_rate=sweeps[0].observed_order if sweeps else None))
    return Convergence3DResult(solid=f"STEP solid {cad.path.name}", sweeps=tuple(sweeps))


def step_inputs(cad: CadSolid, params: ChiselParams, options: StudyOptions) -> dict[str, dict]:
    """What each step depends on: the file and frame, the material, the gauge, its options."""
    solid = {"cad": cad.digest, "gauge_from_impact_mm": params.gauge_from_impact_mm,
             "material": {k: getattr(params, k) for k in MATERIAL_FIELDS}}
    return {"cad-rod": {**solid, "levels": options.levels_1d, "n_axial": options.n_axial},
            "cad-compare": {**solid, "h_mm": options.h_mm, "n_axial": options.n_axial,
                            "n_bending": options.n_bending, "damping": asdict(options.damping)},
            "conv3d": solid}


def run_cad_study(cad: CadSolid, params: ChiselParams, options: StudyOptions, *,
                  cache: StepCache, out: Path) -> CadStudyResult:
    """Run every step on ``cad`` (cached) and write the renders and figures into ``out``."""
    from chisel.studies.pictures import write_area_figure, write_cad_figures, write_renders

    start = time.perf_counter()
    inputs = step_inputs(cad, params, options)

    def rod_step() -> tuple[CadProfile, ConvergenceResult]:
        profile = cad_profile(cad, params)
        return profile, rod_convergence(profile.sliced, params, gauge_z_mm=profile.gauge_z_mm,
                                        levels=options.levels_1d, n_modes=options.n_axial)

    (profile, conv1d), _ = cache.run("cad-rod", rod_step, inputs=inputs["cad-rod"], code=CODE)
    (comparison, renders), _ = cache.run(
        "cad-compare", lambda: _compare(cad, profile, conv1d.frequencies_hz[0], params, options),
        inputs=inputs["cad-compare"], code=CODE)
    conv3d = _converge_3d(cad, params, options, cache, inputs["conv3d"])
    pictures = write_renders(renders, out, gif=options.gif)
    figures = replace(write_cad_figures(profile.rod, comparison.damping_law, conv1d, conv3d, out),
                      area=write_area_figure(profile.sliced, out))
    meta = StudyMeta(options=options, params=params, seconds=time.perf_counter() - start,
                     steps_computed=tuple(cache.computed), steps_loaded=tuple(cache.loaded))
    return CadStudyResult(meta=meta, solid=profile, convergence_1d=conv1d, compare=comparison,
                          convergence_3d=conv3d, renders=pictures, figures=figures)
