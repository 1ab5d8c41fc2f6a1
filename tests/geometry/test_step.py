"""STEP input: the chisel frame, the sliced rod, a round trip, a known answer, bad files."""

from __future__ import annotations

import json
import math

import cadquery as cq
import numpy as np
import pytest
from chisel.fem1d import rod_modes
from chisel.fem1d.sliced import rod_mass_kg, sliced_rod
from chisel.geometry.cad import chisel_solid, export_step
from chisel.geometry.slicing import section_area_mm2, sliced_profile
from chisel.geometry.step import read_cad
from chisel.studies.cli import main
from step_fixtures import cylinder, other_chisel, write
from tolerances import ROUND_TRIP_REL, UNIFORM_ROD_REL

#: Heights of the round-trip check [mm]: blade, ram, shoulder fillet, grooves, overlap.
Z_CHECK_MM = (0.7, 15.0, 100.0, 174.0, 209.5, 218.0, 226.0)


@pytest.fixture(scope="module")
def drawing(chisel):
    return chisel_solid(chisel, "drawing")


@pytest.fixture(scope="module")
def round_trip(drawing, chisel, tmp_path_factory):
    path = export_step(drawing.rotate(cq.Vector(), cq.Vector(0, 1, 0), 90.0),
                       tmp_path_factory.mktemp("step") / "drawing.step")
    return read_cad(path)


def _rod(sliced, p):
    return sliced_rod(sliced, youngs_modulus=p.youngs_modulus_pa, density=p.density_kg_m3)


def test_round_trip_gives_the_same_areas_mass_and_1d_frequencies(drawing, round_trip, chisel,
                                                                 drawing_profile):
    assert np.abs(round_trip.axis_direction) == pytest.approx((1.0, 0.0, 0.0), abs=1e-12)
    assert round_trip.total_length_mm == pytest.approx(chisel.total_length_mm, rel=ROUND_TRIP_REL)
    for z in Z_CHECK_MM:
        assert section_area_mm2(round_trip.shape, z) == pytest.approx(
            section_area_mm2(drawing, z), rel=ROUND_TRIP_REL), z
    direct = drawing_profile  # sliced_profile(drawing, ...), shared with other test files
    again = sliced_profile(round_trip.shape, round_trip.total_length_mm)
    rods = [_rod(s, chisel) for s in (direct, again)]
    assert rod_mass_kg(rods[1]) == pytest.approx(rod_mass_kg(rods[0]), rel=ROUND_TRIP_REL)
    assert rod_mass_kg(rods[1]) == pytest.approx(
        chisel.density_kg_m3 * round_trip.volume_mm3 * 1e-9, rel=1e-4)  # PROFILE_VOLUME_REL
    f = [rod_modes(r, 4).frequencies_hz for r in rods]
    assert f[1] == pytest.approx(f[0], rel=ROUND_TRIP_REL)


@pytest.mark.slow
def test_round_trip_gives_the_same_3d_frequencies(chisel, tmp_path):
    """gmsh is deterministic for a given STEP (pytetwild is not); the nominal solid keeps it
    cheap (the drawing's 1 mm fillets make gmsh's curvature sizing slow)."""
    from chisel.fem3d.axial import find_axial_modes
    from chisel.fem3d.forms import Material
    from chisel.geometry.gmsh_mesh import gmsh_tets
    from chisel.geometry.mesh import mesh_shape

    nominal = chisel_solid(chisel, "nominal")
    cad = read_cad(export_step(nominal, tmp_path / "nominal.step"))
    f = []
    for shape, ends in ((nominal, chisel), (cad.shape, cad)):
        mesh = mesh_shape(shape, ends, h_mm=8.0, label="nominal",
                          tets=lambda s: gmsh_tets(s, chisel, h_mm=8.0))
        f.append(find_axial_modes(mesh, Material.from_params(chisel), n_axial=2,
                                  order=1).axial_frequencies_hz)
    assert f[1] == pytest.approx(f[0], rel=ROUND_TRIP_REL)


