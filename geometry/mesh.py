"""Tetrahedral meshes of the solids: pytetwild (default) or gmsh, tagged, checked and cached.

:func:`mesh_solid` is the entry point. With pytetwild the solid is tessellated (duplicated
vertices merged), tetrahedralised in a temporary working directory, re-oriented to positive
volumes, and its boundary tagged geometrically afterwards (:mod:`chisel.geometry.tagging`):

* ``clamp``: the end face z = 0 and, when ``clamp_length_mm`` > 0, the boundary triangles whose
  centroid lies at z <= ``clamp_length_mm`` (the jaws' region up the tip);
* ``impact``: the face z = L (the shank top, grooves excluded);
* ``lateral``: every other boundary triangle.

pytetwild keeps the surface only within its envelope (``epsilon`` × bounding-box diagonal, about
0.23 mm for the chisel), so the boundary nodes within that distance of the planes z = 0 and
z = L are snapped onto them before tagging; the snap distance is recorded in ``info``.
gmsh (:mod:`chisel.geometry.gmsh_mesh`) meshes the STEP and keeps the CAD faces.

Every mesh is checked (:func:`check_mesh`): tets present and positive, a closed manifold
boundary, each tag non-empty, and a volume within :data:`VOLUME_BOUND_REL` of the CAD solid.
"""

from __future__ import annotations

import logging
import os
import tempfile
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from chisel.geometry.quality import MeshReport, mesh_report
from chisel.geometry.tagging import EndPlanes, orient_positive, snap_end_planes, tag_boundary
from chisel.geometry.tetmesh import TetMesh, boundary_faces, tet_volumes
from numpy.typing import NDArray

if TYPE_CHECKING:
    from chisel.geometry.source import SolidSource

log = logging.getLogger(__name__)

MESHERS = ("pytetwild", "gmsh")  #: available meshers
#: Default target element size [mm]: what a P2 modal analysis of the first four axial modes
#: needs (provisional, pending the 3D convergence benchmarks).
DEFAULT_H_MM = 3.0
#: A mesh whose volume differs from the CAD solid's by more than this is rejected: pytetwild's
#: envelope loses up to 1.8 % on a 10 mm cylinder (measured at h = 3 and 6 mm), so 3 % separates
#: that known bias from a broken mesh.
VOLUME_BOUND_REL = 0.03
TESSELLATION_TOL_MM = 0.01  #: chord tolerance of the surface handed to pytetwild [mm]
TESSELLATION_ANGLE_RAD = 0.1  #: angular tolerance of that tessellation [rad]
PYTETWILD_EPSILON = 1e-3  #: pytetwild envelope, relative to the bounding-box diagonal
#: pytetwild's output varies from run to run (its threads): about one mesh in 20-50 of the
#: chisel's solids came back with a non-manifold boundary edge, and a new run was sound. A mesh
#: that fails :func:`check_mesh` is remade, at most this many times in all.
PYTETWILD_ATTEMPTS = 3
_MERGE_DECIMALS = 6  #: tessellation vertices equal to 1e-6 mm are one vertex


class MeshError(ValueError):
    """A mesher returned a mesh that fails a check (no tets, inverted, volume, tags)."""


def check_request(*, h_mm: float, mesher: str) -> None:
    """Raise ``ValueError`` for a bad mesh request, before any CAD or meshing work."""
    if mesher not in MESHERS:
        raise ValueError(f"mesher must be one of {', '.join(MESHERS)}; got {mesher!r}")
    if isinstance(h_mm, bool) or not isinstance(h_mm, int | float) or not np.isfinite(h_mm) \
            or h_mm <= 0:
        raise ValueError(f"h_mm must be a finite number > 0 mm, got {h_mm!r}")


def mesher_options(mesher: str, h_mm: float) -> dict[str, Any]:
    """Every setting that changes the mesh of ``mesher`` (part of the cache key)."""
    if mesher == "gmsh":
        from chisel.geometry.gmsh_mesh import gmsh_options

        return gmsh_options(h_mm)
    return {"h_mm": float(h_mm), "epsilon": PYTETWILD_EPSILON,
            "tessellation_tol_mm": TESSELLATION_TOL_MM,
            "tessellation_angle_rad": TESSELLATION_ANGLE_RAD}


