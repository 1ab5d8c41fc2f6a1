"""Uniform (red) refinement of a tagged tet mesh, and exact mesh counts after refinement.

:func:`refine_tetmesh` splits every tet into 8 at its edge midpoints, so a refined mesh is
nested in its parent and keeps its faceted surface (the point of the 3D refinement sweep).
:func:`predicted_counts` gives the vertex, edge and tet counts after k refinements without
building them, from Euler's relation V − E + F − T = 1 of a solid ball, F = 2T + F_b/2.
"""

from __future__ import annotations

import hashlib

import numpy as np
from chisel.geometry.tetmesh import TetMesh, boundary_faces, tet_volumes
from numpy.typing import NDArray


def predicted_counts(mesh: TetMesh, refinements: int) -> tuple[int, int, int]:
    """(vertices, edges, tets) after ``refinements`` uniform refinements, exactly (Euler)."""
    v, t, fb = mesh.n_points, mesh.n_tets, len(boundary_faces(mesh.tets))
    for _ in range(refinements):
        v, t, fb = v + (v + t + fb // 2 - 1), 8 * t, 4 * fb
    return v, v + t + fb // 2 - 1, t


def predicted_dofs(mesh: TetMesh, refinements: int, order: int) -> int:
    """Unconstrained DOFs of vector P1/P2 after ``refinements`` (an upper bound on free ones)."""
    v, e, _ = predicted_counts(mesh, refinements)
    return 3 * (v + e) if order == 2 else 3 * v


#: skfem's local edge order of a tet (MeshTet.t2e rows): 01, 12, 02, 03, 13, 23
_EDGE_VERTS = ((0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3))
#: the corner tets: (vertex, its three edges)
_CORNERS = ((0, 0, 2, 3), (1, 0, 1, 4), (2, 1, 2, 5), (3, 3, 4, 5))
#: octahedron diagonals (pairs of opposite edges) and, for each, the other two opposite pairs
_DIAGONALS = (((0, 5), (2, 4), (1, 3)), ((2, 4), (1, 3), (0, 5)), ((1, 3), (0, 5), (2, 4)))


def _triangle_keys(tris: NDArray[np.int64], n: int) -> NDArray[np.int64]:
    s = np.sort(tris, axis=1)
    return (s[:, 0] * n + s[:, 1]) * n + s[:, 2]


def _split_tets(points: NDArray, tets: NDArray, t2e: NDArray) -> NDArray[np.int64]:
    """Bey's red refinement: 4 corner tets and the inner octahedron cut by its shortest diagonal.

    ``t2e`` (n_tets, 6) holds the indices of the edge-midpoint vertices. The diagonal is chosen
    on 3D lengths (skfem's ``refined`` measures it in x-y only, which degrades tets elongated
    along z: the chisel's axis).
    """
    corners = [np.column_stack([tets[:, v]] + [t2e[:, e] for e in es]) for v, *es in _CORNERS]
    lengths = np.stack([np.linalg.norm(points[t2e[:, a]] - points[t2e[:, b]], axis=1)
                        for (a, b), _, _ in _DIAGONALS], axis=1)
    choice = np.argmin(lengths, axis=1)
    inner = np.empty((len(tets), 4, 4), np.int64)
    for c, ((a, b), (x, x2), (y, y2)) in enumerate(_DIAGONALS):
        rows = choice == c
        ring = [x, y, x2, y2]
        for i in range(4):
            inner[rows, i] = t2e[rows][:, [a, b, ring[i], ring[(i + 1) % 4]]]
    return np.concatenate([*corners, inner.reshape(-1, 4)])


def refine_tetmesh(mesh: TetMesh) -> TetMesh:
    """One uniform (red) refinement, each tet into 8, with the boundary tags carried over.

    New vertices are the edge midpoints (skfem's edge numbering), so the refined mesh is nested
    in ``mesh`` and keeps its faceted surface. A child boundary triangle's tag is its parent's:
    the triangle spanned by the original vertices its own vertices come from.
    """
    from skfem import MeshTet

    m = MeshTet(np.ascontiguousarray(mesh.points_mm.T), np.ascontiguousarray(mesh.tets.T))
    edges = m.edges.T.astype(np.int64)
    n0 = mesh.n_points
    points = np.vstack([mesh.points_mm, mesh.points_mm[edges].mean(axis=1)])
    tets = _split_tets(points, mesh.tets, m.t2e.T.astype(np.int64) + n0)
    flip = tet_volumes(points, tets) < 0.0
    tets[flip] = tets[flip][:, [1, 0, 2, 3]]
    parents = np.vstack([np.repeat(np.arange(n0)[:, None], 2, axis=1), edges])
    faces = boundary_faces(tets)
    spans = np.sort(parents[faces].reshape(len(faces), 6), axis=1)
    distinct = np.diff(spans, axis=1) != 0
    if not np.all(distinct.sum(axis=1) == 2):
        raise AssertionError("a refined boundary face does not lie in one parent triangle")
    parent = np.concatenate([spans[:, :1], spans[:, 1:][distinct].reshape(-1, 2)], axis=1)
    keys = _triangle_keys(parent, n0)
    tags = {name: faces[np.isin(keys, _triangle_keys(tris, n0))]
            for name, tris in mesh.tags.items()}
    info = dict(mesh.info)
    info["refinements"] = int(info.get("refinements", 0)) + 1
    return TetMesh(points_mm=points, tets=tets, tags=tags, gauge_mm=mesh.gauge_mm, info=info)


def mesh_digest(mesh: TetMesh) -> str:
    """SHA-256 (16 hex digits) of the vertices and tets: a mesh's identity in step keys."""
    digest = hashlib.sha256(np.ascontiguousarray(mesh.points_mm).tobytes())
    digest.update(np.ascontiguousarray(mesh.tets).tobytes())
    return digest.hexdigest()[:16]


def refined(mesh: TetMesh, times: int) -> TetMesh:
    """``mesh`` refined uniformly ``times`` times."""
    for _ in range(times):
        mesh = refine_tetmesh(mesh)
    return mesh


def mean_edge_mm(mesh: TetMesh) -> float:
    """Mean edge length of the tets [mm] (the sweeps' h; it halves exactly per refinement)."""
    p, t = mesh.points_mm, mesh.tets
    return float(np.mean([np.linalg.norm(p[t[:, a]] - p[t[:, b]], axis=1).mean()
                          for a, b in _EDGE_VERTS]))
