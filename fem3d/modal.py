r"""3D elastic modes: K x = ω² M x on vector P1/P2 tetrahedra, clamped or free–free.

Public API (stable; used by ``studies``)
---------------------------------------
``assemble(mesh, material, *, order=2, clamp="clamp") -> Assembly``
    K and M [SI] condensed to the free dofs (``skfem.condense``, symmetric) and stored as their
    upper triangles (``stiffness_upper``, ``mass_upper``: half the memory; ``stiffness`` and
    ``mass`` rebuild the full matrices on access), with quadrature
    of degree 2(p−1) for K and 2p for M (both exact on straight tets; on a curved
    ``MeshTet2`` two degrees more, :func:`quadrature_degrees`); the clamp dofs are taken through the
    tagged facets, so P2 edge dofs on the clamp face are fixed too. ``clamp=None`` is
    free–free.
``solve_modes(mesh, material, *, order=2, n_modes=20, clamp="clamp", ...) -> Modes3D``
    The lowest ``n_modes`` elastic modes by ``eigsh`` in shift-invert mode, one
    factorization of K − σM (PARDISO by default), M-orthonormal.
``modes_from_assembly(assembly, *, n_modes, ...) -> Modes3D``
    The same on an existing assembly (no second assembly when more modes are needed).
``modes_below_cutoff(assembly, cutoff_hz, *, extra) -> (Modes3D, cutoff_hz, count)``
    Every mode below a cutoff (and ``extra`` above), proved complete by the inertia count,
    which shares the Lanczos factorization's symbolic analysis.
``count_modes_below(assembly, cutoff_hz) -> (cutoff_hz, count)``
    How many eigenvalues lie below a cutoff (Sylvester inertia), the completeness proof.
:class:`Modes3D`
    ``eigenvalues`` (ω² [rad²/s²]), ``frequencies_hz``, ``shapes`` (basis.N, n) with zeros on
    the clamp, ``residuals`` (‖Kx − ω²Mx‖/‖Kx‖), ``orthogonality_error`` (max |ΦᵀMΦ − I|),
    ``assembly`` (basis, mesh, matrices), ``vertex_displacements(k)`` (n_vertices, 3) [m],
    ``axial_profiles(n_slabs, modes)`` (cross-section-averaged u_z(z)).

Eigen solution. Shift-invert around σ = −(2π·``shift_hz``)², default 1 kHz: below zero, so
K − σM is positive definite for the clamped and the free–free solid alike (a free–free solid's
six rigid modes are found next to σ), and far enough below it that K − σM of a free–free solid
is not nearly singular (free–free prism: residuals 2e-7 at 10 Hz, 3e-10 at 1 kHz). Lanczos needs the
k lowest modes anyway, so the shift costs ~2 extra iterations. OpenBLAS runs on one thread
during ``eigsh`` (:func:`chisel.fem3d.factor.single_threaded_blas`). Every returned mode has
``residual <= RESIDUAL_MAX``;
otherwise :class:`ModalSolveError` is raised. Free–free: ``k = n_modes + 6`` modes are computed
and those with ω² < ``RIGID_REL``·max ω² are dropped as rigid (their ω² are kept in
``rigid_eigenvalues``).
"""

from __future__ import annotations

import functools
import logging
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import scipy.sparse as sp
from chisel.damping.rayleigh import NaturalFrequencies
from chisel.fem3d import kernels
from chisel.fem3d.factor import (
    ShiftedFactors,
    factorize,
    full_from_upper,
    single_threaded_blas,
    symmetric_operator,
    symmetric_product,
    upper_triangle,
)
from chisel.fem3d.forms import Material, mass_form, stiffness_form
from chisel.fem3d.mesh import skfem_mesh, vertex_displacements
from chisel.geometry.symmetry import AXIS, PLANES, symmetry_tag
from chisel.geometry.tetmesh import TetMesh
from numpy.typing import NDArray

log = logging.getLogger(__name__)

