"""A resumable step cache: each step's result is kept on disk, keyed on its inputs and code.

A step is a named pure function call. Its key is the SHA-256 of a canonical JSON object
holding the step name, the inputs the step depends on (only those: a 1D step does not see the
Poisson ratio, a mesh step does not see the density) and a code version, the hash of the
source files of the modules the step runs. A changed input or a changed module therefore
invalidates exactly the steps that use it; a downstream step includes the keys of the steps it
consumes, so invalidation propagates.

An entry is data only, never pickle (:mod:`chisel.studies.codec`): ``<root>/<name>-<key>.npz``
holds the result's arrays (read with ``allow_pickle=False``) and ``<root>/<name>-<key>.json``
its structure, the step name and key, and the SHA-256 of the structure and of the arrays.
Both go through a temporary name (:func:`chisel.studies.report.output.atomic_path`), the JSON last,
so an interrupted run leaves a complete entry or none and a rerun resumes from the finished
steps. An entry whose digests, key or layout do not match is not used: the step is
recomputed, with a warning.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import logging
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from chisel.geometry import ChiselParams
from chisel.geometry.cache import code_version
from chisel.geometry.source import SolidSource
from chisel.studies.codec import decode, encode
from chisel.studies.report.output import atomic_path, to_jsonable

log = logging.getLogger(__name__)

T = TypeVar("T")

ENTRY_FORMAT = 2  #: bump when the entry layout changes

MATERIAL_FIELDS = ("youngs_modulus_pa", "density_kg_m3", "poisson_ratio")  #: not geometry
ROD_EXCLUDED = ("poisson_ratio",)  #: the axial rod does not see ν


def source_inputs(source: SolidSource, *, rod: bool = False) -> dict[str, Any]:
    """The solid's part of a step's inputs: a parametric solid's kind and parameters, or a STEP
    file's digest and frame with the material and the gauge; without the Poisson ratio for a
    ``rod`` step (the axial rod does not see ν)."""
    if source.is_step:
        params = {k: getattr(source.params, k) for k in (*MATERIAL_FIELDS, "gauge_from_impact_mm")}
    else:
        params = param_subset(source.params)
    if rod:
        params = {k: v for k, v in params.items() if k not in ROD_EXCLUDED}
    return {"solid": source.mesh_kind, "params": params}


def param_subset(params: ChiselParams, *, exclude: Sequence[str] = ()) -> dict[str, float]:
    """The fields of ``params`` a step depends on: all of them except ``exclude``."""
    names = {f.name for f in fields(ChiselParams)}
    unknown = sorted(set(exclude) - names)
    if unknown:
        raise ValueError(f"exclude: unknown parameter(s) {unknown}")
    return {f.name: getattr(params, f.name) for f in fields(params) if f.name not in exclude}


def step_key(name: str, inputs: Mapping[str, Any], code: Sequence[str], *,
             version: str | None = None) -> str:
    """The cache key of step ``name`` with ``inputs`` run by the modules ``code``.

    ``version``: ``code_version(*code)`` if the caller already has it (many keys, one code).
    """
    blob = json.dumps({"step": name, "inputs": to_jsonable(inputs),
                       "code": version or code_version(*code)}, sort_keys=True, allow_nan=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _structure_text(structure: Any) -> str:
    """The canonical JSON text of a structure (what its digest is taken of)."""
    return json.dumps(structure, sort_keys=True, allow_nan=True, separators=(",", ":"))


def arrays_sha256(arrays: list[np.ndarray]) -> str:
    """SHA-256 of the arrays' dtypes, shapes and bytes (not of the zip file, whose
    timestamps differ between two writes of the same arrays)."""
    digest = hashlib.sha256()
    for i, a in enumerate(arrays):
        a = np.ascontiguousarray(a)
        digest.update(f"{i}:{a.dtype.str}:{a.shape}".encode())
        digest.update(a.tobytes())
    return digest.hexdigest()


def _npz_bytes(arrays: list[np.ndarray]) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **{f"a{i}": a for i, a in enumerate(arrays)})
    return buf.getvalue()


def write_entry(json_path: Path, name: str, key: str, value: Any) -> None:
    """Store ``value`` data-only: arrays in the ``.npz`` beside ``json_path``, then the JSON."""
    structure, arrays = encode(value)
    blob = _npz_bytes(arrays)
    with atomic_path(json_path.with_suffix(".npz")) as tmp:
        tmp.write_bytes(blob)
    meta = {"format": ENTRY_FORMAT, "step": name, "key": key, "n_arrays": len(arrays),
            "arrays_sha256": arrays_sha256(arrays),
            "structure_sha256": _sha256(_structure_text(structure).encode()),
            "structure": structure}
    with atomic_path(json_path) as tmp:
        tmp.write_text(json.dumps(meta, allow_nan=True))


def read_entry(json_path: Path, name: str, key: str) -> Any:
    """The value stored by :func:`write_entry`; ``ValueError`` if anything does not match."""
    meta = json.loads(json_path.read_text())
    if not isinstance(meta, dict):
        raise ValueError("not a JSON object")
    expected = {"format": ENTRY_FORMAT, "step": name, "key": key}
    found = {k: meta.get(k) for k in expected}
    if found != expected:
        raise ValueError(f"entry is {found}, expected {expected}")
    structure = meta["structure"]
    if _sha256(_structure_text(structure).encode()) != meta["structure_sha256"]:
        raise ValueError("structure SHA-256 mismatch")
    with np.load(json_path.with_suffix(".npz"), allow_pickle=False) as data:
        arrays = [data[f"a{i}"] for i in range(int(meta["n_arrays"]))]
    if arrays_sha256(arrays) != meta["arrays_sha256"]:
        raise ValueError("arrays SHA-256 mismatch")
    return decode(structure, arrays)


@dataclass(frozen=True)
class StepCost:
    """What one step of a run took."""

    name: str  #: the step
    loaded: bool  #: loaded from the cache (else computed)
    wall_s: float  #: wall time [s]
    cpu_s: float  #: CPU time of this process, every thread [s]
    peak_rss_gb: float  #: the process's peak resident memory at the step's end [GB]

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return asdict(self)


def peak_rss_gb() -> float:
    """This process's peak resident memory so far [GB] (``VmHWM``; 0 where unknown)."""
    try:
        text = Path("/proc/self/status").read_text()
        return int(text.split("VmHWM:")[1].split()[0]) * 1024 / 1e9
    except (OSError, IndexError, ValueError):
        return 0.0