def mesh_solid(source: SolidSource, *, h_mm: float = DEFAULT_H_MM, mesher: str = "pytetwild",
               cache_dir: str | Path | None = None) -> TetMesh:
    """The tagged tet mesh of ``source`` at target size ``h_mm`` [mm], cached.

    Parameters
    ----------
    source : the solid (:mod:`chisel.geometry.source`)
    h_mm : target edge length [mm]
    mesher : one of :data:`MESHERS` (gmsh: parametric solids only)
    cache_dir : cache directory (default: ``$CHISEL_CACHE`` or the user cache dir)

    Returns
    -------
    TetMesh
        Coordinates in mm, tags ``clamp``, ``impact``, ``lateral``, ``gauge_mm`` on the axis.
    """
    from chisel.geometry.cache import MeshCache, cache_key

    check_request(h_mm=h_mm, mesher=mesher)
    if mesher == "gmsh" and source.is_step:
        raise ValueError("--cad meshes with --mesher pytetwild at a size h (gmsh sizes curved "
                         "faces from the parametric shank; the graded gmsh path takes any "
                         "solid: --rtol)")
    cache = MeshCache(cache_dir)
    key = cache_key(source.params, kind=source.mesh_kind, mesher=mesher,
                    options=mesher_options(mesher, h_mm))
    mesh = cache.load(key)
    if mesh is None:
        with cache.building(key):  # another process building it: wait, then load
            mesh = cache.load(key) if cache.path(key).exists() else None
            if mesh is None:
                mesh = build_mesh(source, h_mm=h_mm, mesher=mesher)
                cache.store(key, mesh)
    return replace(mesh, gauge_mm=np.array(source.gauge_mm))


def build_mesh(source: SolidSource, *, h_mm: float, mesher: str) -> TetMesh:
    """Mesh ``source`` with ``mesher`` now (no cache), checked by :func:`check_mesh`."""
    check_request(h_mm=h_mm, mesher=mesher)
    if mesher == "gmsh":
        from chisel.geometry.gmsh_mesh import gmsh_tets

        return mesh_shape(source.shape, source.ends, h_mm=h_mm, label=source.label,
                          tets=lambda shape: gmsh_tets(shape, source.params, h_mm=h_mm))
    return mesh_shape(source.shape, source.ends, h_mm=h_mm, label=source.label)


def mesh_shape(shape: Any, ends: EndPlanes, *, h_mm: float, label: str,
               tets: Callable[[Any], tuple] | None = None) -> TetMesh:
    """Mesh ``shape`` (chisel frame, mm) with ``tets`` (default pytetwild), tagged and checked.

    ``ends`` gives the end planes and clamp height for the tags (a ``ChiselParams`` or a solid
    read from STEP); ``label`` names the solid in ``info`` and in messages.
    """
    mesher = "pytetwild" if tets is None else "gmsh"
    attempts = PYTETWILD_ATTEMPTS if tets is None else 1
    for attempt in range(1, attempts):
        try:
            return _checked_mesh(shape, ends, h_mm=h_mm, label=label, mesher=mesher, tets=tets)
        except MeshError as error:
            log.warning("%s; meshing again (attempt %d of %d)", error, attempt + 1, attempts)
    return _checked_mesh(shape, ends, h_mm=h_mm, label=label, mesher=mesher, tets=tets)


def _checked_mesh(shape: Any, ends: EndPlanes, *, h_mm: float, label: str, mesher: str,
                  tets: Callable[[Any], tuple] | None) -> TetMesh:
    """One run of the mesher on ``shape``, tagged and checked by :func:`check_mesh`."""
    log.info("meshing %s with %s at h = %g mm", label, mesher, h_mm)
    start = time.perf_counter()
    if tets is None:
        points, cells, tags, info = _pytetwild_tets(shape, ends, h_mm=h_mm)
    else:
        points, cells, tags, info = tets(shape)
    info.update(mesher=mesher, kind=label, h_mm=float(h_mm),
                seconds=time.perf_counter() - start, options=mesher_options(mesher, h_mm))
    info.setdefault("cad_volume_mm3", shape.Volume())  # gmsh records the solid it meshed
    mesh = TetMesh(points_mm=points, tets=cells, tags=tags, gauge_mm=np.full(3, np.nan),
                   info=info)
    check_mesh(mesh, cad_volume_mm3=info["cad_volume_mm3"])
    log.info("%s: %d nodes, %d tets in %.1f s", mesher, mesh.n_points, mesh.n_tets,
             info["seconds"])
    return mesh


