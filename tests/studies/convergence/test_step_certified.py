"""Certified 3D frequencies of a chisel read from STEP: its graded meshes, its singular edges
found on its own B-rep, the CLI, and agreement with the parametric solid it came from."""

from __future__ import annotations

import json

import cadquery as cq
import numpy as np
import pytest
import tolerances as tol
from chisel.geometry import ChiselParams
from chisel.geometry.cad import chisel_solid, export_step
from chisel.geometry.gmsh_mesh import is_clamp_box
from chisel.geometry.singular import singular_edges
from chisel.geometry.step import read_cad
from chisel.studies.cli import main
from step_fixtures import other_chisel, write

#: The fixture chisel clamped at its shank top (``--clamp-end max``): its first axial mode
#: converges smoothly from h = 12 mm. Clamped at its 2.5 mm blade edge (the default) the levels
#: are pre-asymptotic until h ≈ 5.5 mm (README, "Certified 3D frequencies").
CERTIFY = ["--cad", "other.step", "--clamp-end", "max", "--rtol", "1e-2", "--h0-mm", "12",
           "--n-axial", "1"]


@pytest.fixture(scope="module")
def step_dir(tmp_path_factory):
    path = tmp_path_factory.mktemp("step-certified")
    write(other_chisel(), path / "other.step")
    return path


