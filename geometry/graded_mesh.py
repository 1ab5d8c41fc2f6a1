r"""Meshes graded toward the singular edges, with curved (second-order) boundaries, cached.

Grading (:class:`Grading`). With d the distance to the nearest singular edge
(:func:`chisel.geometry.singular.singular_edges`: the clamp face's rim and every re-entrant
edge) and h the target size, the size field is

.. math::

    s(d) = h\,\min\!\Bigl(1,\ \max\bigl(d/R,\ (h/R)^{1/(1-\mu)}\bigr)^{\mu}\Bigr),

a power law of exponent μ inside a zone of radius R, floored at the edge size
:math:`h_e = h\,(h/R)^{\mu/(1-\mu)}` (where the power law equals the distance it is at).
For a singular function r^λ a degree-p element of size s(r) has local error
~ s^p r^{λ−p}, which is balanced over the zone when μ ≥ 1 − λ/p; as h → 0 the edge size
shrinks faster than h (h_e ∝ h^{1/(1−μ)}), so the singular layer is resolved at every level.

Curved boundaries. ``order=2`` asks gmsh for 10-node tets whose mid-edge nodes lie on the
CAD curves and surfaces. A quadratic mesh is stored as a :class:`TetMesh` whose first
``info["quadratic_vertices"]`` points are the tet corners and whose remaining points are the
mid-edge nodes, one per edge, in the order of :func:`tet_edges` (the sorted vertex pairs), so
the mesh cache stores it unchanged; :func:`chisel.fem3d.mesh.skfem_mesh` turns it into an
isoparametric ``MeshTet2``.

Solids: any :class:`~chisel.geometry.source.SolidSource`, parametric or read from STEP, is
meshed the same way: the clamp faces are the faces
below the source's ``clamp_length_mm`` (the end face z = 0 of a STEP solid), and the singular
edges are found on the solid's own B-rep, so nothing about a STEP solid is listed by hand.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from chisel.geometry.tetmesh import TetMesh
from numpy.typing import NDArray

if TYPE_CHECKING:
    from chisel.geometry.source import SolidSource
    from chisel.geometry.tagging import EndPlanes

log = logging.getLogger(__name__)

GRADED_FORMAT = 3  #: bump when the graded/quadratic mesh layout changes (cache key)
#: A mid-edge node farther than this fraction of its edge's length from the chord midpoint
#: (a 90° arc is at 0.21) is put back on the chord: such edges span a face far more curved
#: than the mesh (the drawing blade's corners, radii down to ~0.02 mm, a few dozen edges).
MID_NODE_MAX_OFFSET = 0.25
#: More straightened edges than this fraction means the node order was misread.
MAX_STRAIGHTENED_FRACTION = 0.01
MAX_UNFOLD_ROUNDS = 5  #: straightening rounds for curved tets that fold over
#: Quadrature degree of the fold check (31 points): the degree-3 rule (5 points) missed 10 of
#: the tets of the drawing at h = 3 mm that CalculiX's 4-point C3D10 rule found folded (5 of them).
FOLD_CHECK_ORDER = 8
#: A gmsh curve is a singular edge if its parametric midpoint is this close to one [mm].
MATCH_TOL_MM = 0.05
#: Graded meshes size curved faces by radius (:func:`curved_size_mm`): arc θ = h / this [rad/mm]
ARC_REF_MM = 18.0 / math.pi
CURVATURE_SAMPLES = 9  #: per parametric direction, where a face's curvature is sampled
#: A curved face turning by less than this needs no curvature sizing: one quadratic element
#: spans its arc (a 60° arc's mid-edge node sits 0.14 chord lengths off the chord) [rad].
ONE_ELEMENT_TURN_RAD = math.radians(62.0)
MAX_SURFACE_SAMPLING = 120  #: most sample points per direction of a face's Distance field
#: A face is concave where neighbouring normals converge at more than this curvature [1/mm]
CONCAVE_MIN_CURVATURE = 1e-3
AREA_MATCH_REL = 1e-6  #: gmsh's and OCC's areas of the same face agree to this [-]


@dataclass(frozen=True, kw_only=True)
class Grading:
    """A power-law size field toward the singular edges (see the module docstring)."""

    exponent: float = 0.6  #: μ [-], in (0, 1): 0.6 ≥ 1 − λ/2 for λ ≥ 0.8 (clamp rim)
    #: R, the zone where the size is below h [mm]; 16 puts the edge size h_e at h = 6 mm
    #: (1.4 mm) below the drawing blade's 2.1 mm end thickness (R = 8: 3.9 mm, pre-asymptotic)
    radius_mm: float = 16.0

    def __post_init__(self) -> None:
        if not 0.0 < self.exponent < 1.0:
            raise ValueError(f"grading exponent must be in (0, 1), got {self.exponent}")
        if not self.radius_mm > 0.0:
            raise ValueError(f"grading radius_mm must be > 0 mm, got {self.radius_mm}")

    def edge_size_mm(self, h_mm: float) -> float:
        """h_e, the size on the singular edges [mm]."""
        mu = self.exponent
        return h_mm * min(1.0, h_mm / self.radius_mm) ** (mu / (1.0 - mu))

    def size_mm(self, distance_mm: NDArray[np.float64], h_mm: float) -> NDArray[np.float64]:
        """s(d) [mm] at distances ``distance_mm`` from the nearest singular edge."""
        floor = min(1.0, h_mm / self.radius_mm) ** (1.0 / (1.0 - self.exponent))
        scaled = np.maximum(np.asarray(distance_mm) / self.radius_mm, floor)
        return h_mm * np.minimum(1.0, scaled**self.exponent)

    def law_field(self, gmsh: Any, shape: Any, ends: EndPlanes, *, h_mm: float) -> tuple:
        """(gmsh field of s(d) (C++ Distance + MathEval), info).

        The singular edges are found on ``shape``'s B-rep (the whole solid; its clamp faces
        those of ``ends``, :func:`~chisel.geometry.gmsh_mesh.is_clamp_box`) and matched to the
        imported model's curves (the whole solid or a reduced part of it) by their parametric
        midpoints (within :data:`MATCH_TOL_MM`).
        """
        from chisel.geometry.gmsh_mesh import is_clamp_box
        from chisel.geometry.singular import singular_edges
        from scipy.spatial import cKDTree

        edges = singular_edges(shape, spacing_mm=MATCH_TOL_MM,
                               is_clamp_face=lambda f: is_clamp_box(f.BoundingBox().zmax, ends))
        tree, curves = cKDTree(edges.points_mm), []
        for _, tag in gmsh.model.getEntities(1):
            lo, hi = gmsh.model.getParametrizationBounds(1, tag)
            if tree.query(gmsh.model.getValue(1, tag, [0.5 * (lo[0] + hi[0])]))[0] \
                    <= MATCH_TOL_MM:
                curves.append(tag)
        longest = float(edges.lengths_mm.max())  # closed curves too (a circle's ends meet)
        if not curves:
            raise ValueError("no singular edge of the solid matched a gmsh curve")
        edge = self.edge_size_mm(h_mm)
        distance = gmsh.model.mesh.field.add("Distance")
        gmsh.model.mesh.field.setNumbers(distance, "CurvesList", curves)
        gmsh.model.mesh.field.setNumber(distance, "Sampling",
                                        max(2, math.ceil(4.0 * longest / edge) + 1))
        floor = min(1.0, h_mm / self.radius_mm) ** (1.0 / (1.0 - self.exponent))
        law = gmsh.model.mesh.field.add("MathEval")
        gmsh.model.mesh.field.setString(
            law, "F", f"{h_mm!r}*Min(1,Max(F{distance}/{self.radius_mm!r},{floor!r})"
                      f"^{self.exponent!r})")
        return law, {"singular_edges": edges.summary(), "singular_curves": len(curves),
                     "edge_size_mm": edge}


def size_fields(gmsh: Any, shapes: tuple[Any, Any], ends: EndPlanes, *, h_mm: float,
                grading: Grading | None) -> dict[str, Any]:
    """Set gmsh's background size: the minimum of the curved faces' sizes
    (:func:`curvature_fields`) and, if ``grading``, its law s(d); returns info.

    ``shapes``: (the solid gmsh meshes, the whole solid whose singular edges grade it).
    """
    meshed, whole = shapes
    fields = curvature_fields(gmsh, meshed, h_mm)
    info: dict[str, Any] = {"curved_surfaces": len(fields)}
    if grading is not None:
        law, more = grading.law_field(gmsh, whole, ends, h_mm=h_mm)
        fields.append(law)
        info |= more
    if fields:
        both = gmsh.model.mesh.field.add("Min")
        gmsh.model.mesh.field.setNumbers(both, "FieldsList", fields)
        gmsh.model.mesh.field.setAsBackgroundMesh(both)
    return info


def curved_size_mm(radius_mm: float, h_mm: float) -> float:
    """Size on a face whose smallest radius of curvature is ``radius_mm`` [mm].

    min(h, θ(h)·r) with the arc per element θ(h) = min(π/3, h / :data:`ARC_REF_MM`): the
    shank (r = 5 mm) gets about h, a 1 mm fillet an arc that halves with h.
    """
    return min(h_mm, min(math.pi / 3.0, h_mm / ARC_REF_MM) * radius_mm)


def _normals(face: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(points, outward normals) of cadquery ``face`` on a grid of its trimmed UV box,
    each (:data:`CURVATURE_SAMPLES`, :data:`CURVATURE_SAMPLES`, 3)."""
    u0, u1, v0, v1 = face._uvBounds()
    grid = [(a, b) for a in np.linspace(u0, u1, CURVATURE_SAMPLES)
            for b in np.linspace(v0, v1, CURVATURE_SAMPLES)]
    pairs = [face.normalAt(a, b) for a, b in grid]
    shape = (CURVATURE_SAMPLES, CURVATURE_SAMPLES, 3)
    return (np.reshape([q.toTuple() for _, q in pairs], shape),
            np.reshape([n.toTuple() for n, _ in pairs], shape))


