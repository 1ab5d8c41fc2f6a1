"""Size guards run before expensive work: one memory bound, ``--max-memory-gb``.

The bound defaults to :data:`AVAILABLE_FRACTION` of the memory the machine has available
now (``MemAvailable`` of ``/proc/meminfo``, else the free physical pages). A 3D command
estimates the mesh it is about to make from ``h_mm`` and the solid's volume
(:func:`chisel.geometry.mesh.estimate_mesh`), then the solve's peak memory from the DOFs
(:func:`chisel.studies.convergence.nested.memory_estimate_gb`), and refuses with the estimate in
the message when it exceeds the bound, before any meshing.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import TYPE_CHECKING

from chisel.geometry import ChiselParams

if TYPE_CHECKING:
    from chisel.geometry.mesh import MeshEstimate

AVAILABLE_FRACTION = 0.5  #: share of the available memory one command may plan to use
FALLBACK_GB = 4.0  #: the default bound where the available memory cannot be read [GB]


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


def add_memory_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--max-memory-gb`` (the same option, help and default everywhere)."""
    parser.add_argument(
        "--max-memory-gb", type=float, default=None, metavar="GB",
        help=f"refuse work estimated above this memory [GB] (default {AVAILABLE_FRACTION:g} "
             "x the machine's available memory)")


def memory_bound(value: float | None) -> float:
    """The bound to use: ``value`` (checked > 0) or the machine default."""
    if value is None:
        return default_max_memory_gb()
    if not value > 0:  # also refuses NaN
        raise ValueError(f"--max-memory-gb must be > 0, got {value}")
    return float(value)


def _refuse(estimate_gb: float, bound_gb: float, detail: str, advice: str) -> None:
    if estimate_gb > bound_gb:
        raise ValueError(f"{detail} would need ~{estimate_gb:.3g} GB > "
                         f"--max-memory-gb {bound_gb:.3g} GB; not started ({advice})")


def check_estimate_memory(est: MeshEstimate, *, order: int | None, bound_gb: float,
                          what: str) -> None:
    """Refuse making the mesh ``est`` (and, unless ``order`` is None, a P``order`` solve on it)
    when the estimated peak memory exceeds ``bound_gb``."""
    from chisel.studies.convergence.nested import memory_estimate_gb

    if order is None:
        _refuse(est.meshing_gb, bound_gb,
                f"{what} gives ~{est.nodes:.3g} nodes, {est.tets:.3g} tets, which", "raise --h-mm")
        return
    dofs = est.dofs(order)
    _refuse(max(memory_estimate_gb(dofs, order), est.meshing_gb), bound_gb,
            f"{what} gives ~{est.nodes:.3g} nodes, ~{dofs:.3g} P{order} DOFs, which",
            "raise --h-mm")


def check_mesh_memory(params: ChiselParams, *, h_mm: float, kind: str, bound_gb: float) -> None:
    """Refuse meshing ``kind`` at ``h_mm`` if its estimated peak memory exceeds the bound."""
    from chisel.geometry.mesh import estimate_mesh

    check_estimate_memory(estimate_mesh(params, h_mm=h_mm, kind=kind), order=None,
                          bound_gb=bound_gb, what=f"--h-mm {h_mm:g}")


def check_solve_memory(params: ChiselParams, *, h_mm: float, kind: str, order: int,
                       bound_gb: float) -> None:
    """Refuse meshing and solving ``kind`` at ``h_mm`` with P``order`` above the bound."""
    from chisel.geometry.mesh import estimate_mesh

    check_estimate_memory(estimate_mesh(params, h_mm=h_mm, kind=kind), order=order,
                          bound_gb=bound_gb, what=f"--h-mm {h_mm:g}")


def check_dofs_memory(dofs: int, *, order: int, bound_gb: float, what: str) -> None:
    """Refuse a P``order`` solve of ``dofs`` DOFs (a given mesh) above the bound."""
    from chisel.studies.convergence.nested import memory_estimate_gb

    _refuse(memory_estimate_gb(dofs, order), bound_gb,
            f"{what}: {dofs:.3g} P{order} DOFs", "use a coarser mesh or --order 1")
