"""The second, independent mesher: gmsh on the STEP of the solid, CAD faces kept.

The STEP (mm; ``Geometry.OCCTargetUnit`` set to MM so gmsh does not rescale) is meshed with
tets of target size ``h_mm``. Curved edges and faces are refined by curvature so that a
full circle gets ``CURVATURE_ELEMENTS_PER_H × 2πR / h`` elements (at least
:data:`MIN_CIRCLE_ELEMENTS`): the count is tied to h, so faceting error falls with h instead of
freezing at a fixed count. The clamp faces (the end face, and the faces below
``clamp_length_mm``) and the impact face are physical groups found by their bounding boxes;
every other boundary face is ``lateral``.

Optionally (``sized``) gmsh size fields replace the curvature sizing and
(:class:`~chisel.geometry.graded_mesh.Grading`) grade the mesh toward the singular edges,
and ``order=2`` makes second-order tets whose mid-edge nodes lie on the CAD curves and
surfaces (``gmsh.model.mesh.setOrder(2)``). gmsh runs on one thread (``General.NumThreads``
= ``Mesh.MaxNumThreads*`` = 1), which makes its output a function of its input: reruns give
bit-identical nodes (tested).

gmsh is imported inside the functions.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from chisel.geometry.params import ChiselParams
from numpy.typing import NDArray

if TYPE_CHECKING:
    from chisel.geometry.graded_mesh import Grading
    from chisel.geometry.tagging import EndPlanes

#: Elements per target size h along a curved edge (2: circles get twice the axial density,
#: which keeps the faceting area loss of the 10 mm shank near 0.5 % at h = 3 mm).
CURVATURE_ELEMENTS_PER_H = 2.0
MIN_CIRCLE_ELEMENTS = 16  #: fewest elements on a full circle, whatever h
#: No element below this × h (gmsh's ``Mesh.MeshSizeMin``), uniform or graded: curvature
#: sizing on the drawing's blade corners (radii down to ~0.02 mm) would otherwise make a
#: size-h mesh hundreds of times its estimate; the grading's own floor stays above it for
#: h >= 2 mm.
SIZE_FLOOR_PER_H = 0.1
#: Relative precision of gmsh's integration of the size field along each curve (its
#: ``Mesh.LcIntegrationPrecision``, default 1e-9): node counts within 0.3 % of the default's,
#: the curves meshed a few times faster (docs/certified.md).
LC_INTEGRATION_PRECISION = 1e-6
#: gmsh element types: (tetrahedron, triangle) of order 1 and 2
_GMSH_TYPES = {1: (4, 2), 2: (11, 9)}
#: gmsh's local edges of the 10-node tet, in the order of its nodes 4..9
GMSH_TET10_EDGES = ((0, 1), (1, 2), (2, 0), (0, 3), (2, 3), (1, 3))


def gmsh_base_options(h_mm: float) -> dict[str, Any]:
    """The gmsh settings every mesh at size ``h_mm`` shares (uniform and graded)."""
    return {"h_mm": float(h_mm), "algorithm3d": 1, "optimize": 1, "threads": 1,
            "lc_integration_precision": LC_INTEGRATION_PRECISION}


def gmsh_options(h_mm: float) -> dict[str, Any]:
    """The gmsh settings of a uniform mesh at size ``h_mm`` (also the cache key's mesher part):
    the shared ones and gmsh's curvature sizing."""
    return gmsh_base_options(h_mm) | {"curvature_elements_per_h": CURVATURE_ELEMENTS_PER_H,
                                      "min_circle_elements": MIN_CIRCLE_ELEMENTS,
                                      "floor_per_h": SIZE_FLOOR_PER_H}


def circle_elements(p: ChiselParams, h_mm: float) -> int:
    """Elements per full circle for the shank radius at size ``h_mm``."""
    return max(MIN_CIRCLE_ELEMENTS,
               math.ceil(CURVATURE_ELEMENTS_PER_H * math.pi * p.shank_diameter_mm / h_mm))


def is_clamp_box(zmax_mm: float, p: EndPlanes) -> bool:
    """Whether a face whose bounding box tops out at ``zmax_mm`` is clamped (``p``: a
    ``ChiselParams`` or a STEP solid's :class:`~chisel.geometry.step.CadSolid`)."""
    return zmax_mm <= p.clamp_length_mm + 1e-6 * p.total_length_mm


def _surface_groups(gmsh: Any, p: EndPlanes, planes: tuple[str, ...]) -> dict[str, list[int]]:
    """Surface tags of clamp, impact and lateral, and of the faces on each mirror plane of
    ``planes`` (:func:`chisel.geometry.symmetry.symmetry_tag`), from each face's bounding box."""
    from chisel.geometry.symmetry import AXIS, symmetry_tag

    tol = 1e-6 * p.total_length_mm
    groups: dict[str, list[int]] = {"clamp": [], "impact": [], "lateral": []}
    groups |= {symmetry_tag(plane): [] for plane in planes}
    for _, tag in gmsh.model.getEntities(2):
        box = np.reshape(gmsh.model.getBoundingBox(2, tag), (2, 3))
        zmin, zmax = box[:, 2]
        on = [plane for plane in planes if np.all(np.abs(box[:, AXIS[plane]]) <= tol)]
        if on:
            groups[symmetry_tag(on[0])].append(tag)
        elif is_clamp_box(zmax, p):
            groups["clamp"].append(tag)
        elif zmin >= p.total_length_mm - tol:
            groups["impact"].append(tag)
        else:
            groups["lateral"].append(tag)
    return groups


def _configure(gmsh: Any, h_mm: float, circle: int | None) -> None:
    """gmsh's options; ``circle`` elements per full circle by curvature, None: no curvature
    sizing (the graded path sizes curved faces itself)."""
    options = gmsh_base_options(h_mm)
    gmsh.option.setNumber("General.Terminal", 0)
    for name in ("General.NumThreads", "Mesh.MaxNumThreads1D", "Mesh.MaxNumThreads2D",
                 "Mesh.MaxNumThreads3D"):
        gmsh.option.setNumber(name, options["threads"])
    gmsh.option.setString("Geometry.OCCTargetUnit", "MM")
    gmsh.option.setNumber("Mesh.MeshSizeMax", h_mm)
    gmsh.option.setNumber("Mesh.MeshSizeMin", SIZE_FLOOR_PER_H * h_mm)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", circle or 0)
    gmsh.option.setNumber("Mesh.Algorithm3D", options["algorithm3d"])
    gmsh.option.setNumber("Mesh.Optimize", options["optimize"])
    gmsh.option.setNumber("Mesh.LcIntegrationPrecision", options["lc_integration_precision"])


def _triangles(gmsh: Any, surfaces: list[int], index: NDArray, tri_type: int) -> NDArray:
    """The corner nodes (k, 3) of the triangles on ``surfaces``."""
    blocks = []
    for tag in surfaces:
        types, _, nodes = gmsh.model.mesh.getElements(2, tag)
        for etype, conn in zip(types, nodes, strict=True):
            if etype == tri_type:
                n = 3 if tri_type == 2 else 6
                blocks.append(index[np.asarray(conn, np.int64).reshape(-1, n)[:, :3]])
    return np.concatenate(blocks) if blocks else np.zeros((0, 3), np.int64)


def _extract(gmsh: Any, groups: dict[str, list[int]], order: int) -> tuple:
    """(points (n, 3), tet nodes (m, 4 or 10), tags) of the generated mesh."""
    tet_type, tri_type = _GMSH_TYPES[order]
    node_tags, coords, _ = gmsh.model.mesh.getNodes()
    node_tags = np.asarray(node_tags, np.int64)
    index = np.full(node_tags.max() + 1, -1, np.int64)
    index[node_tags] = np.arange(len(node_tags))
    points = np.asarray(coords, float).reshape(-1, 3)
    _, tet_nodes = gmsh.model.mesh.getElementsByType(tet_type)
    tets = index[np.asarray(tet_nodes, np.int64).reshape(-1, 4 if order == 1 else 10)]
    tags = {name: _triangles(gmsh, surfaces, index, tri_type) for name, surfaces in groups.items()}
    return points, tets, tags


def _generate(gmsh: Any, step: Path, ends: EndPlanes, h_mm: float, grading: Grading | None,
              order: int, shapes: tuple[Any, Any], circle: int | None,
              planes: tuple[str, ...]) -> tuple:
    _configure(gmsh, h_mm, circle)
    gmsh.model.occ.importShapes(str(step))
    gmsh.model.occ.synchronize()
    groups = _surface_groups(gmsh, ends, planes)
    for name, surfaces in groups.items():
        gmsh.model.addPhysicalGroup(2, surfaces, name=name)
    info: dict[str, Any] = {}
    if circle is None:
        from chisel.geometry.graded_mesh import size_fields

        info = size_fields(gmsh, shapes, ends, h_mm=h_mm, grading=grading)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.model.mesh.generate(3)
    if order == 2:
        gmsh.model.mesh.setOrder(2)
    return *_extract(gmsh, groups, order), info | {"surfaces": sum(map(len, groups.values()))}


def gmsh_tets(shape: Any, ends: EndPlanes, *, h_mm: float, grading: Grading | None = None,
              order: int = 1, sized: bool = False, mirror_planes: tuple[str, ...] = ()) -> tuple:
    """Mesh ``shape`` through its STEP with gmsh: (points (n, 3), tets, tags, info).

    With ``mirror_planes`` (``sized`` only) the mesh is of the solid's reduced part
    (:func:`chisel.geometry.symmetry.reduced_solid`), its faces on each plane tagged
    ``symmetry_<plane>`` and their nodes put exactly on it; the grading's singular edges are
    the whole solid's on that part (the nearest singular edge of a point of the part lies in
    the part), so the mesh is the whole solid's size field restricted to it.

    ``ends`` places the clamp and impact faces (``ChiselParams``, or a STEP solid's
    :class:`~chisel.geometry.step.CadSolid`). ``tets`` is (m, 4) for ``order`` 1 and (m, 10)
    (gmsh's node order, mid-edge nodes of :data:`GMSH_TET10_EDGES`) for ``order`` 2.
    Unsized, gmsh sizes curved edges by curvature (:func:`circle_elements`, from the shank of
    ``ends``, which must then be ``ChiselParams``). ``sized``: the size comes from
    :func:`chisel.geometry.graded_mesh.size_fields` instead (curved faces by radius,
    ``grading``'s law if given; no curvature sizing by gmsh, no size extended from the
    boundary). Nothing is below :data:`SIZE_FLOOR_PER_H` × h. Tets are re-oriented to positive
    volume (the corners; mid-edge nodes follow their edge) and unused nodes (CAD vertices)
    dropped.
    """
    import gmsh
    from chisel.geometry.cad import export_step
    from chisel.geometry.tagging import orient_positive

    if order not in _GMSH_TYPES:
        raise ValueError(f"order must be 1 or 2, got {order!r}")
    if not sized and not isinstance(ends, ChiselParams):
        raise TypeError("gmsh's curvature sizing follows ChiselParams' shank: pass sized=True "
                        f"for a {type(ends).__name__}")
    if mirror_planes and not sized:
        raise ValueError("a reduced (mirror_planes) mesh is sized: pass sized=True")
    circle = None if sized else circle_elements(ends, h_mm)
    meshed = shape
    if mirror_planes:
        from chisel.geometry.symmetry import reduced_solid

        meshed = reduced_solid(shape, mirror_planes)
    with tempfile.TemporaryDirectory(prefix="chisel-gmsh-") as tmp:
        step = export_step(meshed, Path(tmp) / "solid.step")
        gmsh.initialize(readConfigFiles=False, interruptible=False)
        try:
            points, tets, tags, info = _generate(gmsh, step, ends, h_mm, grading, order,
                                                 (meshed, shape), circle, mirror_planes)
        finally:
            gmsh.finalize()
    used = np.unique(tets)
    renumber = np.full(len(points), -1, np.int64)
    renumber[used] = np.arange(len(used))
    tets, points = renumber[tets], points[used]
    flip = orient_positive(points, tets[:, :4])[:, 1] != tets[:, 1]
    tets[flip] = tets[flip][:, [0, 2, 1, 3, 6, 5, 4, 7, 9, 8][:tets.shape[1]]]
    tags = {name: renumber[t] for name, t in tags.items()}
    if mirror_planes:
        from chisel.geometry.symmetry import snap_to_planes

        points = snap_to_planes(points, tags, mirror_planes)
    info |= {"order": order} | ({} if sized else {"circle_elements": circle})
    return points, tets, tags, info | {"cad_volume_mm3": meshed.Volume()}
