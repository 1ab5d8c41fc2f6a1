"""``--cad FILE.step``: a chisel read from STEP for ``geometry``, ``mesh``, ``modes``, ``compare``.

The solid comes from :func:`chisel.geometry.step.read_cad` (checked, in the chisel frame). Its
1D rod is built from the areas sliced on its B-rep (:func:`chisel.geometry.slicing.sliced_profile`,
:func:`chisel.fem1d.sliced.sliced_rod`), not from the tet mesh; its 3D mesh is pytetwild's,
cached under the file's digest. The material (E, ρ, ν) comes from the parameters (``--set``).
Its certified 3D frequencies (:func:`cad_certified`) come from graded curved gmsh meshes of the
same solid (:func:`chisel.geometry.graded_mesh.step_source`), cached the same way, their gaps
against its sliced rod.
"""

from __future__ import annotations

import argparse
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from chisel.fem1d import Rod
from chisel.geometry import ChiselParams
from chisel.geometry.slicing import SlicedProfile
from chisel.geometry.solids import DEFAULT_KIND
from chisel.geometry.step import AXES, CLAMP_ENDS, UNITS, CadSolid
from chisel.geometry.tetmesh import TetMesh
from numpy.typing import NDArray

log = logging.getLogger(__name__)


def add_cad_options(parser: argparse.ArgumentParser) -> None:
    """``--cad``, ``--cad-units``, ``--axis``, ``--clamp-end``."""
    parser.add_argument("--cad", type=Path, metavar="FILE.step",
                        help="use the solid of this STEP file instead of the parametric chisel")
    parser.add_argument("--cad-units", choices=UNITS, default=None,
                        help="length unit of a STEP file that names none (default mm)")
    parser.add_argument("--axis", choices=AXES, default="principal",
                        help="chisel axis of --cad (default: principal axis of least inertia)")
    parser.add_argument("--clamp-end", choices=CLAMP_ENDS, default="min",
                        help="clamp the end face of smaller (min, default) or larger area")


def read_cad_args(args: argparse.Namespace) -> CadSolid | None:
    """The solid named by ``--cad`` (checked), or None; frame options without it are an error."""
    from chisel.geometry.step import read_cad

    if args.cad is None:
        if args.cad_units or args.axis != "principal" or args.clamp_end != "min":
            raise ValueError("--cad-units, --axis and --clamp-end need --cad FILE.step")
        return None
    return read_cad(args.cad, units=args.cad_units, axis=args.axis, clamp_end=args.clamp_end)


def cad_gauge_z_mm(cad: CadSolid, params: ChiselParams) -> float:
    """z of the gauge on ``cad`` [mm] (clamp at 0): ``gauge_from_impact_mm`` below the impact
    face, or mid-length when it is 0; refused unless strictly inside the solid."""
    below = params.gauge_from_impact_mm
    length = cad.total_length_mm
    if not below:
        return length / 2.0
    if not below < length:
        raise ValueError(
            f"gauge_from_impact_mm must be in (0, {length:.6g}) mm for --cad {cad.path} (its "
            f"length along the axis; 0: mid-length), got {below:g}")
    return length - below


def check_cad_memory(cad: CadSolid, *, h_mm: float, bound_gb: float,
                     order: int | None = 2, option: str = "--h-mm") -> None:
    """Refuse meshing ``cad`` at ``h_mm`` (and a P``order`` solve; None: meshing only) above
    ``bound_gb``; the message names ``h_mm`` as ``option``.

    nodes ≈ k(h) · V / h³ with the B-rep volume V and the node densities k measured on the
    chisel (:data:`chisel.geometry.mesh.NODE_DENSITY`), as for the parametric solid.
    """
    from chisel.geometry.mesh import EDGES_PER_NODE, NODE_DENSITY, TETS_PER_NODE, MeshEstimate
    from chisel.studies.memory import check_estimate_memory

    hs, ks = zip(*NODE_DENSITY, strict=True)
    nodes = float(np.interp(h_mm, hs, ks)) * cad.volume_mm3 / h_mm**3
    est = MeshEstimate(h_mm=h_mm, volume_mm3=cad.volume_mm3, nodes=int(nodes),
                       edges=int(EDGES_PER_NODE * nodes), tets=int(TETS_PER_NODE * nodes))
    check_estimate_memory(est, order=order, bound_gb=bound_gb,
                          what=f"--cad {cad.path} at {option} {h_mm:g}")


