"""Natural modes of one chisel (``chisel modes``): the 1D rod or the 3D solid.

1D: the rod with the elements asked for (the paper's 4/4/4/3 by default) *and* a converged rod
(elements of at most ``element_length_mm``), so every frequency comes with the coarse rod's
discretisation error e_i = f_i / f_i,converged − 1. The converged rod follows the chisel's own
section lengths: for a chisel longer than the paper's, 15 elements are no longer enough, and
the error column says so.

3D: every mode up to past the ``n_axial``-th axial one, classified (:mod:`chisel.fem3d`).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from chisel.fem1d import PAPER_ELEMENTS
from chisel.geometry import ChiselParams
from chisel.geometry.solids import DEFAULT_KIND
from chisel.geometry.tetmesh import UNITS_MM
from numpy.typing import NDArray

log = logging.getLogger(__name__)

MODELS = ("1d", "3d")  #: the models ``chisel modes`` solves
#: a coarse rod whose mode is off the converged one by more than this gets a warning
DISCRETISATION_WARN_REL = 0.01


@dataclass(frozen=True, kw_only=True)
class ModesOptions:
    """What ``chisel modes`` solves; validated on construction, before any work."""

    model: str  #: ``1d`` or ``3d``
    n_axial: int = 4  #: axial modes wanted
    elements: tuple[int, ...] = PAPER_ELEMENTS  #: 1D: elements per section, top to bottom
    element_length_mm: float = 1.0  #: 1D: longest element of the converged rod [mm]
    order: int = 2  #: 3D: element order (1, 2)
    h_mm: float | None = None  #: 3D: mesh size [mm] (None: the mesher's default)
    mesh: Path | None = None  #: 3D: solve this tagged VTU instead of meshing
    mesh_units: str = "mm"  #: 3D: coordinate units of ``mesh`` ("mm" or "m")

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ValueError(f"model must be one of {MODELS}, got {self.model!r}")
        if self.n_axial < 1:
            raise ValueError(f"n_axial must be >= 1, got {self.n_axial}")
        if len(self.elements) != len(PAPER_ELEMENTS) or min(self.elements) < 1:
            raise ValueError(f"elements must be {len(PAPER_ELEMENTS)} counts >= 1 (one per "
                             f"section, top to bottom), got {list(self.elements)}")
        if not self.element_length_mm > 0:
            raise ValueError(f"element_length_mm must be > 0 mm, got {self.element_length_mm}")
        if self.order not in (1, 2):
            raise ValueError(f"order must be 1 or 2, got {self.order}")
        if self.h_mm is not None and not self.h_mm > 0:
            raise ValueError(f"h_mm must be > 0 mm, got {self.h_mm}")
        if self.mesh_units not in UNITS_MM:
            raise ValueError(f"mesh_units must be one of {', '.join(UNITS_MM)}, got "
                             f"{self.mesh_units!r}")
        if self.mesh is not None and not Path(self.mesh).is_file():
            raise ValueError(f"mesh {self.mesh}: no such file (write one with `chisel mesh`)")


@dataclass(frozen=True, kw_only=True)
class RodModesResult:
    """The coarse rod's axial modes beside the converged rod's."""

    elements: tuple[int, ...]  #: coarse rod: elements per section
    converged_elements: tuple[int, ...]  #: converged rod: elements per section
    frequencies_hz: NDArray[np.float64]  #: coarse rod [Hz], (n_axial,)
    converged_hz: NDArray[np.float64]  #: converged rod [Hz], (n_axial,)

    @property
    def discretisation_rel(self) -> NDArray[np.float64]:
        """The coarse rod's error per mode, f / f_converged − 1."""
        return self.frequencies_hz / self.converged_hz - 1.0

    def to_dict(self) -> dict[str, Any]:
        """The ``chisel modes --model 1d --json`` object."""
        return {"model": "1d", "elements": list(self.elements),
                "converged_elements": list(self.converged_elements),
                "modes": [{"mode": i + 1, "f_hz": float(f), "kind": "axial",
                           "axial_index": i + 1, "converged_f_hz": float(c),
                           "discretisation_rel": float(e)}
                          for i, (f, c, e) in enumerate(zip(
                              self.frequencies_hz, self.converged_hz, self.discretisation_rel,
                              strict=True))]}


