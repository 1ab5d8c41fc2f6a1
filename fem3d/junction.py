r"""Static compliance of one region of the solid against the rod: an axisymmetric or 3D solve.

A region [z_lo, z_hi] (a section step, a groove, a taper, the clamped end) is solved alone
under a static axial force N: its top face (a section of a prismatic part, or the free end)
carries the uniform traction N/A, its bottom face either slides on z = z_lo (u_z = 0, free to
contract: the 1D rod's support, exact for a prismatic part) or is clamped (u = 0). With ū(z)
the section-mean axial displacement and u₁(z) = N∫dz/(EA) the rod's,

.. math::

    \Delta c(z) = \frac{\bar u(z) - u_1(z)}{N},\qquad
    C = \Delta c(z_{hi}) = \frac{2U}{N^2} - \int_{z_{lo}}^{z_{hi}}\frac{dz}{EA}

(the top's mean displacement is the work of the uniform traction, 2U/N), the region's extra
flexibility, cumulative in z (:class:`chisel.fem1d.informed.SeriesCompliance` takes it as
numbers). ū is the right 1D displacement: by Betti's theorem the region's end displacement
under axial loads spread over its sections (the rod's inertia, ρω²ū A dz) is their work on
the static ū, so a rod whose static displacement is ū(z) responds as the solid to any such
load, to first order in its variation; and the kinetic energy of the axial motion is
½∫ρAū̇². ū jumps at a jump of A (the part of the larger section outside the smaller one lags);
the rod splits such a jump between the elements on either side. Far from a feature ū = u₁ and
Δc stays flat. ū − u₁ is the least-squares fit, over the quadrature points weighted by their
volumes, of a function of z linear between nodes and jumping at the jumps of A
(:func:`fitted_excess`): u₁ is subtracted point by point, so only the variation of u_z over
the section is averaged. Everything is solved with E = 1 and N/A = 1 and stored as E·Δc
[1/m]: the compliance of a linear solid is ∝ 1/E; only the dimensionless ν enters.

* :func:`axisymmetric_compliance`: a round region (:class:`chisel.geometry.meridian.Meridian`),
  vector P``degree`` triangles in (r, z), strains (∂_r u_r, ∂_z u_z, u_r/r, ∂_z u_r + ∂_r u_z),
  volume 2πr dr dz; u_r = 0 on the axis.
* :func:`solid_compliance`: any region, a graded curved P2 tet mesh of the slab
  (:func:`chisel.geometry.graded_mesh.build_graded_mesh`); the sliding bottom is held against
  the in-plane rigid motions by three dofs (u_x, u_y at one vertex, u_y at another): the load
  is orthogonal to them, so they carry no force.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from chisel.geometry.meridian import Meridian
    from chisel.geometry.sections import AreaProfile
    from chisel.geometry.tetmesh import TetMesh

#: A jump's two fit nodes sit this far either side of it [m]: a rod node at the jump takes the
#: mean of both sides, so the jump is split between the elements above and below it.
JUMP_OFFSET_M = 1e-7
#: A change of A(z) across a node of the slab's profile above this (relative) is a jump (the
#: two sides of a node inside a taper differ by its slope × 1e-9 of the region's length).
JUMP_REL = 1e-6


@dataclass(frozen=True, kw_only=True)
class AxisymmetricResolution:
    """Mesh of an axisymmetric solve, relative to the region's smallest radius r_min."""

    degree: int = 3  #: polynomial degree of the triangles (P3: E·C within 1e-5 of P4)
    h_rel: float = 0.5  #: size away from the singular points, × r_min [-]
    fit_rel: float = 0.1  #: node spacing of the fit of ū − u₁, × r_min [-]
    corner_rel: float = 2e-4  #: size at a singular point, × r_min [-]
    slope: float = 0.25  #: growth of the size with the distance to it [-]

    def __post_init__(self) -> None:
        if self.degree not in (2, 3, 4):
            raise ValueError(f"degree must be one of 2, 3, 4, got {self.degree!r}")
        for name in ("h_rel", "fit_rel", "corner_rel", "slope"):
            value = getattr(self, name)
            if not 0.0 < value <= 10.0:
                raise ValueError(f"{name} must be in (0, 10], got {value!r}")

    def refined(self, factor: float = 2.0) -> AxisymmetricResolution:
        """Every size divided by ``factor`` (the slope too: more layers toward a corner)."""
        return AxisymmetricResolution(degree=self.degree, h_rel=self.h_rel / factor,
                                      corner_rel=self.corner_rel / factor,
                                      slope=self.slope / factor, fit_rel=self.fit_rel)