def test_cylinder_from_step_gives_the_analytic_rod(tmp_path, chisel):
    cad = read_cad(write(cylinder(200.0, 10.0), tmp_path / "cyl.step"))
    assert np.abs(cad.axis_direction) == pytest.approx((1.0, 0.0, 0.0), abs=1e-12)
    sliced = sliced_profile(cad.shape, cad.total_length_mm)
    assert len(sliced.sections) == 1 and sliced.sections[0].constant
    f = rod_modes(_rod(sliced, chisel), 4).frequencies_hz
    c = math.sqrt(chisel.youngs_modulus_pa / chisel.density_kg_m3)
    exact = (2 * np.arange(1, 5) - 1) * c / (4 * 0.2)
    assert np.all(f >= exact)  # consistent mass: linear elements are stiff
    assert f == pytest.approx(exact, rel=UNIFORM_ROD_REL)


def test_units_from_the_file(tmp_path):
    """A 0.2 x 0.01 cylinder labelled metres is 200 mm long, whatever --cad-units says."""
    millimetres = write(cylinder(0.2, 0.01), tmp_path / "mm.step").read_text()
    assert "SI_UNIT(.MILLI.,.METRE.)" in millimetres
    path = tmp_path / "metres.step"
    path.write_text(millimetres.replace("SI_UNIT(.MILLI.,.METRE.)", "SI_UNIT($,.METRE.)"))
    cad = read_cad(path, units="mm")
    assert (cad.units, cad.units_from_file) == ("m", True)
    assert cad.total_length_mm == pytest.approx(200.0, rel=1e-9)


def _bodies(path):
    a = cq.Workplane().cylinder(100.0, 5.0)
    b = cq.Workplane().cylinder(100.0, 5.0).translate((30, 0, 0))
    cq.exporters.export(cq.Workplane().add(a.val()).add(b.val()), str(path), exportType="STEP")


def _capsule(path):
    body = cq.Workplane().cylinder(100.0, 5.0)
    for z in (-50.0, 50.0):
        body = body.union(cq.Workplane().sphere(5.0).translate((0, 0, z)))
    write(body, path)


def _surface(path):
    write(cq.Workplane().add(cq.Workplane().cylinder(100.0, 5.0).faces("%CYLINDER").val()),
          path)


@pytest.mark.parametrize(("make", "words"), [
    (_bodies, "2 bodies"),
    (_capsule, "no planar end face"),
    (_surface, "no closed solid"),
    (lambda path: write(cq.Workplane().box(30, 30, 30), path), "not elongated"),
    (lambda path: write(cylinder(0.2, 0.01), path), "mm long"),
])
def test_bad_step_is_refused_naming_the_file(tmp_path, make, words):
    path = tmp_path / "bad.step"
    make(path)
    with pytest.raises(ValueError) as err:
        read_cad(path)
    assert str(path) in str(err.value) and words in str(err.value), str(err.value)


