"""3D elastic modes of prisms against closed forms: rod, Rayleigh–Love, torsion, bending, rigid."""

from __future__ import annotations

import math

import numpy as np
import pytest
import tolerances as tol
from chisel.fem3d import modal
from chisel.fem3d.axial import axial_groups, find_axial_modes
from chisel.fem3d.classify import ModeClasses, classify_modes
from chisel.fem3d.factor import count_eigenvalues_below
from chisel.fem3d.forms import Material
from chisel.fem3d.mesh import box_tet_mesh
from chisel.fem3d.modal import ModalSolveError, assemble, solve_modes

STEEL = Material(youngs_modulus=2.1e11, poisson_ratio=0.3, density=7850.0)
MM = 1e-3


def _axial(modes):
    kinds = classify_modes(modes).kinds
    return modes.frequencies_hz[[k for k, kind in enumerate(kinds) if kind == "axial"]]


@pytest.mark.parametrize("order, cells", [(1, (8, 16, 32)), (2, (2, 4, 8))])
def test_observed_order_on_the_exact_rod_mode(order, cells):
    """ν = 0: the free–free axial mode is exactly the rod's f = c/2L; error ~ h^(2p)."""
    mat = Material(youngs_modulus=2.1e11, poisson_ratio=0.0, density=7850.0)
    exact = mat.bar_wave_speed / (2 * 50 * MM)
    errors = []
    for nz in cells:
        mesh = box_tet_mesh(width_mm=10, depth_mm=10, length_mm=50, cells=(1, 1, nz))
        f = _axial(solve_modes(mesh, mat, order=order, n_modes=8, clamp=None))[0]
        errors.append(f / exact - 1)
    assert min(errors) > 0, f"the discrete mode must be stiffer: errors {errors}"
    rate = np.polyfit(np.log(50.0 / np.array(cells)), np.log(errors), 1)[0]
    assert rate == pytest.approx(2 * order, abs=tol.FEM3D_ORDER_ABS), f"observed rate {rate}"
    if order == 2:
        assert errors[-1] < tol.FEM3D_EXACT_ROD_REL


@pytest.fixture(scope="module")
def stubby():
    """Free–free 20 x 20 x 100 mm prism, P2, 5 mm cells."""
    mesh = box_tet_mesh(width_mm=20, depth_mm=20, length_mm=100, cells=(4, 4, 20))
    return solve_modes(mesh, STEEL, n_modes=14, clamp=None)


def test_lateral_inertia_matches_rayleigh_love(stubby):
    """3D free–free axial modes sit below n c / 2L by about the Rayleigh–Love correction."""
    f = _axial(stubby)[:2]
    n = np.arange(1, 3)
    k = n * math.pi / (100 * MM)
    rod = n * STEEL.bar_wave_speed / (2 * 100 * MM)
    r_p = 20 * MM / math.sqrt(6.0)  # polar radius of gyration of a square, sqrt(J/A)
    love = 1.0 / np.sqrt(1.0 + (0.3 * k * r_p) ** 2) - 1.0
    shift = f / rod - 1.0
    assert np.all(shift < 0), f"lateral inertia must lower the frequencies: {shift}"
    np.testing.assert_allclose(shift, love, rtol=tol.RAYLEIGH_LOVE_SHARE)


def test_torsion_matches_saint_venant(stubby):
    """Free–free torsion f_n = n/(2L) √(G J_t / (ρ I_p)), J_t = 0.1406 a⁴, I_p = a⁴/6."""
    classes = classify_modes(stubby)
    f = stubby.frequencies_hz[[k for k, kd in enumerate(classes.kinds) if kd == "torsional"]]
    a, length = 20 * MM, 100 * MM
    shear = STEEL.youngs_modulus / (2 * (1 + STEEL.poisson_ratio))
    speed = math.sqrt(shear * 0.1406 * a**4 / (STEEL.density * a**4 / 6))
    expected = np.arange(1, 3) * speed / (2 * length)
    np.testing.assert_allclose(f[:2], expected, rtol=tol.TORSION_REL)


