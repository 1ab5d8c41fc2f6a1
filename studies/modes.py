"""Natural modes of one solid source (``chisel modes``): its 1D rods or its 3D solid.

1D: the rods asked for (:class:`ModesRod`, ``--rod``), each where the source has it
(:func:`chisel.fem1d.rods.source_rods`):

* ``paper``: the paper's rod with the elements asked for (the paper's 4/4/4/3 by default),
  the nominal areas (:attr:`RodName.PAPER`);
* ``converged``: the converged rods, about 1 mm elements, with the nominal areas
  (:attr:`RodName.NOMINAL`) and with the areas sliced on the solid (:attr:`RodName.SLICED`);
* ``informed``: the sliced rod with lateral inertia and the regions' static compliances
  (:attr:`RodName.INFORMED`, :mod:`chisel.studies.informed`), and its terms.

By default ``paper`` and ``converged``. With the paper's rod, its discretisation error
e_i = f_i / f_i,converged − 1 (against the nominal converged rod) is stated per mode. The
converged rods follow the solid's own section lengths: for a chisel longer than the paper's,
15 elements are no longer enough, and the error column says so.

3D: every mode up to past the ``n_axial``-th axial one, classified (:mod:`chisel.fem3d`), on
one graded curved P2 level of the solid (the 3D path of every study) or on a given mesh file.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any

import numpy as np
from chisel.fem1d import PAPER_ELEMENTS
from chisel.fem1d.rod import FINE_ELEMENT_LENGTH
from chisel.fem3d.axial import AxialModes
from chisel.geometry.mesh import DEFAULT_H_MM
from chisel.geometry.source import SolidSource
from chisel.geometry.tetmesh import UNITS_MM, TetMesh
from chisel.studies.comparison import MeshInfo, RodName, RodSummary
from chisel.studies.informed import InformedDesign, InformedOptions
from numpy.typing import NDArray

log = logging.getLogger(__name__)

MODELS = ("1d", "3d")  #: the models ``chisel modes`` solves
#: a coarse rod whose mode is off the converged one by more than this gets a warning
DISCRETISATION_WARN_REL = 0.01


class ModesRod(StrEnum):
    """The values of ``--rod``: which of the solid's rods ``chisel modes --model 1d`` solves."""

    PAPER = "paper"  #: the paper's rod (nominal areas, ``elements`` per section)
    CONVERGED = "converged"  #: the converged rods, nominal and sliced areas
    INFORMED = "informed"  #: the informed rod

    @property
    def rods(self) -> tuple[RodName, ...]:
        """The rods of the comparison (:class:`RodName`) this value names."""
        return {ModesRod.PAPER: (RodName.PAPER,),
                ModesRod.CONVERGED: (RodName.NOMINAL, RodName.SLICED),
                ModesRod.INFORMED: (RodName.INFORMED,)}[self]


