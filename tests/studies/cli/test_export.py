"""`chisel export --format inp`: node sets, bad input, and ccx on the exported file."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import tolerances as tol
from chisel.fem3d.calculix import calculix_mesh, inp_text, parse_frequencies, run_ccx
from chisel.fem3d.forms import Material
from chisel.fem3d.mesh import box_tet_mesh, skfem_mesh
from chisel.studies.cli import main

needs_ccx = pytest.mark.skipif(shutil.which("ccx") is None, reason="CalculiX ccx not installed")
STEEL = Material(youngs_modulus=2.1e11, poisson_ratio=0.3, density=7850.0)


def _sets(text: str) -> dict[str, np.ndarray]:
    """The *NSET blocks of an .inp text, 0-based."""
    sets, name = {}, None
    for line in text.splitlines():
        if line.startswith("*"):
            name = line.split("=")[1] if line.startswith("*NSET") else None
            if name:
                sets[name] = []
        elif name:
            sets[name] += [int(v) - 1 for v in line.split(",")]
    return {k: np.array(v) for k, v in sets.items()}


@pytest.mark.parametrize("order", [1, 2])
def test_node_sets_lie_on_their_faces(order):
    m = skfem_mesh(box_tet_mesh(width_mm=10, depth_mm=10, length_mm=40, cells=(2, 2, 8)))
    text = inp_text(m, STEEL, order=order, gauge_z_m=0.0145)
    nodes, _, _ = calculix_mesh(m, order=order)
    sets = _sets(text)
    assert list(sets) == ["CLAMP", "IMPACT", "LATERAL", "GAUGE"]
    np.testing.assert_allclose(nodes[sets["CLAMP"], 2], 0.0, atol=1e-15)
    np.testing.assert_allclose(nodes[sets["IMPACT"], 2], 0.04, atol=1e-15)
    # edges 5 mm (7.1 mm diagonals): the gauge set is the whole outside ring nearest the
    # gauge (z = 15 mm) and nothing farther than half the longest boundary edge
    gauge = nodes[sets["GAUGE"]]
    outside = np.isclose(np.abs(nodes[:, :2]).max(axis=1), 0.005)
    ring = np.flatnonzero(outside & np.isclose(nodes[:, 2], 0.015))
    assert set(ring) <= set(sets["GAUGE"]) and len(ring) == (8 if order == 1 else 16)
    assert np.isclose(np.abs(gauge[:, :2]).max(axis=1), 0.005).all()
    assert np.abs(gauge[:, 2] - 0.0145).max() <= 0.5 * 0.005 * np.sqrt(2)
    assert f"TYPE={'C3D10' if order == 2 else 'C3D4'}" in text and "*FREQUENCY\n10\n" in text


@pytest.mark.parametrize("argv", [
    ["export", "--h-mm", "-1"],
    ["export", "--out", "x.vtu"],
    ["export", "--n-modes", "0"],
    ["export", "--mesh", "missing.vtu"],
])
def test_bad_export_input_exits_2_and_writes_nothing(tmp_path, capsys, argv, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert "error" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


@needs_ccx
@pytest.mark.slow
def test_ccx_runs_the_export_unchanged_and_gives_our_frequencies(chisel, nominal_mesh, tmp_path,
                                                                 capsys):
    from chisel.fem3d.modal import solve_modes
    from chisel.geometry.tetmesh import read_vtu

    vtu = nominal_mesh.write_vtu(tmp_path / "m.vtu")
    inp = tmp_path / "job" / "chisel.inp"
    inp.parent.mkdir()
    assert main(["export", "--format", "inp", "--mesh", str(vtu), "--order", "2",
                 "--n-modes", "10", "--out", str(inp), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["element"] == "C3D10"
    theirs = run_ccx(inp, threads=1).frequencies_hz
    ours = solve_modes(read_vtu(vtu), Material.from_params(chisel), n_modes=10).frequencies_hz
    assert len(theirs) == 10
    np.testing.assert_allclose(theirs, ours, rtol=tol.EXPORT_CCX_REL)
    assert parse_frequencies(inp.with_suffix(".dat"))[0] == theirs[0]


@pytest.mark.slow
def test_export_asks_calculix_for_every_mode_up_to_past_the_fourth_axial(chisel, nominal_mesh,
                                                                          tmp_path, capsys):
    from chisel.fem3d.axial import find_axial_modes

    vtu = nominal_mesh.write_vtu(tmp_path / "m.vtu")
    assert main(["export", "--mesh", str(vtu), "--kind", "nominal", "--out",
                 str(tmp_path / "c.inp"), "--json"]) == 0
    n_modes = json.loads(capsys.readouterr().out)["n_modes"]
    axial = find_axial_modes(nominal_mesh, Material.from_params(chisel), n_axial=4)
    assert axial.axial[3] + 1 < n_modes <= axial.modes.n_modes + 2
