r"""Static compliance of one region of the solid against the rod: an axisymmetric or 3D solve.

A region [z_lo, z_hi] (a section step, a groove, a taper, the clamped end) is solved alone
under a static axial force N: its top face (a section of a prismatic part, or the free end)
carries the uniform traction N/A, its bottom face either slides on z = z_lo (u_z = 0, free to
contract: the 1D rod's support, exact for a prismatic part) or is clamped (u = 0). With the
strain energy density e and the rod's e₁ = N²/(2EA(z)²) at every quadrature point,

.. math::

    \Delta c(z) = \frac{2}{N^2}\sum_{q:\,z_q < z} (e_q - e_{1,q})\,dV_q ,\qquad
    C = \Delta c(z_{hi}) = \frac{2U}{N^2} - \int_{z_{lo}}^{z_{hi}}\frac{dz}{EA},

the region's extra flexibility, cumulative in z (:class:`chisel.fem1d.informed.SeriesCompliance`
takes it as numbers). Far from a feature e = e₁ (uniform stress) and Δc stays flat. The
binned sum needs a mesh that does not cross the plane of a jump of A(z), where e₁ is
discontinuous: the meridian mesh has a line there; a 3D slab's tets do cross it, so its C is
taken from the work of the load (2U = uᵀf) and the binned sum's shortfall put back at the
jumps. Everything is solved with E = 1 and N/A = 1 and stored as E·Δc [1/m]: the compliance
of a linear solid is ∝ 1/E; only the dimensionless ν enters.

* :func:`axisymmetric_compliance`: a round region (:class:`chisel.geometry.meridian.Meridian`),
  vector P``degree`` triangles in (r, z), strains (∂_r u_r, ∂_z u_z, u_r/r, ∂_z u_r + ∂_r u_z),
  volume 2πr dr dz; u_r = 0 on the axis.
* :func:`solid_compliance`: any region, a graded curved P2 tet mesh of the slab
  (:func:`chisel.geometry.graded_mesh.build_graded_mesh`); the sliding bottom is held against
  the in-plane rigid motions by three dofs (u_x, u_y at one vertex, u_y at another): the load
  is orthogonal to them, so they carry no force.
"""

from __future__ import annotations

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

BIN_M = 1e-4  #: spacing of the z grid Δc is tabulated on [m]


@dataclass(frozen=True, kw_only=True)
class AxisymmetricResolution:
    """Mesh of an axisymmetric solve, relative to the region's smallest radius r_min."""

    degree: int = 3  #: polynomial degree of the triangles (P3: E·C within 1e-5 of P4)
    h_rel: float = 0.5  #: size away from the singular points, × r_min [-]
    corner_rel: float = 2e-4  #: size at a singular point, × r_min [-]
    slope: float = 0.25  #: growth of the size with the distance to it [-]

    def refined(self, factor: float = 2.0) -> AxisymmetricResolution:
        """Every size divided by ``factor`` (the slope too: more layers toward a corner)."""
        return AxisymmetricResolution(degree=self.degree, h_rel=self.h_rel / factor,
                                      corner_rel=self.corner_rel / factor,
                                      slope=self.slope / factor)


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


def bin_edges(length: float, breaks: NDArray[np.float64]) -> NDArray[np.float64]:
    """The z grid of Δc on [0, ``length``] [m]: every :data:`BIN_M` and at ``breaks``."""
    n = max(1, math.ceil(length / BIN_M - 1e-9))
    inner = breaks[(breaks > 0.0) & (breaks < length)]
    return np.union1d(np.linspace(0.0, length, n + 1), inner)


