"""Benchmark: the 3D P2 axial analysis of the default chisel against CalculiX on the same mesh.

For each mesh size: nodes, tets, DOFs, meshing wall time (uncached, then from the cache), our
wall times (assembly, inertia count, eigen solve, classification, total) and peak memory, and
``ccx`` (C3D10, the same mesh, clamp and number of modes; with 2 threads and, since its
OpenMP threads spin badly on 2 shared cores, with 1) with the ratios ours / ccx; then how far
the first four axial frequencies move between sizes.

Every solve runs in a fresh Python process, so its peak resident memory (``VmHWM``) is its own;
ccx's is ``ru_maxrss`` of the process that ran it. Each is repeated ``--repeat`` times and the
median reported (2 shared cores: single runs are noisy).

Run: ``.venv/bin/python benchmarks/bench_3d.py [--h-mm 6 4 3] [--repeat 3]``
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from harness import median_runs, peak_mb

HERE = Path(__file__).resolve()
ESTIMATES_HZ = (5640.0, 16920.0, 26810.0, 39530.0)  #: the paper's Table 1: only the cutoff


def _source():
    from chisel.geometry import ChiselParams
    from chisel.geometry.source import parametric_source

    return parametric_source(ChiselParams())


def child_ours(h_mm: float, cache: str, factorization: str) -> dict:
    """One P2 axial analysis (what ``chisel modes --model 3d`` does), timed."""
    from chisel.fem3d.axial import find_axial_modes
    from chisel.fem3d.forms import Material
    from chisel.geometry.mesh import mesh_solid

    source = _source()
    mesh = mesh_solid(source, h_mm=h_mm, cache_dir=cache)
    start = time.perf_counter()
    result = find_axial_modes(mesh, Material.from_params(source.params),
                              estimates_hz=ESTIMATES_HZ, factorization=factorization)
    total = time.perf_counter() - start
    return {"nodes": mesh.n_points, "tets": mesh.n_tets, "dofs": result.modes.n_dofs,
            "n_modes": result.modes.n_modes, "axial_index": list(result.axial),
            "axial_hz": result.axial_frequencies_hz.tolist(), "total_s": total,
            "peak_mb": peak_mb(), **result.info}


def child_ccx(h_mm: float, cache: str, n_modes: int, threads: int) -> dict:
    """CalculiX on the same mesh, clamp and number of modes."""
    from chisel.fem3d.calculix import run_ccx, write_inp
    from chisel.fem3d.forms import Material
    from chisel.fem3d.mesh import skfem_mesh
    from chisel.geometry.mesh import mesh_solid

    source = _source()
    m = skfem_mesh(mesh_solid(source, h_mm=h_mm, cache_dir=cache))
    work = Path(tempfile.mkdtemp(prefix="bench_ccx_"))
    inp = write_inp(work / "chisel.inp", m, Material.from_params(source.params), order=2,
                    n_modes=n_modes)
    run = run_ccx(inp, threads=threads)
    return {"total_s": run.seconds, "peak_mb": run.peak_rss_mb,
            "frequencies_hz": run.frequencies_hz.tolist()}


def _mesh_times(h_mm: float, cache: str) -> tuple[float, float]:
    from chisel.geometry.mesh import mesh_solid

    start = time.perf_counter()
    mesh_solid(_source(), h_mm=h_mm, cache_dir=cache)
    built = time.perf_counter() - start
    start = time.perf_counter()
    mesh_solid(_source(), h_mm=h_mm, cache_dir=cache)
    return built, time.perf_counter() - start


def bench_size(h_mm: float, cache: str, args: argparse.Namespace) -> dict:
    """Mesh, our solve and ccx's at one size."""
    mesh_s, cached_s = _mesh_times(h_mm, cache)
    ours = median_runs(HERE, args.repeat, "ours", str(h_mm), cache, "pardiso")
    ccx = {n: median_runs(HERE, args.repeat, "ccx", str(h_mm), cache, str(ours["n_modes"]),
                          str(n)) for n in args.threads}
    row = {"h_mm": h_mm, "mesh_s": mesh_s, "mesh_cached_s": cached_s, "ours": ours, "ccx": ccx}
    if args.superlu:
        row["superlu"] = median_runs(HERE, args.repeat, "ours", str(h_mm), cache, "superlu")
    return row