#: Largest accepted relative residual ‖Kx − ω²Mx‖/‖Kx‖. ARPACK at tol=0 with a direct
#: factorization gives ~1e-10 at 100k DOFs, but the lowest (bending, 60-90 Hz) mode of the
#: drawing chisel reached 1.0-1.1e-6 at 460-540k DOFs (its ‖Kx‖ is small); 1e-5 still means
#: ω² is right to ~1e-10 (quadratic in the error), far below any discretisation error here.
RESIDUAL_MAX = 1e-5
#: Rigid-body modes of a free–free solid symmetric about 0, 1, 2 mirror planes
RIGID_MODES = (6, 3, 1)
#: Largest accepted |ΦᵀMΦ − I|: Lanczos keeps orthogonality to ~1e-12 at these sizes.
ORTHOGONALITY_MAX = 1e-8
#: A free–free mode with ω² below this fraction of the largest computed ω² is rigid: rigid
#: modes come out at ~1e-12 of the elastic ones (round-off of K·rigid), elastic ones at > 1e-3.
RIGID_REL = 1e-6
ORDERS = (1, 2)
#: Extra quadrature degree on curved (isoparametric) tets, whose integrands are rational: on a
#: graded curved cylinder +2 moves the frequencies by 3e-8 against +4, +0 by up to 1.7e-5.
CURVED_EXTRA_DEGREE = 2
ASSEMBLY_METHODS = ("kernels", "skfem")
#: Lanczos vectors beyond the k wanted (ARPACK's ncv = k + this): fewer solves than ARPACK's
#: 2k + 1 (75 against 88 for k = 34 at 97k P2 dofs), fewer vectors held, the same residuals.
LANCZOS_EXTRA_VECTORS = 20


class ModalSolveError(RuntimeError):
    """The eigen solution failed its residual or orthogonality check."""


@dataclass(frozen=True)
class Assembly:
    """K and M of one mesh, order and material, condensed by the clamp, as upper triangles.

    The eigen solution reads only the upper triangles (PARDISO's symmetric factorization,
    symmetric products for ARPACK and the residuals); the full K and M are not kept, as they
    would be held through the factorization, the peak of the solve.
    """

    mesh: Any  #: skfem MeshTet [m] with named boundaries
    order: int  #: polynomial order of the vector tetrahedra (1 or 2)
    material: Material  #: E, nu, rho
    basis: Any  #: vector skfem CellBasis for the dof numbering only (no quadrature points)
    stiffness_upper: sp.csr_matrix  #: upper triangle of K_II [N/m] (free dofs), (n, n)
    mass_upper: sp.csr_matrix  #: upper triangle of M_II [kg] (free dofs), (n, n)
    fixed_dofs: NDArray[np.int64]  #: clamped dofs and normal dofs on mirror planes
    free_dofs: NDArray[np.int64]  #: the remaining dofs, ascending: row i of K_II is dof free[i]
    seconds: float  #: wall time of basis building and assembly [s]
    clamped: bool  #: whether a clamp boundary is fixed (False: free–free)
    #: the mirror planes the mesh slides on (a reduced solid: its symmetric modes only)
    mirror_planes: tuple[str, ...]

    @property
    def n_dofs(self) -> int:
        """Unconstrained degrees of freedom of the eigenproblem."""
        return len(self.free_dofs)

    @property
    def stiffness(self) -> sp.csr_matrix:
        """K_II [N/m], full, built on each access (hold it only while needed)."""
        return full_from_upper(self.stiffness_upper)

    @property
    def mass(self) -> sp.csr_matrix:
        """M_II [kg], full, built on each access (hold it only while needed)."""
        return full_from_upper(self.mass_upper)

    @property
    def n_rigid_modes(self) -> int:
        """Rigid-body modes of the pencil: 0 clamped; free–free the rigid motions symmetric
        about every mirror plane, 6 with none, 3 with one (two translations in it, the
        rotation about its normal), 1 with two (the translation along the axis)."""
        return 0 if self.clamped else RIGID_MODES[len(self.mirror_planes)]

    @property
    def n_total_dofs(self) -> int:
        """All dofs of the basis, the clamped ones included."""
        return int(self.basis.N)

    @functools.cached_property
    def mass_basis(self) -> Any:
        """Scalar CellBasis with the quadrature exact for M, for post-processing (built on
        first use: the eigen solution does not need its quadrature data)."""
        return _scalar_basis(self.mesh, self.order, quadrature_degrees(self.mesh, self.order)[1])


def quadrature_degrees(m: Any, order: int) -> tuple[int, int]:
    """(degree for K, degree for M) on mesh ``m``: exact on affine tets, +2 on curved ones."""
    extra = 0 if getattr(m, "affine", True) else CURVED_EXTRA_DEGREE
    return 2 * (order - 1) + extra, 2 * order + extra


