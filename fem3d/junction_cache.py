"""A disk cache of region compliances (:class:`chisel.fem3d.junction.RegionCompliance`).

It lives beside the mesh cache, in ``<cache>/junctions`` (``<cache>``: the directory given,
else ``$CHISEL_CACHE``, as :func:`chisel.geometry.cache.default_cache_dir`), and follows its
conventions (:func:`chisel.geometry.cache.write_entry`, :func:`~chisel.geometry.cache.read_entry`):
one ``.npz`` file per entry (no pickle), written to a temporary name and renamed, holding the
arrays and the SHA-256 of their bytes; an entry that cannot be read or whose digest does not
match is deleted and recomputed, never used; a cache that cannot be written is a warning; one
process solves an entry at a time (:meth:`ComplianceCache.building`, the mesh cache's lock).

An entry is found in two steps. Its *bucket* is the SHA-256 of the exact part of the region's
signature (:class:`chisel.geometry.junctions.RegionSignature`: clamped or not, round or not,
its numbers of jumps and breaks, its length to 0.1 mm), ν, the solve's method and resolution,
and the source of the modules that mesh and solve it; the entries of a bucket are
``region-<bucket>-<hash of the vector>.npz``, each holding its signature's vector, and the
first whose vector matches (:meth:`RegionSignature.matches`, :data:`SIGNATURE_REL`) is the
region's compliance. The compliance is stored E-normalised, so E is not in the key. Entries
read once are kept in memory by the cache object.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from chisel.fem3d.junction import RegionCompliance
from chisel.geometry.cache import code_version
from chisel.geometry.junctions import RegionSignature

ENTRY_FORMAT = 3  #: bump when the entry layout changes
#: Modules whose source is part of every key (slicing is in the fingerprint's inputs).
SOURCES = ("chisel.fem3d.junction", "chisel.fem3d.kernels", "chisel.geometry.meridian",
           "chisel.geometry.junctions", "chisel.geometry.graded_mesh",
           "chisel.geometry.gmsh_mesh", "chisel.geometry.singular")


def _arrays(value: RegionCompliance, signature: RegionSignature) -> dict[str, np.ndarray]:
    return {"z": value.z, "flexibility": value.flexibility, "signature": signature.vector,
            "scalars": np.array([value.rod_flexibility, value.dofs, value.seconds])}


class ComplianceCache:
    """Region compliances in ``<directory>/junctions`` (created on first store)."""

    def __init__(self, directory: str | Path | None = None) -> None:
        from chisel.geometry.cache import cache_root

        self.directory = cache_root(directory) / "junctions"
        self._read: dict[Path, tuple[np.ndarray, RegionCompliance]] = {}

    def bucket(self, signature: RegionSignature, *, poisson_ratio: float,
               method: dict[str, Any]) -> str:
        """The hex SHA-256 naming the bucket of one solve (module docstring)."""
        payload = {"format": ENTRY_FORMAT, "coarse": signature.coarse,
                   "poisson_ratio": float(poisson_ratio), "method": method,
                   "code": code_version(*SOURCES)}
        return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()

    def path(self, bucket: str, signature: RegionSignature) -> Path:
        """The entry file of ``signature`` in ``bucket``."""
        vector = hashlib.sha256(np.ascontiguousarray(signature.vector).tobytes()).hexdigest()
        return self.directory / f"region-{bucket}-{vector[:16]}.npz"

    def _entry(self, path: Path) -> tuple[np.ndarray, RegionCompliance] | None:
        from chisel.geometry.cache import log, read_entry

        if path in self._read:
            return self._read[path]
        arrays = read_entry(path, what="compliance", memo=True)
        if arrays is None:
            return None
        try:
            rod, dofs, seconds = arrays["scalars"]
            value = RegionCompliance(z=arrays["z"], flexibility=arrays["flexibility"],
                                     rod_flexibility=float(rod), dofs=int(dofs),
                                     seconds=float(seconds))
            entry = (arrays["signature"], value)
        except (KeyError, ValueError) as err:
            log.warning("compliance cache entry %s is corrupt (%s): recomputing", path, err)
            path.unlink(missing_ok=True)
            return None
        self._read[path] = entry
        return entry

    def load(self, bucket: str, signature: RegionSignature) -> RegionCompliance | None:
        """The cached compliance of a region matching ``signature`` in ``bucket``, or None
        (none stored; a corrupt entry is deleted)."""
        exact = self.path(bucket, signature)

        def paths() -> Iterator[Path]:
            yield exact  # the same numbers as stored: no listing of the bucket
            yield from sorted(p for p in self.directory.glob(f"region-{bucket}-*.npz")
                              if p != exact)

        for path in paths():
            entry = self._entry(path)
            if entry is not None and signature.matches(
                    RegionSignature(coarse=signature.coarse, vector=entry[0])):
                return entry[1]
        return None

    def store(self, bucket: str, signature: RegionSignature,
              value: RegionCompliance) -> Path | None:
        """Write ``value`` for ``signature`` atomically; the path, or None (with a warning)."""
        from chisel.geometry.cache import write_entry

        path = self.path(bucket, signature)
        self._read[path] = (signature.vector, value)
        return write_entry(path, _arrays(value, signature), what="compliance")

    @contextlib.contextmanager
    def building(self, bucket: str, signature: RegionSignature) -> Iterator[None]:
        """Hold the solve lock of ``signature`` for the block: another process solving the
        same region is waited for (:func:`chisel.geometry.cache.build_lock`)."""
        from chisel.geometry.cache import build_lock

        entry = self.path(bucket, signature)
        with build_lock(entry.with_suffix(".lock"), entry, what="compliance"):
            yield