def cumulative_excess(z_q: NDArray[np.float64], excess_q: NDArray[np.float64],
                      edges: NDArray[np.float64]) -> NDArray[np.float64]:
    """Σ_{z_q < edge} excess_q at each of ``edges`` (the excess of every quadrature point
    assigned to the bin holding it), (n_edges,)."""
    k = np.clip(np.searchsorted(edges, z_q.ravel(), side="right") - 1, 0, len(edges) - 2)
    bins = np.bincount(k, weights=excess_q.ravel(), minlength=len(edges) - 1)
    return np.concatenate([[0.0], np.cumsum(bins)])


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
    field = basis.interpolate(u)
    x = np.asarray(basis.global_coordinates())
    eps = strains(field, x[0])
    energy = 0.5 * density(eps, eps) * 2 * math.pi * x[0] * basis.dx
    rod = 0.5 * (force / (math.pi * meridian.radius(x[1]) ** 2)) ** 2 \
        * 2 * math.pi * x[0] * basis.dx
    edges = bin_edges(z_hi - z_lo, meridian.z - z_lo)
    excess = cumulative_excess(x[1] - z_lo, 2.0 * (energy - rod) / force**2, edges)
    return RegionCompliance(z=edges, flexibility=excess,
                            rod_flexibility=float(meridian.flexibility(np.array([z_hi]))[0]),
                            dofs=len(interior), seconds=time.perf_counter() - start)


def _rigid_in_plane(basis: Any, bottom_vertices: NDArray[np.int64], x: NDArray) -> NDArray:
    """u_x, u_y of the bottom vertex of least x and u_y of the one of largest x: the three
    dofs that stop the in-plane translations and the rotation about z of a sliding bottom."""
    first = bottom_vertices[np.argmin(x[0, bottom_vertices])]
    last = bottom_vertices[np.argmax(x[0, bottom_vertices])]
    return np.array([basis.nodal_dofs[0, first], basis.nodal_dofs[1, first],
                     basis.nodal_dofs[1, last]])


def solid_compliance(mesh: TetMesh, *, poisson_ratio: float, clamped: bool,
                     profile: AreaProfile) -> RegionCompliance:
    """E·Δc(z) of a slab meshed with tags ``clamp`` (its bottom, z = 0) and ``impact`` (its
    top), curved P2; ``profile`` is the slab's A(z) [m, m^2] from z = 0 (module docstring)."""
    from chisel.fem3d.factor import PardisoFactor, single_threaded_blas
    from chisel.fem3d.forms import Material, lame_parameters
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
    lam, mu = lame_parameters(1.0, poisson_ratio)
    grads = [scalar.interpolate(u[i]).grad for i in dofs.split_indices()]
    strain = [[0.5 * (grads[a][b] + grads[b][a]) for b in range(3)] for a in range(3)]
    trace = strain[0][0] + strain[1][1] + strain[2][2]
    density = 0.5 * lam * trace**2 + mu * sum(strain[a][b] ** 2 for a in range(3)
                                              for b in range(3))
    z = np.asarray(scalar.global_coordinates())[2]
    rod = 0.5 * (force / profile.area(z)) ** 2
    length = float(m.p[2].max())
    edges = bin_edges(length, profile.z)
    excess = cumulative_excess(z, 2.0 * (density - rod) * scalar.dx / force**2, edges)
    flex = float(profile.element_integrals(np.array([0.0, length]))[1][0])
    total = float(f[free] @ u[free]) / force**2 - flex
    return RegionCompliance(z=edges, flexibility=excess + _at_jumps(total - excess[-1], profile,
                                                                    edges),
                            rod_flexibility=flex, dofs=len(free),
                            seconds=time.perf_counter() - start)


def _at_jumps(mismatch: float, profile: AreaProfile, edges: NDArray[np.float64]
              ) -> NDArray[np.float64]:
    """The binned excess's shortfall against the work of the load, put back as steps at the
    jumps of A(z) (weights |1/A₊ − 1/A₋|), or linearly in z if there is none (0 at z = 0).

    A tet crossing a jump's plane has quadrature points on both sides of a discontinuous
    e₁, an O(h) error of the binned sum alone; the work uᵀf has no such error.
    """
    below, above = profile.area_hi[:-1], profile.area_lo[1:]
    jump = np.abs(1.0 / above - 1.0 / below)
    where = profile.z[1:-1][jump > 0.0]
    if not len(where):
        return mismatch * edges / edges[-1]
    weights = jump[jump > 0.0] / jump.sum()
    return mismatch * np.sum(weights[:, None] * (edges[None, :] > where[:, None]), axis=0)