def _turn_and_concavity(face: Any) -> tuple[float, bool]:
    """(largest angle between the face's normals [rad], whether it curves concavely in some
    direction: neighbouring normals converge, (n₂ − n₁)·(x₂ − x₁) < 0, as in a fillet)."""
    x, n = _normals(face)
    flat = n.reshape(-1, 3)
    turn = float(np.arccos(np.clip(flat @ flat.T, -1.0, 1.0)).max())
    bends = [np.sum(np.diff(n, axis=a) * np.diff(x, axis=a), axis=-1) /
             np.maximum(np.sum(np.diff(x, axis=a) ** 2, axis=-1), 1e-30) for a in (0, 1)]
    return turn, bool(min(b.min() for b in bends) < -CONCAVE_MIN_CURVATURE)


def _constant_field(gmsh: Any, tag: int, size: float) -> int:
    field = gmsh.model.mesh.field.add("Constant")
    gmsh.model.mesh.field.setNumbers(field, "SurfacesList", [tag])
    gmsh.model.mesh.field.setNumber(field, "IncludeBoundary", 1)
    gmsh.model.mesh.field.setNumber(field, "VIn", size)
    gmsh.model.mesh.field.setNumber(field, "VOut", 1e22)
    return field


def curvature_fields(gmsh: Any, shape: Any, h_mm: float) -> list[int]:
    """One gmsh field per curved surface: with r its smallest radius of curvature (from the
    largest curvature at :data:`CURVATURE_SAMPLES`² points) and d the distance to it,
    s(d) = min(h, θ(h)·(r + d)) on a concave face (:func:`curved_size_mm` on it, growing
    linearly away from it, so the volume around a fillet, a stress raiser, is as fine as
    its surface: the shoulder's otherwise dominated the error of axial mode 3), and the
    constant θ(h)·r on the surface of a convex one; every size ∝ h.

    A face whose normals turn by at most :data:`ONE_ELEMENT_TURN_RAD` (the ram's 60° corner
    roundings) is left at h: one quadratic element spans its whole arc. gmsh numbers the
    STEP's faces in OCC's order, as ``shape.Faces()`` does (checked by area).
    """
    faces = shape.Faces()
    surfaces = [tag for _, tag in gmsh.model.getEntities(2)]
    if len(faces) != len(surfaces):
        raise ValueError(f"gmsh read {len(surfaces)} faces of the solid's {len(faces)}")
    fields = []
    for face, tag in zip(faces, surfaces, strict=True):
        if not math.isclose(gmsh.model.occ.getMass(2, tag), face.Area(), rel_tol=AREA_MATCH_REL):
            raise ValueError(f"gmsh surface {tag} is not the solid's face {tag} (areas differ)")
        (u0, v0), (u1, v1) = np.transpose(gmsh.model.getParametrizationBounds(2, tag))
        u, v = np.meshgrid(np.linspace(u0, u1, CURVATURE_SAMPLES),
                           np.linspace(v0, v1, CURVATURE_SAMPLES))
        uv = np.column_stack([u.ravel(), v.ravel()]).ravel()
        kappa = np.abs(gmsh.model.getCurvature(2, tag, uv))
        turn, concave = _turn_and_concavity(face) if kappa.max() > 1e-9 else (0.0, False)
        if turn <= ONE_ELEMENT_TURN_RAD:
            continue
        radius = float(1.0 / kappa.max())
        size = curved_size_mm(radius, h_mm)
        if size >= h_mm:
            continue
        if not concave:
            fields.append(_constant_field(gmsh, tag, size))
            continue
        distance = gmsh.model.mesh.field.add("Distance")
        gmsh.model.mesh.field.setNumbers(distance, "SurfacesList", [tag])
        diagonal = math.dist(*np.reshape(gmsh.model.getBoundingBox(2, tag), (2, 3)))
        gmsh.model.mesh.field.setNumber(distance, "Sampling", min(
            MAX_SURFACE_SAMPLING, math.ceil(4.0 * diagonal / size) + 1))
        field = gmsh.model.mesh.field.add("MathEval")
        gmsh.model.mesh.field.setString(
            field, "F", f"Min({h_mm!r},{size / radius!r}*({radius!r}+F{distance}))")
        fields.append(field)
    return fields


