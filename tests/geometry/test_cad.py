"""The CAD solid against the dataclass's analytic A(z): volumes, sliced areas, STEP, errors."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from chisel.geometry import ChiselParams, cad, chisel_sections, volume_m3
from chisel.geometry.solids import (
    EXACT_KINDS,
    KINDS,
    TIP_AREA_REL,
    polygon_area,
    tip_end_vertices_mm,
    tip_stations,
    variant_profile,
)
from chisel.studies.cli import main
from tolerances import CAD_AREA_REL, STEP_VOLUME_REL, TIP_STATION_REL


@pytest.fixture(scope="module")
def solids(chisel):
    return {kind: cad.chisel_solid(chisel, kind) for kind in KINDS}


def _sum_of_integrals_mm3(p: ChiselParams) -> float:
    """Σ per section of ∫A dz by the trapezoid rule, exact for A linear in z [mm^3]."""
    return sum(0.5 * (s.area_bottom + s.area_top) * s.length for s in chisel_sections(p)) * 1e9


@pytest.mark.parametrize("kind", EXACT_KINDS)
def test_solid_is_valid_and_its_volume_is_analytic(solids, chisel, kind):
    shape = solids[kind]
    assert shape.isValid()
    if kind == "uniform_cylinder":
        expected = math.pi / 4 * chisel.shank_diameter_mm**2 * chisel.total_length_mm
    else:  # the stepped cylinder keeps each section's mass
        expected = _sum_of_integrals_mm3(chisel)
    assert shape.Volume() == pytest.approx(expected, rel=CAD_AREA_REL)


def test_variant_profiles_keep_the_mass_and_the_length(chisel):
    stepped = variant_profile(chisel, "stepped_cylinder")
    assert stepped.volume() == pytest.approx(volume_m3(chisel), rel=1e-12)
    assert variant_profile(chisel, "uniform_cylinder").length == pytest.approx(
        chisel.total_length_mm * 1e-3, rel=1e-12)
    assert np.all(stepped.area_lo == stepped.area_hi)  # no taper anywhere


def _slice_heights_mm(p: ChiselParams) -> list[float]:
    """Three heights strictly inside each section (the channels and the tip included)."""
    return [1e3 * (s.z_bottom + f * s.length) for s in chisel_sections(p) for f in (0.1, 0.5, 0.93)]


@pytest.mark.parametrize("kind", EXACT_KINDS)
def test_sliced_areas_match_the_1d_law(solids, chisel, kind):
    profile = variant_profile(chisel, kind)
    for z in _slice_heights_mm(chisel):
        measured = cad.section_area_mm2(solids[kind], z)
        assert measured == pytest.approx(1e6 * float(profile.area(z * 1e-3)), rel=CAD_AREA_REL), z


def test_channels_are_cut_and_the_tip_tapers(solids, chisel):
    upper, lower, _, _ = chisel_sections(chisel)
    grooved = cad.section_area_mm2(solids["nominal"], 1e3 * (upper.z_bottom + upper.z_top) / 2)
    plain = cad.section_area_mm2(solids["nominal"], 1e3 * (lower.z_bottom + lower.z_top) / 2)
    assert grooved / plain == pytest.approx(1 - chisel.channel_area_reduction, rel=CAD_AREA_REL)
    assert cad.section_area_mm2(solids["nominal"], 1e-3) == pytest.approx(
        chisel.tip_end_area_mm2, rel=CAD_AREA_REL)


def test_tip_stations_follow_the_linear_taper(chisel):
    p = chisel.with_values(clamp_length_mm=7.0)
    st = tip_stations(p)
    assert 7.0 in st.z_mm and st.z_mm[0] == 0.0 and st.z_mm[-1] == p.tip_length_mm
    tip = next(s for s in chisel_sections(p) if s.name == "tip")
    for z, poly in zip(st.z_mm, st.polygons_mm, strict=True):
        target = 1e6 * (tip.area_bottom + (tip.area_top - tip.area_bottom) * z / p.tip_length_mm)
        assert polygon_area(poly) == pytest.approx(target, rel=1e-12)
    for a, b in zip(st.polygons_mm[:-1], st.polygons_mm[1:], strict=True):  # ruled mid-points
        mid = polygon_area(0.5 * (a + b)) / (0.5 * (polygon_area(a) + polygon_area(b)))
        assert abs(mid - 1) <= TIP_STATION_REL
    assert st.max_rel_error <= TIP_AREA_REL
    assert polygon_area(tip_end_vertices_mm(p)) == pytest.approx(p.tip_end_area_mm2, rel=1e-12)


def test_measured_profile_matches_nominal_everywhere(solids, chisel):
    measured = cad.measured_profile(chisel, kind="nominal", samples_per_section=6,
                                    shape=solids["nominal"])
    z = np.linspace(1e-7, chisel.total_length_mm * 1e-3 - 1e-7, 400)
    rel = measured.area(z) / variant_profile(chisel).area(z) - 1
    assert np.max(np.abs(rel)) <= CAD_AREA_REL


def test_face_areas_of_clamp_and_impact(solids, chisel):
    areas = cad.face_areas_mm2(solids["nominal"], chisel)
    assert areas["clamp"] == pytest.approx(chisel.tip_end_area_mm2, rel=1e-9)
    upper = chisel_sections(chisel)[0].area_top * 1e6
    assert areas["impact"] == pytest.approx(upper, rel=1e-9)


def test_clamp_length_puts_a_face_boundary_in_the_tip(chisel):
    p = chisel.with_values(clamp_length_mm=10.0)
    for kind in ("nominal", "uniform_cylinder"):
        areas = cad.face_areas_mm2(cad.chisel_solid(p, kind), p)
        end = float(variant_profile(p, kind).area(0.0)) * 1e6
        assert areas["clamp"] > end * 1.5  # the end face plus 10 mm of lateral faces


def test_step_reopens_with_the_same_volume(solids, tmp_path):
    path = cad.export_step(solids["nominal"], tmp_path / "c.step")
    again = cad.import_step(path)
    assert again.isValid()
    assert again.Volume() == pytest.approx(solids["nominal"].Volume(), rel=STEP_VOLUME_REL)


@pytest.mark.parametrize("override", ["channel_area_reduction=0.6", "tip_end_area_mm2=250",
                                      "channel_width_mm=12", "tip_end_width_mm=40"])
def test_invalid_geometry_fails_before_cadquery(monkeypatch, capsys, tmp_path, override):
    def reached(*args, **kwargs):
        raise AssertionError("cadquery was reached")

    monkeypatch.setattr(cad, "chisel_solid", reached)
    step = tmp_path / "c.step"
    assert main(["geometry", "--set", override, "--step", str(step)]) == 2
    assert override.split("=")[0] in capsys.readouterr().err
    assert not step.exists()


@pytest.mark.parametrize("argv", [["--kind", "cone"], ["--step", "c.iges"], ["--samples", "1"]])
def test_bad_geometry_options_exit_2(monkeypatch, tmp_path, argv):
    monkeypatch.chdir(tmp_path)
    assert main(["geometry", *argv]) == 2
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_geometry_command_json_and_exports(tmp_path, capsys, chisel):
    step, stl = tmp_path / "c.step", tmp_path / "c.stl"
    assert main(["geometry", "--json", "--kind", "nominal", "--samples", "4", "--step", str(step),
                 "--stl", str(stl)]) == 0
    data = json.loads(capsys.readouterr().out)["area_check"]
    assert data["volume_m3"] == pytest.approx(volume_m3(chisel), rel=CAD_AREA_REL)
    assert data["length_m"] == pytest.approx(chisel.total_length_mm * 1e-3, rel=1e-12)
    assert [s["name"] for s in data["sections"]] == [s.name for s in chisel_sections(chisel)]
    for s in data["sections"]:
        assert s["measured_area_m2"] == pytest.approx(s["nominal_area_m2"], rel=CAD_AREA_REL)
    assert abs(data["worst_rel_error"]) <= CAD_AREA_REL
    assert step.stat().st_size > 0 and stl.stat().st_size > 0
    assert cad.import_step(step).Volume() == pytest.approx(1e9 * data["volume_m3"], rel=1e-7)
