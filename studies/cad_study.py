"""The study of a chisel read from STEP (``chisel study --cad FILE.step``).

The same cross-check as the default study (:mod:`chisel.studies.study`), on that solid, each
step cached by :class:`chisel.studies.steps.StepCache` under the file's digest and frame
(:attr:`chisel.geometry.step.CadSolid.digest`), the material, the gauge and the options:

1. ``cad-rod``: A(z) sliced on the B-rep (:func:`chisel.geometry.slicing.sliced_profile`), the
   sections found on it, the converged rod (elements of at most 1 mm, the gauge a node), and
   the rod from :data:`COARSE_ELEMENT_MM` elements halved ``levels_1d − 1`` times (1D
   convergence, :func:`chisel.studies.convergence.richardson.analyse`);
2. ``cad-compare``: the 3D solid (P2) against the converged rod: axial frequencies, MAC of the
   rod shape with the cross-section-averaged 3D u_z, the damping law on both;
3. 3D convergence: nested refinement (P1, P2) of the solid's base mesh; with ``--quick`` the
   order check on a clamped square prism of the solid's length and mean area;
4. ``certify-3d`` (not with ``--quick``): the axial frequencies on graded curved gmsh meshes of
   the solid refined until every error bar is below the study's request
   (:func:`chisel.studies.cad_input.cad_certified`), and their gaps to the converged rod;
5. renders of the axial and first bending modes, A(z), the convergence plots and the gauge
   strain of the rod after an impact.

What the default study does and this one cannot (no :class:`~chisel.geometry.ChiselParams`
dimensions describe a STEP solid) is listed in
:data:`chisel.studies.cad_study_types.OMITTED`, and the report says why. The result types are
in :mod:`chisel.studies.cad_study_types`.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np
from chisel.fem1d import Rod
from chisel.geometry import ChiselParams
from chisel.geometry.slicing import SlicedProfile
from chisel.geometry.step import CadSolid
from chisel.studies.cad_study_types import (
    CadAxialPair,
    CadComparison,
    CadDescription,
    CadProfile,
    CadStudyResult,
)
from chisel.studies.convergence.nested import Convergence3DResult
from chisel.studies.convergence.richardson import ConvergenceResult
from chisel.studies.report.render import RenderSet
from chisel.studies.steps import MATERIAL_FIELDS, StepCache
from chisel.studies.study import StudyMeta, StudyOptions
from numpy.typing import NDArray

log = logging.getLogger(__name__)

COARSE_ELEMENT_MM = 16.0  #: element length of the coarsest rod of the 1D convergence [mm]
CODE = ("chisel.geometry", "chisel.fem1d", "chisel.fem3d", "chisel.damping",
        "chisel.studies.cad_input", "chisel.studies.cad_study", "chisel.studies.cad_study_types",
        "chisel.studies.compare",
        "chisel.studies.convergence.richardson", "chisel.studies.numerics", "chisel.studies.report.render",
        "chisel.studies.report.modeset", "chisel.studies.damping_law")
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
    from chisel.fem1d.sliced import sliced_rod
    from chisel.studies.convergence.richardson import rod_sequence_convergence

    def rods() -> Iterator[tuple[str, Rod]]:
        for k in range(levels):
            size = COARSE_ELEMENT_MM / 2**k
            rod = sliced_rod(sliced, youngs_modulus=params.youngs_modulus_pa,
                             density=params.density_kg_m3, element_length=size * 1e-3,
                             gauge=gauge_z_mm * 1e-3)
            yield f"{size:g} mm ({len(rod.lengths)} el.)", rod

    return rod_sequence_convergence(
        rods(), levels=levels, n_modes=n_modes, option="n_axial",
        notes=("elements of at most the stated length on every section found on the sliced "
               "profile (no element straddles an area jump)",))


def _compare(cad: CadSolid, profile: CadProfile, coarse_hz: NDArray, params: ChiselParams,
             options: StudyOptions) -> tuple[CadComparison, RenderSet]:
    from chisel.fem1d import rod_modes
    from chisel.fem3d import Material, find_axial_modes
    from chisel.geometry.refine import mesh_digest
    from chisel.studies.cad_input import mesh_cad
    from chisel.studies.compare import N_SLABS, mesh_info, modal_damping, rod_shapes_at
    from chisel.studies.damping_law import resolve_damping
    from chisel.studies.numerics import mac_matrix
    from chisel.studies.report.render import pick_modes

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
    from chisel.geometry.refine import mesh_digest
    from chisel.studies.cad_input import mesh_cad
    from chisel.studies.convergence.nested import check_memory, refinement_sweep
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


def _certified(cad: CadSolid, params: ChiselParams, options: StudyOptions, cache: StepCache,
               comparison: CadComparison, inputs: dict[str, Any]) -> Any:
    """The certified 3D frequencies of the solid and their gaps to its sliced rod
    (:func:`chisel.studies.cad_input.cad_certified`), cached as a step."""
    from chisel.studies.cad_input import cad_certified
    from chisel.studies.convergence.certified import CertifyOptions
    from chisel.studies.study import STUDY_RTOL

    o = CertifyOptions(rtol=STUDY_RTOL, n_axial=options.n_axial,
                       max_memory_gb=options.max_memory_gb or CertifyOptions().max_memory_gb)
    f1d = np.array([a.f1d_hz for a in comparison.axial])
    result, _ = cache.run(
        "certify-3d", lambda: cad_certified(cad, params, f1d_hz=f1d, options=o,
                                            cache_dir=options.mesh_cache),
        inputs={**inputs, "rtol": o.rtol, "n_axial": o.n_axial,
                "max_memory_gb": o.max_memory_gb, "f1d": f1d.tolist()},
        code=(*CODE, "chisel.studies.convergence.certified"))
    return result


def step_inputs(cad: CadSolid, params: ChiselParams, options: StudyOptions) -> dict[str, dict]:
    """What each step depends on: the file and frame, the material, the gauge, its options."""
    solid = {"cad": cad.digest, "gauge_from_impact_mm": params.gauge_from_impact_mm,
             "material": {k: getattr(params, k) for k in MATERIAL_FIELDS}}
    return {"cad-rod": {**solid, "levels": options.levels_1d, "n_axial": options.n_axial},
            "cad-compare": {**solid, "h_mm": options.h_mm, "n_axial": options.n_axial,
                            "n_bending": options.n_bending, "damping": asdict(options.damping)},
            "conv3d": solid, "certify-3d": solid}


def run_cad_study(cad: CadSolid, params: ChiselParams, options: StudyOptions, *,
                  cache: StepCache, out: Path) -> CadStudyResult:
    """Run every step on ``cad`` (cached) and write the renders and figures into ``out``."""
    from chisel.studies.report.figures import write_area_figure, write_cad_figures, write_renders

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
    certified = None if options.quick else _certified(cad, params, options, cache, comparison,
                                                      inputs["certify-3d"])
    pictures = write_renders(renders, out, gif=options.gif)
    figures = replace(write_cad_figures(profile.rod, comparison.damping_law, conv1d, conv3d, out),
                      area=write_area_figure(profile.sliced, out))
    meta = StudyMeta(options=options, params=params, seconds=time.perf_counter() - start,
                     steps_computed=tuple(cache.computed), steps_loaded=tuple(cache.loaded))
    return CadStudyResult(meta=meta, solid=profile, convergence_1d=conv1d, compare=comparison,
                          convergence_3d=conv3d, renders=pictures, figures=figures,
                          certified=certified)