def _scalar_basis(m: Any, order: int, intorder: int) -> Any:
    from skfem import Basis, ElementTetP1, ElementTetP2

    return Basis(m, ElementTetP2() if order == 2 else ElementTetP1(), intorder=intorder)


def _matrices(m: Any, material: Material, order: int, method: str, dofs: Any,
              free: NDArray[np.int64]) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Upper triangles of (K_II, M_II) by the block kernels or by ``skfem.asm`` on the forms.

    One matrix at a time is assembled and condensed, to bound the peak memory. The rows and
    columns of ``free`` are ascending, so condensing an upper triangle gives the condensed
    matrix's upper triangle.
    """
    from skfem import Basis, asm

    def condensed(matrix: sp.csr_matrix) -> sp.csr_matrix:
        return matrix if len(free) == dofs.N else matrix[free][:, free]

    q_k, q_m = quadrature_degrees(m, order)
    if method == "skfem":
        return tuple(condensed(upper_triangle(asm(form(material),
                                                  Basis(m, dofs.elem, intorder=q))))
                     for form, q in ((stiffness_form, q_k), (mass_form, q_m)))
    K = condensed(kernels.stiffness_matrix(dofs, _scalar_basis(m, order, q_k), material))
    return K, condensed(kernels.mass_matrix(dofs, _scalar_basis(m, order, q_m), material))


def assemble(
    mesh: TetMesh | Any, material: Material, *, order: int = 2, clamp: str | None = "clamp",
    method: str = "kernels",
) -> Assembly:
    """Assemble K and M on ``mesh`` (a :class:`TetMesh` [mm] or a skfem ``MeshTet`` [m]).

    ``method`` is ``kernels`` (:mod:`chisel.fem3d.kernels`, fast, the default) or ``skfem``
    (``skfem.asm`` on :mod:`chisel.fem3d.forms`, the reference the kernels are tested against).
    Condensing keeps the rows and columns of the free dofs, as ``skfem.condense`` does
    (symmetric, unlike ``enforce``).

    Raises
    ------
    ValueError
        If ``order`` is not 1 or 2, ``method`` is unknown, or the mesh has no boundary
        named ``clamp``.
    """
    from skfem import Basis, ElementTetP1, ElementTetP2, ElementVector

    if order not in ORDERS:
        raise ValueError(f"order must be one of {ORDERS}, got {order!r}")
    if method not in ASSEMBLY_METHODS:
        raise ValueError(f"method must be one of {ASSEMBLY_METHODS}, got {method!r}")
    m = skfem_mesh(mesh) if isinstance(mesh, TetMesh) else mesh
    if clamp is not None and clamp not in (m.boundaries or {}):
        raise ValueError(f"mesh has no boundary {clamp!r}; it has {sorted(m.boundaries or {})}")
    start = time.perf_counter()
    scalar = ElementTetP2() if order == 2 else ElementTetP1()
    dofs = Basis(m, ElementVector(scalar), quadrature=(np.zeros((3, 0)), np.zeros(0)))
    planes = mirror_planes(m)
    fixed = [dofs.get_dofs(clamp).all()] if clamp else []
    fixed += [dofs.get_dofs(symmetry_tag(plane)).all(f"u^{AXIS[plane] + 1}") for plane in planes]
    fixed = np.unique(np.concatenate(fixed) if fixed else np.zeros(0)).astype(np.int64)
    free = np.setdiff1d(np.arange(dofs.N), fixed)
    K, M = _matrices(m, material, order, method, dofs, free)
    seconds = time.perf_counter() - start
    log.info("assembled P%d: %d dofs (%d free) in %.2f s", order, dofs.N, len(free), seconds)
    return Assembly(mesh=m, order=order, material=material, basis=dofs, stiffness_upper=K,
                    mass_upper=M, fixed_dofs=fixed, free_dofs=free, seconds=seconds,
                    clamped=clamp is not None, mirror_planes=planes)


def mirror_planes(m: Any) -> tuple[str, ...]:
    """The mirror planes skfem mesh ``m`` has boundaries on (a reduced solid's, see
    :mod:`chisel.geometry.symmetry`); none for a whole solid."""
    return tuple(p for p in PLANES if symmetry_tag(p) in (m.boundaries or {}))


@dataclass(frozen=True)
class AxialProfiles:
    """Cross-section-averaged axial displacement ū_z(z) of each mode."""

    z: NDArray[np.float64]  #: slab centres [m], ascending, (n_slabs,)
    values: NDArray[np.float64]  #: ū_z in each slab [m], (n_slabs, n_modes)


@dataclass(frozen=True)
class Modes3D(NaturalFrequencies):
    """Elastic modes of a 3D solid, M-orthonormal (φᵀMφ = I); ``omega`` and
    ``frequencies_hz`` from :class:`~chisel.damping.rayleigh.NaturalFrequencies`."""

    eigenvalues: NDArray[np.float64]  #: ω² [rad²/s²], ascending, (n_modes,)
    shapes: NDArray[np.float64]  #: (basis.N, n_modes), zeros on the clamp dofs
    residuals: NDArray[np.float64]  #: ‖Kx − ω²Mx‖ / ‖Kx‖ [-], (n_modes,)
    orthogonality_error: float  #: max |ΦᵀMΦ − I| over the returned modes [-]
    assembly: Assembly  #: mesh, bases, K, M and clamp
    sigma: float  #: shift of the factorization [rad²/s²]
    rigid_eigenvalues: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    info: dict[str, Any] = field(default_factory=dict)  #: factorization, solves, timings [s]

    @property
    def n_modes(self) -> int:
        """Number of elastic modes returned."""
        return len(self.eigenvalues)

    @property
    def basis(self) -> Any:
        """The vector basis (dof numbering: ``nodal_dofs``, ``split_indices``, ``get_dofs``)."""
        return self.assembly.basis

    @property
    def mesh(self) -> Any:
        """The skfem mesh [m]."""
        return self.assembly.mesh

    @property
    def n_dofs(self) -> int:
        """Free degrees of freedom."""
        return self.assembly.n_dofs

    def vertex_displacements(self, k: int) -> NDArray[np.float64]:
        """Mode ``k`` at the mesh vertices, (n_vertices, 3) [m] (M-normalised amplitude)."""
        return vertex_displacements(self.basis, self.shapes[:, k])

    def quadrature_values(self, component: int,
                          modes: Sequence[int] | None = None) -> NDArray[np.float64]:
        """Component ``component`` (0, 1, 2: x, y, z) of the modes ``modes`` (default every
        one) at the quadrature points of ``assembly.mass_basis`` [m],
        (n_elements · n_points, n_modes), ordered as its ``dx``."""
        shapes = self.shapes if modes is None else self.shapes[:, list(modes)]
        return quadrature_operator(self.assembly, component) @ shapes

    def axial_profiles(self, n_slabs: int = 100,
                       modes: Sequence[int] | None = None) -> AxialProfiles:
        """ū_z(z) of the modes ``modes`` (default every one): u_z averaged (by quadrature)
        over ``n_slabs`` equal slabs along z.

        A slab average is the section average at its centre to O(Δz²) where ū_z is smooth.
        """
        z = np.asarray(self.assembly.mass_basis.global_coordinates())[2].ravel()
        weights = self.assembly.mass_basis.dx.ravel()
        edges = np.linspace(z.min(), z.max(), n_slabs + 1)
        slab = np.clip(np.searchsorted(edges, z, side="right") - 1, 0, n_slabs - 1)
        volume = np.bincount(slab, weights, minlength=n_slabs)
        weighted = self.quadrature_values(2, modes) * weights[:, None]
        values = np.column_stack([np.bincount(slab, column, minlength=n_slabs)
                                  for column in weighted.T]) / volume[:, None]
        return AxialProfiles(z=0.5 * (edges[1:] + edges[:-1]), values=values)


def quadrature_operator(assembly: Assembly, component: int) -> sp.csr_matrix:
    """The sparse map from dofs to one displacement component at the mass quadrature points.

    Row e · n_points + q holds the scalar basis values φ_k(x_eq) in the columns of the
    element's dofs of that component, so one sparse product evaluates every mode at once.
    """
    scalar, dofs = assembly.mass_basis, assembly.basis
    n_el, n_q = scalar.dx.shape
    ks, comps = kernels.local_dof_map(dofs.element_dofs.shape[0])
    local = np.flatnonzero(comps == component)
    values = np.array([np.asarray(scalar.basis[ks[j]][0]) for j in local])  # (n, e, q)
    rows = np.broadcast_to(np.arange(n_el * n_q).reshape(1, n_el, n_q), values.shape)
    cols = np.broadcast_to(dofs.element_dofs[local][:, :, None], values.shape)
    return sp.csr_matrix((values.ravel(), (rows.ravel(), cols.ravel())),
                         shape=(n_el * n_q, dofs.N))


def _check(K: sp.csr_matrix, M: sp.csr_matrix, w2: NDArray,
           X: NDArray) -> tuple[NDArray, float]:
    """Relative residuals and M-orthogonality error (K, M: upper triangles); raises
    :class:`ModalSolveError`."""
    KX, MX = symmetric_product(K, X), symmetric_product(M, X)
    residuals = np.linalg.norm(KX - MX * w2, axis=0) / np.linalg.norm(KX, axis=0)
    ortho = float(np.abs(X.T @ MX - np.eye(X.shape[1])).max()) if X.size else 0.0
    bad = np.flatnonzero(~(residuals <= RESIDUAL_MAX))
    if bad.size:
        raise ModalSolveError(
            f"modes {bad.tolist()} have residuals {residuals[bad].tolist()} > {RESIDUAL_MAX}"
        )
    if not ortho <= ORTHOGONALITY_MAX:
        raise ModalSolveError(f"M-orthogonality error {ortho:.3g} > {ORTHOGONALITY_MAX}")
    return residuals, ortho


def _lanczos(K, M, *, k: int, sigma: float, factor: Any) -> tuple[NDArray, NDArray, dict]:
    """``eigsh`` shift-invert around ``sigma`` with ``factor`` of K − σM (K, M: upper
    triangles; in this mode ARPACK applies M and (K − σM)⁻¹, never K itself)."""
    from scipy.sparse.linalg import LinearOperator, eigsh

    start, solves = time.perf_counter(), factor.n_solves
    op = LinearOperator(K.shape, matvec=factor.solve, dtype=np.float64)
    v0 = np.random.default_rng(0).standard_normal(K.shape[0])
    with single_threaded_blas():
        w2, X = eigsh(symmetric_operator(K), k=k, M=symmetric_operator(M), sigma=sigma,
                      which="LM", OPinv=op, v0=v0,
                      ncv=min(K.shape[0], k + LANCZOS_EXTRA_VECTORS))
    info = {"lanczos_s": time.perf_counter() - start, "n_solves": factor.n_solves - solves}
    order = np.argsort(w2)
    return w2[order], X[:, order], info


def _count_below(factors: ShiftedFactors, cutoff_hz: float) -> tuple[float, int]:
    """(cutoff [Hz], number of eigenvalues below it) by the inertia of K − (2π f_cut)² M, the
    cutoff nudged up by 0.1 % (at most 3 times) while it sits on an eigenvalue."""
    for _ in range(4):
        try:
            return cutoff_hz, factors.inertia_below((2 * math.pi * cutoff_hz) ** 2)
        except RuntimeError:
            cutoff_hz *= 1.001
    raise ModalSolveError(f"no reliable inertia count near {cutoff_hz:.6g} Hz")


def count_modes_below(assembly: Assembly, cutoff_hz: float) -> tuple[float, int]:
    """(cutoff [Hz], number of eigenvalues below it): :func:`_count_below` on a factorization
    of its own (a solve after it: :func:`modes_below_cutoff`).

    Raises
    ------
    ModalSolveError
        If no nudged cutoff gave a reliable count (PARDISO perturbed pivots every time).
    """
    with ShiftedFactors(assembly.stiffness_upper, assembly.mass_upper) as factors:
        return _count_below(factors, cutoff_hz)


def _fix_signs(X: NDArray[np.float64]) -> NDArray[np.float64]:
    """Make each mode's largest-magnitude entry positive (reproducible shapes)."""
    idx = np.argmax(np.abs(X), axis=0)
    return X * np.sign(X[idx, np.arange(X.shape[1])])