def tet_edges(tets: NDArray[np.int64]) -> NDArray[np.int64]:
    """The unique edges (n_edges, 2) of ``tets``' corners, each (low, high), sorted."""
    pairs = np.sort(tets[:, :4][:, [0, 1, 1, 2, 2, 0, 0, 3, 2, 3, 1, 3]].reshape(-1, 2), axis=1)
    return np.unique(pairs, axis=0)


def edge_index(edges: NDArray[np.int64], pairs: NDArray[np.int64],
               n_vertices: int) -> NDArray[np.int64]:
    """Where each vertex pair (..., 2), low first, sits among ``edges`` (:func:`tet_edges`'
    sorted rows), i.e. the number of its mid-edge node past the ``n_vertices`` corners; a pair
    that is no edge gets a position whose edge differs from it."""
    keys = edges[:, 0] * n_vertices + edges[:, 1]
    wanted = pairs[..., 0] * n_vertices + pairs[..., 1]
    return np.clip(np.searchsorted(keys, wanted), 0, len(keys) - 1)


def is_quadratic(mesh: TetMesh) -> bool:
    """Whether ``mesh`` carries mid-edge nodes (a curved, second-order geometry)."""
    return "quadratic_vertices" in mesh.info


def corner_mesh(mesh: TetMesh) -> TetMesh:
    """The straight-sided mesh of ``mesh``'s tet corners (where vertex fields and pictures
    live); a linear mesh is returned unchanged."""
    if not is_quadratic(mesh):
        return mesh
    n_vertices = int(mesh.info["quadratic_vertices"])
    info = {k: v for k, v in mesh.info.items() if k != "quadratic_vertices"}
    return replace(mesh, points_mm=mesh.points_mm[:n_vertices], info=info)


