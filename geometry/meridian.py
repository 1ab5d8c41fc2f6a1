r"""The meridian of a round region of a solid, and its graded triangle mesh (gmsh, 2D).

Where every section of a region [z_lo, z_hi] is a disk on the axis (a body of revolution:
a step between two cylinders, a cone, a filleted shoulder), the region is its meridian
polygon in the (r, z) half-plane, r = √(A(z)/π) at the nodes of the sliced A(z), a jump of A
a horizontal edge:

    (0, z_lo) → (r_0, z_lo) → … outer profile … → (r_n, z_hi) → (0, z_hi) → axis → (0, z_lo).

Vertices within :data:`SIMPLIFY_REL` × r_max of the chord of their neighbours are dropped (a
cone's sliced nodes are collinear). :func:`meridian_mesh` meshes it with straight triangles
(the polygon is exact), graded linearly toward its singular points: the re-entrant vertices
(interior angle above 180° + :data:`REENTRANT_MIN_BEND_DEG`: u ~ ρ^0.54 at a 270° step,
Williams 1952) and, if the bottom is clamped, the clamp rim (r_0, z_lo):

.. math::

    s(d) = \min\bigl(h,\ s_0 + \kappa\, d\bigr),

d the distance to the nearest singular point, s₀ the size there, κ the slope (a geometric
mesh toward the point, as hp-FEM grades toward corners).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from chisel.geometry.sections import AreaProfile
from numpy.typing import NDArray

SIMPLIFY_REL = 1e-7  #: a vertex this close to its neighbours' chord (× r_max) is dropped
REENTRANT_MIN_BEND_DEG = 30.0  #: as :data:`chisel.geometry.singular.REENTRANT_MIN_BEND_DEG`
DISK_REL = 1e-6  #: J·2π/A² − 1 below this at every sample: the section is a disk


@dataclass(frozen=True, kw_only=True)
class Meridian:
    """The outer profile of a body of revolution about z, bottom to top [m]."""

    z: NDArray[np.float64]  #: vertex heights [m], non-decreasing (a jump repeats z), (n,)
    r: NDArray[np.float64]  #: vertex radii [m], > 0, (n,)
    clamped: bool  #: the bottom face is clamped (else it slides on z = z_lo)

    def __post_init__(self) -> None:
        if len(self.z) < 2 or np.any(np.diff(self.z) < 0.0) or np.any(self.r <= 0.0):
            raise ValueError("a meridian needs >= 2 vertices, z non-decreasing, r > 0")

    @property
    def z_lo(self) -> float:
        """Bottom face height [m]."""
        return float(self.z[0])

    @property
    def z_hi(self) -> float:
        """Top face height [m]."""
        return float(self.z[-1])

    def jumps(self) -> NDArray[np.float64]:
        """Heights of the horizontal outer edges (area jumps) [m]."""
        return self.z[1:][np.diff(self.z) == 0.0]

    def polygon(self) -> NDArray[np.float64]:
        """The closed polygon (r, z), counter-clockwise, a vertex on the axis at every jump,
        (n + 2 + n_jumps, 2) [m]."""
        outer = np.column_stack([self.r, self.z])
        axis = [[0.0, z] for z in self.jumps()[::-1]]
        return np.vstack([[0.0, self.z_lo], outer, [0.0, self.z_hi], *axis])

    def radius(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """R(z) on the outer profile [m] (at a jump: the radius below it)."""
        z = np.asarray(z, float)
        sloped = np.diff(self.z) > 0.0
        z0, z1 = self.z[:-1][sloped], self.z[1:][sloped]
        r0, r1 = self.r[:-1][sloped], self.r[1:][sloped]
        k = np.clip(np.searchsorted(z1, z, side="left"), 0, len(z1) - 1)
        t = (z - z0[k]) / (z1[k] - z0[k])
        return r0[k] + t * (r1[k] - r0[k])

    def flexibility(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """∫_{z_lo}^{z} dζ / (πR(ζ)²) at ascending ``z`` [1/m] (exact for R linear per edge:
        l / (π R₀ R₁))."""
        sloped = np.diff(self.z) > 0.0
        z0, z1 = self.z[:-1][sloped], self.z[1:][sloped]
        r0, r1 = self.r[:-1][sloped], self.r[1:][sloped]
        ends = np.concatenate([[0.0], np.cumsum((z1 - z0) / (math.pi * r0 * r1))])
        z = np.asarray(z, float)
        k = np.clip(np.searchsorted(z1, z, side="left"), 0, len(z1) - 1)
        partial_r = self.radius(z)
        return ends[k] + (z - z0[k]) / (math.pi * r0[k] * partial_r)

    def singular_points(self) -> NDArray[np.float64]:
        """(r, z) of the re-entrant vertices and, if clamped, of the clamp rim, (k, 2) [m]."""
        poly = np.vstack([[0.0, self.z_lo], np.column_stack([self.r, self.z]),
                          [0.0, self.z_hi]])
        points = [poly[1]] if self.clamped else []
        for i in range(1, len(poly) - 1):
            a, b = poly[i] - poly[i - 1], poly[i + 1] - poly[i]
            turn = math.degrees(math.atan2(a[0] * b[1] - a[1] * b[0], a @ b))
            if turn < -REENTRANT_MIN_BEND_DEG:  # a right turn on a CCW polygon: re-entrant
                points.append(poly[i])
        return np.array(points).reshape(-1, 2)


def _simplified(z: NDArray[np.float64], r: NDArray[np.float64]) -> tuple:
    """Drop vertices within :data:`SIMPLIFY_REL` × max r of their neighbours' chord."""
    keep = list(range(len(z)))
    tol = SIMPLIFY_REL * float(r.max())
    i = 1
    while i < len(keep) - 1:
        a, b, c = (np.array([r[k], z[k]]) for k in keep[i - 1:i + 2])
        chord = c - a
        distance = abs(chord[0] * (b - a)[1] - chord[1] * (b - a)[0]) / np.hypot(*chord)
        if z[keep[i]] not in (z[keep[i - 1]], z[keep[i + 1]]) and distance <= tol:
            del keep[i]
        else:
            i += 1
    return z[keep], r[keep]


