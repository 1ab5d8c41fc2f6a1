r"""An independent reference for the clamped cylinder: axisymmetric elasticity, P4 triangles.

The axial (and radial) modes of a solid cylinder are axisymmetric, u = (u_r(r, z), u_z(r, z)),
so a 2D model in (r, z) with strains (∂_r u_r, ∂_z u_z, u_r / r, ∂_z u_r + ∂_r u_z) and the
volume element 2πr dr dz gives them without the 3D mesh, on a tensor mesh of triangles graded
geometrically (x = t^g) toward the clamped rim (r = a, z = 0) where the solution is singular.
u_r = 0 on the axis; z = 0 fully clamped. Written for the tests only (scikit-fem, nothing of
ours): with 8 × 24 cells, g = 2.5 and P4 the first frequency of a Ø10 × 25 mm steel
cylinder is within 4e-7 of the 24 × 72, g = 3 solve.
"""

from __future__ import annotations

import itertools

import numpy as np


def _graded(n: int, length: float, power: float, toward_zero: bool) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n + 1) ** power
    return t * length if toward_zero else length * (1.0 - t[::-1])


def _lame(youngs_modulus: float, poisson_ratio: float) -> tuple[float, float]:
    """Lamé's λ and μ."""
    e, nu = youngs_modulus, poisson_ratio
    return e * nu / ((1 + nu) * (1 - 2 * nu)), e / (2 * (1 + nu))


def _stiffness_form(lam: float, mu: float):
    """The axisymmetric elasticity form, strains (∂_r u_r, ∂_z u_z, u_r / r, γ_rz), 2π dropped."""
    from skfem import BilinearForm

    def strains(u, r):
        return (u.grad[0][0], u.grad[1][1], u[0] / r, u.grad[0][1] + u.grad[1][0])

    @BilinearForm
    def stiffness(u, v, w):
        a, b = strains(u, w.x[0]), strains(v, w.x[0])
        return (lam * (a[0] + a[1] + a[2]) * (b[0] + b[1] + b[2])
                + 2 * mu * (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) + mu * a[3] * b[3]) * w.x[0]

    return stiffness


def _clamped_modes_hz(m, *, youngs_modulus: float, poisson_ratio: float, density: float,
                      n_modes: int) -> np.ndarray:
    """The lowest ``n_modes`` frequencies [Hz] of the meridian ``m`` [m] clamped at z = 0
    (P4; u_r = 0 on the axis)."""
    from scipy.sparse.linalg import eigsh
    from skfem import Basis, BilinearForm, ElementTriP4, ElementVector, asm

    @BilinearForm
    def mass(u, v, w):
        return density * (u[0] * v[0] + u[1] * v[1]) * w.x[0]

    basis = Basis(m, ElementVector(ElementTriP4()), intorder=8)
    K = asm(_stiffness_form(*_lame(youngs_modulus, poisson_ratio)), basis)
    M = asm(mass, basis)
    fixed = np.concatenate([basis.get_dofs(lambda x: np.isclose(x[1], 0.0)).all(),
                            basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all("u^1")])
    free = np.setdiff1d(np.arange(basis.N), fixed)
    w2 = eigsh(K[free][:, free], k=n_modes, M=M[free][:, free], sigma=0, which="LM")[0]
    return np.sqrt(np.sort(w2)) / (2 * np.pi)


def clamped_cylinder_hz(*, radius: float, length: float, youngs_modulus: float,
                        poisson_ratio: float, density: float, n_modes: int = 2,
                        cells: tuple[int, int] = (8, 24), power: float = 2.5) -> np.ndarray:
    """The lowest ``n_modes`` axisymmetric frequencies [Hz] of a cylinder clamped at z = 0."""
    from skfem import MeshTri

    m = MeshTri.init_tensor(_graded(cells[0], radius, power, False),
                            _graded(cells[1], length, power, True))
    return _clamped_modes_hz(m, youngs_modulus=youngs_modulus, poisson_ratio=poisson_ratio,
                             density=density, n_modes=n_modes)