def report(rows: list[dict]) -> str:
    """The printed table."""
    lines = ["wall times [s], peak resident memory [MB]; count = inertia factorization, "
             "factor + lanczos = eigsh; ours/ccx as ratios",
             f"{'h':>4} {'nodes':>6} {'tets':>6} {'dofs':>7} {'mesh':>6} {'cached':>6} "
             f"{'asm':>5} {'count':>5} {'factor':>6} {'lanczos':>7} {'class':>5} "
             f"{'total':>6} {'peak':>6} | ccx: threads, s, MB, ours/ccx time, memory"]
    for r in rows:
        o = r["ours"]
        ccx = "; ".join(f"{n}: {c['total_s']:.1f} {c['peak_mb']:.0f} "
                        f"{o['total_s'] / c['total_s']:.2f} {o['peak_mb'] / c['peak_mb']:.2f}"
                        for n, c in r["ccx"].items())
        lines.append(
            f"{r['h_mm']:4g} {o['nodes']:6d} {o['tets']:6d} {o['dofs']:7d} {r['mesh_s']:6.1f} "
            f"{r['mesh_cached_s']:6.2f} {o['assembly_s']:5.1f} {o['count_s']:5.1f} "
            f"{o['factorize_s']:6.1f} {o['lanczos_s']:7.1f} {o['classify_s']:5.1f} "
            f"{o['total_s']:6.1f} {o['peak_mb']:6.0f} | {ccx}")
        if "superlu" in r:
            s = r["superlu"]
            lines.append(f"     superlu instead of pardiso: factor {s['factorize_s']:.1f} s, "
                         f"lanczos {s['lanczos_s']:.1f} s, total {s['total_s']:.1f} s, "
                         f"peak {s['peak_mb']:.0f} MB")
    lines.append("\naxial frequencies [Hz] and change from the previous (coarser) size; "
                 "ccx C3D10 rel. difference on the same mesh")
    previous = None
    for r in rows:
        f = r["ours"]["axial_hz"]
        first = next(iter(r["ccx"].values()))
        ccx = [first["frequencies_hz"][k] for k in r["ours"]["axial_index"]]
        change = "" if previous is None else "  change " + " ".join(
            f"{100 * (a / b - 1):+.3f}%" for a, b in zip(f, previous, strict=True))
        agree = " ".join(f"{abs(c / a - 1):.1e}" for a, c in zip(f, ccx, strict=True))
        lines.append(f"h = {r['h_mm']:g} mm: " + " ".join(f"{x:.1f}" for x in f) + change
                     + f"  | ccx {agree}")
        previous = f
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--h-mm", type=float, nargs="+", default=[6.0, 4.0, 3.0])
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--threads", type=int, nargs="+", default=[2, 1],
                        help="ccx thread counts to run (default: 2 1)")
    parser.add_argument("--superlu", action="store_true", help="also time SuperLU")
    parser.add_argument("--cache", default=None, help="mesh cache (default: a fresh one)")
    parser.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        kind, h, cache, *rest = args.child
        data = (child_ours(float(h), cache, rest[0]) if kind == "ours"
                else child_ccx(float(h), cache, int(rest[0]), int(rest[1])))
        print(json.dumps(data))
        return
    cache = args.cache or tempfile.mkdtemp(prefix="bench_3d_cache_")
    rows = [bench_size(h, cache, args) for h in args.h_mm]
    print(report(rows))


if __name__ == "__main__":
    main()