def modes_from_assembly(
    assembly: Assembly, *, n_modes: int, shift_hz: float = 1000.0, factorization: str = "pardiso",
    factors: ShiftedFactors | None = None,
) -> Modes3D:
    """The lowest ``n_modes`` elastic modes of an assembled solid (see module docstring).

    ``factors``: PARDISO factorizations of this assembly's pencil to reuse (the symbolic
    analysis of an inertia count just made); ``factorization`` is then PARDISO.
    """
    free_free = assembly.n_rigid_modes > 0
    k = n_modes + assembly.n_rigid_modes
    if not 1 <= k < assembly.n_dofs:
        raise ValueError(f"n_modes must be in [1, "
                         f"{assembly.n_dofs - assembly.n_rigid_modes - 1}], got {n_modes}")
    K, M = assembly.stiffness_upper, assembly.mass_upper
    sigma = -((2.0 * math.pi * shift_hz) ** 2)
    start = time.perf_counter()
    factor = factors.at(sigma) if factors is not None else factorize(K, M, sigma,
                                                                      method=factorization)
    factored = time.perf_counter()
    try:
        w2, X, info = _lanczos(K, M, k=k, sigma=sigma, factor=factor)
    finally:
        if factors is None:
            factor.release()
    info = {"factorization": factorization, "factorize_s": factored - start, **info}
    rigid = np.zeros(0)
    if free_free:
        is_rigid = w2 < RIGID_REL * w2.max()
        rigid, w2, X = w2[is_rigid], w2[~is_rigid], X[:, ~is_rigid]
    residuals, ortho = _check(K, M, w2, X)
    shapes = np.zeros((assembly.n_total_dofs, len(w2)))
    shapes[assembly.free_dofs] = _fix_signs(X)
    log.info("%d modes, %.1f-%.1f Hz, max residual %.2g", len(w2),
             math.sqrt(max(w2[0], 0)) / 2 / math.pi, math.sqrt(w2[-1]) / 2 / math.pi,
             residuals.max(initial=0.0))
    return Modes3D(eigenvalues=w2, shapes=shapes, residuals=residuals, orthogonality_error=ortho,
                   assembly=assembly, sigma=sigma, rigid_eigenvalues=rigid, info=info)