def test_cli_modes_1d_on_an_independent_chisel(tmp_path, capsys):
    path = write(other_chisel(), tmp_path / "other.step")
    assert main(["modes", "--model", "1d", "--cad", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["source"]["length_mm"] == pytest.approx(260.0)
    assert data["rods"]["paper"] is None and data["rods"]["nominal"] is None
    sliced = data["rods"]["sliced"]
    assert sliced["mass_kg"] == pytest.approx(data["cad_mass_kg"], rel=1e-4)  # PROFILE_VOLUME_REL
    assert sliced["elements"] == 260 and len(sliced["frequencies_hz"]) == 4
    assert main(["modes", "--model", "1d", "--cad", str(tmp_path / "none.step")]) == 2


@pytest.mark.parametrize("argv", [
    ["modes", "--model", "1d", "--axis", "x"],  # a frame option without --cad
    ["geometry", "--cad", "cube.step"],  # not elongated
    ["modes", "--model", "1d", "--cad", "cube.step", "--elements", "1", "1", "1", "1"],
])
def test_cli_bad_cad_input_exits_2_and_writes_nothing(tmp_path, monkeypatch, argv):
    monkeypatch.chdir(tmp_path)
    write(cq.Workplane().box(30, 30, 30), tmp_path / "cube.step")
    assert main(argv) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cube.step"]


def _unreadable(path):
    path.write_text("ISO-10303-21;\nHEADER;\nthis is not STEP\n")


def _truncated(path):
    text = write(cylinder(), path).read_text()
    path.write_text(text[: len(text) // 3])


@pytest.mark.parametrize(("make", "name", "words"), [
    (_unreadable, "bad.step", "not a readable STEP file"),
    (lambda path: path.write_bytes(b""), "bad.step", "not a readable STEP file"),
    (_truncated, "bad.step", "not a readable STEP file"),
    (lambda path: write(cylinder(), path), "bad.stl", "must end in .step or .stp"),
    (lambda path: None, "bad.step", "no such file"),
    (_bodies, "bad.step", "2 bodies"),
    (_surface, "bad.step", "no closed solid"),
    (_capsule, "bad.step", "no planar end face"),
])
@pytest.mark.parametrize("command", [["geometry"], ["study", "--quick"]])
def test_cli_bad_step_is_one_line_naming_the_file_exit_2_nothing_written(
        tmp_path, monkeypatch, capfd, make, name, words, command):
    monkeypatch.chdir(tmp_path)
    make(tmp_path / name)
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main([*command, "--cad", name, "--out" if command[0] == "study" else "--samples",
                 "out" if command[0] == "study" else "8"]) == 2
    captured = capfd.readouterr()
    lines = (captured.out + captured.err).strip().splitlines()
    assert len(lines) == 1 and name in lines[0] and words in lines[0], lines
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_gauge_from_impact_places_the_rods_gauge_node(tmp_path, capsys):
    path = write(cylinder(200.0, 10.0), tmp_path / "cyl.step")
    assert main(["modes", "--model", "1d", "--cad", str(path), "--json",
                 "--set", "gauge_from_impact_mm=50.25"]) == 0
    assert json.loads(capsys.readouterr().out)["source"]["gauge_z_mm"] == pytest.approx(
        149.75, abs=1e-9)
    assert main(["modes", "--model", "1d", "--cad", str(path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["source"]["gauge_z_mm"] == pytest.approx(100.0)


@pytest.mark.parametrize(("argv", "words"), [
    (["modes", "--model", "1d", "--cad", "cyl.step", "--set", "gauge_from_impact_mm=200"],
     "gauge_from_impact_mm must be in (0, 200) mm for --cad cyl.step"),
    (["study", "--quick", "--cad", "cyl.step", "--out", "out", "--set",
      "gauge_from_impact_mm=250"], "gauge_from_impact_mm must be in (0, 200) mm"),
    (["mesh", "--cad", "cyl.step", "--out", "out/m.vtu", "--set",
      "gauge_from_impact_mm=200.5"], "got 200.5"),
    (["modes", "--model", "1d", "--set", "gauge_from_impact_mm=30"],
     "gauge_from_impact_mm applies to a --cad FILE.step chisel only"),
    (["modes", "--model", "1d", "--cad", "cyl.step", "--set", "gauge_from_impact_mm=-1"],
     "gauge_from_impact_mm must be in [0, 5000] mm"),
])
def test_a_gauge_off_the_solid_is_refused_before_any_work(tmp_path, monkeypatch, capsys,
                                                          argv, words):
    monkeypatch.chdir(tmp_path)
    write(cylinder(200.0, 10.0), tmp_path / "cyl.step")
    assert main(argv) == 2
    assert words in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cyl.step"]


@pytest.mark.parametrize(("argv", "option"), [
    (["modes", "--model", "3d", "--cad", "cyl.step"], "--h-mm"),
    (["compare", "--cad", "cyl.step"], "--h0-mm"),
    (["mesh", "--cad", "cyl.step", "--out", "m.vtu"], "--h-mm"),
    (["study", "--cad", "cyl.step", "--out", "out"], "--h0-mm"),
])
def test_a_step_chisel_too_big_for_the_memory_bound_is_refused_from_its_own_volume(
        tmp_path, monkeypatch, capsys, argv, option):
    monkeypatch.chdir(tmp_path)
    write(cylinder(200.0, 10.0), tmp_path / "cyl.step")
    assert main([*argv, option, "0.3", "--max-memory-gb", "1"]) == 2
    err = capsys.readouterr().err
    assert (f"--cad cyl.step at {option} 0.3 gives ~" in err if option == "--h-mm" else
            "--cad cyl.step with --h0-mm 0.3: the third certified level" in err), err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cyl.step"]
