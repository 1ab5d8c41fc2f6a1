"""Tet meshes of the solids: volume, tags at the right z, orientation, checks, VTU, CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
from chisel.geometry.cad import chisel_solid, face_areas_mm2
from chisel.geometry.mesh import MeshError, build_mesh, check_mesh, mesh_report
from chisel.geometry.quality import dihedral_angles_deg, radius_ratios
from chisel.geometry.source import parametric_source
from chisel.geometry.tagging import PLANE_TOL_REL, snap_end_planes, tag_boundary
from chisel.geometry.tetmesh import TetMesh, read_vtu, tet_volumes
from chisel.studies.cli import main
from tolerances import (
    GMSH_CLAMP_AREA_REL,
    GMSH_RULED_CLAMP_REL,
    MESH_VOLUME_REL,
    PYTETWILD_CLAMP_AREA_REL,
    SHAPE_MEASURE_ABS,
)

H_COARSE_MM = 6.0  #: coarse test size: the tip still gets elements, meshing takes seconds


@pytest.fixture(scope="module")
def meshes(chisel):
    return {m: build_mesh(parametric_source(chisel, "nominal"), h_mm=H_COARSE_MM, mesher=m)
            for m in ("gmsh", "pytetwild")}


@pytest.fixture(scope="module")
def cad_volume(chisel):
    return chisel_solid(chisel, "nominal").Volume()


pytestmark = pytest.mark.slow


@pytest.mark.parametrize("mesher", ["gmsh", "pytetwild"])
def test_volume_matches_the_solid_and_no_tet_is_inverted(meshes, cad_volume, mesher):
    mesh = meshes[mesher]
    assert np.all(tet_volumes(mesh.points_mm, mesh.tets) > 0)
    assert mesh.volume_mm3() == pytest.approx(cad_volume, rel=MESH_VOLUME_REL)


@pytest.mark.parametrize("mesher", ["gmsh", "pytetwild"])
def test_tags_are_non_empty_and_at_the_right_z(meshes, chisel, mesher):
    mesh = meshes[mesher]
    tol = PLANE_TOL_REL * chisel.total_length_mm
    for name, z in (("clamp", 0.0), ("impact", chisel.total_length_mm)):
        tris = mesh.tags[name]
        assert len(tris) > 0, name
        assert np.all(np.abs(mesh.points_mm[tris, 2] - z) <= tol), name
    boundary = sum(len(t) for t in mesh.tags.values())
    assert boundary == len(np.unique(np.sort(np.concatenate(list(mesh.tags.values())), 1), axis=0))


def test_clamp_area_against_the_cad_face(meshes, chisel):
    cad = face_areas_mm2(chisel_solid(chisel, "nominal"), chisel)["clamp"]
    assert meshes["gmsh"].tag_area_mm2("clamp") == pytest.approx(cad, rel=GMSH_CLAMP_AREA_REL)
    assert meshes["pytetwild"].tag_area_mm2("clamp") == pytest.approx(
        cad, rel=PYTETWILD_CLAMP_AREA_REL)


def test_clamp_length_region_is_meshed_exactly_by_gmsh(chisel):
    p = chisel.with_values(clamp_length_mm=10.0)
    mesh = build_mesh(parametric_source(p, "nominal"), h_mm=H_COARSE_MM, mesher="gmsh")
    cad = face_areas_mm2(chisel_solid(p, "nominal"), p)["clamp"]
    assert cad > 5 * p.tip_end_area_mm2  # the end face and 10 mm of the tip's sides
    assert mesh.tag_area_mm2("clamp") == pytest.approx(cad, rel=GMSH_RULED_CLAMP_REL)
    assert mesh.points_mm[mesh.tags["clamp"], 2].max() <= p.clamp_length_mm * (1 + PLANE_TOL_REL)


def test_snapping_restores_the_end_planes(meshes, chisel):
    mesh = meshes["gmsh"]
    rng = np.random.default_rng(3)
    nodes = np.unique(mesh.tags["clamp"])
    moved = mesh.points_mm.copy()
    moved[nodes, 2] += rng.uniform(0.0, 0.05, len(nodes))
    assert len(tag_boundary(moved, mesh.tets, chisel)["clamp"]) == 0  # off the plane: untagged
    snapped, stats = snap_end_planes(moved, mesh.tets, chisel, tol_mm=0.1)
    assert stats["nodes"] >= len(nodes) and stats["max_mm"] <= 0.05
    assert np.all(snapped[nodes, 2] == 0.0)
    interior = np.setdiff1d(np.arange(mesh.n_points), np.unique(mesh.tags["lateral"]))
    interior = np.setdiff1d(interior, np.concatenate([nodes, np.unique(mesh.tags["impact"])]))
    assert np.array_equal(snapped[interior], moved[interior])
    assert len(tag_boundary(snapped, mesh.tets, chisel)["clamp"]) == len(mesh.tags["clamp"])


def test_check_mesh_rejects_inverted_tets_and_empty_tags(meshes, cad_volume):
    mesh = meshes["gmsh"]
    flipped = mesh.tets.copy()
    flipped[0, [1, 2]] = flipped[0, [2, 1]]
    bad = TetMesh(points_mm=mesh.points_mm, tets=flipped, tags=mesh.tags,
                  gauge_mm=mesh.gauge_mm, info=mesh.info)
    with pytest.raises(MeshError, match="inverted"):
        check_mesh(bad, cad_volume_mm3=cad_volume)
    untagged = TetMesh(points_mm=mesh.points_mm, tets=mesh.tets,
                       tags={**mesh.tags, "impact": np.zeros((0, 3), int)},
                       gauge_mm=mesh.gauge_mm, info=mesh.info)
    with pytest.raises(MeshError, match="impact"):
        check_mesh(untagged, cad_volume_mm3=cad_volume)
    with pytest.raises(MeshError, match="volume"):
        check_mesh(mesh, cad_volume_mm3=1.1 * cad_volume)


def test_shape_measures_of_the_regular_tet():
    points = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float)
    tets = np.array([[0, 1, 2, 3]])
    tets = tets if tet_volumes(points, tets)[0] > 0 else tets[:, [0, 2, 1, 3]]
    assert radius_ratios(points, tets)[0] == pytest.approx(1.0, abs=SHAPE_MEASURE_ABS)
    expected = np.degrees(np.arccos(1.0 / 3.0))
    assert np.allclose(dihedral_angles_deg(points, tets), expected, atol=1e-9)


def test_report_and_vtu_round_trip(meshes, chisel, tmp_path):
    mesh = meshes["pytetwild"]
    report = mesh_report(mesh, chisel, "nominal")
    assert (report.nodes, report.tets) == (mesh.n_points, mesh.n_tets)
    assert abs(report.volume_rel_error) <= MESH_VOLUME_REL
    assert 0 < report.min_radius_ratio <= report.p01_radius_ratio <= 1
    assert 0 < report.min_dihedral_deg <= report.p01_dihedral_deg < 90
    # within pytetwild's envelope, plus at most one envelope more for nodes snapped along z
    assert 0 <= report.max_surface_distance_mm <= 2 * mesh.info["snap_tol_mm"]
    back = read_vtu(mesh.write_vtu(tmp_path / "m.vtu"))
    assert back.n_tets == mesh.n_tets
    assert {k: len(v) for k, v in back.tags.items()} == {k: len(v) for k, v in mesh.tags.items()}


def test_mesh_command_writes_a_tagged_vtu(tmp_path, capsys):
    out = tmp_path / "o" / "c.vtu"
    # the nominal solid: gmsh takes minutes on the drawing's fillets and ball tracks
    argv = ["mesh", "--h-mm", str(H_COARSE_MM), "--mesher", "gmsh", "--kind", "nominal",
            "--out", str(out), "--mesh-cache", str(tmp_path / "cache"), "--json"]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    back = read_vtu(out)
    assert (data["nodes"], data["tets"]) == (back.n_points, back.n_tets)
    assert abs(data["volume_rel_error"]) <= MESH_VOLUME_REL


@pytest.mark.parametrize("argv", [["--h-mm", "0"], ["--h-mm", "nan"], ["--mesher", "netgen"],
                                  ["--kind", "cone"], ["--set", "tip_end_area_mm2=400"]])
def test_bad_mesh_input_exits_2_and_writes_nothing(tmp_path, monkeypatch, capsys, argv):
    def reached(*args, **kwargs):
        raise AssertionError("cadquery was reached")

    monkeypatch.setattr("chisel.geometry.cad.chisel_solid", reached)
    out = tmp_path / "o" / "c.vtu"
    assert main(["mesh", *argv, "--out", str(out), "--mesh-cache", str(tmp_path / "c")]) == 2
    assert "error" in capsys.readouterr().err
    assert not (tmp_path / "o").exists() and not (tmp_path / "c").exists()


def test_mesh_out_must_be_vtu(tmp_path):
    assert main(["mesh", "--out", str(tmp_path / "c.msh")]) == 2
    assert list(tmp_path.iterdir()) == []
