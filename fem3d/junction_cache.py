"""A disk cache of region compliances (:class:`chisel.fem3d.junction.RegionCompliance`).

The key is the SHA-256 of: the region's geometric fingerprint
(:func:`chisel.geometry.junctions.fingerprint`: its A(z), J(z), breaks, clamped or not), ν, the
solve's method and resolution, and the source of the modules that mesh and solve it. The
compliance is stored E-normalised, so E is not in the key. As in
:mod:`chisel.geometry.cache`: one ``.npz`` file per entry (no pickle), written to a temporary
name and renamed, holding the arrays and the SHA-256 of their bytes; an entry that cannot be
read or whose digest does not match is deleted and recomputed, never used; a cache that cannot
be written is a warning. The directory is ``<cache>/junctions``, ``<cache>`` as for the mesh
cache. Entries read once are kept in memory by the cache object.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import tempfile
import zipfile
from functools import cache
from importlib.util import find_spec
from pathlib import Path
from typing import Any

import numpy as np
from chisel.fem3d.junction import RegionCompliance
from chisel.geometry.locks import TEMP_MARK

log = logging.getLogger(__name__)

ENTRY_FORMAT = 1  #: bump when the entry layout changes
#: Modules whose source is part of every key (slicing is in the fingerprint's inputs).
SOURCES = ("chisel.fem3d.junction", "chisel.fem3d.kernels", "chisel.geometry.meridian",
           "chisel.geometry.junctions", "chisel.geometry.graded_mesh",
           "chisel.geometry.gmsh_mesh", "chisel.geometry.singular")


@cache
def source_digest() -> str:
    """SHA-256 of the source of :data:`SOURCES`."""
    digest = hashlib.sha256()
    for name in SOURCES:
        digest.update(Path(find_spec(name).origin).read_bytes())
    return digest.hexdigest()


def _arrays(value: RegionCompliance) -> dict[str, np.ndarray]:
    return {"z": value.z, "flexibility": value.flexibility,
            "scalars": np.array([value.rod_flexibility, value.dofs, value.seconds])}


def _digest(arrays: dict[str, np.ndarray]) -> str:
    digest = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        digest.update(f"{name}:{a.dtype.str}:{a.shape}".encode())
        digest.update(a.tobytes())
    return digest.hexdigest()


class ComplianceCache:
    """Region compliances in one directory (created on first store)."""

    def __init__(self, directory: str | Path | None = None) -> None:
        from chisel.geometry.cache import default_cache_dir

        root = Path(directory).expanduser() if directory else default_cache_dir()
        self.directory = root / "junctions"
        self._read: dict[str, RegionCompliance] = {}

    def key(self, fingerprint: str, *, poisson_ratio: float, method: dict[str, Any]) -> str:
        """The hex SHA-256 naming the entry of one solve."""
        payload = {"format": ENTRY_FORMAT, "fingerprint": fingerprint,
                   "poisson_ratio": float(poisson_ratio), "method": method,
                   "code": source_digest()}
        return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()

    def path(self, key: str) -> Path:
        """The entry file of ``key``."""
        return self.directory / f"region-{key}.npz"

    def load(self, key: str) -> RegionCompliance | None:
        """The cached compliance of ``key``, or None (missing, or corrupt and now deleted)."""
        if key in self._read:
            return self._read[key]
        path = self.path(key)
        if not path.exists():
            return None
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {k: data[k] for k in data.files}
            if str(arrays.pop("digest")) != _digest(arrays):
                raise ValueError("digest mismatch")
            rod, dofs, seconds = arrays["scalars"]
            value = RegionCompliance(z=arrays["z"], flexibility=arrays["flexibility"],
                                     rod_flexibility=float(rod), dofs=int(dofs),
                                     seconds=float(seconds))
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as err:
            log.warning("compliance cache entry %s is corrupt (%s): recomputing", path, err)
            path.unlink(missing_ok=True)
            return None
        self._read[key] = value
        return value

    def store(self, key: str, value: RegionCompliance) -> Path | None:
        """Write ``value`` under ``key`` atomically; the path, or None (with a warning)."""
        arrays = _arrays(value)
        path, tmp = self.path(key), None
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}{TEMP_MARK}", suffix=".npz",
                                       dir=self.directory)
            with os.fdopen(fd, "wb") as f:
                np.savez(f, digest=np.array(_digest(arrays)), **arrays)
            os.replace(tmp, path)
        except OSError as err:
            log.warning("compliance cache %s cannot be written (%s)", self.directory,
                        err.strerror or err)
            return None
        finally:
            if tmp is not None and os.path.exists(tmp):
                os.unlink(tmp)
        self._read[key] = value
        return path
