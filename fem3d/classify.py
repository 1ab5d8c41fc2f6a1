r"""Which 3D modes are axial, bending, torsional or mixed: energy-based classification.

``classify_modes(modes: Modes3D) -> ModeClasses`` gives, per mode, the kinetic-energy
fractions in x, y, z (e_c = φ_cᵀ M φ_c / φᵀ M φ, summing to 1), the fraction e_θ in the
circumferential direction about the solid's mass axis (∫ρ(u·e_θ)² / ∫ρ|u|², by quadrature),
the effective modal mass fraction per direction Γ_d²/(r_dᵀ M r_d) with Γ_d = φᵀ M r_d, a
kind, and the nearly degenerate bending pairs (compare those as subspaces, not as vectors).

Kinds, with e_z the axial and e_θ the circumferential kinetic-energy fraction:

* ``axial`` if e_z >= :data:`AXIAL_MIN`;
* ``torsional`` if e_z < :data:`LATERAL_MAX_AXIAL` and e_θ >= :data:`TORSIONAL_MIN` · (1 − e_z);
* ``bending`` if e_z < :data:`LATERAL_MAX_AXIAL` otherwise;
* ``mixed`` in between.

The axial energy fraction decides, not a MAC of the axial profile (torsional modes can have
axial profiles close to axial ones while carrying almost no axial energy). The search for the
first N axial modes, with its completeness check, is :mod:`chisel.fem3d.axial`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from chisel.fem3d.modal import Modes3D, quadrature_operator
from chisel.geometry.symmetry import AXIS
from numpy.typing import NDArray

#: Axial modes of a slender rod carry > 0.95 of their kinetic energy axially (the rest is the
#: Poisson breathing); bending and torsional modes carry < 0.05. 0.8 leaves room for coupling.
AXIAL_MIN = 0.8
#: Below this axial fraction a mode is lateral (bending or torsional); see AXIAL_MIN.
LATERAL_MAX_AXIAL = 0.2
#: Torsional modes move sections circumferentially (share of lateral energy ~1); bending moves
#: them along one direction, half radial and half circumferential on average (share ~0.5).
TORSIONAL_MIN = 0.8
#: Two bending modes closer than this relative gap are a degenerate pair (hexagon: the mesh
#: splits a continuum double root by ~1e-4; the flat tip splits it by more).
DEGENERATE_REL = 5e-3
KINDS = ("axial", "bending", "torsional", "mixed")
#: quadrature points per block of the circumferential sums (34 modes: 9 MB a component)
CHUNK_POINTS = 32768


@dataclass(frozen=True)
class ModeClasses:
    """Energy-based classification of the modes of one :class:`Modes3D`."""

    kinds: tuple[str, ...]  #: one of :data:`KINDS` per mode
    energy_fractions: NDArray[np.float64]  #: kinetic energy share in x, y, z [-], (n, 3)
    circumferential_fraction: NDArray[np.float64]  #: share along e_θ about the axis [-], (n,)
    effective_mass_fractions: NDArray[np.float64]  #: Γ_d² / m per direction x, y, z [-], (n, 3)
    degenerate_pairs: tuple[tuple[int, int], ...]  #: nearly equal bending frequencies

    @property
    def axial_energy_fraction(self) -> NDArray[np.float64]:
        """e_z, the kinetic-energy share of u_z [-], (n,)."""
        return self.energy_fractions[:, 2]


def _component_fractions(modes: Modes3D) -> NDArray[np.float64]:
    """φ_cᵀ M φ_c for c = x, y, z (M couples no components), (n, 3)."""
    M, X = modes.assembly.mass, modes.shapes[modes.assembly.free_dofs]
    out = np.empty((modes.n_modes, 3))
    for c in range(3):
        Xc = X * _free_component(modes, c)[:, None]
        out[:, c] = np.einsum("ij,ij->j", Xc, M @ Xc)
    return out / out.sum(axis=1, keepdims=True)


def _free_component(modes: Modes3D, c: int) -> NDArray[np.float64]:
    """1 on the free dofs of component ``c``, 0 elsewhere, (n_dofs,)."""
    indicator = np.zeros(modes.assembly.n_total_dofs)
    indicator[modes.basis.split_indices()[c]] = 1.0
    return indicator[modes.assembly.free_dofs]


def _circumferential_fractions(modes: Modes3D) -> NDArray[np.float64]:
    """∫ρ(u·e_θ)² / ∫ρ|u|² about the mass axis, by the mass basis's quadrature, (n,).

    The quadrature points are taken ``CHUNK_POINTS`` at a time: the sums need no array of every
    mode at every point.
    """
    basis = modes.assembly.mass_basis
    x, y = (c.ravel() for c in np.asarray(basis.global_coordinates())[:2])
    w = basis.dx.ravel()
    dx, dy = (c - _axis_coordinate(c, w, plane, modes.assembly.mirror_planes)
              for c, plane in ((x, "x"), (y, "y")))
    r = np.maximum(np.hypot(dx, dy), 1e-12)
    ops = [quadrature_operator(modes.assembly, c) for c in range(3)]
    tangential, total = np.zeros(modes.n_modes), np.zeros(modes.n_modes)
    for start in range(0, len(w), CHUNK_POINTS):
        rows = slice(start, start + CHUNK_POINTS)
        ux, uy, uz = (op[rows] @ modes.shapes for op in ops)
        wc = w[rows]
        tangential += wc @ ((-dy[rows] / r[rows])[:, None] * ux
                            + (dx[rows] / r[rows])[:, None] * uy) ** 2
        total += wc @ (ux**2 + uy**2 + uz**2)
    return tangential / total


def _axis_coordinate(c: NDArray[np.float64], w: NDArray[np.float64], plane: str,
                     planes: tuple[str, ...]) -> float:
    """The mass axis's coordinate ``c`` (x or y, the normal of ``plane``) from points ``c``
    with weights ``w``: 0 on a reduced solid's mirror plane (the whole solid's axis lies in it)."""
    return 0.0 if plane in planes else float((c * w).sum() / w.sum())


def _effective_mass_fractions(modes: Modes3D) -> NDArray[np.float64]:
    """Γ_d² / (r_dᵀ M r_d) with Γ_d = φᵀ M r_d, r_d the unit translation along d of the free
    dofs (M = M_II; its sum over all modes is 1), (n, 3). On a reduced solid the modes are
    the whole solid's symmetric ones, whose Γ along a mirror plane's normal is 0."""
    M, X = modes.assembly.mass, modes.shapes[modes.assembly.free_dofs]
    out = np.zeros((modes.n_modes, 3))
    normals = {AXIS[plane] for plane in modes.assembly.mirror_planes}
    for c in set(range(3)) - normals:
        r = _free_component(modes, c)
        Mr = M @ r
        out[:, c] = (X.T @ Mr) ** 2 / (r @ Mr)
    return out


def _kind(e_z: float, e_theta: float) -> str:
    if e_z >= AXIAL_MIN:
        return "axial"
    if e_z >= LATERAL_MAX_AXIAL:
        return "mixed"
    return "torsional" if e_theta >= TORSIONAL_MIN * (1.0 - e_z) else "bending"


def classify_modes(modes: Modes3D) -> ModeClasses:
    """Classify every mode of ``modes`` (see module docstring)."""
    fractions = _component_fractions(modes)
    theta = _circumferential_fractions(modes)
    kinds = tuple(_kind(e, t) for e, t in zip(fractions[:, 2], theta, strict=True))
    f = modes.frequencies_hz
    pairs = tuple(
        (i, i + 1) for i in range(len(f) - 1)
        if kinds[i] == kinds[i + 1] == "bending" and f[i + 1] - f[i] <= DEGENERATE_REL * f[i]
    )
    return ModeClasses(kinds=kinds, energy_fractions=fractions, circumferential_fraction=theta,
                       effective_mass_fractions=_effective_mass_fractions(modes),
                       degenerate_pairs=pairs)
