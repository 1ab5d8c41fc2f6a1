"""The 1D rod: analytic fixed-free rod, convergence order, eigen routes, Table 1."""

from __future__ import annotations

import math

import numpy as np
import pytest
import tolerances as tol
from chisel.fem1d import (
    FINE_ELEMENT_LENGTH,
    PAPER_ELEMENTS,
    chisel_rod,
    converged_rod,
    rod_modes,
    state_space_frequencies,
    uniform_rod,
)
from chisel.studies.paper import PAPER

E, RHO = 2.1e11, 7850.0
C = math.sqrt(E / RHO)


def _uniform(n: int):
    return uniform_rod(length=0.25, area=1e-4, youngs_modulus=E, density=RHO, n_elements=n)


def test_uniform_rod_converges_at_order_two():
    levels = [8, 16, 32, 64]
    exact = np.array([(2 * k - 1) * C / (4 * 0.25) for k in (1, 2, 3)])
    errors = np.array([rod_modes(_uniform(n), 3).frequencies_hz / exact - 1 for n in levels])
    assert np.all(errors > 0)  # consistent mass and linear elements bound from above
    for k in range(3):
        rate = np.polyfit(np.log(0.25 / np.array(levels)), np.log(errors[:, k]), 1)[0]
        assert rate == pytest.approx(2.0, abs=tol.ORDER_ABS), f"mode {k + 1}: rate {rate}"
    assert errors[-1, 0] < 1e-4  # 64 elements: first mode within 0.01 % of (2n−1)c/4L


def test_eigh_and_state_space_qr_agree(chisel):
    rod = chisel_rod(chisel)
    lam = state_space_frequencies(rod, 15)
    assert np.abs(lam.real).max() < 1e-6 * np.abs(lam).max()  # undamped: purely imaginary
    assert lam.imag == pytest.approx(rod_modes(rod).omega, rel=tol.EIG_ROUTES_REL)


def test_modes_are_mass_orthonormal(chisel):
    rod = chisel_rod(chisel)
    modes = rod_modes(rod)
    M, K = rod.matrices()
    phi = modes.shapes
    assert phi.T @ M @ phi == pytest.approx(np.eye(rod.n_dofs), abs=tol.ORTHO_ABS)
    offdiag = phi.T @ K @ phi - np.diag(modes.eigenvalues)
    assert np.abs(offdiag).max() < tol.ORTHO_ABS * modes.eigenvalues.max()


def test_paper_discretisation_has_a_node_at_the_gauge(chisel):
    rod = chisel_rod(chisel, elements_per_section=PAPER_ELEMENTS)
    assert rod.n_dofs == 15 and len(rod.lengths) == 15
    assert rod.gauge_node == 10  # the paper's node 11
    ram_top = (chisel.upper_shank_length_mm + chisel.lower_shank_length_mm) * 1e-3
    assert rod.x[rod.gauge_node] == pytest.approx(ram_top + chisel.ram_length_mm * 0.5e-3)
    assert rod.element_sections.count("tip") == 3
    assert rod.lengths[-3:] == pytest.approx([0.010] * 3)


def test_default_chisel_reproduces_table1(chisel):
    f = rod_modes(chisel_rod(chisel), 4).frequencies_hz
    assert f == pytest.approx(PAPER["table1_hz"], rel=tol.TABLE1_REL)


def test_element_areas_keep_mass_and_flexibility(chisel):
    rod = chisel_rod(chisel)
    tip = slice(12, 15)
    assert np.all(rod.stiffness_area[tip] < rod.mass_area[tip])  # harmonic < arithmetic mean
    mass = float(np.sum(rod.mass_area * rod.lengths))
    from chisel.geometry import volume_m3

    assert mass == pytest.approx(volume_m3(chisel), rel=1e-12)


def test_gauge_section_needs_two_elements(chisel):
    with pytest.raises(ValueError, match="at least 2 elements"):
        chisel_rod(chisel, elements_per_section=(4, 4, 1, 3))
    with pytest.raises(ValueError, match="elements_per_section must hold 4"):
        chisel_rod(chisel, elements_per_section=(4, 4, 4))