@dataclass(frozen=True, kw_only=True)
class CadRod:
    """The rod of a STEP solid beside the solid itself."""

    cad: CadSolid  #: the solid
    sliced: SlicedProfile  #: its A(z)
    rod: Rod  #: fixed at the clamp end

    def to_dict(self, density: float) -> dict[str, Any]:
        """Solid, sections, and mass and length of the solid against the rod's."""
        from chisel.fem1d.sliced import rod_mass_kg

        return {"solid": self.cad.to_dict(), "profile": self.sliced.to_dict(),
                "elements": len(self.rod.lengths),
                "gauge_z_m": self.rod.length - float(self.rod.x[self.rod.gauge_node]),
                "mass_kg": {"cad": density * self.cad.volume_mm3 * 1e-9,
                            "rod": rod_mass_kg(self.rod)},
                "length_m": {"cad": self.cad.total_length_mm * 1e-3, "rod": self.rod.length}}


def cad_rod(cad: CadSolid, params: ChiselParams, element_length_mm: float = 1.0) -> CadRod:
    """Slice ``cad`` on its B-rep and build its rod (elements of at most ``element_length_mm``)."""
    from chisel.fem1d.sliced import sliced_rod
    from chisel.geometry.slicing import sliced_profile

    gauge_mm = cad_gauge_z_mm(cad, params)
    log.info("slicing %s", cad.path.name)
    sliced = sliced_profile(cad.shape, cad.total_length_mm)
    rod = sliced_rod(sliced, youngs_modulus=params.youngs_modulus_pa,
                     density=params.density_kg_m3, element_length=element_length_mm * 1e-3,
                     gauge=gauge_mm * 1e-3)
    return CadRod(cad=cad, sliced=sliced, rod=rod)


def mesh_cad(cad: CadSolid, params: ChiselParams, *, h_mm: float,
             cache_dir: str | Path | None = None) -> TetMesh:
    """The tagged pytetwild mesh of ``cad`` (cached by file digest and frame), its gauge at
    :func:`cad_gauge_z_mm`."""
    from chisel.geometry.cache import MeshCache, cache_key
    from chisel.geometry.mesh import check_request, mesh_shape, mesher_options

    check_request(h_mm=h_mm, kind=DEFAULT_KIND, mesher="pytetwild")
    gauge_mm = cad_gauge_z_mm(cad, params)
    cache = MeshCache(cache_dir)
    key = cache_key(params, kind=f"step:{cad.digest}", mesher="pytetwild",
                    options=mesher_options("pytetwild", h_mm))
    mesh = cache.load(key)
    if mesh is None:
        mesh = mesh_shape(cad.shape, cad, h_mm=h_mm, label=cad.path.name)
        cache.store(key, mesh)
    return TetMesh(points_mm=mesh.points_mm, tets=mesh.tets, tags=mesh.tags,
                   gauge_mm=np.array([0.0, 0.0, gauge_mm]), info=mesh.info)


def cad_rod_hz(cad: CadSolid, params: ChiselParams, n_axial: int) -> NDArray[np.float64]:
    """The first ``n_axial`` frequencies of ``cad``'s converged sliced rod [Hz]."""
    from chisel.fem1d import rod_modes

    return rod_modes(cad_rod(cad, params).rod, n_axial).frequencies_hz


def check_certify_memory(cad: CadSolid, options: Any) -> None:
    """Refuse certifying ``cad`` (``options``: a ``CertifyOptions``) when its first level, at
    ``h0_mm``, would already exceed ``max_memory_gb`` (:func:`check_cad_memory`); the later
    levels are stopped before they start by the DOFs of the levels done."""
    check_cad_memory(cad, h_mm=options.h0_mm, bound_gb=options.max_memory_gb,
                     option="--h0-mm")