def test_free_free_has_six_rigid_modes(stubby):
    assert len(stubby.rigid_eigenvalues) == 6
    rigid_hz = np.sqrt(np.abs(stubby.rigid_eigenvalues)) / (2 * math.pi)
    assert np.all(rigid_hz < tol.RIGID_HZ), rigid_hz
    assert stubby.frequencies_hz[0] > 1e3 * tol.RIGID_HZ


@pytest.fixture(scope="module")
def cantilever():
    """Clamped 10 x 12 x 200 mm prism, P2."""
    mesh = box_tet_mesh(width_mm=10, depth_mm=12, length_mm=200, cells=(3, 3, 40))
    return find_axial_modes(mesh, STEEL, n_axial=3)


def test_first_bending_matches_euler_bernoulli(cantilever):
    """f_1 = (1.8751²/2π) √(E I / (ρ A L⁴)) about each principal axis (I = b h³/12)."""
    f = cantilever.modes.frequencies_hz[:2]
    length, b, h = 200 * MM, 10 * MM, 12 * MM
    eb = [1.8751**2 / (2 * math.pi) * math.sqrt(STEEL.youngs_modulus * s**2 / 12
                                                 / STEEL.density / length**4) for s in (b, h)]
    assert cantilever.classes.kinds[:2] == ("bending", "bending")
    np.testing.assert_allclose(f, eb, rtol=tol.BENDING_EB_REL)


def test_clamped_axial_modes_near_the_quarter_wave_rod(cantilever):
    n = np.arange(1, 4)
    rod = (2 * n - 1) * STEEL.bar_wave_speed / (4 * 200 * MM)
    np.testing.assert_allclose(cantilever.axial_frequencies_hz, rod, rtol=tol.CLAMPED_ROD_REL)
    assert np.all(cantilever.classes.axial_energy_fraction[list(cantilever.axial)] > 0.99)


def test_every_mode_below_the_cutoff_was_found(cantilever):
    f, kinds = cantilever.modes.frequencies_hz, cantilever.classes.kinds
    below = int((f < cantilever.cutoff_hz).sum())
    assert below == cantilever.count_below_cutoff
    assert len(f) > below  # neighbours above the cutoff are listed
    for k, (lo, hi) in zip(cantilever.axial, cantilever.neighbours, strict=True):
        assert lo < k < hi and "axial" not in (kinds[lo], kinds[hi])


def test_modes_are_m_orthonormal_and_k_diagonal(cantilever):
    modes = cantilever.modes
    X, K, M = modes.shapes[modes.assembly.free_dofs], modes.assembly.stiffness, modes.assembly.mass
    np.testing.assert_allclose(X.T @ (M @ X), np.eye(modes.n_modes), atol=tol.FEM3D_ORTHO_ABS)
    scaled = (X.T @ (K @ X)) / modes.eigenvalues.max()
    np.testing.assert_allclose(scaled, np.diag(modes.eigenvalues) / modes.eigenvalues.max(),
                               atol=tol.FEM3D_ORTHO_ABS)
    assert np.all(modes.residuals <= modal.RESIDUAL_MAX)
    assert np.all(modes.shapes[modes.assembly.fixed_dofs] == 0.0)


def test_inertia_count_matches_the_spectrum(cantilever):
    f = cantilever.modes.frequencies_hz
    asm = cantilever.modes.assembly
    K, M = asm.stiffness_upper, asm.mass_upper
    for k in (0, 5, 12):
        middle = 2 * math.pi * 0.5 * (f[k] + f[k + 1])
        assert count_eigenvalues_below(K, M, middle**2) == k + 1


