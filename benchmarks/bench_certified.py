"""Benchmark: certified 3D axial frequencies of the default chisel against CalculiX C3D10.

1. ``ours``: ``certify_axial`` (graded, curved, deterministic gmsh meshes; Richardson error
   bars), run twice in fresh processes: the first builds the mesh cache, the second is timed
   with the meshes cached. Prints every level (h, DOFs, times), each mode's frequency, error
   bar and order, the wall time and the peak resident memory (``VmHWM``).
2. ``ccx same mesh``: CalculiX C3D10 (2 threads) on the finest level's curved mesh (its own
   mid-edge nodes), asked for as many modes as our solve computed there, for the peak-memory
   comparison and as a solver check. With ``--fine N`` also on N graded meshes finer than
   our finest (h/√2, h/2, ...): an independent solver on a much finer mesh, printed against
   the certified intervals.
3. ``time to accuracy``: CalculiX C3D10 (2 threads) on uniform (ungraded, curved) gmsh
   meshes h = 6, 6/√2, ...
   until its four axial frequencies move by ≤ ``--stop`` (0.05 %) between sizes (or the next
   mesh would exceed ``--max-dofs``); its axial modes are the ones our classification finds on
   the same mesh (by index: same mesh, same spectrum to 1e-4). The ratio ours / ccx of the
   wall times is printed beside both.

Every solve runs in a fresh process. The machine may be shared: the load
average is printed before and after; run with ``--repeat 3`` for medians and read the times
with that caveat. The targets are printed beside the figures.

``--solid`` picks another solid (``nominal``, ``stepped_cylinder``, or a STEP file): the
error bars are then checked on chisels they were not tuned on (``--fine 1 --skip-uniform``:
CalculiX one graded level finer than ours, the bar against the distance to it).

Run: ``.venv/bin/python benchmarks/bench_certified.py [--solid drawing] [--rtol 5e-4]
[--repeat 1] [--fine N] [--skip-uniform]``
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from pathlib import Path

from harness import load_line, median_runs, peak_mb, spawn

HERE = Path(__file__).resolve()


def _source(solid: str):
    """The solid: a parametric kind (``drawing``, ``nominal``, ...) or a STEP file."""
    from chisel.geometry import ChiselParams
    from chisel.geometry.source import parametric_source, step_source

    if solid.lower().endswith((".step", ".stp")):
        return step_source(solid, ChiselParams())
    return parametric_source(ChiselParams(), solid)


def child_ours(solid: str, rtol: float, cache: str) -> dict:
    """One certified run (what ``chisel modes --model 3d --rtol`` does), timed."""
    from chisel.studies.convergence.certified import CertifyOptions, certify_axial

    start = time.perf_counter()
    result = certify_axial(_source(solid), options=CertifyOptions(rtol=rtol), cache_dir=cache)
    return {"wall_s": time.perf_counter() - start, "peak_mb": peak_mb(),
            **result.frequencies.to_dict()}


def _ccx(m, n_modes: int) -> dict:
    from chisel.fem3d.calculix import run_ccx, write_inp
    from chisel.fem3d.forms import Material
    from chisel.geometry import ChiselParams

    work = Path(tempfile.mkdtemp(prefix="bench_ccx_"))
    inp = write_inp(work / "chisel.inp", m, Material.from_params(ChiselParams()), order=2,
                    n_modes=n_modes)
    run = run_ccx(inp, threads=2)
    return {"wall_s": run.seconds, "peak_mb": run.peak_rss_mb,
            "frequencies_hz": run.frequencies_hz.tolist()}


def child_ccx(solid: str, h_mm: float, graded: bool, cache: str) -> dict:
    """Our classification, then CalculiX for as many modes, on the curved gmsh mesh of
    ``h_mm`` (graded like ours, or uniform); its axial modes are ours by index (same mesh)."""
    from chisel.fem3d.axial import find_axial_modes
    from chisel.fem3d.forms import Material
    from chisel.fem3d.mesh import skfem_mesh
    from chisel.geometry.graded_mesh import Grading, graded_mesh

    source = _source(solid)
    m = skfem_mesh(graded_mesh(source, h_mm=h_mm, grading=Grading() if graded else None,
                               cache_dir=cache))
    found = find_axial_modes(m, Material.from_params(source.params))
    run = _ccx(m, found.modes.n_modes)
    axial = [run["frequencies_hz"][k] for k in found.axial]
    return run | {"axial_hz": axial, "dofs": found.modes.n_dofs, "ours_hz":
                  found.axial_frequencies_hz.tolist(), "h_mm": h_mm}


def ccx_to_accuracy(solid: str, cache: str, stop: float, max_dofs: int) -> list[dict]:
    """CalculiX on uniform meshes until the four frequencies move by ≤ ``stop``."""
    rows: list[dict] = []
    h = 6.0
    while True:
        rows.append(spawn(HERE, "ccx", solid, str(h), "uniform", cache))
        if len(rows) >= 2:
            change = max(abs(a / b - 1) for a, b in zip(rows[-1]["axial_hz"],
                                                          rows[-2]["axial_hz"], strict=True))
            rows[-1]["change"] = change
            if change <= stop or rows[-1]["dofs"] * 2.83 > max_dofs:
                return rows
        h /= math.sqrt(2.0)


def report_ours(ours: dict) -> str:
    """Our certified run."""
    lines = ["ours: certified levels (mesh cached)",
             f"{'h':>6} {'dofs':>7} {'mesh s':>7} {'solve s':>7} {'vol err':>9}  axial [Hz]"]
    for lv in ours["levels"]:
        lines.append(f"{lv['h_mm']:6.3g} {lv['dofs']:7d} {lv['mesh_seconds']:7.1f} "
                     f"{lv['solve_seconds']:7.1f} {lv['volume_rel_error']:9.1e}  "
                     + " ".join(f"{f:.2f}" for f in lv["axial_hz"]))
    for k, (f, e, q) in enumerate(zip(ours["frequencies_hz"], ours["errors_hz"],
                                      ours["orders"], strict=True)):
        lines.append(f"axial {k + 1}: {f:.2f} ± {e:.2f} Hz ({100 * e / f:.3f} %), order {q:.2f}")
    lines.append(f"ours: {ours['wall_s']:.1f} s wall, peak {ours['peak_mb']:.0f} MB, "
                 f"{ours['stop_reason']}")
    worst = 100 * max(e / f for f, e in zip(ours["frequencies_hz"], ours["errors_hz"],
                                            strict=True))
    lines.append(f"target: four axial modes <= 0.02 % each in <= 30 s (mesh cached, 2 cores): "
                 f"worst {worst:.3f} % in {ours['wall_s']:.0f} s"
                 f" -> {'met' if worst <= 0.02 and ours['wall_s'] <= 30 else 'NOT met'}")
    return "\n".join(lines)


def report_same(ours: dict, same: dict) -> str:
    """CalculiX on our finest mesh, as many modes as ours computed."""
    return (f"ccx C3D10 on the finest mesh ({len(same['frequencies_hz'])} modes, as ours): "
            f"{same['wall_s']:.1f} s, peak {same['peak_mb']:.0f} MB; ours/ccx memory "
            f"{ours['peak_mb'] / same['peak_mb']:.2f} (target <= 1); axial rel. diff "
            + " ".join(f"{c / f - 1:+.1e}" for c, f in zip(same["axial_hz"], same["ours_hz"],
                                                            strict=True)))


def report_fine(ours: dict, fine: list[dict]) -> str:
    """CalculiX on graded meshes finer than our finest, against the certified intervals."""
    lines = ["ccx C3D10 on finer graded meshes, against the certified f ± ε:"]
    for r in fine:
        cells = []
        for c, f, e in zip(r["axial_hz"], ours["frequencies_hz"], ours["errors_hz"],
                           strict=True):
            where = "inside" if abs(c - f) <= e else "OUTSIDE"
            cells.append(f"{c:.2f} ({(c - f) / e:+.2f} ε, {where}; bar / distance "
                         f"{e / max(abs(c - f), 1e-12):.1f})")
        lines.append(f"  h {r['h_mm']:.3g} mm, {r['dofs']} dofs, {r['wall_s']:.1f} s, "
                     f"{r['peak_mb']:.0f} MB: " + "; ".join(cells))
        lines.append("    ours on that mesh " + " ".join(f"{f:.2f}" for f in r["ours_hz"])
                     + ", ccx/ours − 1: " + " ".join(
                         f"{c / f - 1:+.1e}" for c, f in zip(r["axial_hz"], r["ours_hz"],
                                                              strict=True)))
    return "\n".join(lines)


def report_uniform(ours: dict, uniform: list[dict]) -> str:
    """CalculiX's time to accuracy against ours."""
    lines = ["ccx C3D10 on uniform gmsh meshes (time to accuracy):"]
    total = 0.0
    for r in uniform:
        total += r["wall_s"]
        lines.append(f"  h {r['h_mm']:.3g} mm, {r['dofs']} dofs, {r['wall_s']:.1f} s, "
                     f"{r['peak_mb']:.0f} MB, change {100 * r.get('change', math.nan):.3f} %: "
                     + " ".join(f"{f:.1f}" for f in r["axial_hz"]))
    gaps = " ".join(f"{100 * (c / f - 1):+.3f}%" for c, f in zip(
        uniform[-1]["axial_hz"], ours["frequencies_hz"], strict=True))
    lines.append(f"ccx total {total:.1f} s; ours/ccx time to accuracy {ours['wall_s'] / total:.2f}"
                 f" (target <= 0.2); ccx final vs certified {gaps}")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--solid", default="drawing",
                        help="a parametric kind (drawing, nominal, ...) or a STEP file")
    parser.add_argument("--rtol", type=float, default=5e-4)
    parser.add_argument("--skip-uniform", action="store_true",
                        help="skip the CalculiX uniform sequence (the long part)")
    parser.add_argument("--stop", type=float, default=5e-4, help="ccx convergence criterion")
    parser.add_argument("--max-dofs", type=int, default=250_000)
    parser.add_argument("--repeat", type=int, default=1,
                        help="runs of ours (median); each CalculiX run is made once")
    parser.add_argument("--fine", type=int, default=0,
                        help="CalculiX on this many graded meshes finer than our finest")
    parser.add_argument("--cache", default=None,
                        help="mesh cache, assumed warm (default: a fresh one, warmed first)")
    parser.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        kind, *rest = args.child
        solid, *rest = rest
        data = {"ours": lambda: child_ours(solid, float(rest[0]), rest[1]),
                "ccx": lambda: child_ccx(solid, float(rest[0]), rest[1] == "graded",
                                         rest[2])}[kind]()
        print(json.dumps(data))
        return
    cache = args.cache or tempfile.mkdtemp(prefix="bench_certified_cache_")
    if not args.cache:
        spawn(HERE, "ours", args.solid, str(args.rtol), cache)  # builds the mesh cache
    print(f"solid: {args.solid}")
    print(load_line("before"), flush=True)
    ours = median_runs(HERE, args.repeat, "ours", args.solid, str(args.rtol), cache)
    print(report_ours(ours), flush=True)
    finest = ours["levels"][-1]["h_mm"]
    print(report_same(ours, spawn(HERE, "ccx", args.solid, str(finest), "graded", cache)),
          flush=True)
    if args.fine:
        fine = [spawn(HERE, "ccx", args.solid, str(finest / math.sqrt(2.0) ** j), "graded",
                      cache)
                for j in range(1, args.fine + 1)]
        print(report_fine(ours, fine), flush=True)
    if not args.skip_uniform:
        uniform = ccx_to_accuracy(args.solid, cache, args.stop, args.max_dofs)
        print(report_uniform(ours, uniform), flush=True)
    print(load_line("after"), flush=True)


if __name__ == "__main__":
    main()
