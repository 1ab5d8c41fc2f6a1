"""Chisel parameters, validation, configuration and the exact area law A(z)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from chisel.geometry import (
    AreaProfile,
    ChiselParams,
    area,
    channel_depth_mm,
    chisel_sections,
    gauge_z,
    hexagon_area_mm2,
    make_params,
    nominal_profile,
    parameter_table,
    si,
    volume_m3,
)
from chisel.geometry import mesh as mesh_module
from chisel.geometry.tetmesh import tet_volumes


def test_default_sections_match_the_paper_description(chisel):
    upper, lower, ram, tip = chisel_sections(chisel)
    shank = math.pi * 0.010**2 / 4
    assert upper.area_top == pytest.approx(0.8 * shank, rel=1e-12)  # 20 % channel reduction
    assert lower.area_top == pytest.approx(shank, rel=1e-12)
    assert ram.area_top == pytest.approx(math.sqrt(3) / 2 * 0.015**2, rel=1e-12)
    assert tip.length == pytest.approx(0.030, rel=1e-12)  # three 10 mm elements
    assert tip.area_bottom < tip.area_top  # monotone taper toward the clamp
    assert 0.200 <= upper.z_top <= 0.300  # plausible overall length (issue: 200–300 mm)
    assert gauge_z(chisel) == pytest.approx(0.5 * (ram.z_top + ram.z_bottom), rel=1e-12)


def test_hexagon_area_by_triangles():
    # six equilateral triangles of height s/2: side a = s/√3, area 6 · (√3/4) a²
    s = 15.0
    assert hexagon_area_mm2(s) == pytest.approx(6 * math.sqrt(3) / 4 * (s / math.sqrt(3)) ** 2)


def test_channel_depth_removes_the_requested_area(chisel):
    depth, r, w = channel_depth_mm(chisel), 5.0, chisel.channel_width_mm
    # Monte-Carlo-free check: integrate the removed strip numerically on a fine grid
    y = np.linspace(-w / 2, w / 2, 200001)
    removed = 2 * np.trapezoid(np.clip(np.sqrt(r**2 - y**2) - (r - depth), 0, None), y)
    assert removed / (math.pi * r**2) == pytest.approx(chisel.channel_area_reduction, rel=1e-6)


def test_area_is_piecewise_and_tapers_linearly(chisel):
    tip = chisel_sections(chisel)[3]
    z = np.array([0.0, tip.z_top / 2])
    expected = [tip.area_bottom, 0.5 * (tip.area_bottom + tip.area_top)]
    assert area(chisel, z) == pytest.approx(expected, rel=1e-12)
    with pytest.raises(ValueError, match="z must lie in"):
        area(chisel, [-1e-3])


def test_volume_is_the_sum_of_section_integrals(chisel):
    expected = sum(0.5 * (s.area_top + s.area_bottom) * s.length for s in chisel_sections(chisel))
    assert volume_m3(chisel) == pytest.approx(expected, rel=1e-12)


def test_profile_means_against_hand_values():
    # A(z) = 1 + z on [0, 1]: mean 1.5, harmonic mean 1/ln 2
    p = AreaProfile(np.array([0.0, 1.0]), np.array([1.0]), np.array([2.0]))
    assert p.mean_area(0.0, 1.0) == pytest.approx(1.5, rel=1e-14)
    assert p.harmonic_mean_area(0.0, 1.0) == pytest.approx(1 / math.log(2), rel=1e-14)
    assert p.mean_area(0.25, 0.75) == pytest.approx(1.5, rel=1e-14)


def test_profile_from_samples_keeps_steps():
    p = AreaProfile.from_samples([0, 1, 2, 3, 4], [1, 1, 5, 5, 5], breaks=[1.5])
    assert p.area(np.array([0.5, 1.4, 1.6, 3.5])) == pytest.approx([1, 1, 5, 5])


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"ram_length_mm": 0.0}, r"ram_length_mm must be in \(0, 2000\] mm, got 0.0"),
        ({"upper_shank_length_mm": -5.0}, "upper_shank_length_mm must be in"),
        ({"channel_area_reduction": 0.6}, "channel_area_reduction must be < 0.4"),
        ({"channel_width_mm": 10.0}, "channel_width_mm must be < shank_diameter_mm"),
        ({"tip_end_area_mm2": 300.0}, "tip_end_area_mm2 must be < the ram's hexagon area"),
        ({"tip_end_width_mm": 36.0}, "tip_end_width_mm must be <= 2 x the ram's across-corners"),
        ({"tip_end_width_mm": 4.0}, "tip end thickness"),
        ({"poisson_ratio": 0.6}, "poisson_ratio must be in"),
        ({"youngs_modulus_pa": float("nan")}, "youngs_modulus_pa must be a finite number"),
        ({"gauge_ram_fraction": 1.5}, "gauge_ram_fraction must be in"),
        ({"clamp_length_mm": 30.0}, "clamp_length_mm must be < tip_length_mm"),
        ({"shank_diameter_mm": 16.0}, "shank_diameter_mm must be <= ram_across_flats_mm"),
    ],
)
def test_invalid_parameters_name_themselves(values, message):
    with pytest.raises(ValueError, match=message):
        ChiselParams(**values)


def test_si_converts_every_mm_field_once(chisel):
    s = si(chisel)
    assert s.ram_length == pytest.approx(chisel.ram_length_mm * 1e-3, rel=1e-15)
    assert s.tip_end_area == pytest.approx(chisel.tip_end_area_mm2 * 1e-6, rel=1e-15)
    assert s.youngs_modulus == chisel.youngs_modulus_pa


def test_parameter_table_lists_every_field():
    rows = parameter_table()
    names = {r["name"] for r in rows}
    assert "ram_length_mm" in names and len(rows) == len(ChiselParams.__dataclass_fields__)
    assert all({"name", "unit", "default", "min", "max"} <= set(r) for r in rows)


def test_config_file_and_overrides(tmp_path):
    cfg = tmp_path / "chisel.toml"
    cfg.write_text("[chisel]\nram_length_mm = 120.0\ntip_end_area_mm2 = 25\n")
    p = make_params(cfg, ["ram_length_mm=110"])
    assert (p.ram_length_mm, p.tip_end_area_mm2) == (110.0, 25)
    with pytest.raises(ValueError, match="unknown parameter"):
        make_params(None, ["ram_len=1"])
    with pytest.raises(ValueError, match="is not a number"):
        make_params(None, ["ram_length_mm=abc"])
    bad = tmp_path / "bad.toml"
    bad.write_text("ram_length_mm = = 3")
    with pytest.raises(ValueError, match="not valid TOML"):
        make_params(bad)
    with pytest.raises(ValueError, match="not found"):
        make_params(tmp_path / "missing.toml")


def test_nominal_profile_volume_matches_sections(chisel):
    assert nominal_profile(chisel).length == pytest.approx(chisel.total_length_mm * 1e-3)


@dataclass(frozen=True)
class _Ends:
    total_length_mm: float = 40.0
    clamp_length_mm: float = 0.0


def _flaky(real, bad_runs):
    """``_pytetwild_tets`` whose first ``bad_runs`` results have one tet turned inside out."""
    calls = []

    def tets(shape, ends, *, h_mm):
        points, cells, tags, info = real(shape, ends, h_mm=h_mm)
        calls.append(h_mm)
        if len(calls) <= bad_runs:
            cells = cells.copy()
            cells[0, [0, 1]] = cells[0, [1, 0]]
        return points, cells, tags, info
    return tets, calls


@pytest.mark.parametrize("bad_runs", [1, mesh_module.PYTETWILD_ATTEMPTS])
def test_a_pytetwild_mesh_that_fails_its_check_is_remade(monkeypatch, bad_runs):
    import cadquery as cq

    tets, calls = _flaky(mesh_module._pytetwild_tets, bad_runs)
    monkeypatch.setattr(mesh_module, "_pytetwild_tets", tets)
    shape = cq.Workplane().box(8.0, 8.0, 40.0).translate((0.0, 0.0, 20.0)).val()
    if bad_runs < mesh_module.PYTETWILD_ATTEMPTS:
        mesh = mesh_module.mesh_shape(shape, _Ends(), h_mm=6.0, label="bar")
        assert np.all(tet_volumes(mesh.points_mm, mesh.tets) > 0)
        assert len(calls) == bad_runs + 1
    else:
        with pytest.raises(mesh_module.MeshError, match="1 inverted or flat tets"):
            mesh_module.mesh_shape(shape, _Ends(), h_mm=6.0, label="bar")
        assert len(calls) == mesh_module.PYTETWILD_ATTEMPTS
