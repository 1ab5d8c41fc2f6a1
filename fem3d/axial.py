r"""The first N axial modes of a 3D model, with every mode below them proved found.

``find_axial_modes(mesh, material, *, n_axial=4, ...) -> AxialModes`` computes every mode
below a cutoff above the n-th axial mode and proves the set complete by Sylvester's law of
inertia: the LDLᵀ of K − σ_cut M has exactly as many negative pivots as there are eigenvalues
below σ_cut = (2π f_cut)². The modes are classified (:func:`chisel.fem3d.classify.classify_modes`)
and the axial ones picked with their neighbours; if fewer than N axial modes lie below the
cutoff it is raised by 1.3× and the search repeated.

An axial mode close to a bending mode can couple with it (veering): two adjacent ``mixed``
modes then share the axial energy. Adjacent mixed modes within :data:`COUPLED_REL` in
frequency whose e_z add up to at least :data:`~chisel.fem3d.classify.AXIAL_MIN` form one axial
*group*; its frequency is the energy-weighted

.. math::

    \omega_\text{group} = \sqrt{\sum_i e_i \omega_i^2 / \sum_i e_i}

(the uncoupled axial ω² of a two-mode coupling) and its representative, for shapes, the
member with the largest e_z.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from chisel.fem3d.classify import AXIAL_MIN, ModeClasses, classify_modes
from chisel.fem3d.factor import single_threaded_blas
from chisel.fem3d.forms import Material
from chisel.fem3d.modal import (
    Assembly,
    ModalSolveError,
    Modes3D,
    assemble,
    modes_below_cutoff,
)
from numpy.typing import NDArray

log = logging.getLogger(__name__)

#: Largest relative frequency spread of mixed modes grouped as one coupled axial mode.
COUPLED_REL = 0.03


@dataclass(frozen=True, kw_only=True)
class AxialModes:
    """Every mode below ``cutoff_hz`` (verified complete), classified, and the axial ones."""

    modes: Modes3D  #: all computed modes, ascending
    classes: ModeClasses  #: their classification
    axial: tuple[int, ...]  #: index (into ``modes``) representing each of the n axial modes
    groups: tuple[tuple[int, ...], ...]  #: the modes sharing each axial mode (usually one)
    neighbours: tuple[tuple[int | None, int | None], ...]  #: nearest mode below / above each
    cutoff_hz: float  #: frequency below which the inertia count was checked [Hz]
    count_below_cutoff: int  #: eigenvalues below the cutoff by the inertia (rigid ones too)
    info: dict[str, Any] = field(default_factory=dict)  #: wall times [s] and rounds

    @property
    def axial_frequencies_hz(self) -> NDArray[np.float64]:
        """The first n axial frequencies [Hz], (n_axial,): √(Σ e_i ω_i² / Σ e_i) per group."""
        e, w2 = self.classes.axial_energy_fraction, self.modes.eigenvalues
        omega = [math.sqrt((e[list(g)] @ w2[list(g)]) / e[list(g)].sum()) for g in self.groups]
        return np.array(omega) / (2.0 * math.pi)

    def to_rows(self) -> list[dict[str, Any]]:
        """One JSON-ready row per computed mode."""
        c = self.classes
        return [
            {"mode": k + 1, "f_hz": float(f), "kind": c.kinds[k],
             "axial_index": next((i + 1 for i, g in enumerate(self.groups) if k in g), None),
             "axial_energy_fraction": float(c.energy_fractions[k, 2]),
             "energy_fractions": c.energy_fractions[k].tolist(),
             "circumferential_fraction": float(c.circumferential_fraction[k]),
             "effective_mass_fractions": c.effective_mass_fractions[k].tolist(),
             "residual": float(self.modes.residuals[k])}
            for k, f in enumerate(self.modes.frequencies_hz)
        ]


def quarter_wave_estimates_hz(assembly: Assembly, n: int) -> NDArray[np.float64]:
    """Axial frequencies of a uniform rod as long as the mesh: (2k−1)c/4L clamped, kc/2L free."""
    z = assembly.mesh.p[2]
    length, c = float(z.max() - z.min()), assembly.material.bar_wave_speed
    k = np.arange(1, n + 1)
    return (2 * k - 1) * c / (4 * length) if assembly.clamped else k * c / (2 * length)


def axial_groups(classes: ModeClasses, frequencies_hz: NDArray) -> list[tuple[int, ...]]:
    """Axial modes, and runs of adjacent coupled mixed modes, as groups (see module docstring)."""
    groups: list[tuple[int, ...]] = []
    run: list[int] = []
    e = classes.axial_energy_fraction
    for k, kind in enumerate([*classes.kinds, "end"]):
        if kind == "mixed" and (not run or frequencies_hz[k] <= (1 + COUPLED_REL)
                                * frequencies_hz[run[0]]):
            run.append(k)
            continue
        if run and e[run].sum() >= AXIAL_MIN:
            groups.append(tuple(run))
        run = [k] if kind == "mixed" else []
        if kind == "axial":
            groups.append((k,))
    return sorted(groups)


def _neighbours(n: int, groups: list[tuple[int, ...]]) -> tuple[tuple[Any, Any], ...]:
    """The nearest mode below and above each group (None at the ends of the spectrum)."""
    return tuple((g[0] - 1 if g[0] > 0 else None, g[-1] + 1 if g[-1] + 1 < n else None)
                 for g in groups)


def find_axial_modes(
    mesh: Any,
    material: Material,
    *,
    n_axial: int = 4,
    order: int = 2,
    clamp: str | None = "clamp",
    estimates_hz: Any = None,
    margin: float = 1.12,
    min_cutoff_hz: float = 0.0,
    factorization: str = "pardiso",
    max_rounds: int = 4,
) -> AxialModes:
    """The first ``n_axial`` axial modes of ``mesh``, with every mode below them.

    Parameters
    ----------
    mesh
        :class:`~chisel.geometry.tetmesh.TetMesh` [mm] (or skfem ``MeshTet`` [m]) with a clamp tag.
    material, order, clamp, factorization
        As for :func:`chisel.fem3d.modal.solve_modes`.
    n_axial
        Axial modes wanted.
    estimates_hz
        Rough axial frequencies [Hz] (e.g. the 1D model's), at least ``n_axial``; default: a
        uniform rod as long as the mesh. Only the cutoff (``margin`` × the n-th) depends on it.
    margin
        The first cutoff over the n-th estimate; raised by 1.3× per round if too few axial
        modes are found below it.
    min_cutoff_hz
        The first cutoff is at least this [Hz] (every mode below it is wanted too, e.g. for a
        modal sum).

    Returns
    -------
    AxialModes

    Raises
    ------
    ModalSolveError
        If the computed modes below the cutoff are fewer than the inertia count (a missed
        mode), or ``max_rounds`` cutoffs hold fewer than ``n_axial`` axial modes.
    """
    if not isinstance(n_axial, int) or n_axial < 1:
        raise ValueError(f"n_axial must be an integer >= 1, got {n_axial!r}")
    assembly = assemble(mesh, material, order=order, clamp=clamp)
    if estimates_hz is None:
        estimates_hz = quarter_wave_estimates_hz(assembly, n_axial)
    estimates = np.asarray(estimates_hz, float)
    if estimates.size < n_axial or np.any(estimates <= 0):
        raise ValueError(f"estimates_hz must hold {n_axial} frequencies > 0 Hz, got {estimates}")
    if not min_cutoff_hz >= 0.0:
        raise ValueError(f"min_cutoff_hz must be >= 0 Hz, got {min_cutoff_hz}")
    cutoff = max(margin * float(estimates[n_axial - 1]), min_cutoff_hz)
    info = {"assembly_s": assembly.seconds, "count_s": 0.0, "solve_s": 0.0, "classify_s": 0.0}
    for rounds in range(1, max_rounds + 1):
        found = _below_cutoff(assembly, cutoff, factorization, info)
        info["rounds"] = rounds
        f = found.modes.frequencies_hz
        groups = axial_groups(found.classes, f)
        if len(groups) >= n_axial and f[groups[n_axial - 1][-1]] < cutoff:
            groups = groups[:n_axial]
            e = found.classes.axial_energy_fraction
            return AxialModes(modes=found.modes, classes=found.classes,
                              axial=tuple(max(g, key=lambda k: e[k]) for g in groups),
                              groups=tuple(groups),
                              neighbours=_neighbours(found.modes.n_modes, groups),
                              cutoff_hz=found.cutoff_hz,
                              count_below_cutoff=found.count_below_cutoff, info=info)
        cutoff = 1.3 * found.cutoff_hz
    raise ModalSolveError(f"only {len(groups)} axial modes below {found.cutoff_hz:.0f} Hz "
                          f"after {max_rounds} rounds; kinds: {found.classes.kinds}")


@dataclass(frozen=True, kw_only=True)
class _Spectrum:
    """Every mode below a cutoff, checked complete, and their classification."""

    modes: Modes3D  #: the computed modes, ascending
    classes: ModeClasses  #: their classification
    cutoff_hz: float  #: the (possibly nudged) cutoff [Hz]
    count_below_cutoff: int  #: eigenvalues below it by the inertia count


def _below_cutoff(assembly: Assembly, cutoff_hz: float, factorization: str,
                  info: dict[str, Any]) -> _Spectrum:
    """Every mode below ``cutoff_hz`` (+2 above), checked against the inertia count, classified.

    ``info`` accumulates the wall times. OpenBLAS runs on one thread throughout: its threads
    would only contend with MKL's (PARDISO's, which spin on after each call) over vector work.
    """
    start = time.perf_counter()
    with single_threaded_blas():
        modes, cutoff_hz, count = modes_below_cutoff(assembly, cutoff_hz, extra=2,
                                                     factorization=factorization)
        solved = time.perf_counter()
        classes = classify_modes(modes)
    counted = modes.info["count_s"]
    info.update({**modes.info, "count_s": info["count_s"] + counted,
                 "solve_s": info["solve_s"] + solved - start - counted,
                 "classify_s": info["classify_s"] + time.perf_counter() - solved})
    return _Spectrum(modes=modes, classes=classes, cutoff_hz=cutoff_hz,
                     count_below_cutoff=count)
