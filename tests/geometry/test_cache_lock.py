"""Issue 12: one builder per mesh cache entry; a cache that cannot be written is not fatal."""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
import threading
import time

import chisel.geometry.mesh as mesh_module
import numpy as np
import pytest
from chisel.fem3d.mesh import box_tet_mesh
from chisel.geometry.cache import MeshCache, cache_key
from chisel.geometry.source import parametric_source
from chisel.studies.cli import main
from lockfiles import write_lock

KIND, MESHER, H_MM = "uniform_cylinder", "gmsh", 8.0  #: the cheapest real mesh


def _key(p):
    return cache_key(p, kind=KIND, mesher=MESHER,
                     options=mesh_module.mesher_options(MESHER, H_MM))


def test_a_second_process_waits_for_the_builder_and_uses_its_entry(chisel, tmp_path, counted,
                                                                   live_pid):
    cache, key = MeshCache(tmp_path), _key(chisel)
    write_lock(cache.lock_path(key), live_pid, "chisel mesh")
    theirs = box_tet_mesh(width_mm=10, depth_mm=10, length_mm=chisel.total_length_mm,
                          cells=(1, 1, 3))

    def other_process_finishes():
        time.sleep(0.5)
        cache.store(key, theirs)
        cache.lock_path(key).unlink()

    threading.Thread(target=other_process_finishes).start()
    mesh = mesh_module.mesh_solid(parametric_source(chisel, KIND), h_mm=H_MM, mesher=MESHER,
                                  cache_dir=tmp_path)
    assert counted == [], "built its own instead of waiting"
    np.testing.assert_array_equal(mesh.tets, theirs.tets)
    assert sorted(p.name for p in tmp_path.iterdir()) == [cache.path(key).name]


def test_a_stale_build_lock_is_taken_over_and_its_temporaries_removed(chisel, tmp_path):
    cache, key = MeshCache(tmp_path), _key(chisel)
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    write_lock(cache.lock_path(key), dead.pid, "chisel mesh")
    stale = tmp_path / f".{cache.path(key).stem}.tmp-abcd1234.npz"
    stale.write_bytes(b"half written")
    with cache.building(key):
        assert json.loads(cache.lock_path(key).read_text())["pid"] == os.getpid()
        assert not stale.exists()
    assert not cache.lock_path(key).exists()


def test_a_live_builder_that_never_finishes_is_waited_for_then_built_beside(
        chisel, tmp_path, live_pid, monkeypatch, caplog):
    import chisel.geometry.cache as cache_module

    monkeypatch.setattr(cache_module, "BUILD_WAIT_S", 0.3)
    cache, key = MeshCache(tmp_path), _key(chisel)
    write_lock(cache.lock_path(key), live_pid, "chisel mesh")
    with caplog.at_level(logging.WARNING), cache.building(key):
        assert not cache.path(key).exists()
    assert f"pid {live_pid}" in caplog.text and "building here too" in caplog.text
    assert cache.lock_path(key).exists(), "the other builder's lock is not ours to remove"


@pytest.mark.slow
def test_an_unwritable_mesh_cache_warns_and_the_mesh_is_still_written(tmp_path, capsys):
    (tmp_path / "file").write_text("a file where the cache directory should be")
    out = tmp_path / "m.vtu"
    assert main(["mesh", "--kind", KIND, "--mesher", MESHER, "--h-mm", str(H_MM), "--out",
                 str(out), "--mesh-cache", str(tmp_path / "file" / "cache")]) == 0
    assert out.stat().st_size > 1000
    assert "cannot be written" in capsys.readouterr().err
