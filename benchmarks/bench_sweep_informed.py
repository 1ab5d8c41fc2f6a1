"""Sweep throughput of the informed rod, once its solids' slices and regions are cached.

A grid of ``--geometries`` drawing chisels (ram and lower shank lengths: lengths of prismatic
parts, so the regions keep their geometry and are solved once) times ``--materials`` Young's
moduli (the same solid, the compliances E-normalised) with ``models = ["informed"]``:

1. warm-up: the sweep run once, serially into its own directory: every solid built and
   sliced (the slice cache), every region solved (the compliance cache); its wall time;
2. timed: the same sweep into an empty sweep directory (no case cached), on ``--workers``
   local worker processes: every case reads its slices and regions from the caches and
   builds and solves its rods. Printed: the wall time with and without the cluster's start,
   designs per second (target >= 200 /s on 2 workers), and the median case time.

The caches live in ``$CHISEL_CACHE`` (give one that already holds the regions to skip most of
the warm-up). The 1-minute load average is printed before and after.
Run: ``CHISEL_CACHE=... .venv/bin/python benchmarks/bench_sweep_informed.py [--workers 2]``.
"""

from __future__ import annotations

import argparse
import logging
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from chisel.geometry import ChiselParams
from chisel.studies.sweep.run import RunOptions, dask_client, run_sweep
from chisel.studies.sweep.spec import parse_spec
from harness import load_line  # the script's own folder


def spec(geometries: int, materials: int, kind: str):
    """The benchmark's grid: ram x lower shank lengths, times Young's moduli."""
    rams = np.linspace(125.0, 155.0, max(1, geometries // 4)).round(3).tolist()
    shanks = np.linspace(33.0, 42.0, min(4, geometries)).round(3).tolist()
    moduli = np.linspace(2.0e11, 2.2e11, materials).tolist()
    return parse_spec({"sweep": {"design": "grid", "models": ["informed"], "parameters": {
        "ram_length_mm": rams, "lower_shank_length_mm": shanks, "youngs_modulus_pa": moduli,
        "kind": [kind]}}})


def cluster_start_s(workers: int) -> float:
    """Seconds to start and stop a LocalCluster of ``workers`` processes with no work."""
    start = time.perf_counter()
    with dask_client(RunOptions(workers=workers)):
        pass
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--geometries", type=int, default=16)
    parser.add_argument("--materials", type=int, default=128)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--kind", default="drawing")
    parser.add_argument("--verbose", action="store_true")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(asctime)s %(name)s %(message)s")
    s = spec(args.geometries, args.materials, args.kind)
    print(load_line("before"))
    with tempfile.TemporaryDirectory() as tmp:
        warm = run_sweep(s, ChiselParams(), out=Path(tmp) / "warm",
                         run=RunOptions(workers=0))
        failed = [r.error for r in warm.results if r.status != "ok"]
        if failed:
            print(f"warm-up: {len(failed)} cases failed, e.g. {failed[0]}")
            return 1
        print(f"warm-up (serial; slicing and region solves, or cache reads): "
              f"{len(warm.results)} designs in {warm.seconds:.1f} s")
        startup = cluster_start_s(args.workers)
        timed = run_sweep(s, ChiselParams(), out=Path(tmp) / "timed",
                          run=RunOptions(workers=args.workers))
    n = len(timed.results)
    case_ms = 1e3 * statistics.median(r.seconds for r in timed.results)
    same = all(np.allclose(a.f_informed_hz, b.f_informed_hz, rtol=1e-12)
               for a, b in zip(warm.results, timed.results, strict=True))
    print(f"timed: {n} designs ({timed.failed} failed) on {timed.workers} workers in "
          f"{timed.seconds:.2f} s, the cluster's start and stop {startup:.2f} s of it")
    print(f"  throughput {n / timed.seconds:.0f} designs/s with the cluster's start, "
          f"{n / max(timed.seconds - startup, 1e-9):.0f} designs/s without (target >= 200 /s "
          f"on 2 workers); median case {case_ms:.1f} ms; the same frequencies as the warm-up: "
          f"{same}")
    print(load_line("after"))
    return 0 if same and not timed.failed else 1


if __name__ == "__main__":
    raise SystemExit(main())
