"""Certified 3D axial frequencies of the benchmark solids, computed once and kept as JSON.

A reference is :func:`chisel.studies.convergence.certified.certify_axial` of one solid source
(:func:`source_of`: a parametric kind of the default chisel, or a STEP file of the family
through :func:`chisel.geometry.source.step_source`, its gauge at mid-length) at a given
``rtol``. It costs minutes, so it is stored under ``<cache>/bench_informed/`` as
``ref-<key>.json``, the key the SHA-256 of the solid (kind, or the STEP file's digest), the
material, the certify options and the source of the modules that compute it; a file whose
key does not match is recomputed. Nothing here runs in the test suite.

Run ``python benchmarks/references.py NAME ...`` to compute references in this process
(one core: set ``OMP_NUM_THREADS=1`` and friends), ``--list`` for the names.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import logging
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from chisel_family import FAMILY, write_family  # the script's own folder

PARAMETRIC = ("drawing", "nominal", "stepped_cylinder", "uniform_cylinder")  #: built-in solids
#: The certify modules whose source is in the key (a changed solver recomputes).
CODE = ("chisel.studies.convergence.certified", "chisel.geometry.graded_mesh",
        "chisel.fem3d.axial", "chisel.fem3d.modal", "chisel.geometry.gmsh_mesh",
        "chisel.geometry.singular")


@dataclass(frozen=True, kw_only=True)
class Reference:
    """Certified axial frequencies of one solid."""

    name: str  #: solid name (a parametric kind or a family member)
    frequencies_hz: list[float]  #: certified values [Hz], (n_axial,)
    errors_hz: list[float]  #: their bars ε [Hz]
    converged: bool  #: every bar ≤ rtol · f
    stop_reason: str  #: why refinement stopped
    levels: list[dict[str, Any]]  #: h, DOFs, values of each level
    seconds: float  #: wall time of the levels [s]


def cache_root(cache_dir: str | Path | None = None) -> Path:
    """``<cache>/bench_informed``, the cache being ``cache_dir`` or ``$CHISEL_CACHE``."""
    from chisel.geometry.cache import default_cache_dir

    return Path(cache_dir or default_cache_dir()) / "bench_informed"


def step_dir(cache_dir: str | Path | None = None) -> Path:
    """Where the family's STEP files are written."""
    return cache_root(cache_dir) / "step"


def _options(rtol: float, max_memory_gb: float) -> Any:
    from chisel.studies.convergence.certified import CertifyOptions

    return CertifyOptions(rtol=rtol, max_memory_gb=max_memory_gb)


def solid_identity(name: str, cache_dir: str | Path | None = None) -> dict[str, Any]:
    """What identifies solid ``name``: its kind, or its STEP file's digest."""
    if name in PARAMETRIC:
        return {"kind": name}
    from chisel.geometry.step import read_cad

    path = write_family(step_dir(cache_dir), names=[name])[name]
    return {"step": read_cad(path).digest}


def reference_key(name: str, rtol: float, max_memory_gb: float,
                  cache_dir: str | Path | None = None) -> str:
    """The SHA-256 naming the reference of ``name`` at ``rtol``."""
    from chisel.geometry import ChiselParams
    from chisel.geometry.cache import code_version

    payload = {"solid": solid_identity(name, cache_dir), "params": asdict(ChiselParams()),
               "options": asdict(_options(rtol, max_memory_gb)), "code": code_version(*CODE)}
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:20]


def source_of(name: str, cache_dir: str | Path | None = None) -> Any:
    """The :class:`~chisel.geometry.source.SolidSource` of ``name``: a parametric kind of the
    default chisel, or a family member's STEP file (written if missing), gauge at mid-length."""
    from chisel.geometry import ChiselParams
    from chisel.geometry.source import parametric_source, step_source

    if name in PARAMETRIC:
        return parametric_source(ChiselParams(), name)
    return step_source(write_family(step_dir(cache_dir), names=[name])[name], ChiselParams())


def _estimates(name: str, source: Any) -> Any:
    """1D estimates of the axial frequencies [Hz]: the nominal rod (parametric), else the
    sliced rod."""
    from chisel.fem1d import rod_modes
    from chisel.fem1d.rods import nominal_rod, source_sliced_rod
    from chisel.geometry import ChiselParams

    if name in PARAMETRIC:
        return rod_modes(nominal_rod(ChiselParams(), name), 4).frequencies_hz
    return rod_modes(source_sliced_rod(source), 4).frequencies_hz


def certified_reference(name: str, *, rtol: float = 5e-4, max_memory_gb: float = 6.0,
                        cache_dir: str | Path | None = None,
                        compute: bool = True) -> Reference | None:
    """The stored reference of ``name`` at ``rtol``, computed now if missing and ``compute``."""
    from chisel.studies.convergence.certified import certify_axial

    key = reference_key(name, rtol, max_memory_gb, cache_dir)
    path = cache_root(cache_dir) / f"ref-{name}-{key}.json"
    if path.exists():
        return Reference(**json.loads(path.read_text()))
    if not compute:
        return None
    source = source_of(name, cache_dir)
    run = certify_axial(source, options=_options(rtol, max_memory_gb), cache_dir=cache_dir,
                        estimates_hz=_estimates(name, source))
    data = run.frequencies.to_dict()
    ref = Reference(name=name, frequencies_hz=data["frequencies_hz"],
                    errors_hz=data["errors_hz"], converged=data["converged"],
                    stop_reason=data["stop_reason"], levels=data["levels"],
                    seconds=data["seconds"])
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(asdict(ref), indent=1))
    os.replace(tmp, path)
    return ref


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("names", nargs="*", help="solids (default: all)")
    parser.add_argument("--rtol", type=float, default=5e-4)
    parser.add_argument("--max-memory-gb", type=float, default=6.0)
    parser.add_argument("--list", action="store_true")
    args = parser.parse_args(argv)
    names = args.names or [*PARAMETRIC, *FAMILY]
    if args.list:
        print("\n".join([*PARAMETRIC, *FAMILY]))
        return 0
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(message)s")
    for name in names:
        ref = certified_reference(name, rtol=args.rtol, max_memory_gb=args.max_memory_gb)
        print(name, [f"{f:.2f} ± {e:.2f}" for f, e in zip(ref.frequencies_hz, ref.errors_hz,
                                                           strict=True)],
              ref.stop_reason, f"{ref.seconds:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
