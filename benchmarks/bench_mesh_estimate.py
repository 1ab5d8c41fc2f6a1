"""Benchmark: the size guard's mesh estimate against real pytetwild meshes of the chisel.

For each ``--h-mm``: the estimate of :func:`chisel.geometry.mesh.estimate_mesh` (nodes, edges,
tets, P2 DOFs, meshing memory) beside the mesh pytetwild makes (uncached, in a fresh process,
its peak resident memory ``VmHWM``), as ratios estimate / measured. The node densities
``NODE_DENSITY`` were measured at 6, 4, 3 and 2.5 mm; other sizes check the interpolation.

Run: ``.venv/bin/python benchmarks/bench_mesh_estimate.py [--h-mm 6 5 4 3.5 3]``
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve()


def child(h_mm: float) -> dict:
    """Mesh the default chisel at ``h_mm`` now (no cache); counts and peak memory."""
    import numpy as np
    from chisel.geometry import ChiselParams
    from chisel.geometry.mesh import build_mesh
    from chisel.geometry.source import parametric_source

    mesh = build_mesh(parametric_source(ChiselParams()), h_mm=h_mm, mesher="pytetwild")
    edges = np.unique(np.sort(mesh.tets[:, [0, 1, 0, 2, 0, 3, 1, 2, 1, 3, 2, 3]].reshape(-1, 2),
                              axis=1), axis=0)
    peak_kb = int(Path("/proc/self/status").read_text().split("VmHWM:")[1].split()[0])
    return {"nodes": mesh.n_points, "edges": len(edges), "tets": mesh.n_tets,
            "peak_gb": peak_kb * 1024 / 1e9}


def main() -> None:
    """Print the estimate / measured table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--h-mm", type=float, nargs="+", default=[6.0, 5.0, 4.0, 3.5, 3.0])
    parser.add_argument("--child", type=float, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        print(json.dumps(child(args.child)))
        return
    from chisel.geometry import ChiselParams
    from chisel.geometry.mesh import estimate_mesh
    from chisel.geometry.source import parametric_source
    from chisel.studies.memory import meshing_gb

    print(f"{'h [mm]':>7} {'nodes est/meas':>20} {'edges est/meas':>20} {'tets est/meas':>20} "
          f"{'mesh GB est/meas':>20}")
    for h in args.h_mm:
        out = subprocess.run([sys.executable, str(HERE), "--child", str(h)], check=True,
                             capture_output=True, text=True).stdout
        got = json.loads(out.strip().splitlines()[-1])
        est = estimate_mesh(parametric_source(ChiselParams()), h_mm=h)
        cells = [(est.nodes, got["nodes"]), (est.edges, got["edges"]), (est.tets, got["tets"]),
                 (meshing_gb(est.nodes), got["peak_gb"])]
        print(f"{h:7g} " + " ".join(f"{e:>9.4g}/{m:<7.4g}({e / m:4.2f})" for e, m in cells))


if __name__ == "__main__":
    main()
