r"""Mirror symmetry of a solid: its planes, its reduced part, and the reduced mesh unfolded.

A chisel solid is often mirror-symmetric about the planes x = 0 and y = 0 through its axis
(the parametric solids by construction: grooves, hexagon corners and blade in pairs on ±x and
±y). Its displacement fields then split into the symmetric and antisymmetric parts about each
plane, and the axial modes are symmetric about every plane: they are the modes of the
*reduced* solid (the part x ≥ 0 for the plane x = 0, and y ≥ 0 for y = 0) whose face on each
plane slides on it (u·n = 0: :func:`chisel.fem3d.modal.assemble` fixes that component on the
facets tagged :func:`symmetry_tag`). With both planes that is a quarter of the solid.

* :func:`mirror_planes` finds the planes of a B-rep: the solid is symmetric about x = 0 when
  the mirror image of every face (its area and centroid, x negated) is a face of the solid, to
  :data:`MIRROR_TOL` of its diagonal.
* :func:`reduced_solid` cuts the part to mesh.
* :func:`mirrored_mesh` unfolds a reduced :class:`~chisel.geometry.tetmesh.TetMesh` (linear
  or quadratic) into the whole solid's: the same nodes reflected, the nodes on a plane shared,
  the plane's tag dropped (its faces become interior). A field solved on the reduced mesh is
  then the whole mesh's symmetric field, node for node, and the whole mesh can be solved for
  the modes of every symmetry.

OCP (cadquery) is imported inside the functions that need it; the mesh functions are numpy.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
from chisel.geometry.tetmesh import TetMesh
from numpy.typing import NDArray

PLANES = ("x", "y")  #: the mirror planes x = 0 and y = 0, by their normal's axis
AXIS = {"x": 0, "y": 1}  #: coordinate index of each plane's normal
#: Face signatures (area, centroid) of a mirror-symmetric B-rep and of its mirror image agree
#: to this fraction of the solid's diagonal: the drawing's lofted blade to 4e-9, while a 1°
#: rotation about the axis moves them by 1e-3.
MIRROR_TOL = 1e-6
#: A mesh node within this fraction of the mesh's extent of a plane is on it (gmsh's nodes on
#: a planar CAD face lie within ~1e-15 of it).
ON_PLANE_REL = 1e-9


def symmetry_tag(plane: str) -> str:
    """The boundary tag of a reduced mesh's facets on mirror plane ``plane`` (``x`` or ``y``)."""
    if plane not in PLANES:
        raise ValueError(f"mirror plane must be one of {PLANES}, got {plane!r}")
    return f"symmetry_{plane}"


def planes_of(mesh: TetMesh) -> tuple[str, ...]:
    """The mirror planes a reduced mesh carries facets on (none: a whole solid's mesh)."""
    return tuple(p for p in PLANES if len(mesh.tags.get(symmetry_tag(p), ())))


def _face_signatures(shape: Any) -> NDArray[np.float64]:
    """(area, centroid x, y, z) of every face, (n_faces, 4) [mm², mm]."""
    import cadquery as cq

    rows = []
    for face in shape.Faces():
        c = cq.Shape.centerOfMass(face)
        rows.append((face.Area(), c.x, c.y, c.z))
    return np.array(rows)


def mirror_planes(shape: Any) -> tuple[str, ...]:
    """The planes of :data:`PLANES` the cadquery solid ``shape`` is mirror-symmetric about."""
    from scipy.spatial import cKDTree

    signatures = _face_signatures(shape)
    diagonal = shape.BoundingBox().DiagonalLength
    scale = np.array([diagonal**2, diagonal, diagonal, diagonal])
    tree = cKDTree(signatures / scale)
    planes = []
    for plane in PLANES:
        mirrored = signatures.copy()
        mirrored[:, 1 + AXIS[plane]] *= -1.0
        if tree.query(mirrored / scale)[0].max() <= MIRROR_TOL:
            planes.append(plane)
    return tuple(planes)


