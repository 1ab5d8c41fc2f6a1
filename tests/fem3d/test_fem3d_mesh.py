"""The TetMesh (mm, (N, 3)) <-> skfem (m, (3, N)) boundary, and mode classification helpers."""

from __future__ import annotations

import numpy as np
import pytest
from chisel.fem3d.forms import Material, lame_parameters
from chisel.fem3d.mesh import box_tet_mesh, displacement_grid, skfem_mesh, vertex_displacements
from chisel.fem3d.modal import assemble
from chisel.geometry.tetmesh import TetMesh

STEEL = Material(youngs_modulus=2.1e11, poisson_ratio=0.3, density=7850.0)


@pytest.fixture(scope="module")
def box() -> TetMesh:
    return box_tet_mesh(width_mm=10, depth_mm=12, length_mm=40, cells=(2, 2, 4))


def test_conversion_scales_transposes_and_names_the_tags(box):
    m = skfem_mesh(box)
    assert m.p.shape == (3, box.n_points) and m.t.shape == (4, box.n_tets)
    np.testing.assert_allclose(m.p.T, box.points_mm * 1e-3)
    for name in ("clamp", "impact", "lateral"):
        facets = m.boundaries[name]
        assert len(facets) == len(box.tags[name])
        z = m.p[2, m.facets[:, facets]]
        if name == "clamp":
            assert np.allclose(z, 0.0)
        if name == "impact":
            assert np.allclose(z, 0.040)
    assert sum(len(v) for v in m.boundaries.values()) == len(m.boundary_facets())


def test_inverted_tets_and_foreign_tags_are_refused(box):
    flipped = box.tets.copy()
    flipped[3] = flipped[3][[1, 0, 2, 3]]
    with pytest.raises(ValueError, match="non-positive volume"):
        skfem_mesh(TetMesh(points_mm=box.points_mm, tets=flipped, tags=box.tags,
                           gauge_mm=box.gauge_mm))
    tags = dict(box.tags) | {"clamp": np.array([[0, 1, box.n_points - 1]])}
    with pytest.raises(ValueError, match="not faces"):
        skfem_mesh(TetMesh(points_mm=box.points_mm, tets=box.tets, tags=tags,
                           gauge_mm=box.gauge_mm))


@pytest.mark.parametrize("order", [1, 2])
def test_vertex_displacements_of_a_linear_field(box, order):
    """Lagrange dofs of u = (x, 2y, 3z) are its values: the vertex export must return them."""
    basis = assemble(box, STEEL, order=order).basis
    x = np.zeros(basis.N)
    for c, dofs in enumerate(basis.split_indices()):
        x[dofs] = (c + 1) * basis.doflocs[c, dofs]
    u = vertex_displacements(basis, x)
    m = basis.mesh
    np.testing.assert_allclose(u, m.p.T * [1.0, 2.0, 3.0], atol=1e-15)
    grid = displacement_grid(m, {"u": u})
    assert grid.n_points == m.p.shape[1] and grid.n_cells == m.t.shape[1]


def test_mass_matrix_holds_the_mass(box):
    a = assemble(box, STEEL, clamp=None)
    volume = 10 * 12 * 40 * 1e-9
    r = np.zeros(a.mass.shape[0])
    r[a.basis.split_indices()[2]] = 1.0
    assert r @ (a.mass @ r) == pytest.approx(STEEL.density * volume, rel=1e-12)


def test_lame_parameters():
    lam, mu = lame_parameters(2.6, 0.3)  # E = 2(1 + ν) μ: μ = 1
    assert mu == pytest.approx(1.0)
    assert lam == pytest.approx(2.6 * 0.3 / (1.3 * 0.4))


@pytest.mark.parametrize("order", [1, 2])
def test_block_kernels_equal_the_skfem_forms(box, order):
    """The fast kernels and ``skfem.asm`` on the forms are the same integrals."""
    fast = assemble(box, STEEL, order=order, clamp=None)
    reference = assemble(box, STEEL, order=order, clamp=None, method="skfem")
    for a, b in ((fast.stiffness, reference.stiffness), (fast.mass, reference.mass)):
        assert abs(a - b).max() <= 1e-13 * abs(b).max()


def test_stiffness_form_is_skfems_linear_elasticity(box):
    """Our explicit form and skfem's ``linear_elasticity(*lame_parameters(E, nu))`` agree."""
    from chisel.fem3d.forms import stiffness_form
    from chisel.fem3d.mesh import skfem_mesh
    from skfem import Basis, ElementTetP2, ElementVector, asm
    from skfem.models.elasticity import linear_elasticity

    basis = Basis(skfem_mesh(box), ElementVector(ElementTetP2()), intorder=2)
    ours = asm(stiffness_form(STEEL), basis)
    theirs = asm(linear_elasticity(*lame_parameters(2.1e11, 0.3)), basis)
    assert abs(ours - theirs).max() <= 1e-13 * abs(theirs).max()