def surface_triangles(shape: Any) -> tuple[NDArray[np.float64], NDArray[np.int32]]:
    """A watertight triangulation of ``shape`` [mm]: (vertices (n, 3), triangles (m, 3)).

    ``Shape.tessellate`` repeats the vertices of shared edges face by face; they are merged.
    """
    vertices, triangles = shape.tessellate(TESSELLATION_TOL_MM, TESSELLATION_ANGLE_RAD)
    v = np.array([x.toTuple() for x in vertices], float)
    unique, inverse = np.unique(np.round(v, _MERGE_DECIMALS), axis=0, return_inverse=True)
    faces = inverse.ravel()[np.asarray(triangles, np.int64)]
    keep = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & \
        (faces[:, 2] != faces[:, 0])
    return unique, faces[keep].astype(np.int32)


def _pytetwild_tets(shape: Any, p: EndPlanes, *, h_mm: float) -> tuple:
    """pytetwild on the tessellation, in a temporary cwd; oriented, snapped, tagged."""
    import pytetwild

    vertices, faces = surface_triangles(shape)
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="chisel-tetwild-") as tmp:
        os.chdir(tmp)  # pytetwild writes __tracked_surface.stl into the cwd
        try:
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", message=".*_connectivity_array.*")
                points, tets = pytetwild.tetrahedralize(
                    vertices, faces, edge_length_abs=float(h_mm), epsilon=PYTETWILD_EPSILON)
        finally:
            os.chdir(cwd)
    if len(tets) == 0:
        raise MeshError(f"pytetwild returned no tets at h_mm = {h_mm}")
    tets = orient_positive(points, np.asarray(tets, np.int64))
    envelope = PYTETWILD_EPSILON * float(np.linalg.norm(np.ptp(vertices, axis=0)))
    points, snapped = snap_end_planes(points, tets, p, tol_mm=envelope)
    info = {"snap_tol_mm": envelope, "snapped_nodes": snapped["nodes"],
            "max_snap_mm": snapped["max_mm"], "surface_triangles": len(faces)}
    return points, tets, tag_boundary(points, tets, p), info