@pytest.mark.parametrize("ram_length_mm", [None, 300.0])
def test_converged_rod_follows_the_chisel_and_is_converged(chisel, ram_length_mm):
    p = chisel if ram_length_mm is None else chisel.with_values(ram_length_mm=ram_length_mm)
    rod = converged_rod(p)
    assert rod.lengths.max() <= FINE_ELEMENT_LENGTH * (1 + tol.NODE_ROUNDING_REL)
    assert rod.length == pytest.approx(p.total_length_mm * 1e-3, rel=tol.NODE_ROUNDING_REL)
    f = rod_modes(rod, 4).frequencies_hz
    halved = rod_modes(converged_rod(p, element_length=FINE_ELEMENT_LENGTH / 2), 4).frequencies_hz
    assert np.all(np.abs(halved / f - 1) < tol.CONVERGED_ROD_REL)


def _discrete_uniform_w2(n: int, k: int, length: float = 0.25) -> float:
    """ω²_k of n equal linear elements, consistent mass, fixed–free: the FE rod's own spectrum.

    u_j = cos(jθ) from the free end satisfies the interior and free-end equations with
    ω² = 6c²(1 − cos θ)/(h²(2 + cos θ)); the clamp u_n = 0 gives θ = (2k − 1)π/(2n).
    """
    h, theta = length / n, (2 * k - 1) * math.pi / (2 * n)
    one_minus_cos = 2 * math.sin(theta / 2) ** 2  # no cancellation at small θ
    return 6 * C**2 * one_minus_cos / (h**2 * (2 + math.cos(theta)))


def test_banded_modes_are_the_discrete_rod_exactly():
    rod = _uniform(240)
    modes = rod_modes(rod, 4)  # 4 of 240 DOFs: the tridiagonal path
    exact = [_discrete_uniform_w2(240, k) for k in (1, 2, 3, 4)]
    assert modes.eigenvalues == pytest.approx(exact, rel=tol.BANDED_EXACT_REL)
    M, _ = rod.matrices()
    phi = modes.shapes
    assert phi.T @ M @ phi == pytest.approx(np.eye(4), abs=tol.ORTHO_ABS)
    assert np.all(phi[0] > 0)


def test_banded_and_dense_paths_agree_on_the_converged_rod(chisel):
    import scipy.linalg
    from chisel.fem1d.modal import tridiagonal_modes

    rod = converged_rod(chisel)
    banded = tridiagonal_modes(rod, 6)
    assert banded is not None, "the Sturm check refused the banded modes"
    M, K = rod.matrices()
    w2, phi = scipy.linalg.eigh(K, M, subset_by_index=[0, 5])
    assert banded[0] == pytest.approx(w2, rel=tol.BANDED_VS_DENSE_REL)
    signs = np.sign(phi[0] * banded[1][0])
    assert banded[1] == pytest.approx(phi * signs, abs=1e3 * tol.BANDED_VS_DENSE_REL)


def test_element_means_are_exact_on_a_taper_and_a_step():
    from chisel.geometry import AreaProfile

    # A = 1 + z on [0, 1], then a step down to 0.5 constant on [1, 2]
    p = AreaProfile(np.array([0.0, 1.0, 2.0]), np.array([1.0, 0.5]), np.array([2.0, 0.5]))
    edges = np.array([0.0, 0.3, 0.8, 1.4, 2.0])
    mean, harmonic = p.element_means(edges)
    assert mean[:2] == pytest.approx([1.15, 1.55], rel=1e-14)  # 1 + (a + b)/2
    assert harmonic[:2] == pytest.approx([0.3 / math.log(1.3), 0.5 / math.log(1.8 / 1.3)],
                                         rel=1e-14)
    across = 0.2 * 1.9 + 0.4 * 0.5  # [0.8, 1.4]: ∫A over the taper's end and the step
    assert mean[2] == pytest.approx(across / 0.6, rel=1e-14)
    assert harmonic[2] == pytest.approx(0.6 / (math.log(2 / 1.8) + 0.4 / 0.5), rel=1e-14)
    assert mean[3] == harmonic[3] == pytest.approx(0.5, rel=1e-14)