def cad_certified(cad: CadSolid, params: ChiselParams, *, f1d_hz: NDArray[np.float64],
                  options: Any, cache_dir: str | Path | None = None) -> Any:
    """The certified 3D axial frequencies of ``cad`` (``options``: a ``CertifyOptions``) and
    their gaps to its sliced rod's ``f1d_hz`` (also the first level's cutoff estimates), as a
    :class:`~chisel.studies.convergence.certified.CertifiedComparison` without paper-rod gaps."""
    from chisel.geometry.graded_mesh import step_source
    from chisel.studies.convergence.certified import certified_comparison

    source = step_source(cad, params, gauge_z_mm=cad_gauge_z_mm(cad, params))
    return certified_comparison(params, f1d_converged_hz=f1d_hz, options=options,
                                cache_dir=cache_dir, source=source, estimates_hz=f1d_hz)


def cad_modes(cad: CadSolid, params: ChiselParams, options: Any) -> dict[str, Any]:
    """``chisel modes --cad`` (``options``: a ``studies.modes.ModesOptions``), as JSON data."""
    from chisel.fem1d import rod_modes

    if options.model == "1d":
        built = cad_rod(cad, params, options.element_length_mm)
        if options.n_axial > built.rod.n_dofs:
            raise ValueError(f"n_axial must be <= {built.rod.n_dofs}, got {options.n_axial}")
        f = rod_modes(built.rod, options.n_axial).frequencies_hz
        return {"model": "1d", "cad": built.to_dict(params.density_kg_m3),
                "modes": [{"mode": i + 1, "f_hz": float(x), "kind": "axial",
                           "axial_index": i + 1} for i, x in enumerate(f)]}
    from chisel.fem3d import Material, find_axial_modes
    from chisel.geometry.mesh import DEFAULT_H_MM
    from chisel.studies.compare import mesh_info
    from chisel.studies.modes import SolidModesResult

    h_mm = options.h_mm or DEFAULT_H_MM
    mesh = mesh_cad(cad, params, h_mm=h_mm)
    axial = find_axial_modes(mesh, Material.from_params(params), n_axial=options.n_axial,
                             order=options.order)
    result = SolidModesResult(axial=axial, mesh=mesh_info(axial, h_mm), source=str(cad.path),
                              tet_mesh=mesh)
    return result.to_dict() | {"cad": cad.to_dict()}


def cad_compare(cad: CadSolid, params: ChiselParams, *, h_mm: float | None,
                n_axial: int, certify: Any = None) -> dict[str, Any]:
    """``chisel compare --cad``: the sliced rod of the STEP solid against its 3D solid.

    No paper columns: the rod is this chisel's own (converged, areas from its B-rep), and the
    difference f_3D/f_1D − 1 is what the 1D model misses on it (3D effects only). With
    ``certify`` (a ``CertifyOptions``) the JSON has a ``certified`` block too
    (:func:`cad_certified`: ``gaps_paper_rod`` None, ``gaps_converged_rod`` against the
    sliced rod).
    """
    from chisel.fem1d import rod_modes
    from chisel.fem3d import Material, find_axial_modes
    from chisel.geometry.mesh import DEFAULT_H_MM
    from chisel.studies.compare import mesh_info

    built = cad_rod(cad, params)
    f1 = rod_modes(built.rod, n_axial).frequencies_hz
    h_mm = h_mm or DEFAULT_H_MM
    axial = find_axial_modes(mesh_cad(cad, params, h_mm=h_mm), Material.from_params(params),
                             n_axial=n_axial, estimates_hz=f1)
    f3 = axial.axial_frequencies_hz
    data = {"cad": built.to_dict(params.density_kg_m3),
            "mesh": mesh_info(axial, h_mm).to_dict(),
            "axial": [{"mode": i + 1, "f1d_hz": float(a), "f3d_hz": float(b),
                       "rel_diff": float(b / a - 1.0)} for i, (a, b) in enumerate(zip(
                           f1, f3, strict=True))]}
    if certify is not None:
        data["certified"] = cad_certified(cad, params, f1d_hz=f1, options=certify).to_dict()
    return data