def quadratic_skfem_mesh(mesh: TetMesh, *, scale: float = 1.0) -> Any:
    """The isoparametric skfem ``MeshTet2`` of quadratic ``mesh``, coordinates × ``scale``.

    skfem numbers a ``MeshTet2``'s dof locations as vertices, then ``MeshTet.edges``; the
    mesh's mid-edge nodes follow :func:`tet_edges`: they are matched by vertex pair.
    """
    from skfem import MeshTet, MeshTet2

    n_vertices = int(mesh.info["quadratic_vertices"])
    vertices = np.ascontiguousarray(mesh.points_mm[:n_vertices].T * scale)
    m = MeshTet(vertices, np.ascontiguousarray(mesh.tets.T))
    edges = tet_edges(mesh.tets)
    wanted = np.sort(m.edges, axis=0).astype(np.int64).T
    position = edge_index(edges, wanted, n_vertices)
    if len(edges) != len(wanted) or np.any(edges[position] != wanted):
        raise ValueError("quadratic mesh: its mid-edge nodes do not match the tets' edges")
    mid = mesh.points_mm[n_vertices + position].T * scale
    return MeshTet2(np.ascontiguousarray(np.hstack([vertices, mid])), m.t)


#: Reference-tet barycentric gradients ∇λ_0..∇λ_3 in (ξ, η, ζ)
_BARYCENTRIC_GRADIENTS = np.array([[-1.0, -1.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0],
                                   [0.0, 0.0, 1.0]])
