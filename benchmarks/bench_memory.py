"""Benchmark: the memory model (:mod:`chisel.studies.memory`) against measured peaks.

Every item runs in a fresh process and reports its own peak resident memory (``VmHWM``):

* ``libraries``: importing what a 3D solve imports (the base of every solve);
* ``occ``: building the default (drawing) solid and slicing it with OpenCascade;
* ``mesh gmsh H``: the graded curved P2 mesh of the drawing at H mm, built (no cache);
* ``mesh pytetwild H``: the pytetwild mesh of the drawing at H mm, built (no cache);
* ``solve P2 graded H``: a certified level of the drawing at H mm (mesh from the cache: what a
  certified level with a cached mesh does: assembly, inertia count, LDLᵀ, Lanczos, classify);
* ``solve P1/P2 prism L``: the clamped square prism of the chisel's length refined L times.

The solves run without OpenCascade loaded, so their model is :func:`solve_gb` with
``occ=False``; a run that builds its solid adds :data:`~chisel.studies.memory.OCC_GB`
(``occ``), which ``benchmarks/bench_study.py`` measures on whole runs.

For each item the model's estimate is printed beside the measurement and their ratio; the
model is good where every ratio of the levels the study runs is within 1 ± 0.25. The graded
meshes' DOFs are printed against :func:`chisel.geometry.mesh.estimate_graded_dofs` as well.

Run: ``.venv/bin/python benchmarks/bench_memory.py [--cache DIR] [--json FILE]`` (about 10 min
on 2 cores; the first run builds the graded meshes into ``DIR``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from harness import load_line, peak_mb, spawn

HERE = Path(__file__).resolve()
GRADED_H_MM = tuple(6.0 / math.sqrt(2) ** k for k in range(4))  #: the certified levels (as floats)
PYTETWILD_H_MM = (6.0, 4.0, 3.0)
PRISM_CASES = ((1, 1), (1, 2), (1, 3), (2, 0), (2, 1), (2, 2))  #: (order, refinements)


def _source():
    from chisel.geometry import ChiselParams
    from chisel.geometry.source import parametric_source

    return parametric_source(ChiselParams())


def child(kind: str, value: str, cache: str) -> dict:
    """One measured item (see the module docstring)."""
    start = time.perf_counter()
    if kind == "libraries":
        import chisel.fem3d.axial  # noqa: F401
        import pypardiso  # noqa: F401
        import skfem  # noqa: F401
        return {"peak_mb": peak_mb(), "seconds": time.perf_counter() - start}
    if kind == "occ":
        source = _source()
        source.shape, source.sliced  # noqa: B018 (built on first access)
        return {"peak_mb": peak_mb(), "seconds": time.perf_counter() - start}
    if kind == "mesh-gmsh":
        from chisel.geometry.graded_mesh import build_graded_mesh

        mesh = build_graded_mesh(_source(), h_mm=float(value))
        return {"peak_mb": peak_mb(), "seconds": time.perf_counter() - start,
                "nodes": int(mesh.info["quadratic_vertices"]), "tets": mesh.n_tets}
    if kind == "mesh-pytetwild":
        from chisel.geometry.mesh import build_mesh

        mesh = build_mesh(_source(), h_mm=float(value), mesher="pytetwild")
        return {"peak_mb": peak_mb(), "seconds": time.perf_counter() - start,
                "nodes": mesh.n_points, "tets": mesh.n_tets}
    if kind == "solve-graded":
        from chisel.studies.convergence.certified import CertifyOptions, single_level

        level = single_level(_source(), h_mm=float(value), options=CertifyOptions(),
                             cache_dir=cache)
        return {"peak_mb": peak_mb(), "seconds": time.perf_counter() - start,
                "dofs": level.axial.modes.n_dofs, "order": 2}
    if kind == "solve-prism":
        from chisel.fem3d.axial import find_axial_modes
        from chisel.fem3d.forms import Material
        from chisel.fem3d.mesh import box_tet_mesh
        from chisel.geometry.refine import refined

        order, level = (int(x) for x in value.split(","))
        mesh = refined(box_tet_mesh(width_mm=8.9, depth_mm=8.9, length_mm=230.9,
                                    cells=(2, 2, 24)), level)
        found = find_axial_modes(mesh, Material(youngs_modulus=2.1e11, poisson_ratio=0.3,
                                                density=7850.0), order=order, n_axial=4)
        return {"peak_mb": peak_mb(), "seconds": time.perf_counter() - start,
                "dofs": found.modes.n_dofs, "order": order}
    raise ValueError(f"unknown item {kind!r}")


def _prepare(cache: str) -> None:
    """Build the graded meshes into ``cache`` (each in its own process, not measured)."""
    for h in GRADED_H_MM:
        spawn(HERE, "prepare", str(h), cache)


def _prepare_child(h_mm: float, cache: str) -> dict:
    from chisel.geometry.graded_mesh import graded_mesh

    graded_mesh(_source(), h_mm=h_mm, cache_dir=cache)
    return {}


def _rows(cache: str) -> list[dict]:
    from chisel.geometry.mesh import estimate_graded_dofs
    from chisel.studies.memory import BASE_GB, OCC_GB, meshing_gb, solve_gb

    source = _source()
    rows = [{"item": "libraries", **spawn(HERE, "libraries", "0", cache), "model_gb": BASE_GB},
            {"item": "occ", **spawn(HERE, "occ", "0", cache), "model_gb": BASE_GB + OCC_GB}]
    for h in GRADED_H_MM:
        r = spawn(HERE, "mesh-gmsh", str(h), cache)
        rows.append({"item": f"mesh gmsh {h:.3g}", **r, "model_gb": meshing_gb(r["nodes"])})
    for h in PYTETWILD_H_MM:
        r = spawn(HERE, "mesh-pytetwild", str(h), cache)
        rows.append({"item": f"mesh pytetwild {h:.3g}", **r, "model_gb": meshing_gb(r["nodes"])})
    for h in GRADED_H_MM:
        r = spawn(HERE, "solve-graded", str(h), cache)
        rows.append({"item": f"solve P2 graded {h:.3g}", **r,
                     "model_gb": solve_gb(r["dofs"], 2, occ=False),
                     "estimated_dofs": estimate_graded_dofs(source, h_mm=h)})
    for order, level in PRISM_CASES:
        r = spawn(HERE, "solve-prism", f"{order},{level}", cache)
        rows.append({"item": f"solve P{order} prism {level}", **r,
                     "model_gb": solve_gb(r["dofs"], order, occ=False)})
    return rows


def _print(rows: list[dict]) -> None:
    print(f"{'item':<24} {'DOFs/nodes':>10} {'est. DOFs':>9} {'s':>6} {'peak GB':>8} "
          f"{'model GB':>8} {'model/peak':>10}")
    for r in rows:
        size = r.get("dofs", r.get("nodes", ""))
        est = r.get("estimated_dofs", "")
        model = r["model_gb"]
        peak = r["peak_mb"] / 1e3
        ratio = "" if model is None else f"{model / peak:10.2f}"
        print(f"{r['item']:<24} {size!s:>10} {est!s:>9} {r['seconds']:6.1f} {peak:8.2f} "
              f"{'' if model is None else f'{model:8.2f}':>8} {ratio:>10}")


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        kind, value, cache = sys.argv[2:5]
        out = _prepare_child(float(value), cache) if kind == "prepare" else child(kind, value,
                                                                                  cache)
        print(json.dumps(out))
        return
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", default=str(Path.home() / ".cache" / "chisel-bench"),
                        help="mesh cache of the graded levels (built on the first run)")
    parser.add_argument("--json", type=Path, help="also write the rows as JSON")
    args = parser.parse_args()
    print(load_line("before"))
    _prepare(args.cache)
    rows = _rows(args.cache)
    _print(rows)
    print(load_line("after"))
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