@dataclass(frozen=True, kw_only=True)
class ModesOptions:
    """What ``chisel modes`` solves; validated on construction, before any work."""

    model: str  #: ``1d`` or ``3d``
    n_axial: int = 4  #: axial modes wanted
    elements: tuple[int, ...] = PAPER_ELEMENTS  #: 1D: the paper rod's elements per section
    element_length_mm: float = FINE_ELEMENT_LENGTH * 1e3  #: 1D: converged rods' longest [mm]
    order: int = 2  #: 3D on a mesh file: element order (1, 2)
    h_mm: float = DEFAULT_H_MM  #: 3D: size of the graded curved P2 level [mm]
    mesh: Path | None = None  #: 3D: solve this tagged VTU instead of meshing
    mesh_units: str = "mm"  #: 3D: coordinate units of ``mesh`` ("mm" or "m")
    #: 1D: the rods solved (any of :class:`ModesRod`)
    rods: tuple[ModesRod, ...] = (ModesRod.PAPER, ModesRod.CONVERGED)
    #: 1D: the informed rod's region solves
    informed: InformedOptions = field(default_factory=InformedOptions)

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ValueError(f"model must be one of {MODELS}, got {self.model!r}")
        try:
            rods = tuple(dict.fromkeys(ModesRod(r) for r in self.rods))
        except ValueError:
            raise ValueError(f"rods must be among {', '.join(ModesRod)}, got "
                             f"{', '.join(map(str, self.rods))}") from None
        if not rods:
            raise ValueError(f"rods must name at least one of {', '.join(ModesRod)}")
        object.__setattr__(self, "rods", rods)
        if self.n_axial < 1:
            raise ValueError(f"n_axial must be >= 1, got {self.n_axial}")
        if len(self.elements) != len(PAPER_ELEMENTS) or min(self.elements) < 1:
            raise ValueError(f"elements must be {len(PAPER_ELEMENTS)} counts >= 1 (one per "
                             f"section, top to bottom), got {list(self.elements)}")
        if not self.element_length_mm > 0:
            raise ValueError(f"element_length_mm must be > 0 mm, got {self.element_length_mm}")
        if self.order not in (1, 2):
            raise ValueError(f"order must be 1 or 2, got {self.order}")
        if not self.h_mm > 0:
            raise ValueError(f"h_mm must be > 0 mm, got {self.h_mm}")
        if self.mesh_units not in UNITS_MM:
            raise ValueError(f"mesh_units must be one of {', '.join(UNITS_MM)}, got "
                             f"{self.mesh_units!r}")
        if self.mesh is not None and not Path(self.mesh).is_file():
            raise ValueError(f"mesh {self.mesh}: no such file (write one with `chisel mesh`)")


@dataclass(frozen=True, kw_only=True)
class RodModesResult:
    """The rods of a source asked for and their first axial frequencies."""

    elements: tuple[int, ...]  #: the paper rod's elements per section
    asked: tuple[ModesRod, ...]  #: the rods asked for (``--rod``)
    #: every rod of the comparison (None: not asked for, or not defined for the source)
    rods: dict[RodName, RodSummary | None]
    cad_mass_kg: float  #: ρ V of the solid's B-rep [kg]
    #: the paper rod's error per mode, f / f_nominal − 1, (n,) (None without a paper rod)
    discretisation_rel: NDArray[np.float64] | None
    informed: InformedDesign | None  #: the informed rod's terms and regions (if asked)

    def to_dict(self) -> dict[str, Any]:
        """The ``chisel modes --model 1d --json`` object."""
        e = self.discretisation_rel
        return {"model": "1d", "elements": list(self.elements),
                "rod": [str(r) for r in self.asked], "cad_mass_kg": self.cad_mass_kg,
                "rods": {str(k): None if v is None else v.to_dict() for k, v in self.rods.items()},
                "discretisation_rel": None if e is None else e.tolist(),
                "informed": None if self.informed is None else self.informed.to_dict()}


def rod_modes_result(source: SolidSource, options: ModesOptions, *,
                     cache_dir: str | Path | None = None) -> RodModesResult:
    """Solve the rods ``options.rods`` of ``source`` (the paper rod with ``options.elements``;
    the informed rod's compliances cached in ``cache_dir``, None: ``$CHISEL_CACHE``)."""
    from chisel.fem1d.rods import source_rods, variant_rod
    from chisel.studies.informed import check_informed, informed_design

    asked = {r for x in options.rods for r in x.rods}
    if RodName.INFORMED in asked:
        check_informed(source)
    length, n = options.element_length_mm * 1e-3, options.n_axial
    rods = source_rods(source, element_length=length)
    paper = None if rods.paper is None else variant_rod(source.params, source.kind,
                                                       tuple(options.elements))
    out = {name: RodSummary.of(name, rod, n) if name in asked else None
           for name, rod in ((RodName.PAPER, paper), (RodName.NOMINAL, rods.nominal),
                             (RodName.SLICED, rods.sliced))}
    informed = None
    if RodName.INFORMED in asked:
        informed = informed_design(source, options=options.informed, n_modes=n,
                                   element_length=length, cache_dir=cache_dir)
    out[RodName.INFORMED] = RodSummary.of_informed(informed)
    e = None
    if out[RodName.PAPER] is not None:
        nominal = out[RodName.NOMINAL] or RodSummary.of(RodName.NOMINAL, rods.nominal, n)
        e = out[RodName.PAPER].frequencies_hz / nominal.frequencies_hz - 1.0
    result = RodModesResult(elements=tuple(options.elements), asked=options.rods, rods=out,
                            cad_mass_kg=source.params.density_kg_m3 * source.sliced.volume_m3,
                            discretisation_rel=e, informed=informed)
    if e is not None and np.max(np.abs(e)) > DISCRETISATION_WARN_REL:
        worst = int(np.argmax(np.abs(e)))
        log.warning("the %d-element rod is %+.1f %% off the converged rod on mode %d: use "
                    "--elements to refine it", sum(options.elements), 100 * e[worst], worst + 1)
    return result