def reduced_solid(shape: Any, planes: tuple[str, ...]) -> Any:
    """The part of ``shape`` on the positive side of each of ``planes`` (cadquery solid)."""
    import cadquery as cq

    box = shape.BoundingBox()
    reach = 2.0 * max(abs(box.xmin), abs(box.xmax), abs(box.ymin), abs(box.ymax)) + 1.0
    lo = [(-reach if p not in planes else 0.0) for p in PLANES]
    cutter = cq.Solid.makeBox(reach - lo[0], reach - lo[1], box.zlen + 2.0,
                              pnt=cq.Vector(lo[0], lo[1], box.zmin - 1.0))
    part = shape.intersect(cutter)
    solids = part.Solids()
    if len(solids) != 1:
        raise ValueError(f"the solid's part beyond the mirror planes {planes} is "
                         f"{len(solids)} solids, not one")
    return solids[0]


def snap_to_planes(points: NDArray[np.float64], tags: dict[str, NDArray[np.int64]],
                   planes: tuple[str, ...]) -> NDArray[np.float64]:
    """``points`` with the nodes within :data:`ON_PLANE_REL` of a mirror plane put on it."""
    out = points.copy()
    extent = float(np.ptp(points, axis=0).max())
    for plane in planes:
        a = AXIS[plane]
        near = np.abs(out[:, a]) <= ON_PLANE_REL * extent
        tagged = np.unique(tags[symmetry_tag(plane)])
        if not np.all(near[tagged]):
            raise ValueError(f"{int((~near[tagged]).sum())} nodes of the facets on the mirror "
                             f"plane {plane} = 0 lie off it")
        out[near, a] = 0.0
    return out


def _mirror_once(mesh: TetMesh, plane: str) -> TetMesh:
    """``mesh`` and its image in plane ``plane``, the nodes on the plane shared."""
    from chisel.geometry.graded_mesh import edge_index, is_quadratic, tet_edges

    a = AXIS[plane]
    n_vertices = int(mesh.info.get("quadratic_vertices", mesh.n_points))
    corners = mesh.points_mm[:n_vertices]
    on = corners[:, a] == 0.0
    image = np.where(on, np.arange(n_vertices), n_vertices + np.cumsum(~on) - 1)
    new = corners[~on].copy()
    new[:, a] *= -1.0
    swap = [0, 2, 1, 3]  # a reflection reverses orientation
    tets = np.vstack([mesh.tets, image[mesh.tets][:, swap]])
    tags = {name: np.vstack([t, image[t][:, [0, 2, 1]]]) for name, t in mesh.tags.items()
            if name != symmetry_tag(plane)}
    points = np.vstack([corners, new])
    info = dict(mesh.info)
    if "cad_volume_mm3" in info:
        info["cad_volume_mm3"] = 2.0 * info["cad_volume_mm3"]
    if is_quadratic(mesh):
        preimage = np.concatenate([np.arange(n_vertices), np.flatnonzero(~on)])
        edges = tet_edges(tets)
        back = np.sort(preimage[edges], axis=1)  # each edge's preimage among the mesh's own
        position = edge_index(tet_edges(mesh.tets), back, n_vertices)
        mids = mesh.points_mm[n_vertices + position].copy()
        reflected = edges.max(axis=1) >= n_vertices
        mids[reflected, a] *= -1.0
        points = np.vstack([points, mids])
        info["quadratic_vertices"] = len(corners) + len(new)
    return replace(mesh, points_mm=points, tets=tets, tags=tags, info=info)


def mirrored_mesh(mesh: TetMesh) -> TetMesh:
    """The whole solid's mesh of reduced ``mesh``, unfolded about each of its planes
    (:func:`planes_of`); ``mesh`` itself if it has none. ``info["mirrored_from_tets"]`` is the
    reduced mesh's tet count."""
    planes = planes_of(mesh)
    if not planes:
        return mesh
    out = mesh
    for plane in planes:
        out = _mirror_once(out, plane)
    return replace(out, info=dict(out.info) | {"mirrored_from_tets": mesh.n_tets,
                                               "mirror_planes": list(planes)})
