"""The one memory model, and the guard that refuses work above ``--max-memory-gb``.

Peak resident memory [GB] of the work a command is about to do, estimated before it starts
(every figure measured by ``benchmarks/bench_memory.py``, each run in a fresh process):

* the process: :data:`BASE_GB` (interpreter and numerical libraries) + :data:`OCC_GB` once it
  has built a solid with OpenCascade (the comparison and the study always do: they slice it);
* making a mesh: + :data:`MESHING_GB_PER_VERTEX` × vertices (:func:`meshing_gb`), the vertices
  estimated from the solid's volume and h (:mod:`chisel.geometry.mesh`);
* a modal solve (assembly, inertia count, LDLᵀ, Lanczos, classification):
  + :data:`GB_PER_DOF` × free DOFs, P1 or P2 (:func:`solve_gb`).

The bound defaults to :data:`AVAILABLE_FRACTION` of the memory the machine has available now
(``MemAvailable`` of ``/proc/meminfo``, else the free physical pages). A refusal names the
request, the estimate and the bound, before any meshing or solving; a mesh is checked again
on its real counts once made (:func:`check_graded_mesh`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from chisel.geometry.mesh import MeshEstimate
    from chisel.geometry.source import SolidSource
    from chisel.geometry.tetmesh import TetMesh

AVAILABLE_FRACTION = 0.5  #: share of the available memory one command may plan to use
FALLBACK_GB = 4.0  #: the default bound where the available memory cannot be read [GB]
#: The bound of a solve called from Python without one (the CLI passes the machine's) [GB]
DEFAULT_MAX_MEMORY_GB = 6.0
BASE_GB = 0.10  #: a process with the numerical libraries loaded, before any work (0.07 GB)
#: What building and slicing a solid with OpenCascade adds and keeps (the drawing: 0.51 GB
#: peak for that alone, 0.45 GB over the base)
OCC_GB = 0.45
#: Peak growth per free DOF of a modal solve [GB]: P2 fits the drawing's certified levels
#: (24k–228k DOFs: 0.23–1.66 GB) and the prism (3.6k–166k) within +22/−18 %; P1 the prism's
#: (3.6k–166k: 0.13–1.89 GB) within +9/−1 %.
GB_PER_DOF = {1: 1.1e-5, 2: 7.2e-6}
#: Peak growth per mesh vertex of meshing [GB]: gmsh's graded meshes of the drawing (1.4k–5.4k
#: vertices: 0.63–0.82 GB with its solid) within 3 %, pytetwild's (3.6k–5.0k) within 7 %.
MESHING_GB_PER_VERTEX = 4.7e-5


def available_memory_gb() -> float | None:
    """Memory available to new processes now [GB], or None if it cannot be read."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024 / 1e9
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") / 1e9
    except (ValueError, OSError, AttributeError):
        return None


def default_max_memory_gb() -> float:
    """:data:`AVAILABLE_FRACTION` of the available memory, else :data:`FALLBACK_GB`."""
    available = available_memory_gb()
    return FALLBACK_GB if available is None else AVAILABLE_FRACTION * available


def memory_bound(value: float | None) -> float:
    """The bound to use: ``value`` (checked > 0) or the machine default [GB]."""
    if value is None:
        return default_max_memory_gb()
    if not value > 0:  # also refuses NaN
        raise ValueError(f"--max-memory-gb must be > 0, got {value}")
    return float(value)


def solve_gb(dofs: int, order: int, *, occ: bool = True) -> float:
    """Estimated peak memory of one modal solve with ``dofs`` P``order`` DOFs [GB], in a
    process that built a solid with OpenCascade (``occ``) or not."""
    return BASE_GB + (OCC_GB if occ else 0.0) + GB_PER_DOF[order] * dofs


def meshing_gb(vertices: int) -> float:
    """Estimated peak memory of making a mesh of ``vertices`` vertices, the solid built [GB]."""
    return BASE_GB + OCC_GB + MESHING_GB_PER_VERTEX * vertices