def check_mesh(mesh: TetMesh, *, cad_volume_mm3: float,
               mesh_volume_mm3: float | None = None) -> None:
    """Raise :class:`MeshError` unless ``mesh`` is fit to solve on.

    Checks: every tet positive, every boundary edge shared by exactly two boundary triangles,
    tags ``clamp`` and ``impact`` non-empty, volume within :data:`VOLUME_BOUND_REL`
    (``mesh_volume_mm3`` if given, e.g. of curved elements; else of the straight tets).
    """
    name = f"{mesh.info.get('mesher', 'mesh')} (h = {mesh.info.get('h_mm')} mm)"
    volumes = tet_volumes(mesh.points_mm, mesh.tets)
    if np.any(volumes <= 0.0):
        raise MeshError(f"{name}: {int(np.sum(volumes <= 0))} inverted or flat tets")
    edges = np.sort(boundary_faces(mesh.tets)[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    if np.any(counts != 2):
        raise MeshError(f"{name}: boundary not a closed manifold "
                        f"({int(np.sum(counts != 2))} edges not shared by two triangles)")
    for tag in ("clamp", "impact"):
        if len(mesh.tags.get(tag, ())) == 0:
            raise MeshError(f"{name}: tag {tag!r} is empty")
    total = volumes.sum() if mesh_volume_mm3 is None else mesh_volume_mm3
    rel = total / cad_volume_mm3 - 1.0
    if abs(rel) > VOLUME_BOUND_REL:
        raise MeshError(f"{name}: volume {total:.6g} mm^3 is {100 * rel:+.2f} % off the "
                        f"CAD solid's {cad_volume_mm3:.6g} mm^3 (bound "
                        f"{100 * VOLUME_BOUND_REL:g} %)")


#: Vertices per (volume / h^3) of pytetwild meshes of the default chisel, measured at
#: h = 6, 4, 3, 2.5 mm (886, 1695, 3341, 5280 nodes on 35517 mm^3; the coarse meshes are
#: dominated by the slender tip's surface). Below 2.5 mm the last value is kept: the ratio
#: falls toward the bulk value as h shrinks, so the estimate errs high.
NODE_DENSITY = ((2.5, 2.32), (3.0, 2.54), (4.0, 3.05), (6.0, 5.39))
EDGES_PER_NODE = 5.9  #: edges / vertices of those meshes (5.1 at 6 mm to 5.9 at 2.5 mm)
TETS_PER_NODE = 4.5  #: tets / vertices of those meshes (3.4 at 6 mm to 4.4 at 2.5 mm)


@dataclass(frozen=True, kw_only=True)
class MeshEstimate:
    """Size of a mesh before it is made, from the solid's volume and ``h_mm``."""

    h_mm: float  #: target element size [mm]
    volume_mm3: float  #: the solid's exact volume [mm^3]
    nodes: int  #: estimated vertices
    edges: int  #: estimated edges
    tets: int  #: estimated tetrahedra

    def dofs(self, order: int) -> int:
        """Vector P1 (3 per vertex) or P2 (3 per vertex and per edge) DOFs."""
        return 3 * (self.nodes + self.edges) if order == 2 else 3 * self.nodes


#: Free P2 DOFs per (volume / h^3) of the graded curved levels of the drawing chisel, measured
#: at h = 6/√2^k mm (24471, 44769, 97350, 228k DOFs on 35517 mm^3); the fillets and the thin
#: blade keep a fixed share, so the ratio falls with h. Other solids differ (the stepped
#: cylinder's graded circles: 1.1–2.4× these), which the check after meshing catches.
GRADED_P2_DENSITY = ((6.0 / 2**1.5, 61.3), (3.0, 74.0), (6.0 / 2**0.5, 96.3), (6.0, 148.8))


def estimate_graded_dofs(source: SolidSource, *, h_mm: float) -> int:
    """Free P2 DOFs of the graded curved mesh of ``source`` at ``h_mm``, unmeshed:
    k(h) · V / h³, k from :data:`GRADED_P2_DENSITY` (linear between the measured sizes,
    constant outside)."""
    check_request(h_mm=h_mm, mesher="gmsh")
    hs, ks = zip(*GRADED_P2_DENSITY, strict=True)
    return int(float(np.interp(h_mm, hs, ks)) * source.volume_mm3 / h_mm**3)


def estimate_mesh(source: SolidSource, *, h_mm: float) -> MeshEstimate:
    """Vertices, edges and tets of the pytetwild mesh of ``source`` at ``h_mm``, unmeshed.

    nodes ≈ k(h) · V / h³, k from :data:`NODE_DENSITY` (linear between the measured sizes,
    constant outside), V the source's volume (:attr:`SolidSource.volume_mm3`: no CAD work).
    """
    check_request(h_mm=h_mm, mesher="pytetwild")
    volume = source.volume_mm3
    hs, ks = zip(*NODE_DENSITY, strict=True)
    nodes = float(np.interp(h_mm, hs, ks)) * volume / h_mm**3
    return MeshEstimate(h_mm=float(h_mm), volume_mm3=volume, nodes=int(nodes),
                        edges=int(EDGES_PER_NODE * nodes), tets=int(TETS_PER_NODE * nodes))


__all__ = ["DEFAULT_H_MM", "MESHERS", "MeshError", "MeshEstimate", "MeshReport", "build_mesh",
           "check_mesh", "check_request", "estimate_graded_dofs", "estimate_mesh", "mesh_report",
           "mesh_shape", "mesh_solid", "surface_triangles"]