@dataclass(frozen=True, kw_only=True)
class SolidModesResult:
    """Every 3D mode up to past the n-th axial one, with the mesh it was solved on."""

    axial: AxialModes  #: the modes, classified, the axial ones picked
    mesh: MeshInfo  #: the discretisation
    source: str  #: the VTU solved, or the solid's graded level
    tet_mesh: TetMesh  #: the mesh [mm] solved (mode files)

    def to_dict(self) -> dict[str, Any]:
        """The ``chisel modes --model 3d --json`` object."""
        ax = self.axial
        f = ax.modes.frequencies_hz
        return {"model": "3d", "mesh": self.mesh.to_dict() | {"source": self.source},
                "cutoff_hz": ax.cutoff_hz, "count_below_cutoff": ax.count_below_cutoff,
                "axial": [{"axial_index": i + 1, "mode": k + 1, "f_hz": float(f[k])}
                          for i, k in enumerate(ax.axial)],
                "modes": ax.to_rows()}


def solid_modes_result(source: SolidSource, options: ModesOptions, *,
                       max_memory_gb: float, cache_dir: str | None = None) -> SolidModesResult:
    """The 3D modes up to the n-th axial one on a graded level of ``source`` (or on
    ``options.mesh``, refused if its extent does not match the solid's length); a solve
    estimated above ``max_memory_gb`` [GB] is refused before meshing or solving."""
    from chisel.fem3d import Material, find_axial_modes
    from chisel.geometry.refine import predicted_dofs
    from chisel.geometry.tetmesh import check_extent, read_vtu
    from chisel.studies.compare import mesh_info
    from chisel.studies.convergence.certified import CertifyOptions, single_level
    from chisel.studies.memory import check_dofs, check_source

    if options.mesh is None:
        check_source(source, h_mm=options.h_mm, order=2, bound_gb=max_memory_gb)
        level = single_level(source, h_mm=options.h_mm,
                             options=CertifyOptions(n_axial=options.n_axial,
                                                    max_memory_gb=max_memory_gb),
                             cache_dir=cache_dir)
        return SolidModesResult(axial=level.axial, mesh=mesh_info(level.axial, options.h_mm),
                                source=f"graded level of {source.label}", tet_mesh=level.mesh)
    mesh = read_vtu(options.mesh, units=options.mesh_units)
    check_extent(mesh, source.length_mm, where=f"--mesh {options.mesh}")
    check_dofs(predicted_dofs(mesh, 0, options.order), order=options.order,
               bound_gb=max_memory_gb, what=f"--mesh {options.mesh}")
    mesh = TetMesh(points_mm=mesh.points_mm, tets=mesh.tets, tags=mesh.tags,
                   gauge_mm=np.array(source.gauge_mm), info=mesh.info)
    axial = find_axial_modes(mesh, Material.from_params(source.params),
                             n_axial=options.n_axial, order=options.order)
    return SolidModesResult(axial=axial, mesh=mesh_info(axial, None), tet_mesh=mesh,
                            source=str(options.mesh))
