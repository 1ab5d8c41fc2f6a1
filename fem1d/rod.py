r"""The axial rod: discretisation and global mass and stiffness matrices (paper eq. 3.2).

Nodes are numbered as in the paper, from the free impact end (node 1, index 0) down to the
clamp; ``x`` is the distance from the impact face and the displacement u is positive along x
(toward the clamp), so the gauge strain is ε = (u_{g} − u_{g−1}) / l_{g−1}, the paper's
(u11 − u10)/l10 for the default 4/4/4/3 rod.

Element areas. A linear element with constant area cannot hold a tapered section exactly; we
give each element two areas from the exact A(z):

* mass: the arithmetic mean (1/l)∫A dz, so every element keeps its exact mass;
* stiffness: the harmonic mean l / ∫dz/A, so every element keeps its exact static flexibility
  (a tapered bar under an end load stretches by F∫dz/(EA)).

On constant sections both equal A; in the default tip they differ by 0.9, 2.1 and 9 %.

.. math::

    M^{(e)} = \frac{\rho \bar A_e l_e}{6}\begin{bmatrix}2&1\\1&2\end{bmatrix}
              + g_e\begin{bmatrix}1&-1\\-1&1\end{bmatrix},\qquad
    K^{(e)} = k_e\begin{bmatrix}1&-1\\-1&1\end{bmatrix},\qquad
    k_e = \Bigl(\frac{l_e}{E \tilde A_e} + \Delta c_e\Bigr)^{-1}

with the optional lateral-inertia coefficients g_e [kg] and series compliances Δc_e [m/N]
(both zero for the paper's rod; :mod:`chisel.fem1d.informed` sets them).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from chisel.geometry import SECTION_NAMES, AreaProfile, ChiselParams, chisel_sections, gauge_z, si
from chisel.geometry.sections import Section
from numpy.typing import NDArray

PAPER_ELEMENTS = (4, 4, 4, 3)  #: elements per section in the paper (upper, lower shank, ram, tip)
#: Element length of the converged rod [m]: its 4th axial frequency moves by < 1e-4 when the
#: elements are halved, far below the 1D–3D differences studied with it.
FINE_ELEMENT_LENGTH = 1e-3


@dataclass(frozen=True)
class Rod:
    """A discretised fixed–free (or free–free) rod, nodes top (impact) to bottom (clamp)."""

    x: NDArray[np.float64]  #: node distance from the impact face [m], ascending, (n_nodes,)
    mass_area: NDArray[np.float64]  #: element area for M [m^2], (n_elements,)
    stiffness_area: NDArray[np.float64]  #: element area for K [m^2], (n_elements,)
    youngs_modulus: float  #: E [Pa]
    density: float  #: rho [kg/m^3]
    gauge_node: int  #: index of the node at the gauge (paper: node 11, index 10)
    element_sections: tuple[str, ...]  #: section name of each element
    clamped: bool = True  #: bottom node fixed
    #: g_e of the lateral-inertia mass term g_e [[1, −1], [−1, 1]] [kg], (n_elements,); None: 0
    lateral_mass: NDArray[np.float64] | None = None
    #: Δc_e, compliance in series with each element [m/N], (n_elements,); None: 0
    series_compliance: NDArray[np.float64] | None = None

    @property
    def lengths(self) -> NDArray[np.float64]:
        """Element lengths [m], (n_elements,)."""
        return np.diff(self.x)

    @property
    def length(self) -> float:
        """Rod length [m]."""
        return float(self.x[-1] - self.x[0])

    @property
    def n_dofs(self) -> int:
        """Free degrees of freedom (one per node, less the clamp)."""
        return len(self.x) - int(self.clamped)

    def element_coefficients(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(m_e = ρ Ā_e l_e / 6 [kg], k_e [N/m]) of each element, (n_elements,) each."""
        lengths = self.lengths
        flexibility = lengths / (self.youngs_modulus * self.stiffness_area)
        if self.series_compliance is not None:
            flexibility = flexibility + self.series_compliance
        return self.density * self.mass_area * lengths / 6.0, 1.0 / flexibility

    def lateral_coefficients(self) -> NDArray[np.float64]:
        """g_e of each element [kg], (n_elements,) (zeros without lateral inertia)."""
        if self.lateral_mass is None:
            return np.zeros(len(self.mass_area))
        return self.lateral_mass

    def bands(self) -> tuple[NDArray[np.float64], ...]:
        """Diagonals of M and K on the free DOFs: (M main, M off, K main, K off).

        Main diagonals (n_dofs,), off-diagonals (n_dofs − 1,) [kg], [N/m]; node i collects
        2m_{i−1} + g_{i−1} + 2m_i + g_i and k_{i−1} + k_i of its elements, the pair (i, i+1)
        m_i − g_i and −k_i.
        """
        me, ke = self.element_coefficients()
        ge = self.lateral_coefficients()
        zero = np.zeros(1)
        m_main = np.concatenate([zero, 2.0 * me + ge]) + np.concatenate([2.0 * me + ge, zero])
        k_main = np.concatenate([zero, ke]) + np.concatenate([ke, zero])
        n = self.n_dofs
        return m_main[:n], (me - ge)[: n - 1], k_main[:n], -ke[: n - 1]

    def matrices(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Global (M, K) on the free DOFs [kg], [N/m], dense (n_dofs, n_dofs)."""
        m_main, m_off, k_main, k_off = self.bands()
        M = np.diag(m_main) + np.diag(m_off, 1) + np.diag(m_off, -1)
        K = np.diag(k_main) + np.diag(k_off, 1) + np.diag(k_off, -1)
        return M, K

    def gauge_strain(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """ε = (u_g − u_{g−1}) / l_{g−1} from nodal displacements u (n_dofs, ...) [-]."""
        g = self.gauge_node
        return (u[g] - u[g - 1]) / self.lengths[g - 1]


def _section_nodes(length: float, n: int, split: float | None) -> NDArray[np.float64]:
    """Node offsets in one section of ``n`` equal-ish elements; a node at ``split`` if given."""
    if split is None or split <= 0.0 or split >= length:
        return np.linspace(0.0, length, n + 1)
    if n < 2:
        raise ValueError("the section holding the gauge needs at least 2 elements")
    above = int(np.clip(round(n * split / length), 1, n - 1))
    return np.concatenate(
        [np.linspace(0.0, split, above + 1), np.linspace(split, length, n - above + 1)[1:]]
    )


def rod_from_profile(
    profile: AreaProfile,
    *,
    section_bounds: Sequence[float],
    elements_per_section: Sequence[int],
    gauge: float | None,
    youngs_modulus: float,
    density: float,
    section_names: Sequence[str] | None = None,
    clamped: bool = True,
) -> Rod:
    """Discretise a rod with area law ``profile``.

    Parameters
    ----------
    profile
        A(z), with z = 0 at the clamp.
    section_bounds
        z of the section ends [m], top to bottom (n_sections + 1 values, descending).
    elements_per_section
        Elements in each section, top to bottom; each section's elements are equal, except that
        the section holding the gauge is split at it so the gauge is a node.
    gauge
        z of the gauge [m], or None for no gauge node (the middle node stands in).
    youngs_modulus, density
        E [Pa], rho [kg/m^3].
    """
    bounds = np.asarray(section_bounds, float)
    counts = list(elements_per_section)
    if len(counts) != len(bounds) - 1 or min(counts) < 1:
        raise ValueError(
            f"elements_per_section must hold {len(bounds) - 1} integers >= 1, got {counts}"
        )
    names = list(section_names or [f"section{i + 1}" for i in range(len(counts))])
    top = bounds[0]
    xs, owners = [np.zeros(1)], []
    for i, n in enumerate(counts):
        x0, length = top - bounds[i], bounds[i] - bounds[i + 1]
        split = None if gauge is None else top - gauge - x0
        nodes = x0 + _section_nodes(length, n, split)
        xs.append(nodes[1:])
        owners += [names[i]] * n
    x = np.concatenate(xs)
    mass, stiff = (m[::-1] for m in profile.element_means((top - x)[::-1]))
    g = len(x) // 2 if gauge is None else int(np.argmin(np.abs(x - (top - gauge))))
    if not 0 < g < len(x) - 1 or (gauge is not None and not np.isclose(x[g], top - gauge)):
        raise ValueError(f"gauge z = {gauge} m must lie strictly inside the rod")
    return Rod(x, mass, stiff, youngs_modulus, density, g, tuple(owners), clamped)


def chisel_rod(
    p: ChiselParams,
    *,
    elements_per_section: Sequence[int] = PAPER_ELEMENTS,
    profile: AreaProfile | None = None,
    clamped: bool = True,
) -> Rod:
    """The chisel as a rod (paper: 4/4/4/3 elements), areas from ``profile`` (default: A(z))."""
    return _sections_rod(p, chisel_sections(p), elements_per_section, profile, clamped)


def _sections_rod(p: ChiselParams, sections: Sequence[Section], counts: Sequence[int],
                  profile: AreaProfile | None, clamped: bool) -> Rod:
    """:func:`chisel_rod` given the chisel's :func:`chisel_sections` (computed once)."""
    s = si(p)
    return rod_from_profile(
        profile or AreaProfile.from_sections(sections),
        section_bounds=[sections[0].z_top] + [sec.z_bottom for sec in sections],
        elements_per_section=counts,
        gauge=gauge_z(p, sections),
        youngs_modulus=s.youngs_modulus,
        density=s.density,
        section_names=SECTION_NAMES,
        clamped=clamped,
    )


def elements_for(lengths: Sequence[float], element_length: float, *,
                 minimum: int = 1) -> tuple[int, ...]:
    """Elements per section so that none is longer than ``element_length``: ⌈L/l⌉ (≥ ``minimum``).

    ``lengths`` and ``element_length`` in the same unit.
    """
    if not element_length > 0:
        raise ValueError(f"element_length must be > 0, got {element_length}")
    return tuple(max(minimum, math.ceil(L / element_length - 1e-9)) for L in lengths)


def converged_rod(
    p: ChiselParams,
    *,
    profile: AreaProfile | None = None,
    element_length: float = FINE_ELEMENT_LENGTH,
) -> Rod:
    """The chisel rod with elements of at most ``element_length`` [m] (default ~1 mm).

    Its discretisation error drops out of any 1D–3D difference; the counts follow the
    chisel's own section lengths (``--set ram_length_mm=300`` gets as fine a rod).
    """
    sections = chisel_sections(p)
    counts = elements_for([s.length for s in sections], element_length)
    return _sections_rod(p, sections, counts, profile, True)


def uniform_rod(
    *, length: float, area: float, youngs_modulus: float, density: float, n_elements: int
) -> Rod:
    """A uniform fixed–free rod of ``n_elements`` equal elements (verification)."""
    profile = AreaProfile(np.array([0.0, length]), np.array([area]), np.array([area]))
    return rod_from_profile(
        profile,
        section_bounds=[length, 0.0],
        elements_per_section=[n_elements],
        gauge=None,
        youngs_modulus=youngs_modulus,
        density=density,
    )