def meridian_of(profile: AreaProfile, z_lo: float, z_hi: float, *, clamped: bool) -> Meridian:
    """The meridian of the disks of area ``profile`` on [z_lo, z_hi] [m] (jumps kept)."""
    inner = profile.z[1:-1][(profile.z[1:-1] > z_lo) & (profile.z[1:-1] < z_hi)]
    zs, rs = [z_lo], [float(profile.area(z_lo))]
    for z in inner:
        k = int(np.searchsorted(profile.z, z))
        below, above = float(profile.area_hi[k - 1]), float(profile.area_lo[k])
        zs += [z, z] if below != above else [z]
        rs += [below, above] if below != above else [below]
    k = min(int(np.searchsorted(profile.z, z_hi, side="left")) - 1, len(profile.area_lo) - 1)
    t = (z_hi - profile.z[k]) / (profile.z[k + 1] - profile.z[k])
    zs.append(z_hi)
    rs.append(float(profile.area_lo[k] + t * (profile.area_hi[k] - profile.area_lo[k])))
    z, r = _simplified(np.array(zs), np.sqrt(np.array(rs) / math.pi))
    return Meridian(z=z, r=r, clamped=clamped)


def is_round(profile: AreaProfile, polar_moment: AreaProfile, z_lo: float, z_hi: float) -> bool:
    """Whether every sampled section in [z_lo, z_hi] is a disk: J = A²/(2π), the least polar
    moment of any section of area A, to :data:`DISK_REL` (at the samples and just below
    each, so both sides of a jump are seen, and at the ends and the middle)."""
    inset = 1e-9 * (z_hi - z_lo)
    z = np.union1d(profile.z, polar_moment.z)
    z = np.concatenate([z, z - inset, [z_lo + inset, 0.5 * (z_lo + z_hi), z_hi - inset]])
    z = z[(z > z_lo) & (z < z_hi)]
    ratio = 2.0 * math.pi * polar_moment.area(z) / profile.area(z) ** 2
    return bool(np.all(np.abs(ratio - 1.0) <= DISK_REL))


@dataclass(frozen=True, kw_only=True)
class MeridianMesh:
    """Straight triangles of a meridian [m]."""

    points: NDArray[np.float64]  #: (2, n_points): r, z [m]
    triangles: NDArray[np.int64]  #: (3, n_triangles), counter-clockwise


def meridian_mesh(m: Meridian, *, h: float, corner_size: float, slope: float) -> MeridianMesh:
    """gmsh's triangles of ``m``: size h [m] away from the singular points, ``corner_size`` [m]
    at them, growing with ``slope`` [-] (module docstring); no triangle crosses the plane of
    a jump (a line is embedded there: A(z) is discontinuous across it)."""
    import gmsh

    poly = m.polygon()
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
        geo = gmsh.model.geo
        tags = [geo.addPoint(float(r), float(z), 0.0) for r, z in poly]
        lines = [geo.addLine(tags[i], tags[(i + 1) % len(tags)]) for i in range(len(tags))]
        surface = geo.addPlaneSurface([geo.addCurveLoop(lines)])
        cuts = []
        for z in m.jumps():
            inner = [i for i, (r, zi) in enumerate(poly) if zi == z and r > 0.0]
            axis = next(i for i, (r, zi) in enumerate(poly) if zi == z and r == 0.0)
            cuts.append(geo.addLine(tags[min(inner, key=lambda i: poly[i][0])], tags[axis]))
        geo.synchronize()
        if cuts:
            gmsh.model.mesh.embed(1, cuts, 2, surface)
        singular = m.singular_points()
        if len(singular):
            corners = [tags[int(np.argmin(np.hypot(*(poly - s).T)))] for s in singular]
            distance = gmsh.model.mesh.field.add("Distance")
            gmsh.model.mesh.field.setNumbers(distance, "PointsList", corners)
            law = gmsh.model.mesh.field.add("MathEval")
            gmsh.model.mesh.field.setString(law, "F",
                                            f"Min({h!r},{corner_size!r}+{slope!r}*F{distance})")
            gmsh.model.mesh.field.setAsBackgroundMesh(law)
        gmsh.model.mesh.generate(2)
        node_tags, coords, _ = gmsh.model.mesh.getNodes()
        _, tri_nodes = gmsh.model.mesh.getElementsByType(2)
    finally:
        gmsh.finalize()
    node_tags = np.asarray(node_tags, np.int64)
    index = np.full(node_tags.max() + 1, -1, np.int64)
    index[node_tags] = np.arange(len(node_tags))
    points = np.asarray(coords, float).reshape(-1, 3)[:, :2]
    tris = index[np.asarray(tri_nodes, np.int64).reshape(-1, 3)]
    used = np.unique(tris)
    renumber = np.full(len(points), -1, np.int64)
    renumber[used] = np.arange(len(used))
    tris, points = renumber[tris], points[used]
    a, b, c = (points[tris[:, k]] for k in range(3))
    cross = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
    tris[cross < 0] = tris[cross < 0][:, [0, 2, 1]]
    return MeridianMesh(points=np.ascontiguousarray(points.T),
                        triangles=np.ascontiguousarray(tris.T))
