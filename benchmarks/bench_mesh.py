"""Meshing cost and fidelity: pytetwild vs gmsh at several sizes.

Each run is a fresh child process (no cache), so its peak resident memory is its own; the
figures are medians over ``--repeat`` runs (the machine is shared and noisy). Printed per
mesher, kind and h: nodes, tets, seconds, peak RSS, volume error and clamp-area error against
the CAD solid, and the ratio of pytetwild's time to gmsh's in the same process pool.

    .venv/bin/python benchmarks/bench_mesh.py [--h-mm 6 4 3] [--kinds chisel] [--repeat 3]
"""

from __future__ import annotations

import argparse
import multiprocessing
import resource
import statistics
from concurrent.futures import ProcessPoolExecutor

from chisel.geometry import ChiselParams
from chisel.geometry.mesh import MESHERS, build_mesh, mesh_report
from chisel.geometry.source import parametric_source
from chisel.studies.report.output import format_table


def _run(mesher: str, kind: str, h_mm: float) -> dict[str, float]:
    """One uncached mesh in this (child) process, with its report and peak RSS."""
    import time

    p = ChiselParams()
    start = time.perf_counter()
    mesh = build_mesh(parametric_source(p, kind), h_mm=h_mm, mesher=mesher)
    seconds = time.perf_counter() - start
    report = mesh_report(mesh, p, kind)
    return {"nodes": report.nodes, "tets": report.tets, "seconds": seconds,
            "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
            "volume_err": report.volume_rel_error, "clamp_err": report.clamp_area_rel_error,
            "min_dihedral": report.min_dihedral_deg}


def _median_run(mesher: str, kind: str, h_mm: float, repeat: int) -> dict[str, float]:
    runs = []
    for _ in range(repeat):
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=1, mp_context=context) as pool:
            runs.append(pool.submit(_run, mesher, kind, h_mm).result())
    return {k: statistics.median(r[k] for r in runs) for k in runs[0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--h-mm", type=float, nargs="+", default=[6.0, 4.0, 3.0])
    parser.add_argument("--kinds", nargs="+", default=["drawing"])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    rows, ratios = [], []
    for kind in args.kinds:
        for h in args.h_mm:
            res = {m: _median_run(m, kind, h, args.repeat) for m in MESHERS}
            ratios.append((kind, h, res["pytetwild"]["seconds"] / res["gmsh"]["seconds"]))
            rows += [(kind, m, f"{h:g}", f"{r['nodes']:.0f}", f"{r['tets']:.0f}",
                      f"{r['seconds']:.2f}", f"{r['peak_mb']:.0f}",
                      f"{100 * r['volume_err']:+.3f}", f"{100 * r['clamp_err']:+.3f}",
                      f"{r['min_dihedral']:.1f}") for m, r in res.items()]
    print(f"medians of {args.repeat} runs, each in a fresh process (no cache)")
    print(format_table(("kind", "mesher", "h [mm]", "nodes", "tets", "seconds", "peak RSS [MB]",
                        "volume err [%]", "clamp area err [%]", "min dihedral [deg]"), rows))
    print()
    print(format_table(("kind", "h [mm]", "time pytetwild / gmsh"),
                       [(k, f"{h:g}", f"{r:.1f}") for k, h, r in ratios]))


if __name__ == "__main__":
    main()