def modes_below_cutoff(assembly: Assembly, cutoff_hz: float, *, extra: int,
                       factorization: str = "pardiso") -> tuple[Modes3D, float, int]:
    """Every elastic mode below ``cutoff_hz`` and ``extra`` above it, proved complete by the
    inertia count; the count and the Lanczos shift share one symbolic analysis (PARDISO).

    Returns
    -------
    (Modes3D, cutoff [Hz] as nudged by :func:`count_modes_below`, eigenvalues below it)

    Raises
    ------
    ModalSolveError
        If the modes computed below the cutoff are fewer than the inertia count says.
    """
    start = time.perf_counter()
    with ShiftedFactors(assembly.stiffness_upper, assembly.mass_upper) as factors:
        cutoff_hz, count = _count_below(factors, cutoff_hz)
        counted = time.perf_counter() - start
        log.info("cutoff %.0f Hz: %d eigenvalues below (inertia)", cutoff_hz, count)
        modes = modes_from_assembly(assembly, n_modes=count - assembly.n_rigid_modes + extra,
                                    factorization=factorization,
                                    factors=factors if factorization == "pardiso" else None)
    found = int((modes.frequencies_hz < cutoff_hz).sum()) + len(modes.rigid_eigenvalues)
    if found != count:
        raise ModalSolveError(
            f"missed modes: {found} computed below {cutoff_hz:.0f} Hz, inertia says {count}")
    return replace(modes, info={"count_s": counted, **modes.info}), cutoff_hz, count


def solve_modes(
    mesh: TetMesh | Any,
    material: Material,
    *,
    order: int = 2,
    n_modes: int = 20,
    clamp: str | None = "clamp",
    shift_hz: float = 1000.0,
    factorization: str = "pardiso",
) -> Modes3D:
    """Assemble and solve for the lowest ``n_modes`` elastic modes.

    Parameters
    ----------
    mesh
        :class:`TetMesh` [mm] with a ``clamp`` tag, or a skfem ``MeshTet`` [m].
    material
        E, nu, rho.
    order
        1 or 2 (P2, the default: P1 tets converge poorly for vibration and lock in bending).
    n_modes
        Elastic modes wanted (rigid modes of a free–free solid are extra and dropped).
    clamp
        Boundary whose facets are fixed (all components), or None for free–free.
    shift_hz
        The shift σ = −(2π·shift_hz)² [rad²/s²] of the factorization.
    factorization
        ``pardiso`` (MKL, default) or ``superlu``.

    Returns
    -------
    Modes3D
    """
    return modes_from_assembly(assemble(mesh, material, order=order, clamp=clamp),
                               n_modes=n_modes, shift_hz=shift_hz, factorization=factorization)
