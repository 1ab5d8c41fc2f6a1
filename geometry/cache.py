"""Disk caches of tet meshes and of sliced profiles, keyed on everything that changes them.

The key is the SHA-256 of: the geometric parameters (material and gauge position do not change
the mesh; the gauge is set on load), the solid kind, the mesher and its settings, the versions
of the libraries that make the mesh, and the source of the geometry modules that build it.
An entry is one ``.npz`` file, written to a temporary name and renamed, holding the arrays and
a SHA-256 of their bytes; an entry that cannot be read or whose digest does not match is
deleted and rebuilt, never used.

One process builds an entry at a time: the builder holds ``mesh-<key>.lock``
(:mod:`chisel.geometry.locks`); another process asking for the same mesh waits for the entry
(up to :data:`BUILD_WAIT_S`), then builds its own if it did not appear; both write the same
name, so one entry is kept. A cache that cannot be written is a warning, not a failure: the
mesh is returned all the same.

The directory is ``cache_dir`` if given, else ``$CHISEL_CACHE``, else
``$XDG_CACHE_HOME/chisel`` (default ``~/.cache/chisel``).

The entry format (:func:`write_entry`, :func:`read_entry`: arrays and their digest in one
``.npz``, written atomically, read with ``allow_pickle=False``, a bad entry deleted) is shared
by every cache of the project: the :class:`SliceCache` here (``<cache>/slices``: a solid's
:class:`~chisel.geometry.slicing.SlicedProfile`, seconds of OCC work, keyed like a mesh on the
geometric parameters and kind, or the STEP file's digest, and the slicing source) and the
region compliances (:mod:`chisel.fem3d.junction_cache`, ``<cache>/junctions``).
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import logging
import os
import tempfile
import time
import zipfile
from collections.abc import Iterator
from dataclasses import asdict
from importlib import metadata
from importlib.util import find_spec
from pathlib import Path
from typing import Any

import numpy as np
from chisel.geometry.locks import TEMP_MARK, describe, release, try_acquire
from chisel.geometry.params import ChiselParams
from chisel.geometry.tetmesh import TetMesh

log = logging.getLogger(__name__)

CACHE_FORMAT = 1  #: bump when the entry layout changes
BUILD_WAIT_S = 600.0  #: longest wait for another process building the same entry [s]
POLL_S = 0.25  #: how often that wait looks for the entry [s]
#: Parameters that do not change the solid or its mesh (left out of the key).
NON_GEOMETRIC = ("youngs_modulus_pa", "density_kg_m3", "poisson_ratio", "gauge_ram_fraction",
                 "gauge_from_impact_mm")
_LIBRARIES = {"pytetwild": ("cadquery", "cadquery-ocp", "pytetwild", "numpy"),
              "gmsh": ("cadquery", "cadquery-ocp", "gmsh", "numpy")}
#: Modules whose source is part of a mesh key.
_SOURCES = tuple(f"chisel.geometry.{m}" for m in (
    "params", "sections", "solids", "drawing", "cad", "step", "source", "tagging", "mesh",
    "gmsh_mesh", "tetmesh", "singular", "graded_mesh"))


def default_cache_dir() -> Path:
    """``$CHISEL_CACHE``, else ``$XDG_CACHE_HOME/chisel``, else ``~/.cache/chisel``."""
    if os.environ.get("CHISEL_CACHE"):
        return Path(os.environ["CHISEL_CACHE"]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "chisel"


def _version(name: str) -> str:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "absent"


@functools.cache
def code_version(*modules: str) -> str:
    """SHA-256 (16 hex digits) of the source of ``modules`` (a package: all its ``.py``), read
    once per process: the part of a cache key that changes with the code computing the entry."""
    digest = hashlib.sha256()
    for name in sorted(modules):
        spec = find_spec(name)
        if spec is None:
            raise ValueError(f"code_version: module {name!r} not found")
        if spec.submodule_search_locations:  # a package (namespace packages have no origin)
            root = Path(next(iter(spec.submodule_search_locations)))
            files = sorted(root.rglob("*.py"))
        else:
            root, files = Path(spec.origin).parent, [Path(spec.origin)]
        for path in files:
            digest.update(f"{name}:{path.relative_to(root)}".encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_root(directory: str | Path | None) -> Path:
    """``directory`` (``~`` expanded), else :func:`default_cache_dir`."""
    return Path(directory).expanduser() if directory else default_cache_dir()


def cache_key(p: ChiselParams, *, kind: str, mesher: str, options: dict[str, Any]) -> str:
    """The hex SHA-256 naming the cache entry of this mesh request."""
    geometry = {k: v for k, v in asdict(p).items() if k not in NON_GEOMETRIC}
    payload = {"format": CACHE_FORMAT, "params": geometry, "kind": kind, "mesher": mesher,
               "options": options, "code": code_version(*_SOURCES),
               "versions": {lib: _version(lib) for lib in _LIBRARIES[mesher]}}
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


def _digest(arrays: dict[str, np.ndarray]) -> str:
    digest = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        digest.update(f"{name}:{a.dtype.str}:{a.shape}".encode())
        digest.update(a.tobytes())
    return digest.hexdigest()


#: Small entries read by this process, by (path, mtime, size): a sweep's cases read the same
#: slices and compliances again and again (a stat instead of an npz parse and a digest)
_READ: dict[tuple[str, int, int], dict[str, np.ndarray]] = {}
_READ_MAX = 1024  #: entries kept in :data:`_READ` (the oldest dropped first)


def read_entry(path: Path, *, what: str, memo: bool = False) -> dict[str, np.ndarray] | None:
    """The arrays of the entry at ``path`` (its digest checked), or None: missing, or unreadable
    or not matching its digest, and then deleted (``what`` names the cache in the warning).
    ``memo``: keep it for this process (small entries; a changed file is read again)."""
    try:
        stat = path.stat()
    except OSError:
        return None
    token = (str(path), stat.st_mtime_ns, stat.st_size)
    if memo and token in _READ:
        return _READ[token]
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
        if str(arrays.pop("digest")) != _digest(arrays):
            raise ValueError("digest mismatch")
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as err:
        log.warning("%s cache entry %s is corrupt (%s): recomputing", what, path, err)
        path.unlink(missing_ok=True)
        return None
    if memo:
        for a in arrays.values():
            a.flags.writeable = False  # shared by every later read in this process
        if len(_READ) >= _READ_MAX:
            _READ.pop(next(iter(_READ)))
        _READ[token] = arrays
    return arrays


def write_entry(path: Path, arrays: dict[str, np.ndarray], *, what: str) -> Path | None:
    """Write ``arrays`` and their digest to ``path`` atomically (a temporary name renamed);
    the path, or None with a warning if the cache cannot be written."""
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}{TEMP_MARK}", suffix=".npz",
                                   dir=path.parent)
        with os.fdopen(fd, "wb") as f:
            np.savez(f, digest=np.array(_digest(arrays)), **arrays)
        os.replace(tmp, path)
    except OSError as err:
        log.warning("%s cache %s cannot be written (%s); the entry is not cached", what,
                    path.parent, err.strerror or err)
        return None
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
    return path


def json_array(value: Any) -> np.ndarray:
    """``value`` (JSON data) as a uint8 array, for an entry."""
    return np.frombuffer(json.dumps(value, sort_keys=True).encode(), np.uint8)


def array_json(array: np.ndarray) -> Any:
    """The inverse of :func:`json_array`."""
    return json.loads(array.tobytes().decode())


def _arrays(mesh: TetMesh) -> dict[str, np.ndarray]:
    arrays = {"points_mm": mesh.points_mm, "tets": mesh.tets, "info": json_array(dict(mesh.info))}
    arrays.update({f"tag_{k}": v for k, v in mesh.tags.items()})
    return arrays


def _mesh(arrays: dict[str, np.ndarray]) -> TetMesh:
    tags = {k.removeprefix("tag_"): v for k, v in arrays.items() if k.startswith("tag_")}
    info = array_json(arrays["info"])
    return TetMesh(points_mm=arrays["points_mm"], tets=arrays["tets"], tags=tags,
                   gauge_mm=np.full(3, np.nan), info=info)


class MeshCache:
    """Mesh entries in one directory (created on first store)."""

    def __init__(self, directory: str | Path | None = None) -> None:
        self.directory = cache_root(directory)

    def path(self, key: str) -> Path:
        """The entry file of ``key``."""
        return self.directory / f"mesh-{key}.npz"

    def load(self, key: str) -> TetMesh | None:
        """The cached mesh of ``key``, or None (missing, or corrupt and now deleted)."""
        path = self.path(key)
        if not path.exists():
            log.info("mesh cache miss: %s", path.name)
            return None
        arrays = read_entry(path, what="mesh")
        try:
            mesh = None if arrays is None else _mesh(arrays)
        except (ValueError, KeyError) as err:
            log.warning("mesh cache entry %s is corrupt (%s): rebuilding", path, err)
            path.unlink(missing_ok=True)
            return None
        if mesh is not None:
            log.info("mesh cache hit: %s", path.name)
        return mesh

    def store(self, key: str, mesh: TetMesh) -> Path | None:
        """Write ``mesh`` under ``key`` atomically; the entry path, or None (with a warning)
        if the cache cannot be written."""
        return write_entry(self.path(key), _arrays(mesh), what="mesh")

    def lock_path(self, key: str) -> Path:
        """The lock file held while the entry of ``key`` is built."""
        return self.directory / f"mesh-{key}.lock"

    @contextlib.contextmanager
    def building(self, key: str) -> Iterator[None]:
        """Hold the build lock of ``key`` for the block (:func:`build_lock`)."""
        with build_lock(self.lock_path(key), self.path(key), what="mesh"):
            yield


@contextlib.contextmanager
def build_lock(lock: Path, entry: Path, *, what: str) -> Iterator[None]:
    """Hold ``lock`` while the block builds ``entry`` (see the module docstring).

    If another live process holds it, wait until its entry appears or its lock goes (at most
    :data:`BUILD_WAIT_S`), then run the block, which should load the entry first and build
    only if it is still missing. ``what`` names the cache in messages.
    """
    deadline = time.monotonic() + BUILD_WAIT_S
    waited = False
    while True:
        try:
            info = try_acquire(lock)
        except OSError as err:  # read-only cache: build without a lock
            log.warning("%s cache lock %s cannot be made (%s)", what, lock, err.strerror or err)
            yield
            return
        if info is None:
            for stale in entry.parent.glob(f".{entry.stem}{TEMP_MARK}*"):
                stale.unlink(missing_ok=True)  # ours to remove: we hold the lock
            try:
                yield
            finally:
                release(lock)
            return
        if entry.exists() or time.monotonic() > deadline:
            if not entry.exists():
                log.warning("%s cache: %s still builds %s; building here too", what,
                            describe(info), entry.name)
            yield
            return
        if not waited:
            log.info("%s cache: waiting for %s to build %s", what, describe(info), entry.name)
            waited = True
        time.sleep(POLL_S)


SLICE_FORMAT = 1  #: bump when the slice entry layout changes
#: Modules whose source is part of a slice key (the solid and its slicing).
_SLICE_SOURCES = tuple(f"chisel.geometry.{m}" for m in (
    "params", "sections", "solids", "drawing", "cad", "step", "slicing"))
_SLICE_LIBRARIES = ("cadquery", "cadquery-ocp", "numpy")  #: their versions are in a slice key


def slice_key(p: ChiselParams, *, kind: str) -> str:
    """The hex SHA-256 naming the sliced profile of solid ``kind`` of ``p`` (a parametric
    kind, or ``step:<file digest>``, :attr:`~chisel.geometry.source.SolidSource.mesh_kind`)."""
    geometry = {k: v for k, v in asdict(p).items() if k not in NON_GEOMETRIC}
    payload = {"format": SLICE_FORMAT, "params": geometry, "kind": kind,
               "code": code_version(*_SLICE_SOURCES),
               "versions": {lib: _version(lib) for lib in _SLICE_LIBRARIES}}
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


class SliceCache:
    """Sliced profiles in ``<cache>/slices`` (created on first store)."""

    def __init__(self, directory: str | Path | None = None) -> None:
        self.directory = cache_root(directory) / "slices"

    def path(self, key: str) -> Path:
        """The entry file of ``key``."""
        return self.directory / f"slices-{key}.npz"

    def load(self, key: str) -> Any:
        """The cached :class:`~chisel.geometry.slicing.SlicedProfile` of ``key``, or None."""
        from chisel.geometry.slicing import profile_from_arrays

        path = self.path(key)
        arrays = read_entry(path, what="slice", memo=True)
        if arrays is None:
            return None
        try:
            return profile_from_arrays(arrays)
        except (ValueError, KeyError) as err:
            log.warning("slice cache entry %s is corrupt (%s): recomputing", path, err)
            path.unlink(missing_ok=True)
            return None

    def store(self, key: str, sliced: Any) -> Path | None:
        """Write ``sliced`` under ``key`` atomically (None with a warning if it cannot be)."""
        from chisel.geometry.slicing import profile_arrays

        return write_entry(self.path(key), profile_arrays(sliced), what="slice")
