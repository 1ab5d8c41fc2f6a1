"""Peak memory of one 3D modal solve against the sweep's estimate (studies.convergence3d).

Each solve runs in a fresh subprocess (its own peak RSS), on the clamped square prism of the
chisel's length refined uniformly. Prints DOFs, measured peak, estimate and their ratio: the
estimate must stay above the measurement (ratio > 1) for the memory bound to stop a sweep in
time. Usage: ``.venv/bin/python benchmarks/bench_sweep_memory.py``.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time

CHILD = """
import json, sys, time
from chisel.fem3d.forms import Material
from chisel.fem3d.mesh import box_tet_mesh
from chisel.studies.convergence.nested import solve_axial
from chisel.geometry.refine import refined
order, level = int(sys.argv[1]), int(sys.argv[2])
mesh = refined(box_tet_mesh(width_mm=8.9, depth_mm=8.9, length_mm=230.9, cells=(2, 2, 24)), level)
t = time.perf_counter()
run = solve_axial(mesh, Material(youngs_modulus=2.1e11, poisson_ratio=0.3, density=7850.0),
                  order=order, n_axial=2)
print(json.dumps({"dofs": run.dofs, "seconds": time.perf_counter() - t}))
"""

CASES = ((1, 1), (2, 0), (1, 2), (2, 1), (1, 3), (2, 2))  #: (order, level), up to 166k DOFs


def measure(order: int, level: int) -> dict:
    """Run one solve in a subprocess under GNU time; its DOFs, time and peak RSS [GB]."""
    start = time.perf_counter()
    proc = subprocess.run(["/usr/bin/time", "-f", "%M", sys.executable, "-c", CHILD,
                           str(order), str(level)], check=True, capture_output=True, text=True)
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    peak_kb = int(proc.stderr.strip().splitlines()[-1])
    result.update(order=order, level=level, wall_s=time.perf_counter() - start,
                  peak_gb=peak_kb / 1e6)
    return result


def main() -> None:
    from chisel.studies.memory import solve_gb

    print(f"{'order':>5} {'level':>5} {'DOFs':>8} {'solve s':>8} {'peak GB':>8} "
          f"{'estimate GB':>11} {'est/peak':>8}")
    for order, level in CASES:
        r = measure(order, level)
        est = solve_gb(r["dofs"], order)
        peak = r["peak_gb"]
        print(f"{order:5d} {level:5d} {r['dofs']:8d} {r['seconds']:8.2f} {peak:8.3f} "
              f"{est:11.3f} {est / peak:8.2f}")


if __name__ == "__main__":
    main()