class StepCache:
    """Run steps once; later runs with the same key load the stored result.

    ``computed`` and ``loaded`` list the step names of this cache object's run, in order, so a
    caller (or a test) can see what was recomputed; ``rejected`` the steps whose entry existed
    but was damaged (and so were recomputed); ``costs`` what each step took.
    """

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.computed: list[str] = []
        self.loaded: list[str] = []
        self.rejected: list[str] = []
        self.costs: list[StepCost] = []

    def path(self, name: str, key: str) -> Path:
        """File of the entry for ``name`` with ``key``."""
        return self.root / f"{name}-{key}.json"

    def run(self, name: str, fn: Callable[[], T], *, inputs: Mapping[str, Any],
            code: Sequence[str]) -> tuple[T, str]:
        """The result of ``fn()`` for these ``inputs``, and the step key.

        Parameters
        ----------
        name
            Step name (file-name safe).
        fn
            The computation, called only when no entry exists.
        inputs
            Everything the result depends on (JSON-able), including upstream step keys.
        code
            Modules whose source the result depends on.
        """
        with self.timed(name):
            return self._run(name, fn, inputs, code)

    @contextlib.contextmanager
    def timed(self, name: str) -> Iterator[None]:
        """Record the block's cost in :attr:`costs` as step ``name`` (also work that is not
        cached, such as writing the report)."""
        wall, cpu = time.perf_counter(), time.process_time()
        try:
            yield
        finally:
            self.costs.append(StepCost(
                name=name, loaded=bool(self.loaded) and self.loaded[-1] == name,
                wall_s=time.perf_counter() - wall, cpu_s=time.process_time() - cpu,
                peak_rss_gb=peak_rss_gb()))

    def _run(self, name: str, fn: Callable[[], T], inputs: Mapping[str, Any],
             code: Sequence[str]) -> tuple[T, str]:
        key = step_key(name, inputs, code)
        path = self.path(name, key)
        if path.exists():
            try:
                value = read_entry(path, name, key)
            except Exception as err:  # any bad entry means: recompute it
                log.warning("step %s: cache entry %s is damaged or stale (%s: %s); "
                            "recomputing", name, path, type(err).__name__, err)
                self.rejected.append(name)
            else:
                self.loaded.append(name)
                log.info("step %s: loaded from cache", name)
                return value, key
        value = fn()
        self.computed.append(name)
        try:
            write_entry(path, name, key, value)
        except (TypeError, OSError) as err:  # an unknown type; a full or read-only disk
            log.warning("step %s: result not cached (%s); a rerun computes it again", name,
                        err)
        return value, key