@pytest.mark.slow
def test_compare_and_modes_certify_a_step_chisel_against_its_sliced_rod(
        step_dir, monkeypatch, capsys):
    monkeypatch.chdir(step_dir)
    assert main(["compare", *CERTIFY, "--json", "--no-informed"]) == 0
    data = json.loads(capsys.readouterr().out)
    f, (row,) = data["certified"], data["axial"]
    assert len(f["levels"]) == 3 and f["converged"] and f["rtol"] == 1e-2
    assert [lv["h_mm"] for lv in f["levels"]] == pytest.approx([12.0, 12 / 2**0.5, 6.0])
    assert all(abs(lv["volume_rel_error"]) < tol.CURVED_VOLUME_REL * 10 for lv in f["levels"])
    assert 0.0 < f["errors_hz"][0] <= 1e-2 * f["frequencies_hz"][0]
    assert data["rods"]["paper"] is None and row["rods"]["paper"]["f_hz"] is None  # no paper rod
    assert {x["capability"] for x in data["source"]["limits"]} >= {"paper", "nominal_areas"}
    gap, rod_hz = row["rods"]["sliced"], data["rods"]["sliced"]["frequencies_hz"][0]
    assert gap["f_hz"] == rod_hz and row["f3d_hz"] == f["frequencies_hz"][0]
    assert gap["gap"] == pytest.approx(row["f3d_hz"] / rod_hz - 1.0, rel=tol.UNIT_REL)
    assert gap["gap_error"] == pytest.approx(row["f3d_error_hz"] / rod_hz, rel=tol.UNIT_REL)
    assert gap["sign_resolved"] == (abs(gap["gap"]) > gap["gap_error"])
    assert gap["sign_resolved"] and gap["gap"] < 0.0  # measured -0.70 % ± 0.53 %: 3D is softer
    # modes --rtol on the same solid: the meshes come from the cache, the values again
    assert main(["modes", "--model", "3d", *CERTIFY, "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["source"]["step"]["clamp_end"] == "max"
    np.testing.assert_allclose(again["certified"]["frequencies_hz"], f["frequencies_hz"],
                               rtol=tol.RERUN_REL)
    assert [lv["dofs"] for lv in again["certified"]["levels"]] == [lv["dofs"] for lv in
                                                                  f["levels"]]


@pytest.mark.slow
def test_the_half_beyond_the_step_chisels_mirror_plane_certifies_what_the_whole_does(
        step_dir, monkeypatch, capsys):
    monkeypatch.chdir(step_dir)
    assert main(["modes", "--model", "3d", *CERTIFY, "--json"]) == 0
    whole = json.loads(capsys.readouterr().out)["certified"]
    # compare: the half's levels, then its finest mesh unfolded and solved whole (checked to
    # give the half's axial frequencies) for the modes of the table and the MAC
    assert main(["compare", *CERTIFY, "--symmetry", "--no-budget", "--no-informed",
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    half = data["certified"]
    assert len(half["mirror_planes"]) == 1 and whole["mirror_planes"] == []
    assert [a["dofs"] < b["dofs"] for a, b in zip(half["levels"], whole["levels"],
                                                   strict=True)] == [True] * 3
    assert data["mesh"]["dofs"] > half["levels"][-1]["dofs"]  # the finest, solved whole
    assert data["axial"][0]["f3d_hz"] == half["frequencies_hz"][0]
    # two sequences on different meshes: each bar holds the exact answer, so they overlap
    f, g = np.array(half["frequencies_hz"]), np.array(whole["frequencies_hz"])
    assert np.all(np.abs(f - g) <= np.array(half["errors_hz"]) + np.array(whole["errors_hz"]))


def _schema(a, b, where="") -> None:
    """The same keys at every level of two JSON values; a null on one side stands for any
    value on the other (what a source cannot give)."""
    if a is None or b is None:
        return
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), (where, set(a) ^ set(b))
        for k in a:
            _schema(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list), where
        if a and b:
            _schema(a[0], b[0], f"{where}[0]")
    else:
        assert type(a) is type(b) or {type(a), type(b)} <= {int, float}, (where, a, b)


@pytest.mark.slow
def test_compare_json_has_one_schema_for_parametric_and_step_sources(step_dir, monkeypatch,
                                                                      capsys):
    monkeypatch.chdir(step_dir)
    cheap = ["--rtol", "1e-2", "--h0-mm", "12", "--n-axial", "1", "--no-budget", "--json",
             "--no-informed"]  # the informed rod's schema: tests/studies/cli/test_informed_cli.py
    assert main(["compare", "--kind", "nominal", *cheap]) == 0
    parametric = json.loads(capsys.readouterr().out)
    assert main(["compare", "--cad", "other.step", "--clamp-end", "max", *cheap]) == 0
    step = json.loads(capsys.readouterr().out)
    _schema(parametric, step)
    assert parametric["areas"] is not None and step["areas"] is None
    assert parametric["source"]["limits"] == [] and step["source"]["limits"]


@pytest.mark.parametrize("argv", [
    ["compare", "--cad", "other.step", "--rtol", "5e-4", "--h0-mm", "0.3",
     "--max-memory-gb", "1"],
    ["modes", "--model", "3d", "--cad", "other.step", "--rtol", "5e-4", "--h0-mm", "0.3",
     "--max-memory-gb", "1"],
    ["modes", "--model", "3d", "--cad", "other.step", "--rtol", "5e-4", "--h0-mm", "-1"],
    ["modes", "--model", "3d", "--cad", "other.step", "--rtol", "0.5"],
])
def test_a_certified_step_request_it_cannot_honour_is_one_line_exit_2(tmp_path, monkeypatch,
                                                                      capfd, argv):
    monkeypatch.chdir(tmp_path)
    write(other_chisel(), tmp_path / "other.step")
    assert main(argv) == 2
    captured = capfd.readouterr()
    lines = (captured.out + captured.err).strip().splitlines()
    assert len(lines) == 1 and ("h0" in lines[0] or "rtol" in lines[0]), lines
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other.step"]


def _edges(shape, ends):
    return singular_edges(shape, spacing_mm=0.5,
                          is_clamp_face=lambda f: is_clamp_box(f.BoundingBox().zmax, ends))


def _distances_mm(points):
    """The sorted pairwise distances of ``points``: equal for two sets a rigid motion apart."""
    from scipy.spatial.distance import pdist

    return np.sort(pdist(points))


@pytest.mark.parametrize(("kind", "reentrant"), [("drawing", 0), ("nominal", 11)])
def test_singular_edges_found_on_a_step_solid_are_those_of_its_parametric_solid(
        tmp_path, kind, reentrant):
    """The drawing's shoulder is filleted and its grooves are capsules: its singular edges are
    the clamp rim only; the nominal solid adds the shoulder circle and the groove edges."""
    p = ChiselParams()
    solid = chisel_solid(p, kind)
    turned = solid.rotate(cq.Vector(), cq.Vector(0, 1, 0), 90.0)  # read_cad turns it back
    cad = read_cad(export_step(turned, tmp_path / f"{kind}.step"))
    ours, theirs = _edges(solid, p), _edges(cad.shape, cad)
    assert theirs.kinds == ours.kinds and ours.count("clamp") > 0  # the clamp rim
    assert theirs.count("reentrant") == reentrant
    np.testing.assert_allclose(np.sort(theirs.lengths_mm), np.sort(ours.lengths_mm),
                               rtol=tol.ROUND_TRIP_REL)
    # the same points up to the frame (read_cad centres the centroid axis): same distances
    assert theirs.points_mm.shape == ours.points_mm.shape
    assert np.abs(_distances_mm(theirs.points_mm) - _distances_mm(ours.points_mm)).max() \
        < tol.STEP_SINGULAR_POINT_MM
    assert np.abs(theirs.points_mm[:, 2].min()) < tol.STEP_SINGULAR_POINT_MM  # rim at z = 0


@pytest.mark.slow
def test_a_step_of_the_parametric_solid_gives_its_rod_and_certified_values(tmp_path):
    """Exported (turned 90°, read back into the chisel frame) and given the parametric gauge,
    a STEP of the nominal solid has the same sliced rod and, within their error bars, the
    same certified 3D values as the parametric source."""
    from chisel.fem1d import rod_modes
    from chisel.fem1d.rods import source_sliced_rod
    from chisel.geometry.source import parametric_source, step_source
    from chisel.studies.convergence.certified import CertifyOptions, certify_axial

    p = ChiselParams()
    direct = parametric_source(p, "nominal")  # the drawing's fillets make its meshes slow
    path = export_step(direct.shape.rotate(cq.Vector(), cq.Vector(0, 1, 0), 90.0),
                       tmp_path / "nominal.step")
    below = direct.length_mm - direct.gauge_z_mm
    step = step_source(path, p.with_values(gauge_from_impact_mm=below))
    assert step.gauge_z_mm == pytest.approx(direct.gauge_z_mm, rel=tol.ROUND_TRIP_REL)
    rods = [rod_modes(source_sliced_rod(s), 4).frequencies_hz for s in (direct, step)]
    np.testing.assert_allclose(rods[1], rods[0], rtol=tol.ROUND_TRIP_REL)
    options = CertifyOptions(h0_mm=12.0, rtol=1e-2, n_axial=1, max_levels=3)
    ours, theirs = (certify_axial(s, options=options, cache_dir=tmp_path).frequencies
                    for s in (direct, step))
    assert len(ours.levels) == len(theirs.levels) == 3
    gap = abs(theirs.frequencies_hz - ours.frequencies_hz)
    assert np.all(gap <= np.minimum(theirs.errors_hz, ours.errors_hz)), (gap, theirs.errors_hz)


def test_graded_mesh_of_a_step_chisel_tags_its_end_faces_and_grades_toward_its_own_edges(
        step_dir, tmp_path):
    from chisel.geometry.graded_mesh import graded_mesh
    from chisel.geometry.source import step_source

    source = step_source(step_dir / "other.step", ChiselParams(gauge_from_impact_mm=130.0))
    cad = source.cad  # clamped at the 20 x 2.5 mm blade edge
    mesh = graded_mesh(source, h_mm=12.0, cache_dir=tmp_path)

    def area(tag):
        a, b, c = (mesh.points_mm[mesh.tags[tag][:, k]] for k in range(3))
        return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()

    assert area("clamp") == pytest.approx(cad.clamp_area_mm2, rel=tol.UNIT_REL)  # a rectangle
    assert np.all(mesh.points_mm[mesh.tags["clamp"], 2] == 0.0)
    assert np.abs(mesh.points_mm[mesh.tags["impact"], 2] - cad.total_length_mm).max() < 1e-6
    assert 0.0 < area("impact") <= cad.impact_area_mm2  # its Ø12 arc by inscribed chords
    edges = mesh.info["singular_edges"]  # found on the STEP's B-rep: rim, step, flat's end
    assert edges["clamp"]["length_mm"] == pytest.approx(2 * (20.0 + 2.5), rel=tol.UNIT_REL)
    assert edges["reentrant"]["edges"] == 2
    assert mesh.gauge_mm.tolist() == [0.0, 0.0, 130.0] and mesh.info["kind"] == "other.step"
