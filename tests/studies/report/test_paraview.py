"""ParaView files: the mode collection (PVD) of `chisel modes --vtu` and the mesh VTU's tags."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest
import tolerances as tol
from chisel.fem3d.mesh import box_tet_mesh
from chisel.geometry.tetmesh import TAG_IDS, read_vtu, tet_volumes
from chisel.studies.cli import main
from chisel.studies.report.paraview import read_mode_collection

STEEL_DENSITY = 7850.0  # the default chisel's density [kg/m^3]


@pytest.fixture(scope="module")
def prism_vtu(tmp_path_factory):
    """A clamped 10 x 12 x 100 mm prism as a tagged mesh file."""
    path = tmp_path_factory.mktemp("prism") / "prism.vtu"
    return box_tet_mesh(width_mm=10, depth_mm=12, length_mm=100, cells=(2, 2, 12)).write_vtu(path)


@pytest.fixture(scope="module")
def solved(prism_vtu, tmp_path_factory):
    """`chisel modes --vtu DIR --json` on the prism: (the JSON, the collection read back)."""
    out = tmp_path_factory.mktemp("pvd")
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        assert main(["modes", "--model", "3d", "--mesh", str(prism_vtu), "--n-axial", "2",
                     "--vtu", str(out / "pv"), "--json"]) == 0
    data = json.loads(buffer.getvalue())
    return data, read_mode_collection(data["vtu"])


def test_every_mode_is_a_time_step_with_its_frequency(solved):
    data, entries = solved
    assert len(entries) == len(data["modes"]) > 2
    assert [e.timestep for e in entries] == [r["mode"] for r in data["modes"]]
    assert [e.frequency_hz for e in entries] == [r["f_hz"] for r in data["modes"]]
    assert [e.kind for e in entries] == [r["kind"] for r in data["modes"]]


def test_points_and_displacements_share_metres(solved, prism_vtu):
    """The shapes are mass-normalised: ∫ρ|u|² dV = 1 kg·(m/√kg)² only if both are in metres
    (P1 consistent mass of the vertex values; a mm/m mix would be off by 1e6 or 1e-6)."""
    _, entries = solved
    mesh = read_vtu(prism_vtu)
    assert {e.units for e in entries} == {"m"}
    for e in entries[:6]:  # up to the first axial mode: the P1 interpolant is close enough
        np.testing.assert_allclose(e.points, mesh.points_mm * 1e-3, rtol=1e-15)
        u = e.displacement[mesh.tets]  # (tets, 4, 3)
        volumes = tet_volumes(e.points, mesh.tets)
        energy = STEEL_DENSITY * volumes / 20.0 * (np.sum(u**2, axis=(1, 2))
                                                  + np.sum(u.sum(axis=1) ** 2, axis=1))
        assert energy.sum() == pytest.approx(1.0, rel=tol.PVD_MASS_NORM_REL)


def test_field_data_carries_the_mode(solved):
    import pyvista as pv

    data, _ = solved
    first = pv.read(str(Path(data["vtu"]).parent / "modes" / "mode_001.vtu"))
    fd = first.field_data
    row = data["modes"][0]
    assert fd["mode"][0] == 1 and fd["frequency_hz"][0] == row["f_hz"]
    assert fd["axial_energy_fraction"][0] == row["axial_energy_fraction"]
    omega = 2 * np.pi * row["f_hz"]
    assert fd["damping_ratio"][0] == pytest.approx(3153.7 / (2 * omega) + 8.86e-7 * omega / 2,
                                                   rel=1e-12)
    index = json.loads((Path(data["vtu"]).parent / "modes.json").read_text())
    assert "Rayleigh" in index["damping_law"]
    assert index["kinds"][int(fd["kind_code"][0])] == row["kind"] == index["modes"][0]["kind"]


def test_meshio_reads_every_mode_file(solved):
    """meshio (which refuses VTK string arrays) reads each VTU: points, tets, displacement."""
    import meshio

    data, entries = solved
    files = sorted((Path(data["vtu"]).parent / "modes").glob("mode_*.vtu"))
    assert len(files) == len(entries)
    for path, e in zip(files[:3], entries[:3], strict=True):
        m = meshio.read(path)
        np.testing.assert_array_equal(m.points, e.points)
        np.testing.assert_array_equal(m.point_data["displacement"], e.displacement)
        assert m.cells_dict["tetra"].shape[1] == 4


def test_mesh_vtu_names_its_tags(prism_vtu):
    import pyvista as pv

    grid = pv.read(str(prism_vtu))
    for name, tag_id in TAG_IDS.items():
        assert grid.field_data[f"tag_{name}"][0] == tag_id
        assert np.array_equal(grid.cell_data[name] == 1, grid.cell_data["tag"] == tag_id)
    assert grid.field_data["length_unit_m"][0] == 1e-3
    back = read_vtu(prism_vtu)
    assert sorted(back.tags) == sorted(TAG_IDS)


def test_a_mesh_file_written_before_the_names_still_reads(tmp_path):
    """The old layout: meshio, integer `tag` only, no field data."""
    import meshio

    mesh = box_tet_mesh(width_mm=10, depth_mm=12, length_mm=100, cells=(1, 1, 4))
    cells = [("tetra", mesh.tets)] + [("triangle", t) for t in mesh.tags.values()]
    tags = [np.zeros(mesh.n_tets, np.int32)] + [np.full(len(t), TAG_IDS[n], np.int32)
                                                 for n, t in mesh.tags.items()]
    meshio.write(str(tmp_path / "old.vtu"), meshio.Mesh(mesh.points_mm, cells,
                                                        cell_data={"tag": tags}))
    back = read_vtu(tmp_path / "old.vtu")
    assert {k: len(v) for k, v in back.tags.items()} == {k: len(v) for k, v in mesh.tags.items()}


def test_a_tag_without_a_fixed_id_gets_the_next_one(tmp_path):
    mesh = box_tet_mesh(width_mm=10, depth_mm=12, length_mm=100, cells=(1, 1, 4))
    tags = dict(mesh.tags)
    tags["gauge_patch"] = tags.pop("lateral")[:4]
    odd = type(mesh)(points_mm=mesh.points_mm, tets=mesh.tets, tags=tags,
                     gauge_mm=mesh.gauge_mm)
    back = read_vtu(odd.write_vtu(tmp_path / "odd.vtu"))
    assert len(back.tags["gauge_patch"]) == 4 and "lateral" not in back.tags


@pytest.mark.parametrize("argv", [["--model", "1d", "--vtu", "d"],
                                  ["--model", "3d", "--uff", "x.csv"]])
def test_mode_files_need_3d_and_a_known_suffix(argv, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["modes", *argv]) == 2
    assert "error" in capsys.readouterr().err and list(tmp_path.iterdir()) == []