class MemoryBoundError(ValueError):
    """Work estimated above the memory bound (bad input: exit 2), refused before it starts."""


def _refuse(estimate_gb: float, bound_gb: float, detail: str, advice: str) -> None:
    if estimate_gb > bound_gb:
        raise MemoryBoundError(f"{detail} would need ~{estimate_gb:.3g} GB > "
                               f"--max-memory-gb {bound_gb:.3g} GB; not started ({advice})")


def check_estimate(est: MeshEstimate, *, order: int | None, bound_gb: float, what: str,
                   option: str = "--h-mm") -> None:
    """Refuse making the mesh ``est`` (and, unless ``order`` is None, a P``order`` solve on it)
    when the estimated peak memory exceeds ``bound_gb``; the advice names ``option``."""
    if order is None:
        _refuse(meshing_gb(est.nodes), bound_gb,
                f"{what} gives ~{est.nodes:.3g} nodes, {est.tets:.3g} tets, which",
                f"raise {option}")
        return
    dofs = est.dofs(order)
    _refuse(max(solve_gb(dofs, order), meshing_gb(est.nodes)), bound_gb,
            f"{what} gives ~{est.nodes:.3g} nodes, ~{dofs:.3g} P{order} DOFs, which",
            f"raise {option}")


def check_source(source: SolidSource, *, h_mm: float, order: int | None, bound_gb: float,
                 option: str = "--h-mm") -> None:
    """Refuse meshing ``source`` at ``h_mm`` (and solving it with P``order``; None: meshing
    only) above ``bound_gb``; the message names ``h_mm`` as ``option``."""
    from chisel.geometry.mesh import estimate_mesh

    where = "" if not source.is_step else f"--cad {source.cad.path} at "
    check_estimate(estimate_mesh(source, h_mm=h_mm), order=order, bound_gb=bound_gb,
                   what=f"{where}{option} {h_mm:g}", option=option)


def check_dofs(dofs: int, *, order: int, bound_gb: float, what: str,
               advice: str = "use a coarser mesh or --order 1") -> None:
    """Refuse a P``order`` solve of ``dofs`` DOFs (a mesh already made) above the bound."""
    _refuse(solve_gb(dofs, order), bound_gb, f"{what}: {dofs:.3g} P{order} DOFs", advice)


def check_graded_mesh(mesh: TetMesh, *, bound_gb: float, what: str, advice: str) -> None:
    """Refuse the P2 solve of a graded quadratic mesh (its DOFs: 3 per point, the corners and
    mid-edge nodes) above the bound: the check after meshing, on the real counts."""
    vertices = int(mesh.info.get("quadratic_vertices", mesh.n_points))
    check_dofs(3 * mesh.n_points, order=2, bound_gb=bound_gb,
               what=f"{what}: the mesh has {vertices} vertices, {mesh.n_tets} tets", advice=advice)


def check_certified(source: SolidSource, *, h0_mm: float, bound_gb: float) -> None:
    """Refuse a certified sequence of ``source`` from ``h0_mm`` whose third level (h0 / 2: an
    error bar needs three) is estimated above ``bound_gb``
    (:func:`chisel.geometry.mesh.estimate_graded_dofs`); later levels are stopped before they
    start by the DOFs of those done, and every mesh is checked again once made
    (:mod:`chisel.studies.convergence.certified`)."""
    from chisel.geometry.mesh import estimate_graded_dofs

    where = "" if not source.is_step else f"--cad {source.cad.path} with "
    dofs = estimate_graded_dofs(source, h_mm=h0_mm / 2.0)
    _refuse(solve_gb(dofs, 2), bound_gb,
            f"{where}--h0-mm {h0_mm:g}: the third certified level (h = {h0_mm / 2:g} mm, "
            f"~{dofs:.3g} P2 DOFs)", "raise --h0-mm")
