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