#: The six edges of a tet as corner pairs, the order of :func:`_tet_nodes`' mid-edge columns
_LOCAL_EDGES = ((0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3))
JACOBIAN_CHUNK = 8192  #: tets per block of :func:`jacobian_determinants` (31 points: 18 MB)


def _tet_nodes(mesh: TetMesh) -> NDArray[np.int64]:
    """The 10 nodes of each tet of quadratic ``mesh``: its corners, then the mid-edge nodes of
    :data:`_LOCAL_EDGES`, (n_tets, 10) indices into ``points_mm``."""
    n_vertices = int(mesh.info["quadratic_vertices"])
    local = np.sort(mesh.tets[:, np.array(_LOCAL_EDGES)], axis=2)
    mids = n_vertices + edge_index(tet_edges(mesh.tets), local, n_vertices)
    return np.hstack([mesh.tets[:, :4], mids])


def _p2_gradients(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """∇N of the 10 P2 shape functions (corners λ_i(2λ_i − 1), edges 4λ_iλ_j) at reference
    points (3, n_points), (n_points, 10, 3)."""
    lam = np.vstack([1.0 - points.sum(axis=0), points])  # (4, n_points)
    g = _BARYCENTRIC_GRADIENTS
    corners = (4.0 * lam.T - 1.0)[:, :, None] * g[None]
    edges = [4.0 * (lam[i][:, None] * g[j] + lam[j][:, None] * g[i]) for i, j in _LOCAL_EDGES]
    return np.concatenate([corners, np.stack(edges, axis=1)], axis=1)


def jacobian_determinants(mesh: TetMesh, order: int) -> tuple[NDArray, NDArray]:
    """(det J of the isoparametric P2 map of every tet of quadratic ``mesh`` at the points of
    the degree-``order`` rule on the reference tet, (n_tets, n_points) [mm³ per reference
    volume], the rule's weights (n_points,), summing to 1/6): det J = det Σ_k x_k ∇N_kᵀ."""
    from skfem.quadrature import get_quadrature
    from skfem.refdom import RefTet

    points, weights = get_quadrature(RefTet, order)
    gradients = _p2_gradients(points)
    nodes = _tet_nodes(mesh)
    det = np.empty((len(nodes), len(weights)))
    for start in range(0, len(nodes), JACOBIAN_CHUNK):
        block = slice(start, start + JACOBIAN_CHUNK)
        x = mesh.points_mm[nodes[block]].transpose(0, 2, 1)[:, None]  # (n, 1, 3, 10)
        j = x @ gradients[None]  # (n, q, 3, 3): J_ab = Σ_k x_ka ∂N_k/∂ξ_b
        det[block] = (j[..., 0, 0] * (j[..., 1, 1] * j[..., 2, 2] - j[..., 1, 2] * j[..., 2, 1])
                      - j[..., 0, 1] * (j[..., 1, 0] * j[..., 2, 2] - j[..., 1, 2] * j[..., 2, 0])
                      + j[..., 0, 2] * (j[..., 1, 0] * j[..., 2, 1] - j[..., 1, 1] * j[..., 2, 0]))
    return det, weights


def folded_tets(mesh: TetMesh) -> NDArray[np.bool_]:
    """Which tets of quadratic ``mesh`` fold over: det J changes sign at one of the points of
    the degree-:data:`FOLD_CHECK_ORDER` rule, (n_tets,)."""
    det, _ = jacobian_determinants(mesh, FOLD_CHECK_ORDER)
    return np.any(det * np.sign(np.median(det)) <= 0.0, axis=1)


def quadratic_volume_mm3(mesh: TetMesh) -> float:
    """Volume of quadratic ``mesh`` [mm^3] (det J of the P2 map is cubic: exact at degree 3).

    Raises ``ValueError`` if a curved tet folds over (:func:`folded_tets`).
    """
    folded = int(folded_tets(mesh).sum())
    if folded:
        raise ValueError(f"quadratic mesh: {folded} curved tets fold over (det J changes sign)")
    det, weights = jacobian_determinants(mesh, 3)
    return float(np.abs(det @ weights).sum())


def unfolded(mesh: TetMesh) -> TetMesh:
    """``mesh`` with the edges of every folded tet straightened (mid-edge node on the chord),
    repeated until none folds (straight tets are positive: :func:`check_mesh`)."""
    n_vertices = int(mesh.info["quadratic_vertices"])
    edges = tet_edges(mesh.tets)
    tet_edge = _tet_nodes(mesh)[:, 4:] - n_vertices
    points, count = mesh.points_mm.copy(), 0
    for _ in range(MAX_UNFOLD_ROUNDS):
        folded = folded_tets(replace(mesh, points_mm=points))
        if not folded.any():
            break
        bent = np.unique(tet_edge[folded])
        points[n_vertices + bent] = points[edges[bent]].mean(axis=1)
        count += len(bent)
    info = mesh.info | {"straightened_edges": mesh.info.get("straightened_edges", 0) + count}
    return replace(mesh, points_mm=points, info=info)


def _quadratic(points: NDArray, tets10: NDArray, tags: dict) -> tuple:
    """Corners first, then one mid-edge node per :func:`tet_edges` edge; (points, tets, tags)."""
    from chisel.geometry.gmsh_mesh import GMSH_TET10_EDGES

    corners = np.unique(tets10[:, :4])
    renumber = np.full(len(points), -1, np.int64)
    renumber[corners] = np.arange(len(corners))
    tets = renumber[tets10[:, :4]]
    local = np.array(GMSH_TET10_EDGES)
    pairs = np.sort(tets[:, local].reshape(-1, 2), axis=1)
    mids = tets10[:, 4:].reshape(-1)
    edges, first = np.unique(pairs, axis=0, return_index=True)
    vertices, mid_points = points[corners], points[mids[first]]
    chord = vertices[edges].mean(axis=1)
    lengths = np.linalg.norm(vertices[edges[:, 1]] - vertices[edges[:, 0]], axis=1)
    offsets = np.linalg.norm(mid_points - chord, axis=1) / lengths
    far = offsets > MID_NODE_MAX_OFFSET
    if far.mean() > MAX_STRAIGHTENED_FRACTION:
        raise ValueError(f"{far.mean():.1%} of gmsh's mid-edge nodes sit more than "
                         f"{MID_NODE_MAX_OFFSET} edge lengths off their chords")
    mid_points[far] = chord[far]
    tags = {name: renumber[t] for name, t in tags.items()}
    return np.vstack([vertices, mid_points]), tets, tags, int(far.sum())


def graded_options(h_mm: float, grading: Grading | None, order: int,
                   mirror_planes: tuple[str, ...] = ()) -> dict[str, Any]:
    """Every setting that changes a graded mesh (the cache key's mesher part); a reduced mesh
    (``mirror_planes``) is keyed by its planes."""
    from chisel.geometry.gmsh_mesh import SIZE_FLOOR_PER_H, gmsh_base_options

    sizing = {"arc_ref_mm": ARC_REF_MM, "one_element_turn_rad": ONE_ELEMENT_TURN_RAD,
              "floor_per_h": SIZE_FLOOR_PER_H, "extend_from_boundary": 0}
    reduced = {"mirror_planes": list(mirror_planes)} if mirror_planes else {}
    return gmsh_base_options(h_mm) | sizing | {
        "grading": asdict(grading) if grading else None, "order": int(order),
        "graded_format": GRADED_FORMAT} | reduced


def build_graded_mesh(source: SolidSource, *, h_mm: float, grading: Grading | None = Grading(),
                      order: int = 2, mirror_planes: tuple[str, ...] = ()) -> TetMesh:
    """Mesh ``source`` with gmsh now: graded, order 1 or 2 (no cache), checked; with
    ``mirror_planes``, its reduced part (:func:`chisel.geometry.gmsh_mesh.gmsh_tets`)."""
    from chisel.geometry.gmsh_mesh import gmsh_tets
    from chisel.geometry.mesh import check_mesh, check_request

    check_request(h_mm=h_mm, mesher="gmsh")
    start = time.perf_counter()
    points, tets, tags, info = gmsh_tets(source.shape, source.ends, h_mm=h_mm, grading=grading,
                                         order=order, sized=True, mirror_planes=mirror_planes)
    if order == 2:
        points, tets, tags, straightened = _quadratic(points, tets, tags)
        info |= {"quadratic_vertices": int(tets.max()) + 1, "straightened_edges": straightened}
    info |= {"mesher": "gmsh", "kind": source.label, "h_mm": float(h_mm),
             "seconds": time.perf_counter() - start,
             "options": graded_options(h_mm, grading, order, mirror_planes)}
    mesh = TetMesh(points_mm=points, tets=tets, tags=tags, gauge_mm=np.full(3, np.nan),
                   info=info)
    if order == 2:
        mesh = unfolded(mesh)
    curved = quadratic_volume_mm3(mesh) if order == 2 else None
    check_mesh(mesh, cad_volume_mm3=info["cad_volume_mm3"], mesh_volume_mm3=curved)
    log.info("graded gmsh P%d geometry of %s at h = %g mm: %d nodes, %d tets in %.1f s",
             order, source.label, h_mm, mesh.n_points, mesh.n_tets, info["seconds"])
    return mesh


def graded_mesh(source: SolidSource, *, h_mm: float, grading: Grading | None = Grading(),
                order: int = 2, cache_dir: str | Path | None = None,
                mirror_planes: tuple[str, ...] = ()) -> TetMesh:
    """:func:`build_graded_mesh`, through the mesh cache (key: the source's parameters and
    kind, :func:`graded_options`), with the source's gauge set."""
    from chisel.geometry.cache import MeshCache, cache_key

    cache = MeshCache(cache_dir)
    key = cache_key(source.params, kind=source.mesh_kind, mesher="gmsh",
                    options=graded_options(h_mm, grading, order, mirror_planes))
    mesh = cache.load(key)
    if mesh is None:
        mesh = build_graded_mesh(source, h_mm=h_mm, grading=grading, order=order,
                                 mirror_planes=mirror_planes)
        cache.store(key, mesh)
    return replace(mesh, gauge_mm=np.array(source.gauge_mm))
