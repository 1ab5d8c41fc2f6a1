r"""The informed rod: the sliced rod plus what the 3D solid adds, as local static quantities.

Two corrections, both from the solid's own geometry and elasticity, none fitted to its modes:

* **lateral inertia** (Rayleigh–Love): a section in uniaxial stress contracts radially by
  −ν ε r, whose kinetic energy is

  .. math::

      T_\text{lat} = \tfrac12 \int \rho\,\nu^2 J(z)\,\bigl(\partial_z \dot u\bigr)^2 dz,
      \qquad J = I_{xx} + I_{yy}\ \text{about the section's centroid},

  on a linear element (∂_z u constant) the consistent mass term
  g_e [[1, −1], [−1, 1]], g_e = ρν²J_e/l_e, J_e the element mean of J(z). On a uniform rod it
  gives ω² = c₀²k² / (1 + ν²k²J/A) (:func:`chisel.fem1d.rayleigh_love_hz`), the first term of
  the Pochhammer–Chree branch, c/c₀ = 1 − ν²π²(r/Λ)² + O((r/Λ)⁴) (Rayleigh, The Theory of
  Sound, vol. 1, §157; Graff, Wave Motion in Elastic Solids, ch. 8).
* **series compliance** Δc(z) (:class:`SeriesCompliance`): the extra flexibility of the solid
  against the rod under a static axial force N, cumulative from the bottom of a region
  (a junction, a taper, the clamp): Δc(z) = (ū(z) − u₁(z))/N, ū the solid's section-mean
  axial displacement, u₁ = N∫dz/(EA) the rod's (:mod:`chisel.fem3d.junction`). Each element
  gets the increment of Δc over its length in series with its own flexibility,

  .. math::

      k_e = \Bigl(\frac{l_e}{E\tilde A_e} + \Delta c(z_{e,\text{top}})
            - \Delta c(z_{e,\text{bottom}})\Bigr)^{-1},

  which keeps M and K tridiagonal and needs no extra DOF, and gives the rod the solid's static
  mean displacement at every node, which (Betti) is what the solid's response to axial loads
  spread over its sections, such as the rod's inertia, depends on. A negative increment (a
  clamp that stops the Poisson contraction) is accepted as long as the element's total
  flexibility stays positive.

With ν = 0 and no compliances the informed rod is the sliced rod.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from chisel.fem1d.rod import Rod
from chisel.geometry.sections import AreaProfile
from numpy.typing import NDArray


@dataclass(frozen=True, kw_only=True)
class SeriesCompliance:
    """Extra flexibility of one region of the solid against the rod, cumulative in z."""

    name: str  #: what the region is (``junction@0.1735``, ``clamp``, ...)
    z: NDArray[np.float64]  #: heights from the clamp face [m], ascending, (n,)
    cumulative: NDArray[np.float64]  #: Δc(z) [m/N], 0 at z[0], (n,)

    def __post_init__(self) -> None:
        if self.z.shape != self.cumulative.shape or self.z.ndim != 1 or len(self.z) < 2:
            raise ValueError(f"{self.name}: z and cumulative must be 1D of one length >= 2")
        if np.any(np.diff(self.z) <= 0.0):
            raise ValueError(f"{self.name}: z must be strictly ascending")

    @property
    def total(self) -> float:
        """C, the region's extra compliance [m/N] (Δc at its top)."""
        return float(self.cumulative[-1] - self.cumulative[0])

    def at(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """Δc(z) [m/N]: linear between the samples, 0 below the region, C above it."""
        return np.interp(z, self.z, self.cumulative - self.cumulative[0])


def node_heights(rod: Rod) -> NDArray[np.float64]:
    """z of the rod's nodes from the clamp face [m], (n_nodes,) (descending: node 1 on top)."""
    return rod.x[-1] - rod.x


def element_compliances(rod: Rod, corrections: Sequence[SeriesCompliance]
                        ) -> NDArray[np.float64]:
    """Σ over ``corrections`` of Δc(z_top) − Δc(z_bottom) for each element [m/N],
    (n_elements,)."""
    z = node_heights(rod)
    out = np.zeros(len(rod.lengths))
    for c in corrections:
        values = c.at(z)
        out += values[:-1] - values[1:]
    return out


def lateral_masses(rod: Rod, polar_moment: AreaProfile, poisson_ratio: float
                   ) -> NDArray[np.float64]:
    """g_e = ρν²J_e/l_e [kg], J_e the mean of J(z) over each element, (n_elements,)."""
    z = node_heights(rod)[::-1]  # ascending
    mean_j = polar_moment.element_means(z)[0][::-1]
    return rod.density * poisson_ratio**2 * mean_j / rod.lengths


def informed_rod(rod: Rod, *, polar_moment: AreaProfile | None, poisson_ratio: float,
                 corrections: Sequence[SeriesCompliance] = ()) -> Rod:
    """``rod`` (areas sliced on the solid) with lateral inertia and series compliances.

    Parameters
    ----------
    rod : the sliced rod (:func:`chisel.fem1d.sliced.sliced_rod`), clamp at z = 0
    polar_moment : J(z) [m^4] sliced on the same solid; None: no lateral inertia
    poisson_ratio : ν [-]
    corrections : the regions' extra compliances (any number; they add)

    Returns
    -------
    Rod
        With ``lateral_mass`` g_e and ``series_compliance`` Δc_e set.

    Raises
    ------
    ValueError
        If an element's flexibility l_e/(EÃ_e) + Δc_e is not positive (K would not be).
    """
    compliance = element_compliances(rod, corrections)
    flexibility = rod.lengths / (rod.youngs_modulus * rod.stiffness_area) + compliance
    if np.any(flexibility <= 0.0):
        bad = int(np.argmin(flexibility))
        raise ValueError(f"element {bad} (z = {node_heights(rod)[bad]:.6g} m): flexibility "
                         f"{flexibility[bad]:.3g} m/N <= 0 after the series compliances")
    lateral = (None if polar_moment is None or poisson_ratio == 0.0
               else lateral_masses(rod, polar_moment, poisson_ratio))
    return replace(rod, lateral_mass=lateral,
                   series_compliance=compliance if len(corrections) else None)
