"""The mesh cache: hit on identical requests, miss on any change, corrupt entries rebuilt."""

from __future__ import annotations

import chisel.geometry.mesh as mesh_module
import numpy as np
import pytest
from chisel.geometry.cache import MeshCache, default_cache_dir
from chisel.geometry.source import parametric_source

H_MM = 6.0  #: coarse: the cache logic, not the mesh, is under test


def _mesh(p, cache_dir, *, h_mm=H_MM, kind="nominal"):
    """A gmsh mesh of the nominal solid (the drawing's 1 mm fillets make gmsh slow)."""
    return mesh_module.mesh_solid(parametric_source(p, kind), h_mm=h_mm, mesher="gmsh",
                                  cache_dir=cache_dir)


pytestmark = pytest.mark.slow


def test_hit_on_identical_request_miss_on_any_change(chisel, tmp_path, counted):
    first = _mesh(chisel, tmp_path)
    again = _mesh(chisel, tmp_path)
    assert len(counted) == 1
    assert np.array_equal(first.points_mm, again.points_mm)
    assert np.array_equal(first.tets, again.tets)
    assert {k: v.tolist() for k, v in first.tags.items()} == \
        {k: v.tolist() for k, v in again.tags.items()}
    _mesh(chisel, tmp_path, h_mm=H_MM * 1.1)
    _mesh(chisel.with_values(ram_length_mm=chisel.ram_length_mm + 1.0), tmp_path)
    _mesh(chisel, tmp_path, kind="stepped_cylinder")
    assert len(counted) == 4


def test_material_and_gauge_share_the_entry_and_gauge_is_updated(chisel, tmp_path, counted):
    _mesh(chisel, tmp_path)
    other = chisel.with_values(youngs_modulus_pa=2.0e11, gauge_ram_fraction=0.25)
    mesh = _mesh(other, tmp_path)
    assert len(counted) == 1
    ram_top = chisel.tip_length_mm + chisel.ram_length_mm
    assert mesh.gauge_mm[2] == pytest.approx(ram_top - 0.25 * chisel.ram_length_mm, rel=1e-12)


@pytest.mark.parametrize("damage", ["truncate", "flip_byte", "empty"])
def test_corrupt_entry_is_rebuilt_not_used(chisel, tmp_path, counted, damage):
    good = _mesh(chisel, tmp_path)
    (entry,) = tmp_path.glob("mesh-*.npz")
    data = entry.read_bytes()
    if damage == "truncate":
        entry.write_bytes(data[: len(data) // 2])
    elif damage == "flip_byte":
        pos = len(data) // 3
        entry.write_bytes(data[:pos] + bytes([data[pos] ^ 0xFF]) + data[pos + 1:])
    else:
        entry.write_bytes(b"")
    rebuilt = _mesh(chisel, tmp_path)
    assert len(counted) == 2
    assert rebuilt.n_tets > 0 and abs(rebuilt.volume_mm3() / good.volume_mm3() - 1) < 1e-2
    assert MeshCache(tmp_path).load(entry.name[5:-4]) is not None  # the new entry is sound


def test_cache_dir_from_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("CHISEL_CACHE", str(tmp_path / "env"))
    assert default_cache_dir() == tmp_path / "env"
    assert MeshCache().directory == tmp_path / "env"
    assert MeshCache(tmp_path / "x").directory == tmp_path / "x"
    monkeypatch.delenv("CHISEL_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert default_cache_dir() == tmp_path / "xdg" / "chisel"


def test_a_solid_is_sliced_once_and_a_corrupt_slice_entry_is_recomputed(chisel, monkeypatch):
    """The slice cache beside the meshes ($CHISEL_CACHE/slices): a second source of the same
    solid reads the first one's profile (no OCC work); another solid or a material change
    does not / does share it; a damaged entry is deleted and sliced again."""
    import chisel.geometry.slicing as slicing
    from chisel.geometry.cache import SliceCache, slice_key
    from profiles import constant_sections

    calls = []

    def fake(shape, length_mm):
        calls.append(length_mm)
        return constant_sections([(0.0, 0.1, 8e-3), (0.1, 0.2, 5e-3)], hexagon=False)

    monkeypatch.setattr(slicing, "sliced_profile", fake)
    monkeypatch.setattr(type(parametric_source(chisel)), "shape", property(lambda s: None))
    first = parametric_source(chisel, "nominal").sliced
    again = parametric_source(chisel.with_values(youngs_modulus_pa=2e11), "nominal").sliced
    assert len(calls) == 1
    for a, b in ((first.profile.z, again.profile.z), (first.shape_moments, again.shape_moments),
                 (first.polar_moment.area_hi, again.polar_moment.area_hi)):
        np.testing.assert_array_equal(a, b)
    assert again.sections == first.sections and again.jumps_m == first.jumps_m
    assert parametric_source(chisel, "stepped_cylinder").sliced is not None
    assert len(calls) == 2
    entry = SliceCache().path(slice_key(chisel, kind="nominal"))
    entry.write_bytes(entry.read_bytes()[:-30])
    assert parametric_source(chisel, "nominal").sliced is not None
    assert len(calls) == 3 and SliceCache().load(slice_key(chisel, kind="nominal")) is not None


def test_the_slices_follow_the_mesh_cache_option(chisel, monkeypatch, tmp_path):
    """``--mesh-cache DIR`` puts the sliced profile in DIR/slices, as it does the meshes;
    $CHISEL_CACHE is not written."""
    import chisel.geometry.slicing as slicing
    from chisel.geometry.cache import SliceCache, slice_key
    from chisel.studies.cli import _parse, build_parser
    from chisel.studies.cli.options import source_from
    from profiles import constant_sections

    monkeypatch.setenv("CHISEL_CACHE", str(tmp_path / "env"))
    monkeypatch.setattr(slicing, "sliced_profile", lambda shape, length_mm: constant_sections(
        [(0.0, 0.1, 8e-3), (0.1, 0.2, 5e-3)], hexagon=False))
    monkeypatch.setattr(type(parametric_source(chisel)), "shape", property(lambda s: None))
    argv = ["modes", "--model", "1d", "--kind", "nominal", "--mesh-cache", str(tmp_path / "given")]
    source = source_from(_parse(build_parser(argv), argv), chisel)
    assert source.sliced is not None
    key = slice_key(chisel, kind="nominal")
    assert SliceCache(tmp_path / "given").path(key).is_file()
    assert not SliceCache().path(key).exists()
