"""Sweep throughput: serial against a LocalCluster of 2 worker processes, side by side.

* 1D: a Latin hypercube of ``--designs`` chisels (four lengths), 1D only: designs per second
  (target: >= 200 /s on 2 workers).
* 3D: a grid of ram and tip lengths (``--designs-3d``: 4, 8 or 20 designs) of solid ``--kind``
  at ``--h-mm`` (default 4 mm), each meshed afresh (an empty mesh cache per run): wall time,
  peak memory per worker, parallel efficiency T_serial / (2 T_parallel) (target >= 80 %) and
  the overhead per case, (workers x wall - sum of case times) / sum of case times.

Every case also records its process's CPU time; the CPU share (sum of case CPU / sum of case
wall) says how much of a core a case got: below 1 the machine was busy with other work. Runs
alternate serial / 2 workers, each from an empty sweep directory (nothing cached); medians over
``--repeat``. The 1-minute load average is printed before and after.
Run: ``.venv/bin/python benchmarks/bench_sweep_dask.py [--only 1d|3d] [--designs 10000]``.
"""

from __future__ import annotations

import argparse
import logging
import os
import resource
import statistics
import tempfile
import time
from pathlib import Path

from chisel.geometry import ChiselParams
from chisel.studies.sweep.run import RunOptions, dask_client, run_sweep
from chisel.studies.sweep.spec import parse_spec

GRIDS_3D = {4: ([130.0, 150.0], [25.0, 35.0]),
            8: ([120.0, 133.0, 147.0, 160.0], [25.0, 35.0]),
            20: ([120.0, 130.0, 140.0, 150.0, 160.0], [22.0, 28.0, 34.0, 40.0])}


def spec_1d(designs: int):
    """The 1D benchmark's spec."""
    return parse_spec({"sweep": {"design": "lhs", "samples": designs, "seed": 3, "parameters": {
        "lower_shank_length_mm": {"min": 30.0, "max": 45.0},
        "ram_length_mm": {"min": 120.0, "max": 160.0},
        "tip_length_mm": {"min": 20.0, "max": 40.0},
        "tip_end_area_mm2": {"min": 20.0, "max": 40.0}}}})


def spec_3d(h_mm: float, designs: int, kind: str):
    """The 3D benchmark's spec: a ram x tip grid of ``designs`` chisels of solid ``kind``."""
    ram, tip = GRIDS_3D[designs]
    return parse_spec({"sweep": {"design": "grid", "models": ["1d", "3d"], "h_mm": h_mm,
                                 "parameters": {"ram_length_mm": ram, "tip_length_mm": tip,
                                                "kind": [kind]}}})


def worker_peak_gb(client) -> list[float]:
    """Peak resident memory of each worker process [GB] (ru_maxrss is in kB on Linux)."""
    peaks = client.run(lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
    return [kb / 1e6 for kb in peaks.values()]


def one_run(spec, workers: int, root: Path) -> dict:
    """One sweep from empty caches; wall time, case-time sums and peak memory."""
    out = Path(tempfile.mkdtemp(dir=root))
    run = RunOptions(workers=workers, cache_dir=str(out / "meshes"), flush_s=5.0)
    if workers:
        # the same run_sweep, with the cluster kept open to read the workers' peaks after it
        with dask_client(run) as client:
            start = time.perf_counter()
            result = run_sweep(spec, ChiselParams(), out=out,
                               run=RunOptions(scheduler=client.scheduler.address,
                                              cache_dir=run.cache_dir, flush_s=5.0))
            wall = time.perf_counter() - start
            peaks = worker_peak_gb(client)
    else:
        start = time.perf_counter()
        result = run_sweep(spec, ChiselParams(), out=out, run=run)
        wall = time.perf_counter() - start
        peaks = [resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6]
    assert result.failed == 0 and result.computed == len(result.results), result
    return {"wall": wall, "busy": sum(r.seconds for r in result.results),
            "cpu": sum(r.cpu_seconds for r in result.results), "peak_gb": max(peaks),
            "cases": len(result.results), "dofs": max(r.dofs_3d for r in result.results)}


def report(name: str, spec, repeat: int, root: Path) -> None:
    """Serial and 2-worker runs, alternating, side by side."""
    load = os.getloadavg()[0]
    rows: dict[int, list[dict]] = {0: [], 2: []}
    for _ in range(repeat):
        for w in rows:
            rows[w].append(one_run(spec, w, root))
    med = {w: {k: statistics.median(r[k] for r in runs) for k in runs[0]}
           for w, runs in rows.items()}
    s, p = med[0], med[2]
    print(f"\n{name}: {s['cases']:.0f} designs, median of {repeat} ({os.cpu_count()} cores; "
          f"load average {load:.1f} before, {os.getloadavg()[0]:.1f} after: other work on the "
          f"machine slows the 2 workers first)")
    print(f"{'':28}{'serial':>12}{'2 workers':>12}{'ratio':>10}")
    print(f"{'wall [s]':28}{s['wall']:12.1f}{p['wall']:12.1f}{s['wall'] / p['wall']:10.2f}")
    print(f"{'designs / s':28}{s['cases'] / s['wall']:12.1f}{p['cases'] / p['wall']:12.1f}")
    print(f"{'peak memory / process [GB]':28}{s['peak_gb']:12.2f}{p['peak_gb']:12.2f}")
    print(f"{'sum of case wall times [s]':28}{s['busy']:12.1f}{p['busy']:12.1f}"
          f"{p['busy'] / s['busy']:10.2f}")
    print(f"{'sum of case CPU times [s]':28}{s['cpu']:12.1f}{p['cpu']:12.1f}"
          f"{p['cpu'] / s['cpu']:10.2f}")
    print(f"{'CPU share of a case':28}{s['cpu'] / s['busy']:12.2f}{p['cpu'] / p['busy']:12.2f}")
    print(f"parallel efficiency T1 / (2 T2): {100 * s['wall'] / (2 * p['wall']):.0f} %")
    print(f"overhead per case (scheduling, serialisation, cache, table) as a fraction of "
          f"compute: 2 workers {100 * (2 * p['wall'] - p['busy']) / p['busy']:.1f} %, "
          f"serial {100 * (s['wall'] - s['busy']) / s['busy']:.1f} %")
    if s["dofs"]:
        print(f"largest 3D case: {s['dofs']:.0f} DOFs; peak / DOF "
              f"{1e6 * p['peak_gb'] / s['dofs']:.1f} kB")


def main() -> None:
    """Run the benchmarks."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=("1d", "3d"))
    ap.add_argument("--designs", type=int, default=10_000)
    ap.add_argument("--designs-3d", type=int, default=20, choices=sorted(GRIDS_3D))
    ap.add_argument("--kind", default="nominal", help="3D solid (default nominal)")
    ap.add_argument("--h-mm", type=float, default=4.0)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    logging.basicConfig(level=logging.WARNING)
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        if args.only in (None, "1d"):
            report("1D sweep", spec_1d(args.designs), args.repeat, Path(tmp))
        if args.only in (None, "3d"):
            report(f"3D sweep ({args.kind}, h = {args.h_mm:g} mm, P2)",
                   spec_3d(args.h_mm, args.designs_3d, args.kind), args.repeat, Path(tmp))


if __name__ == "__main__":
    main()
