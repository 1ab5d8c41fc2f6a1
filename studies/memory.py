"""The one memory model, and the guard that refuses work above ``--max-memory-gb``.

Peak resident memory [GB] of the work a command is about to do, estimated before it starts:

* making a mesh: :data:`MESHING_BASE_GB` + :data:`MESHING_GB_PER_NODE` × vertices, the vertices
  from the solid's volume and h (:func:`chisel.geometry.mesh.estimate_mesh`);
* a modal solve (assembly, LDLᵀ factorization, Lanczos): :data:`SOLVE_BASE_GB` +
  :data:`GB_PER_DOF` × free DOFs, P1 or P2 (:func:`solve_gb`).

The bound defaults to :data:`AVAILABLE_FRACTION` of the memory the machine has available now
(``MemAvailable`` of ``/proc/meminfo``, else the free physical pages). A refusal names the
request, the estimate and the bound, before any meshing or solving.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from chisel.geometry.mesh import MeshEstimate
    from chisel.geometry.source import SolidSource

AVAILABLE_FRACTION = 0.5  #: share of the available memory one command may plan to use
FALLBACK_GB = 4.0  #: the default bound where the available memory cannot be read [GB]
#: Peak memory per free DOF of assembly + factorization + Lanczos [GB]: 1.91 GB measured at
#: 166k DOF for P1 and P2 alike (benchmarks/bench_sweep_memory.py), rounded up.
GB_PER_DOF = {1: 12e-6, 2: 14e-6}
SOLVE_BASE_GB = 0.5  #: interpreter, libraries and mesh beside a solve [GB]
MESHING_BASE_GB = 0.6  #: peak RSS of meshing the chisel at 6 mm (0.59 GB measured)
MESHING_GB_PER_NODE = 2e-5  #: growth of that peak per vertex (0.08 GB from 886 to 5280)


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


def solve_gb(dofs: int, order: int) -> float:
    """Estimated peak memory of one modal solve with ``dofs`` P``order`` DOFs [GB]."""
    return SOLVE_BASE_GB + GB_PER_DOF[order] * dofs


def meshing_gb(nodes: int) -> float:
    """Estimated peak memory of making a mesh of ``nodes`` vertices [GB]."""
    return MESHING_BASE_GB + MESHING_GB_PER_NODE * nodes


def _refuse(estimate_gb: float, bound_gb: float, detail: str, advice: str) -> None:
    if estimate_gb > bound_gb:
        raise ValueError(f"{detail} would need ~{estimate_gb:.3g} GB > "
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


def check_dofs(dofs: int, *, order: int, bound_gb: float, what: str) -> None:
    """Refuse a P``order`` solve of ``dofs`` DOFs (a given mesh) above the bound."""
    _refuse(solve_gb(dofs, order), bound_gb, f"{what}: {dofs:.3g} P{order} DOFs",
            "use a coarser mesh or --order 1")


def check_certified(source: SolidSource, *, h0_mm: float, bound_gb: float) -> None:
    """Refuse a certified sequence of ``source`` from ``h0_mm`` whose third level (h0 / 2: an
    error bar needs three) is estimated above ``bound_gb``; later levels are stopped before
    they start by the DOFs of those done (:mod:`chisel.studies.convergence.certified`)."""
    from chisel.geometry.mesh import estimate_mesh

    where = "" if not source.is_step else f"--cad {source.cad.path} with "
    third = estimate_mesh(source, h_mm=h0_mm / 2.0)
    dofs = third.dofs(2)
    _refuse(solve_gb(dofs, 2), bound_gb,
            f"{where}--h0-mm {h0_mm:g}: the third certified level (h = {h0_mm / 2:g} mm, "
            f"~{dofs:.3g} P2 DOFs)", "raise --h0-mm")
