r"""The 1D and 3D axial modes of one chisel side by side: :func:`compare_1d_3d`.

For the first ``n_axial`` axial modes it returns a :class:`Comparison`:

* ``axial``: the paper's 15-element rod (nominal areas) beside the 3D solid (P2, the first
  axial modes found by energy, :func:`chisel.fem3d.axial.find_axial_modes`), with
  rel_diff = f_3D/f_1D − 1, the same against the converged rod
  (:func:`chisel.fem1d.converged_rod`), and the MAC of the mode shapes;
* ``mac_matrix``: MAC(φ_1D,i, ū_3D,j) (:mod:`chisel.studies.numerics`) of the rod shape and the 3D
  cross-section-averaged u_z(z), both sampled at the 3D slab centres;
* ``area_assumptions``: the converged rod with the nominal areas, with each section's areas
  replaced by those sliced on the CAD solid and with all of them, and the share of the 1D–3D
  gap each explains, (f_1D,assumption − f_1D,nominal) / (f_3D − f_1D,nominal);
* ``damping``: the user's Rayleigh law (:mod:`chisel.studies.damping_law`; default the paper's
  eq. 5.4, ``PAPER["measured"]``; ``--xi`` at the rod's first two modes) applied to the
  1D and the 3D modes, ξ = α/2ω + βω/2, and for the 3D modes the modal projection
  φᵀ(αM + βK)φ / 2ω of the assembled C as a check;
* ``error_budget`` (optional): the 3D model on the simpler solids (:mod:`chisel.studies.budget`).

The result holds numbers only (no mesh or modes); :func:`compare_with_modes` also returns the
3D :class:`~chisel.fem3d.axial.AxialModes` it was computed from.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

import numpy as np
from chisel.damping import RayleighCoefficients
from chisel.fem1d import PAPER_ELEMENTS, Rod, chisel_rod, converged_rod, rod_modes
from chisel.fem3d.axial import AxialModes, find_axial_modes
from chisel.fem3d.forms import Material
from chisel.geometry import SECTION_NAMES, AreaProfile, ChiselParams, chisel_sections
from chisel.geometry.sections import nominal_profile
from chisel.studies.budget import error_budget
from chisel.studies.comparison import (
    AreaAssumptions,
    AreaCase,
    AxialPair,
    Comparison,
    MeshInfo,
    ModalDamping,
    Neighbour,
)
from chisel.studies.damping_law import DampingLawOptions, resolve_damping
from chisel.studies.numerics import mac_matrix
from numpy.typing import NDArray

log = logging.getLogger(__name__)

N_SLABS = 100  #: slabs along z for the 3D cross-section averages
_INSET = 1e-9  #: section ends are sampled this far inside [m] (areas jump at the ends)
#: Sections whose areas are the paper's assumptions, and what each assumes.
ASSUMPTIONS = {"upper_shank": "channels remove 20 % of the shank",
               "ram": "hexagon area from the across-flats size",
               "tip": "tip area linear from the ram hexagon to the end area"}


def rod_shapes_at(rod: Rod, shapes: NDArray[np.float64], z: NDArray[np.float64]) -> NDArray:
    """Rod mode shapes (n_dofs, m) interpolated at heights ``z`` [m] above the clamp, (n_z, m).

    The rod's nodes are at x from the impact face (z = L − x) and its u is along +x (toward the
    clamp), so the shapes are negated to be along +z like the 3D u_z.
    """
    full = np.zeros((len(rod.x), shapes.shape[1]))
    full[: rod.n_dofs] = shapes
    zn = rod.x[-1] - rod.x
    return -np.column_stack([np.interp(z, zn[::-1], full[::-1, k]) for k in range(full.shape[1])])


def hybrid_profile(p: ChiselParams, measured: AreaProfile, sections: Sequence[str]) -> AreaProfile:
    """Nominal A(z), with the ``sections`` named taken from ``measured`` instead.

    Both laws are linear between their own nodes, so sampling each section at its ends
    (inset by :data:`_INSET` at inner ends, to stay on its side of a jump; the hybrid
    extrapolates back to the jump) and at the source's nodes inside it reproduces them.
    """
    nominal = nominal_profile(p)
    parts = sorted(chisel_sections(p), key=lambda s: s.z_bottom)
    z, area = [], []
    for s in parts:
        source = measured if s.name in sections else nominal
        inner = source.z[(source.z > s.z_bottom) & (source.z < s.z_top)]
        ends = np.array([s.z_bottom + _INSET * (s is not parts[0]),
                         s.z_top - _INSET * (s is not parts[-1])])
        zs = np.unique(np.concatenate([ends, inner]))
        z.append(zs)
        area.append(source.area(zs))
    return AreaProfile.from_samples(np.concatenate(z), np.concatenate(area),
                                    breaks=[s.z_bottom for s in parts[1:]])


def area_assumptions(p: ChiselParams, f3d_hz: NDArray[np.float64], *,
                     measured: AreaProfile) -> AreaAssumptions:
    """The converged rod with nominal, per-section measured and all-measured areas."""
    n = len(f3d_hz)
    base = rod_modes(converged_rod(p), n).frequencies_hz
    cases = [(name, [name], ASSUMPTIONS[name]) for name in SECTION_NAMES if name in ASSUMPTIONS]
    cases.append(("all", list(SECTION_NAMES), "every section's area sliced on the CAD solid"))
    rows = tuple(
        AreaCase(measured_sections=name, paper_assumption=assumption,
                 f1d_hz=rod_modes(converged_rod(p, profile=hybrid_profile(p, measured, sections)),
                                  n).frequencies_hz)
        for name, sections, assumption in cases)
    return AreaAssumptions(f1d_nominal_fine_hz=base, f3d_hz=np.asarray(f3d_hz, float),
                           cases=rows)


def modal_damping(coefficients: RayleighCoefficients, f1d_hz: NDArray,
                  axial: AxialModes) -> ModalDamping:
    """ξ and damped frequencies of the 1D and 3D axial modes, with the 3D modal projection."""
    modes = axial.modes
    idx = list(axial.axial)
    omega3 = modes.omega[idx]
    C = coefficients.matrix(modes.assembly.mass, modes.assembly.stiffness)
    X = modes.shapes[modes.assembly.free_dofs][:, idx]
    projected = np.einsum("ij,ij->j", X, C @ X) / (2 * omega3)
    return ModalDamping.of(coefficients, f1d_hz=np.asarray(f1d_hz, float), omega3d=omega3,
                           xi_3d_projected=projected)


def mesh_info(axial: AxialModes, h_mm: float | None) -> MeshInfo:
    """Nodes, tets, order, DOFs and target size of a 3D solution."""
    m = axial.modes.mesh
    return MeshInfo(nodes=int(m.p.shape[1]), tets=int(m.t.shape[1]),
                    order=axial.modes.assembly.order, dofs=axial.n_dofs, h_mm=h_mm)


def axial_pairs(f1d_hz: NDArray, f1d_fine_hz: NDArray, macs: NDArray,
                ax: AxialModes) -> tuple[AxialPair, ...]:
    """One :class:`AxialPair` per axial mode (3D mode numbers 1-based)."""
    f3 = ax.axial_frequencies_hz

    def neighbour(k: int | None) -> Neighbour | None:
        return None if k is None else Neighbour(mode=k + 1, f_hz=float(ax.frequencies_hz[k]),
                                                kind=ax.kinds[k])

    return tuple(
        AxialPair(mode=i + 1, f1d_hz=float(f1d_hz[i]), f3d_hz=float(f3[i]),
                  f1d_fine_hz=float(f1d_fine_hz[i]), mac=float(macs[i, i]),
                  mode_index_3d=ax.axial[i] + 1, modes_3d=tuple(k + 1 for k in ax.groups[i]),
                  axial_energy_fraction=float(
                      ax.axial_energy_fraction[list(ax.groups[i])].sum()),
                  neighbours_3d=tuple(neighbour(k) for k in ax.neighbours[i]))
        for i in range(len(f3)))


def compare_with_modes(
    p: ChiselParams,
    *,
    mesh: Any = None,
    h_mm: float | None = None,
    order: int = 2,
    n_axial: int = 4,
    measured: AreaProfile | None = None,
    budget: bool = True,
    cache_dir: Any = None,
    damping: DampingLawOptions | None = None,
) -> tuple[Comparison, AxialModes]:
    """:func:`compare_1d_3d` and the 3D axial modes it used (for renders).

    Parameters
    ----------
    p
        The chisel.
    mesh
        A :class:`~chisel.geometry.tetmesh.TetMesh` to use; default: ``geometry.mesh.mesh_solid``.
    h_mm
        Mesh size [mm] for ``mesh_solid`` (default: its ``DEFAULT_H_MM``).
    order, n_axial
        Element order of the 3D model and number of axial modes.
    measured
        A(z) sliced on a CAD solid (default: the drawing solid's B-rep,
        :func:`chisel.geometry.slicing.sliced_profile`, and then the result also carries the
        :mod:`chisel.studies.areas` measurement).
    budget
        Also run the error budget on the simpler solids.
    cache_dir
        Mesh cache directory (None: the mesher's default).
    damping
        The damping law (None: the paper's eq. 5.4).
    """
    from chisel.geometry.mesh import DEFAULT_H_MM, mesh_solid

    h_mm = DEFAULT_H_MM if h_mm is None and mesh is None else h_mm
    rod = chisel_rod(p, elements_per_section=PAPER_ELEMENTS)
    r1 = rod_modes(rod, n_axial)
    if mesh is None:
        mesh = mesh_solid(p, h_mm=h_mm, cache_dir=cache_dir)
    log.info("3D axial modes of the chisel")
    ax = find_axial_modes(mesh, Material.from_params(p), n_axial=n_axial, order=order,
                          estimates_hz=r1.frequencies_hz)
    profiles = ax.modes.axial_profiles(N_SLABS)
    macs = mac_matrix(rod_shapes_at(rod, r1.shapes, profiles.z),
                      profiles.values[:, list(ax.axial)])
    sliced = None
    if measured is None:
        from chisel.geometry.cad import chisel_solid
        from chisel.geometry.slicing import sliced_profile

        sliced = sliced_profile(chisel_solid(p, "drawing"), p.total_length_mm)
        measured = sliced.profile
    law = resolve_damping(damping or DampingLawOptions(), lambda: tuple(r1.omega[:2]))
    f3 = ax.axial_frequencies_hz
    areas = area_assumptions(p, f3, measured=measured)
    budget_rows = error_budget(p, f3, h_mm=h_mm or DEFAULT_H_MM, order=order,
                               cache_dir=cache_dir) if budget else ()
    comparison = Comparison(
        axial=axial_pairs(r1.frequencies_hz, areas.f1d_nominal_fine_hz, macs, ax),
        mac_matrix=macs, area_assumptions=areas,
        damping=modal_damping(law.coefficients, r1.frequencies_hz, ax), damping_law=law,
        mesh=mesh_info(ax, h_mm),
        error_budget=budget_rows,
        modes_below_cutoff=ax.count_below_cutoff, cutoff_hz=ax.cutoff_hz,
        area_measurement=None if sliced is None else _measurement(p, sliced, f3, budget_rows))
    return comparison, ax


def _measurement(p: ChiselParams, sliced: Any, f3: NDArray, rows: Sequence[Any]) -> Any:
    """:func:`chisel.studies.areas.measure_area_assumptions` with the budget's 3D effects."""
    from chisel.studies.areas import measure_area_assumptions

    effects = {r.solid: tuple(np.asarray(r.increment, float).tolist()) for r in rows
               if r.solid != "drawing"}
    return measure_area_assumptions(p, sliced, n_modes=len(f3), f3d_hz=f3,
                                    three_d_effects=effects)


def compare_1d_3d(p: ChiselParams, **options: Any) -> Comparison:
    """Compare the paper's rod with the 3D solid of chisel ``p`` (see module docstring).

    ``options`` are the keywords of :func:`compare_with_modes` (``mesh``, ``h_mm``, ``order``,
    ``n_axial``, ``measured``, ``budget``, ``cache_dir``); an unknown one raises ``TypeError``.

    Returns
    -------
    Comparison
    """
    return compare_with_modes(p, **options)[0]