def _per_section(element_sections: tuple[str, ...]) -> tuple[int, ...]:
    """Elements per section, in rod order, from each element's section name."""
    return tuple(element_sections.count(name) for name in dict.fromkeys(element_sections))


def rod_modes_result(params: ChiselParams, options: ModesOptions) -> RodModesResult:
    """Solve the coarse rod of ``options.elements`` and the converged rod of chisel ``params``."""
    from chisel.fem1d import chisel_rod, converged_rod, rod_modes

    rod = chisel_rod(params, elements_per_section=options.elements)
    fine = converged_rod(params, element_length=options.element_length_mm * 1e-3)
    if options.n_axial > rod.n_dofs:
        raise ValueError(f"n_axial must be <= {rod.n_dofs} for a rod of {list(options.elements)}"
                         f" elements, got {options.n_axial}")
    result = RodModesResult(
        elements=tuple(options.elements), converged_elements=_per_section(fine.element_sections),
        frequencies_hz=rod_modes(rod, options.n_axial).frequencies_hz,
        converged_hz=rod_modes(fine, options.n_axial).frequencies_hz)
    worst = int(np.argmax(np.abs(result.discretisation_rel)))
    if abs(result.discretisation_rel[worst]) > DISCRETISATION_WARN_REL:
        log.warning("the %d-element rod is %+.1f %% off the converged rod on mode %d: use "
                    "--elements to refine it", sum(options.elements),
                    100 * result.discretisation_rel[worst], worst + 1)
    return result


@dataclass(frozen=True, kw_only=True)
class SolidModesResult:
    """Every 3D mode up to past the n-th axial one, with the mesh it was solved on."""

    axial: Any  #: :class:`chisel.fem3d.AxialModes`
    mesh: Any  #: :class:`chisel.studies.comparison.MeshInfo`
    source: str  #: the VTU solved, or ``mesh_solid``
    tet_mesh: Any  #: the :class:`chisel.geometry.tetmesh.TetMesh` [mm] solved (mode files)

    def to_dict(self) -> dict[str, Any]:
        """The ``chisel modes --model 3d --json`` object."""
        ax = self.axial
        return {"model": "3d", "mesh": self.mesh.to_dict() | {"source": self.source},
                "cutoff_hz": ax.cutoff_hz, "count_below_cutoff": ax.count_below_cutoff,
                "axial": [{"axial_index": i + 1, "mode": k + 1,
                           "f_hz": float(ax.frequencies_hz[k])} for i, k in enumerate(ax.axial)],
                "modes": ax.to_rows()}


def solid_modes_result(params: ChiselParams, options: ModesOptions, *,
                       max_memory_gb: float = math.inf) -> SolidModesResult:
    """Mesh (or read ``options.mesh``) and find the 3D modes up to the n-th axial one.

    A mesh file is refused if its extent does not match the chisel's length (units) and a
    solve estimated above ``max_memory_gb`` [GB] is refused before meshing or solving.
    """
    from chisel.fem3d import Material, find_axial_modes
    from chisel.geometry.mesh import DEFAULT_H_MM, mesh_solid
    from chisel.geometry.refine import predicted_dofs
    from chisel.geometry.tetmesh import check_extent, read_vtu
    from chisel.studies.compare import mesh_info
    from chisel.studies.memory import check_dofs_memory, check_solve_memory

    h_mm = None if options.mesh else (options.h_mm or DEFAULT_H_MM)
    if options.mesh:
        mesh = read_vtu(options.mesh, units=options.mesh_units)
        check_extent(mesh, params.total_length_mm, where=f"--mesh {options.mesh}")
        check_dofs_memory(predicted_dofs(mesh, 0, options.order), order=options.order,
                          bound_gb=max_memory_gb, what=f"--mesh {options.mesh}")
    else:
        check_solve_memory(params, h_mm=h_mm, kind=DEFAULT_KIND, order=options.order,
                           bound_gb=max_memory_gb)
        mesh = mesh_solid(params, h_mm=h_mm)
    axial = find_axial_modes(mesh, Material.from_params(params), n_axial=options.n_axial,
                             order=options.order)
    return SolidModesResult(axial=axial, mesh=mesh_info(axial, h_mm), tet_mesh=mesh,
                            source=str(options.mesh) if options.mesh else "mesh_solid")