@dataclass(frozen=True, kw_only=True)
class RegionCompliance:
    """Extra flexibility of a region against the rod, E-normalised, z from its bottom."""

    z: NDArray[np.float64]  #: heights above the region's bottom [m], ascending, (n,)
    flexibility: NDArray[np.float64]  #: E·Δc(z) [1/m], 0 at z = 0, (n,)
    rod_flexibility: float  #: E·∫dz/A over the region, the rod's own [1/m]
    dofs: int  #: unknowns of the solve
    seconds: float  #: wall time (meshing excluded) [s]

    @property
    def total(self) -> float:
        """E·C [1/m]: the region's extra flexibility."""
        return float(self.flexibility[-1])


def fit_nodes(length: float, jumps: NDArray[np.float64], spacing: float
              ) -> list[NDArray[np.float64]]:
    """The nodes of the piecewise-linear fit of ū − u₁: on each piece between the region's
    ends and its jumps, equally spaced at most ``spacing`` apart [m]."""
    ends = np.concatenate([[0.0], np.sort(jumps[(jumps > 0.0) & (jumps < length)]), [length]])
    return [np.linspace(a, b, max(1, math.ceil((b - a) / spacing - 1e-9)) + 1)
            for a, b in itertools.pairwise(ends)]


def fitted_excess(z_q: NDArray[np.float64], excess_q: NDArray[np.float64],
                  weights_q: NDArray[np.float64], pieces: list[NDArray[np.float64]]
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The volume-weighted least-squares fit of ``excess_q`` at the quadrature points by a
    function of z, linear between the nodes of each piece and free to jump between pieces:
    (nodes, values), a jump's two nodes :data:`JUMP_OFFSET_M` either side of it.

    It is the L2 projection of ū − u₁ on that space (∫ over the solid, weights ``weights_q``):
    the section means, without binning points of tets cut by a bin's planes.
    """
    z, w, v = z_q.ravel(), excess_q.ravel(), weights_q.ravel()
    nodes, values = [], []
    for k, grid in enumerate(pieces):
        inside = (z >= grid[0]) & ((z < grid[-1]) | (k == len(pieces) - 1))
        n = len(grid)
        t = np.clip(np.searchsorted(grid, z[inside], side="right") - 1, 0, n - 2)
        s = (z[inside] - grid[t]) / (grid[t + 1] - grid[t])
        a, b, vi, wi = 1.0 - s, s, v[inside], w[inside]
        # normal equations of the hat functions (tridiagonal; some rules' weights are < 0)
        normal = np.diag(np.bincount(t, vi * a * a, n) + np.bincount(t + 1, vi * b * b, n))
        off = np.bincount(t, vi * a * b, n - 1)
        normal += np.diag(off, 1) + np.diag(off, -1)
        rhs = np.bincount(t, vi * a * wi, n) + np.bincount(t + 1, vi * b * wi, n)
        values.append(np.linalg.solve(normal, rhs))
        shift = np.zeros(len(grid))
        shift[0] = JUMP_OFFSET_M if k else 0.0
        shift[-1] = -JUMP_OFFSET_M if k < len(pieces) - 1 else 0.0
        nodes.append(grid + shift)
    return np.concatenate(nodes), np.concatenate(values)


def _compliance(nodes: NDArray[np.float64], means: NDArray[np.float64], *, force: float,
                work: float, flexibility: float, dofs: int, start: float) -> RegionCompliance:
    """The region's E·Δc from the fit of ū − u₁ at its nodes, its ends set to their exact
    values: 0 at the bottom (u_z = 0 there), C at the top (its mean u_z is the work / N)."""
    values = means / force
    values[0], values[-1] = 0.0, work / force**2 - flexibility
    return RegionCompliance(z=nodes, flexibility=values, rod_flexibility=flexibility, dofs=dofs,
                            seconds=time.perf_counter() - start)


def axisymmetric_compliance(meridian: Meridian, *, poisson_ratio: float,
                            resolution: AxisymmetricResolution = AxisymmetricResolution()
                            ) -> RegionCompliance:
    """E·Δc(z) of the body of revolution ``meridian`` (module docstring)."""
    from chisel.geometry.meridian import meridian_mesh
    from scipy.sparse.linalg import spsolve
    from skfem import (
        Basis,
        BilinearForm,
        ElementTriP2,
        ElementTriP3,
        ElementTriP4,
        ElementVector,
        FacetBasis,
        LinearForm,
        MeshTri,
        asm,
        condense,
    )

    elements = {2: ElementTriP2, 3: ElementTriP3, 4: ElementTriP4}
    r_min = float(meridian.r.min())
    mm = meridian_mesh(meridian, h=resolution.h_rel * r_min,
                       corner_size=resolution.corner_rel * r_min, slope=resolution.slope)
    start = time.perf_counter()
    z_lo, z_hi = meridian.z_lo, meridian.z_hi
    m = MeshTri(mm.points, mm.triangles)
    tol = 1e-9 * (z_hi - z_lo)
    m = m.with_boundaries({"bottom": lambda x: np.abs(x[1] - z_lo) < tol,
                           "top": lambda x: np.abs(x[1] - z_hi) < tol,
                           "axis": lambda x: np.abs(x[0]) < tol})
    nu = poisson_ratio
    lam, mu = nu / ((1 + nu) * (1 - 2 * nu)), 1.0 / (2 * (1 + nu))  # E = 1
    basis = Basis(m, ElementVector(elements[resolution.degree]()),
                  intorder=2 * resolution.degree)

    def strains(u: Any, r: Any) -> tuple:
        return u.grad[0][0], u.grad[1][1], u[0] / r, u.grad[0][1] + u.grad[1][0]

    def density(a: tuple, b: tuple) -> Any:
        return (lam * (a[0] + a[1] + a[2]) * (b[0] + b[1] + b[2])
                + 2 * mu * (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) + mu * a[3] * b[3])

    @BilinearForm
    def stiffness(u, v, w):
        return density(strains(u, w.x[0]), strains(v, w.x[0])) * 2 * math.pi * w.x[0]

    @LinearForm
    def traction(v, w):
        return v[1] * 2 * math.pi * w.x[0]

    K = asm(stiffness, basis)
    top = FacetBasis(m, basis.elem, facets=m.boundaries["top"], intorder=2 * resolution.degree)
    f = asm(traction, top)
    fixed = [basis.get_dofs("axis").all("u^1"),
             basis.get_dofs("bottom").all() if meridian.clamped
             else basis.get_dofs("bottom").all("u^2")]
    u = np.zeros(basis.N)
    Ki, fi, _, interior = condense(K, f, D=np.unique(np.concatenate(fixed)))
    u[interior] = spsolve(Ki.tocsc(), fi)
    force = math.pi * meridian.r[-1] ** 2  # N = σA with σ = 1
    x = np.asarray(basis.global_coordinates())
    u_z = np.asarray(basis.interpolate(u))[1]
    rod = force * meridian.flexibility(x[1].ravel()).reshape(x[1].shape)
    pieces = fit_nodes(z_hi - z_lo, meridian.jumps() - z_lo, resolution.fit_rel * r_min)
    nodes, means = fitted_excess(x[1] - z_lo, u_z - rod, 2 * math.pi * x[0] * basis.dx, pieces)
    return _compliance(nodes, means, force=force, work=float(f @ u),
                       flexibility=float(meridian.flexibility(np.array([z_hi]))[0]),
                       dofs=len(interior), start=start)


def _rigid_in_plane(basis: Any, bottom_vertices: NDArray[np.int64], x: NDArray) -> NDArray:
    """u_x, u_y of the bottom vertex of least x and u_y of the one of largest x: the three
    dofs that stop the in-plane translations and the rotation about z of a sliding bottom."""
    first = bottom_vertices[np.argmin(x[0, bottom_vertices])]
    last = bottom_vertices[np.argmax(x[0, bottom_vertices])]
    return np.array([basis.nodal_dofs[0, first], basis.nodal_dofs[1, first],
                     basis.nodal_dofs[1, last]])


def solid_compliance(mesh: TetMesh, *, poisson_ratio: float, clamped: bool,
                     profile: AreaProfile, fit_spacing: float) -> RegionCompliance:
    """E·Δc(z) of a slab meshed with tags ``clamp`` (its bottom, z = 0) and ``impact`` (its
    top), curved P2; ``profile`` is the slab's A(z) [m, m^2] from z = 0, ``fit_spacing`` the
    node spacing of the fit of ū − u₁ [m] (at least the mesh size: each node's support must
    hold whole tets across the section) (module docstring)."""
    from chisel.fem3d.factor import PardisoFactor, single_threaded_blas
    from chisel.fem3d.forms import Material
    from chisel.fem3d.kernels import stiffness_matrix
    from chisel.fem3d.mesh import skfem_mesh
    from chisel.fem3d.modal import quadrature_degrees
    from skfem import Basis, ElementTetP2, ElementVector, FacetBasis, LinearForm, asm

    start = time.perf_counter()
    m = skfem_mesh(mesh)
    q = quadrature_degrees(m, 2)[0]
    dofs = Basis(m, ElementVector(ElementTetP2()), quadrature=(np.zeros((3, 0)), np.zeros(0)))
    scalar = Basis(m, ElementTetP2(), intorder=q)
    material = Material(youngs_modulus=1.0, poisson_ratio=poisson_ratio, density=1.0)
    bottom = dofs.get_dofs("clamp")
    if clamped:
        fixed = bottom.all()
    else:
        vertices = np.unique(m.facets[:, m.boundaries["clamp"]])
        fixed = np.concatenate([bottom.all("u^3"), _rigid_in_plane(dofs, vertices, m.p)])
    free = np.setdiff1d(np.arange(dofs.N), fixed)

    @LinearForm
    def traction(v, w):
        return v[2]

    top = FacetBasis(m, dofs.elem, facets=m.boundaries["impact"], intorder=q)
    f = asm(traction, top)
    force = float(top.dx.sum())
    K = stiffness_matrix(dofs, scalar, material)[free][:, free]
    with single_threaded_blas():
        factor = PardisoFactor(K)
        u = np.zeros(dofs.N)
        u[free] = factor.solve(f[free])
        factor.release()
    z = np.asarray(scalar.global_coordinates())[2]
    u_z = np.asarray(scalar.interpolate(u[dofs.split_indices()[2]]))
    length = float(m.p[2].max())
    below, above = profile.area_hi[:-1], profile.area_lo[1:]
    jumps = profile.z[1:-1][np.abs(above - below) > JUMP_REL * np.maximum(above, below)]
    edges = np.union1d(np.linspace(0.0, length, 2 + math.ceil(length / 1e-4)), profile.z)
    cumulative = np.concatenate([[0.0], np.cumsum(profile.element_integrals(edges)[1])])
    rod = force * np.interp(z, edges, cumulative)
    nodes, means = fitted_excess(z, u_z - rod, scalar.dx, fit_nodes(length, jumps, fit_spacing))
    return _compliance(nodes, means, force=force, work=float(f[free] @ u[free]),
                       flexibility=float(cumulative[-1]), dofs=len(free), start=start)
