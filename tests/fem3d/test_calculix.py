"""Our P2 modes against CalculiX C3D10 on the same mesh, material and clamp."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import tolerances as tol
from chisel.fem3d.axial import find_axial_modes
from chisel.fem3d.calculix import C3D10_EDGES, calculix_mesh, parse_frequencies, run_ccx, write_inp
from chisel.fem3d.forms import Material
from chisel.fem3d.mesh import box_tet_mesh, skfem_mesh
from chisel.fem3d.modal import assemble

needs_ccx = pytest.mark.skipif(shutil.which("ccx") is None, reason="CalculiX ccx not installed")


def test_c3d10_midside_nodes_sit_on_their_edges():
    m = skfem_mesh(box_tet_mesh(width_mm=10, depth_mm=10, length_mm=20, cells=(1, 1, 2)))
    nodes, elements, clamp = calculix_mesh(m, order=2)
    assert elements.shape == (m.t.shape[1], 10)
    for k, (i, j) in enumerate(C3D10_EDGES):
        mid = 0.5 * (nodes[elements[:, i]] + nodes[elements[:, j]])
        np.testing.assert_allclose(nodes[elements[:, 4 + k]], mid, atol=1e-15)
    assert np.allclose(nodes[clamp, 2], 0.0)
    # one square of two triangles on the clamp: 4 vertices and 5 edges
    assert len(clamp) == len(np.unique(clamp)) == 4 + 5
    steel = Material(youngs_modulus=2.1e11, poisson_ratio=0.3, density=7850.0)
    assert 3 * len(clamp) == len(assemble(m, steel, order=2).fixed_dofs)


def test_parse_reads_the_eigenvalue_table(tmp_path):
    dat = tmp_path / "job.dat"
    dat.write_text(
        "\n     E I G E N V A L U E   O U T P U T\n\n MODE NO    EIGENVALUE\n"
        "      1   0.2771308E+08   0.5264321E+04   0.8378414E+03   0.0000000E+00\n"
        "      2   0.3957851E+08   0.6291145E+04   0.1001265E+04   0.0000000E+00\n"
        "\n     P A R T I C I P A T I O N   F A C T O R S\n"
        "      1   0.1E+00   0.2E+00   0.3E+00   0.4E+00\n")
    np.testing.assert_allclose(parse_frequencies(dat), [837.8414, 1001.265])
    (tmp_path / "bad.dat").write_text("nothing here")
    with pytest.raises(ValueError, match="no eigenvalue output"):
        parse_frequencies(tmp_path / "bad.dat")


def _agree(mesh, material, tmp_path, n_axial):
    ours = find_axial_modes(mesh, material, n_axial=n_axial)
    inp = write_inp(tmp_path / "job.inp", ours.modes.mesh, material, order=2,
                    n_modes=ours.modes.n_modes)
    theirs = run_ccx(inp, threads=1).frequencies_hz
    axial = list(ours.axial)
    np.testing.assert_allclose(ours.modes.frequencies_hz[axial], theirs[axial],
                               rtol=tol.CALCULIX_REL)
    return ours, theirs


@needs_ccx
def test_p2_matches_c3d10_on_a_prism(tmp_path):
    steel = Material(youngs_modulus=2.1e11, poisson_ratio=0.3, density=7850.0)
    mesh = box_tet_mesh(width_mm=10, depth_mm=12, length_mm=100, cells=(2, 2, 12))
    ours, theirs = _agree(mesh, steel, tmp_path, n_axial=2)
    assert len(theirs) == ours.modes.n_modes


@needs_ccx
@pytest.mark.slow
def test_p2_matches_c3d10_on_the_chisel(chisel, nominal_mesh, tmp_path):
    """On the nominal chisel's gmsh mesh: seconds, where the drawing's pytetwild mesh took a
    minute for the same check (same mesh, material and clamp in both solvers)."""
    _agree(nominal_mesh, Material.from_params(chisel), tmp_path, n_axial=2)


@needs_ccx
def test_a_failing_ccx_run_is_reported(tmp_path):
    bad = tmp_path / "bad.inp"
    bad.write_text("*NODE\n1, 0, 0, 0\n*STEP\n*FREQUENCY\n3\n*END STEP\n")
    with pytest.raises(RuntimeError, match="ccx failed"):
        run_ccx(bad, threads=1)