def test_shifted_factors_reuse_the_analysis_or_redo_it_for_a_new_pattern():
    """ShiftedFactors at σ, then at σ' (same pattern: numerical phase only), then a factor
    refactored with another pattern: every inertia is the dense spectrum's count below σ
    (numpy's eigvalsh), every solve numpy's dense one."""
    import scipy.sparse as sp
    from chisel.fem3d.factor import PardisoFactor, ShiftedFactors, upper_triangle

    rng = np.random.default_rng(1)
    n = 60
    K = sp.diags([-1.0, 2.0 + rng.random(n), -1.0], [-1, 0, 1], shape=(n, n)).tocsr()
    M = sp.diags(1.0 + rng.random(n)).tocsr()
    scale = 1.0 / np.sqrt(M.diagonal())  # K x = λ M x with M diagonal: M^-1/2 K M^-1/2
    lam = np.linalg.eigvalsh(scale[:, None] * K.toarray() * scale[None, :])
    b = rng.standard_normal(n)
    with ShiftedFactors(upper_triangle(K), upper_triangle(M)) as factors:
        for sigma in (0.5 * (lam[9] + lam[10]), 0.5 * (lam[29] + lam[30]), -1.0):
            factor = factors.at(sigma)
            assert factors.inertia_below(sigma) == int((lam < sigma).sum())
            np.testing.assert_allclose(factor.solve(b), np.linalg.solve(
                (K - sigma * M).toarray(), b), rtol=tol.FACTOR_SOLVE_REL,
                atol=tol.FACTOR_SOLVE_REL * np.abs(b).max())
    factor = PardisoFactor(upper_triangle(K + sp.eye(n)))
    try:
        D = sp.diags(2.0 + rng.random(n)).tocsr()  # a pattern of the diagonal only
        factor.refactor(upper_triangle(D))
        np.testing.assert_allclose(factor.solve(b), b / D.diagonal(),
                                   rtol=tol.FACTOR_SOLVE_REL)
    finally:
        factor.release()


def test_a_residual_above_the_bound_is_refused(monkeypatch):
    mesh = box_tet_mesh(width_mm=10, depth_mm=10, length_mm=50, cells=(1, 1, 4))
    monkeypatch.setattr(modal, "RESIDUAL_MAX", 1e-30)
    with pytest.raises(ModalSolveError, match="residuals"):
        solve_modes(mesh, STEEL, n_modes=3)


def test_superlu_and_pardiso_agree():
    mesh = box_tet_mesh(width_mm=10, depth_mm=10, length_mm=50, cells=(1, 1, 6))
    a = solve_modes(mesh, STEEL, n_modes=6, factorization="pardiso").eigenvalues
    b = solve_modes(mesh, STEEL, n_modes=6, factorization="superlu").eigenvalues
    np.testing.assert_allclose(a, b, rtol=1e-9)


@pytest.mark.parametrize("kwargs, match", [
    ({"order": 3}, "order must be one of"),
    ({"clamp": "jaws"}, "no boundary 'jaws'"),
])
def test_bad_input_is_named(kwargs, match):
    mesh = box_tet_mesh(width_mm=10, depth_mm=10, length_mm=50, cells=(1, 1, 2))
    with pytest.raises(ValueError, match=match):
        assemble(mesh, STEEL, **kwargs)


def test_material_checks_its_ranges():
    with pytest.raises(ValueError, match="poisson_ratio"):
        Material(youngs_modulus=2e11, poisson_ratio=0.5, density=7850.0)
    with pytest.raises(ValueError, match="density"):
        Material(youngs_modulus=2e11, poisson_ratio=0.3, density=0.0)


def test_coupled_mixed_modes_form_one_axial_group():
    """Veering: an axial mode split over two adjacent mixed modes counts once."""
    kinds = ("bending", "axial", "mixed", "mixed", "bending", "mixed", "axial")
    e_z = np.array([0.01, 0.99, 0.44, 0.52, 0.05, 0.3, 0.98])
    classes = ModeClasses(kinds=kinds, energy_fractions=np.column_stack([1 - e_z, 0 * e_z, e_z]),
                          circumferential_fraction=np.zeros(7),
                          effective_mass_fractions=np.zeros((7, 3)), degenerate_pairs=())
    f = np.array([100.0, 200.0, 300.0, 302.0, 400.0, 500.0, 600.0])
    assert axial_groups(classes, f) == [(1,), (2, 3), (6,)]
    far = f.copy()
    far[3] = 330.0  # 10 % apart: not one coupled pair
    assert axial_groups(classes, far) == [(1,), (6,)]
