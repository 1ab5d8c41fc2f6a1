"""Every computed 3D mode as vertex shapes on the chisel mesh: what the exchange files hold.

A :class:`ModeSet` is the input of the ParaView collection
(:mod:`chisel.studies.report.paraview`), the
UFF dataset 55 (:mod:`chisel.damping.uff`) and the report's mode viewer
(:mod:`chisel.studies.report.viewer`). Shapes are the solver's mass-normalised ones (φᵀMφ = 1, M in
kg), evaluated at the mesh vertices, in metres per unit modal coordinate [m·kg^½]. The damping
ratio of each mode comes from a Rayleigh law, ξ = α/(2ω) + βω/2 (default: the paper's measured
law, ``PAPER["measured"]``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from chisel.damping import RayleighCoefficients
from chisel.geometry.tetmesh import TetMesh
from numpy.typing import NDArray

if TYPE_CHECKING:
    from chisel.fem3d.axial import AxialModes

NORMALISATION = "mass-normalised: phi^T M phi = 1 with M in kg; u [m] per unit modal coordinate"


@dataclass(frozen=True, kw_only=True)
class ModeSet:
    """All modes of one 3D solve (ascending), with what the files say about each."""

    mesh: TetMesh  #: the chisel mesh [mm]
    frequencies_hz: NDArray[np.float64]  #: natural frequencies [Hz], (n,)
    kinds: tuple[str, ...]  #: "axial", "bending", "torsional", "mixed", (n,)
    axial_energy_fractions: NDArray[np.float64]  #: e_z, kinetic energy share of u_z [-], (n,)
    damping_ratios: NDArray[np.float64]  #: ξ of the damping law [-], (n,)
    shapes_m: NDArray[np.float64]  #: vertex displacements [m], (n, n_points, 3)
    damping_law: str  #: the law the ratios come from, in words

    def __post_init__(self) -> None:
        n = len(self.frequencies_hz)
        shapes = np.asarray(self.shapes_m, float)
        if shapes.shape != (n, self.mesh.n_points, 3):
            raise ValueError(f"shapes_m must have shape ({n}, {self.mesh.n_points}, 3), got "
                             f"{shapes.shape}")
        for name in ("kinds", "axial_energy_fractions", "damping_ratios"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"{name} must hold {n} values, got {len(getattr(self, name))}")
        object.__setattr__(self, "shapes_m", shapes)

    @property
    def n_modes(self) -> int:
        """Number of modes."""
        return len(self.frequencies_hz)

    @property
    def numbers(self) -> tuple[int, ...]:
        """Mode numbers, 1-based in ascending frequency (as ``chisel modes --json``)."""
        return tuple(range(1, self.n_modes + 1))


def paper_damping() -> tuple[RayleighCoefficients, str]:
    """The paper's measured Rayleigh law and its description."""
    from chisel.studies.damping_law import paper_law

    law = paper_law().coefficients
    return law, f"Rayleigh, alpha = {law.alpha:g} 1/s, beta = {law.beta:g} s (paper, measured)"


def mode_set(mesh: TetMesh, axial: AxialModes,
             damping: tuple[RayleighCoefficients, str] | None = None) -> ModeSet:
    """Every mode of ``axial`` (a :class:`chisel.fem3d.axial.AxialModes` solved on ``mesh``)
    with damping ratios from ``damping`` = (law, description), default :func:`paper_damping`."""
    law, text = paper_damping() if damping is None else damping
    modes, classes = axial.modes, axial.classes
    f = np.asarray(modes.frequencies_hz, float)
    return ModeSet(mesh=mesh, frequencies_hz=f, kinds=tuple(classes.kinds),
                   axial_energy_fractions=np.asarray(classes.axial_energy_fraction, float),
                   damping_ratios=law.damping_ratios(2.0 * math.pi * f),
                   shapes_m=np.stack([modes.vertex_displacements(k) for k in range(len(f))]),
                   damping_law=text)


def write_modes_uff(modes: ModeSet, path: str | Path) -> Path:
    """Every mode as UFF datasets 164 + 2411 (vertices [m], ids from 1) + 55 (written atomically).

    Each mode's ``id4`` line states its number, kind and axial energy fraction; ``id2`` the
    damping law and ``id3`` the normalisation (unit modal mass).
    """
    from chisel.damping.uff import write_modes_55
    from chisel.geometry.params import MM
    from chisel.studies.report.output import atomic_path

    texts = tuple(f"mode {n}: {kind}, axial energy fraction {e:.4f}" for n, kind, e in
                  zip(modes.numbers, modes.kinds, modes.axial_energy_fractions, strict=True))
    with atomic_path(path) as tmp:
        write_modes_55(tmp, node_ids=np.arange(1, modes.mesh.n_points + 1),
                       coordinates_m=modes.mesh.points_mm * MM,
                       frequencies_hz=modes.frequencies_hz, damping_ratios=modes.damping_ratios,
                       shapes=modes.shapes_m, descriptions=texts,
                       header=("chisel 3D modes", modes.damping_law, NORMALISATION))
    return Path(path)
