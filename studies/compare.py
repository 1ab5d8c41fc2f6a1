r"""The 1D rods of one solid beside its 3D solid: :func:`compare`.

One function for every solid source (:class:`chisel.geometry.source.SolidSource`, parametric
or STEP). For the first ``n_axial`` axial modes it returns a
:class:`~chisel.studies.comparison.Comparison`:

* ``rods`` (:func:`chisel.fem1d.rods.source_rods`): the paper's 15-element rod and the
  converged rod with the paper's nominal areas (where the source has nominal areas), and the
  converged rod with the areas sliced on the solid (every source);
* ``axial``: each rod beside the 3D solid, f_3D/f_rod − 1, with the 3D error bar ε where the
  3D values are certified; and the MAC of the sliced rod's shape with the 3D
  cross-section-averaged u_z(z) (:func:`chisel.studies.numerics.mac_matrix`);
* the 3D values: the certified sequence (:mod:`chisel.studies.convergence.certified`, graded
  curved P2 levels refined until every error bar is below ``rtol``; the modes, MAC and damping
  are those of its finest level) or, with ``h_mm`` set, one graded level with no error bar;
* ``areas`` (sources with nominal areas): the paper's area assumptions measured on the sliced
  solid (:mod:`chisel.studies.areas`);
* ``damping``: the Rayleigh law (:mod:`chisel.studies.damping_law`; default the paper's
  eq. 5.4; ``--xi`` at the sliced rod's first two modes) on the sliced rod and on the 3D
  modes, ξ = α/2ω + βω/2, with the projection φᵀ(αM + βK)φ / 2ω of the assembled C as a check;
* ``error_budget`` (optional, sources with nominal areas): the 3D model against the exact rod on
  the simpler solids (:mod:`chisel.studies.budget`), through the same 3D path;
* ``informed`` (default, every source): the informed rod (:mod:`chisel.studies.informed`: the
  sliced rod with lateral inertia and each region's static compliance, cached beside the
  meshes), a fourth rod of ``rods`` and ``axial``, and its terms, which split the gap
  (:meth:`~chisel.studies.comparison.Comparison.gap_split`).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace

import numpy as np
from chisel.fem1d import Rod, rod_modes
from chisel.fem1d.rods import SourceRods, source_rods
from chisel.fem3d.axial import AxialModes
from chisel.fem3d.factor import symmetric_product
from chisel.geometry.source import Capability, SolidSource
from chisel.studies.areas import AreaMeasurement
from chisel.studies.budget import BudgetRow
from chisel.studies.comparison import (
    AxialRow,
    Comparison,
    MeshInfo,
    ModalDamping,
    Neighbour,
    RodName,
    RodSummary,
)
from chisel.studies.convergence.certified import (
    CertifiedFrequencies,
    CertifyOptions,
    FinestLevel,
)
from chisel.studies.damping_law import DampingLaw, DampingLawOptions, resolve_damping
from chisel.studies.informed import InformedDesign, InformedOptions
from chisel.studies.numerics import mac_matrix
from numpy.typing import NDArray

log = logging.getLogger(__name__)

N_SLABS = 100  #: slabs along z for the 3D cross-section averages
STUDY_RTOL = 5e-4  #: the default request of the certified 3D values: every error bar ≤ 0.05 %
#: The error budget's request: its terms (rod theory, the steps, the features) are 0.1–1 % of
#: f, so bars of 0.5 % say which term dominates and in which direction
BUDGET_RTOL = 5e-3
#: The budget solids' coarsest level [mm]: their graded levels grow fast (the stepped
#: cylinder's re-entrant circles), and 12 mm meets :data:`BUDGET_RTOL` in three levels
BUDGET_H0_MM = 12.0


@dataclass(frozen=True, kw_only=True)
class CompareOptions:
    """What :func:`compare` computes (validated on construction)."""

    n_axial: int = 4  #: axial modes compared
    #: the certified sequence (its ``n_axial`` is this one's)
    certify: CertifyOptions = field(default_factory=lambda: CertifyOptions(rtol=STUDY_RTOL))
    h_mm: float | None = None  #: one graded level of this size instead, no error bar [mm]
    budget: bool = True  #: the error budget on the simpler solids (nominal-area sources)
    budget_rtol: float = BUDGET_RTOL  #: the budget solids' request [-]
    budget_h0_mm: float = BUDGET_H0_MM  #: the budget solids' coarsest level [mm]
    damping: DampingLawOptions = field(default_factory=DampingLawOptions)  #: the damping law
    mesh_cache: str | None = None  #: mesh cache directory (None: the mesher's default)
    #: the informed rod's region solves (None: no informed rod); its compliances are cached in
    #: the mesh cache's ``junctions`` folder
    informed: InformedOptions | None = field(default_factory=InformedOptions)

    def __post_init__(self) -> None:
        if not isinstance(self.n_axial, int) or self.n_axial < 1:
            raise ValueError(f"n_axial must be an integer >= 1, got {self.n_axial!r}")
        if self.h_mm is not None and not self.h_mm > 0:
            raise ValueError(f"h_mm must be > 0 mm, got {self.h_mm}")
        if not 0 < self.budget_rtol < 0.1:
            raise ValueError(f"budget_rtol must be in (0, 0.1), got {self.budget_rtol}")
        object.__setattr__(self, "certify", replace(self.certify, n_axial=self.n_axial))


def rod_shapes_at(rod: Rod, shapes: NDArray[np.float64], z: NDArray[np.float64]) -> NDArray:
    """Rod mode shapes (n_dofs, m) interpolated at heights ``z`` [m] above the clamp, (n_z, m).

    The rod's nodes are at x from the impact face (z = L − x) and its u is along +x (toward the
    clamp), so the shapes are negated to be along +z like the 3D u_z.
    """
    full = np.zeros((len(rod.x), shapes.shape[1]))
    full[: rod.n_dofs] = shapes
    zn = rod.x[-1] - rod.x
    return -np.column_stack([np.interp(z, zn[::-1], full[::-1, k]) for k in range(full.shape[1])])


def modal_damping(law: DampingLaw, f1d_hz: NDArray, axial: AxialModes) -> ModalDamping:
    """ξ and damped frequencies of the 1D and 3D axial modes, with the 3D modal projection."""
    modes = axial.modes
    idx = list(axial.axial)
    omega3 = modes.omega[idx]
    # C's upper triangle from the stored ones (the full K and M are never built)
    C = law.coefficients.matrix(modes.assembly.mass_upper, modes.assembly.stiffness_upper)
    X = modes.shapes[modes.assembly.free_dofs][:, idx]
    projected = np.einsum("ij,ij->j", X, symmetric_product(C, X)) / (2 * omega3)
    return ModalDamping.of(law, f1d_hz=np.asarray(f1d_hz, float), omega3d=omega3,
                           xi_3d_projected=projected)


def mesh_info(axial: AxialModes, h_mm: float | None) -> MeshInfo:
    """Nodes, tets, order, DOFs and target size of a 3D solution."""
    m = axial.modes.mesh
    return MeshInfo(nodes=int(m.p.shape[1]), tets=int(m.t.shape[1]),
                    order=axial.modes.assembly.order, dofs=axial.modes.n_dofs, h_mm=h_mm)


def _rows(rods: dict[RodName, NDArray | None], f3d: NDArray, errors: NDArray | None,
          macs: NDArray, ax: AxialModes) -> tuple[AxialRow, ...]:
    """One :class:`AxialRow` per axial mode (3D mode numbers 1-based)."""
    f_all = ax.modes.frequencies_hz

    def neighbour(k: int | None) -> Neighbour | None:
        return None if k is None else Neighbour(mode=k + 1, f_hz=float(f_all[k]),
                                                kind=ax.classes.kinds[k])

    e = ax.classes.axial_energy_fraction
    return tuple(
        AxialRow(mode=i + 1, f3d_hz=float(f3d[i]),
                 f3d_error_hz=None if errors is None else float(errors[i]),
                 rods_hz={r: None if f is None else float(f[i]) for r, f in rods.items()},
                 mac=float(macs[i, i]), mode_index_3d=ax.axial[i] + 1,
                 modes_3d=tuple(k + 1 for k in ax.groups[i]),
                 axial_energy_fraction=float(e[list(ax.groups[i])].sum()),
                 neighbours_3d=tuple(neighbour(k) for k in ax.neighbours[i]))
        for i in range(len(f3d)))


def _informed(source: SolidSource, options: CompareOptions) -> InformedDesign | None:
    """The informed rod of ``source`` with its terms (None: not asked for)."""
    if options.informed is None:
        return None
    from chisel.studies.informed import informed_design

    log.info("informed rod of %s: regions and their compliances", source.label)
    return informed_design(source, options=options.informed, n_modes=options.n_axial,
                           cache_dir=options.mesh_cache)


def solve_3d(source: SolidSource, options: CompareOptions, estimates_hz: NDArray[np.float64]
             ) -> tuple[FinestLevel, CertifiedFrequencies | None]:
    """The 3D solution of ``options``: (finest level, its certified values or None)."""
    from chisel.studies.convergence.certified import solve_axial

    return solve_axial(source, options=options.certify, h_mm=options.h_mm,
                       estimates_hz=estimates_hz, cache_dir=options.mesh_cache)


def finest_again(source: SolidSource, options: CompareOptions,
                 comparison: Comparison) -> FinestLevel:
    """The finest 3D level of ``comparison`` (made by :func:`compare` with ``options``) solved
    again as it was: the same mesh, the same first cutoff (the estimates it was given: the
    level before's axial frequencies, or the sliced rod's), so the same modes; for work on
    its modes when the comparison itself was loaded from a cache."""
    from chisel.studies.convergence.certified import single_level

    if comparison.certified is None:
        h_mm, estimates = comparison.mesh.h_mm, comparison.rods[RodName.SLICED].frequencies_hz
    else:
        levels = comparison.certified.levels
        h_mm, estimates = levels[-1].h_mm, levels[-2].axial_hz
    return single_level(source, h_mm=h_mm, options=options.certify, estimates_hz=estimates,
                        cache_dir=options.mesh_cache)


def compare_with_modes(source: SolidSource, options: CompareOptions
                       ) -> tuple[Comparison, FinestLevel]:
    """:func:`compare` and the finest 3D level it used (its mesh and modes, for renders)."""
    if options.informed is not None:
        from chisel.studies.informed import check_informed

        check_informed(source)
    rods: SourceRods = source_rods(source)
    n = options.n_axial
    summaries = {name: RodSummary.of(name, rod, n) for name, rod in (
        (RodName.PAPER, rods.paper), (RodName.NOMINAL, rods.nominal),
        (RodName.SLICED, rods.sliced))}
    informed = _informed(source, options)
    summaries[RodName.INFORMED] = RodSummary.of_informed(informed)
    sliced = rod_modes(rods.sliced, n)
    log.info("3D axial modes of %s", source.label)
    finest, certified = solve_3d(source, options, sliced.frequencies_hz)
    ax = finest.axial
    # the certified values (a reduced sequence's: its finest solved whole agrees to round-off)
    f3 = ax.axial_frequencies_hz if certified is None else certified.frequencies_hz
    profiles = ax.modes.axial_profiles(N_SLABS, modes=ax.axial)
    macs = mac_matrix(rod_shapes_at(rods.sliced, sliced.shapes, profiles.z), profiles.values)
    law = resolve_damping(options.damping, lambda: tuple(sliced.omega[:2]))
    nominal = source.supports(Capability.NOMINAL_AREAS)
    budget = options.budget and source.supports(Capability.ERROR_BUDGET)
    comparison = Comparison(
        source=source.describe(), profile=source.sliced,
        cad_mass_kg=source.params.density_kg_m3 * source.sliced.volume_m3,
        rods=summaries,
        axial=_rows({k: None if v is None else v.frequencies_hz for k, v in summaries.items()},
                    f3, None if certified is None else certified.errors_hz, macs, ax),
        mac_matrix=macs, mesh=mesh_info(ax, float(finest.mesh.info["h_mm"])),
        modes_below_cutoff=ax.count_below_cutoff, cutoff_hz=ax.cutoff_hz,
        damping=modal_damping(law, sliced.frequencies_hz, ax), certified=certified,
        areas=_areas(source, f3) if nominal else None,
        error_budget=_budget(source, f3, None if certified is None else certified.errors_hz,
                             options) if budget else None, informed=informed)
    return comparison, finest


def _areas(source: SolidSource, f3: NDArray[np.float64]) -> AreaMeasurement:
    from chisel.studies.areas import measure_area_assumptions

    return measure_area_assumptions(source, n_modes=len(f3), f3d_hz=f3)


def _budget(source: SolidSource, f3: NDArray[np.float64], errors: NDArray[np.float64] | None,
            options: CompareOptions) -> tuple[BudgetRow, ...]:
    """The error budget; its simpler solids' sequences on their quarters (``symmetry``): only
    their axial frequencies are used, the symmetric modes of a solid mirror-symmetric about
    x = 0 and y = 0 by construction."""
    from chisel.studies.budget import error_budget

    certify = None if options.h_mm is not None else replace(
        options.certify, rtol=options.budget_rtol, h0_mm=options.budget_h0_mm, symmetry=True)
    return error_budget(source, f3, f3d_error_hz=errors, certify=certify, h_mm=options.h_mm,
                        cache_dir=options.mesh_cache)


def compare(source: SolidSource, options: CompareOptions = CompareOptions()) -> Comparison:
    """Compare the rods of ``source`` with its 3D solid (see module docstring).

    Returns
    -------
    Comparison
    """
    return compare_with_modes(source, options)[0]