def _two_sided(n: int, a: float, b: float, power: float) -> np.ndarray:
    """n cells on [a, b], graded geometrically (x = t^power) toward both ends."""
    half = np.linspace(0.0, 1.0, n // 2 + 1) ** power * 0.5
    t = np.concatenate([half, 1.0 - half[::-1][1:]]) if n % 2 == 0 else np.concatenate(
        [half, 1.0 - half[::-1]])
    return a + (b - a) * np.unique(t)


def stepped_cylinder_hz(*, z_mm: list[float], radii_mm: list[float], youngs_modulus: float,
                        poisson_ratio: float, density: float, n_modes: int = 4,
                        cells_per_mm: float = 0.5, radial_cells: int = 6,
                        power: float = 2.0) -> np.ndarray:
    """The lowest ``n_modes`` axisymmetric frequencies [Hz] of coaxial cylinders stacked along
    z (section i: z_mm[i] to z_mm[i + 1], radius radii_mm[i]), clamped at z = 0.

    One tensor grid over every radius and every section end, each interval graded toward
    both its ends (so toward every re-entrant corner and the clamp rim), the cells outside
    the solid dropped: a conforming P4 mesh of the stepped meridian. With the defaults the
    error budget's stepped cylinder is within 1.4e-5 of the solve with twice the cells each
    way, the uniform one within 1e-6.
    """
    from skfem import MeshTri

    r_breaks = sorted({0.0, *radii_mm})
    r = np.unique(np.concatenate([_two_sided(radial_cells, a, b, power)
                                  for a, b in itertools.pairwise(r_breaks)]))
    z = np.unique(np.concatenate([
        _two_sided(max(4, 2 * round(cells_per_mm * (b - a) / 2)), a, b, power)
        for a, b in itertools.pairwise(z_mm)]))
    full = MeshTri.init_tensor(r * 1e-3, z * 1e-3)
    centre = full.p[:, full.t].mean(axis=1) * 1e3  # cell centroids [mm]
    section = np.clip(np.searchsorted(z_mm, centre[1]) - 1, 0, len(radii_mm) - 1)
    keep = centre[0] < np.asarray(radii_mm)[section]
    used = np.unique(full.t[:, keep])
    index = np.full(full.p.shape[1], -1)
    index[used] = np.arange(len(used))
    m = MeshTri(full.p[:, used], index[full.t[:, keep]])
    return _clamped_modes_hz(m, youngs_modulus=youngs_modulus, poisson_ratio=poisson_ratio,
                             density=density, n_modes=n_modes)


def _toward_interior(n: int, a: float, b: float, c: float, power: float) -> np.ndarray:
    """Points on [a, c] graded toward the interior point b from both sides (n cells each)."""
    left = b - (b - a) * np.linspace(1.0, 0.0, n + 1) ** power
    right = b + (c - b) * np.linspace(0.0, 1.0, n + 1) ** power
    return np.concatenate([left, right[1:]])


def step_compliance(*, radii: tuple[float, float], lengths: tuple[float, float],
                    poisson_ratio: float, clamped: bool, cells: int = 16,
                    power: float = 3.0) -> float:
    """E·C [1/m] of a stepped cylinder (radius radii[0] over z in [0, lengths[0]], then
    radii[1] up to lengths[0] + lengths[1]; radii[1] <= radii[0]) under a uniform end traction
    at the top, its bottom sliding (u_z = 0) or ``clamped``: C = uᵀf/N² − Σ l/(EA), from the
    work of the load (not the energy density), with E = 1.

    A tensor mesh of triangles graded (x = t^power) toward the step's corner and, if clamped,
    the clamp rim, from both sides; the cells outside the step are removed; P4.
    """
    from scipy.sparse.linalg import spsolve
    from skfem import (
        Basis,
        ElementTriP4,
        ElementVector,
        FacetBasis,
        LinearForm,
        MeshTri,
        asm,
        condense,
    )

    (r0, r1), (l0, l1) = radii, lengths
    r = _toward_interior(cells, 0.0, r1, r0, power) if r1 < r0 else _graded(cells, r0, power, False)
    r = np.unique(r)
    z = _toward_interior(cells, 0.0, l0, l0 + l1, power)
    if clamped:
        z = np.unique(np.concatenate([_graded(cells, 0.5 * l0, power, True),
                                      z[z > 0.5 * l0]]))
    m = MeshTri.init_tensor(r, z)
    centre = m.p[:, m.t].mean(axis=1)
    m = m.remove_elements(np.nonzero((centre[0] > r1) & (centre[1] > l0))[0])
    top = l0 + l1
    stiffness = _stiffness_form(*_lame(1.0, poisson_ratio))

    @LinearForm
    def traction(v, w):
        return v[1] * w.x[0]

    basis = Basis(m, ElementVector(ElementTriP4()), intorder=8)
    K = asm(stiffness, basis)
    f = asm(traction, FacetBasis(m, basis.elem, facets=m.facets_satisfying(
        lambda x: np.isclose(x[1], top), boundaries_only=True), intorder=8))
    bottom = basis.get_dofs(lambda x: np.isclose(x[1], 0.0))
    fixed = np.concatenate([bottom.all() if clamped else bottom.all("u^2"),
                            basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all("u^1")])
    u = np.zeros(basis.N)
    Ki, fi, _, free = condense(K, f, D=np.unique(fixed))
    u[free] = spsolve(Ki.tocsc(), fi)
    force = 0.5 * r1**2  # ∫ r dr of the unit traction (the 2π cancels with the form's)
    return float(u @ f / force**2 / (2 * np.pi) - l0 / (np.pi * r0**2) - l1 / (np.pi * r1**2))
