"""Cross-section areas along the axis: the exact A(z) of the parametric chisel.

The axis is z [m], with the clamp face at z = 0 and the impact face at z = L. The area is
piecewise linear in z: constant in the shank and ram sections, linear in the tip. A
:class:`AreaProfile` holds such a law (nominal, from :class:`.params.ChiselParams`, or
measured on the CAD solid) and integrates it exactly for element averages.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from chisel.geometry.features import hexagon_area_mm2
from chisel.geometry.params import ChiselParams, si
from numpy.typing import ArrayLike, NDArray

SECTION_NAMES = ("upper_shank", "lower_shank", "ram", "tip")  #: top (impact) to bottom (clamp)


@dataclass(frozen=True)
class Section:
    """One axial section of the chisel (SI)."""

    name: str
    z_bottom: float  #: lower end [m]
    z_top: float  #: upper end [m]
    area_bottom: float  #: area at z_bottom [m^2]
    area_top: float  #: area at z_top [m^2]

    @property
    def length(self) -> float:
        """Section length [m]."""
        return self.z_top - self.z_bottom


def chisel_sections(p: ChiselParams) -> tuple[Section, ...]:
    """The four sections, top (impact end) to bottom (clamp), with their nominal areas."""
    s = si(p)
    shank = math.pi * s.shank_diameter**2 / 4.0
    ram = hexagon_area_mm2(p.ram_across_flats_mm) * 1e-6
    z1 = s.tip_length
    z2 = z1 + s.ram_length
    z3 = z2 + s.lower_shank_length
    z4 = z3 + s.upper_shank_length
    upper = shank * (1.0 - s.channel_area_reduction)
    return (
        Section("upper_shank", z3, z4, upper, upper),
        Section("lower_shank", z2, z3, shank, shank),
        Section("ram", z1, z2, ram, ram),
        Section("tip", 0.0, z1, s.tip_end_area, ram),
    )


def gauge_z(p: ChiselParams, sections: Sequence[Section] | None = None) -> float:
    """Axial position of the strain gauges [m] (``gauge_ram_fraction`` down from the ram top).

    ``sections``: :func:`chisel_sections` of ``p`` if the caller has them already.
    """
    ram = next(s for s in sections or chisel_sections(p) if s.name == "ram")
    return ram.z_top - p.gauge_ram_fraction * ram.length


@dataclass(frozen=True)
class AreaProfile:
    """A piecewise-linear area law A(z), integrated exactly.

    Pieces are contiguous and ascending in z; the area may jump between pieces (section steps).
    """

    z: NDArray[np.float64]  #: piece ends [m], ascending, (n_pieces + 1,)
    area_lo: NDArray[np.float64]  #: area at the lower end of each piece [m^2], (n_pieces,)
    area_hi: NDArray[np.float64]  #: area at the upper end of each piece [m^2], (n_pieces,)

    def __post_init__(self) -> None:
        if np.any(np.diff(self.z) <= 0.0):
            raise ValueError("AreaProfile.z must be strictly ascending")
        if np.any(self.area_lo <= 0.0) or np.any(self.area_hi <= 0.0):
            raise ValueError("AreaProfile areas must be > 0 m^2")

    @classmethod
    def from_sections(cls, sections: Sequence[Section]) -> AreaProfile:
        """The profile of sections given in any order."""
        ordered = sorted(sections, key=lambda s: s.z_bottom)
        z = np.array([ordered[0].z_bottom] + [s.z_top for s in ordered])
        return cls(
            z, np.array([s.area_bottom for s in ordered]), np.array([s.area_top for s in ordered])
        )

    @classmethod
    def from_samples(
        cls, z: ArrayLike, area: ArrayLike, *, breaks: ArrayLike = ()
    ) -> AreaProfile:
        """Linear interpolation of sampled areas; a jump is allowed at each of ``breaks``.

        Samples on either side of a break are not joined, so a section step stays a step. The
        area on each side of a break is extrapolated from that side's nearest samples.
        """
        z, area = np.asarray(z, float), np.asarray(area, float)
        edges = np.concatenate([[z[0]], np.sort(np.asarray(breaks, float)), [z[-1]]])
        zs, lo, hi = [z[0]], [], []
        for a, b in itertools.pairwise(edges):
            inside = (z >= a) & (z <= b)
            zi, ai = z[inside], area[inside]
            nodes = np.concatenate([[a], zi[(zi > a) & (zi < b)], [b]])
            values = np.interp(nodes, zi, ai, left=np.nan, right=np.nan)
            values = _extrapolate_ends(nodes, values, zi, ai)
            zs.extend(nodes[1:])
            lo.extend(values[:-1])
            hi.extend(values[1:])
        return cls(np.array(zs), np.array(lo), np.array(hi))

    @property
    def length(self) -> float:
        """Axial extent [m]."""
        return float(self.z[-1] - self.z[0])

    def area(self, z: ArrayLike) -> NDArray[np.float64]:
        """A(z) [m^2]; at a jump the value of the piece above is returned."""
        z = np.asarray(z, float)
        k = np.clip(np.searchsorted(self.z, z, side="right") - 1, 0, len(self.area_lo) - 1)
        t = (z - self.z[k]) / (self.z[k + 1] - self.z[k])
        return self.area_lo[k] + t * (self.area_hi[k] - self.area_lo[k])

    def integrals(self, z0: float, z1: float) -> tuple[float, float]:
        """Exact (∫ A dz [m^3], ∫ dz / A [1/m]) over [z0, z1] within the profile."""
        total, inverse = self.element_integrals(np.array([z0, z1]))
        return float(total[0]), float(inverse[0])

    def element_integrals(
        self, edges: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Exact (∫ A dz [m^3], ∫ dz / A [1/m]) over each [edges[i], edges[i+1]], vectorised.

        ``edges`` ascending, within the profile. Each element is cut at the profile's piece
        ends inside it; on a cut [a, b] of piece k, A is linear from A(a) to A(b), so
        ∫A = (A(a) + A(b))(b − a)/2 and ∫1/A = (b − a) ln(A(b)/A(a)) / (A(b) − A(a)), or
        (b − a)/A(a) when A(a) ≈ A(b) (relative 1e-9).
        """
        edges = np.asarray(edges, float)
        inner = self.z[(self.z > edges[0]) & (self.z < edges[-1])]
        cuts = np.union1d(edges, inner)
        a, b = cuts[:-1], cuts[1:]
        k = np.minimum(np.searchsorted(self.z, 0.5 * (a + b), side="right") - 1,
                       len(self.area_lo) - 1)
        slope = (self.area_hi[k] - self.area_lo[k]) / (self.z[k + 1] - self.z[k])
        fa = self.area_lo[k] + slope * (a - self.z[k])
        fb = self.area_lo[k] + slope * (b - self.z[k])
        flat = np.abs(fa - fb) <= 1e-9 * np.maximum(np.abs(fa), np.abs(fb))
        with np.errstate(divide="ignore", invalid="ignore"):
            tapered = (b - a) * np.log(fb / fa) / (fb - fa)
        inverse = np.where(flat, (b - a) / fa, tapered)
        first = np.searchsorted(cuts, edges[:-1])  # the first cut of each element
        return (np.add.reduceat(0.5 * (fa + fb) * (b - a), first),
                np.add.reduceat(inverse, first))

    def element_means(
        self, edges: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(arithmetic, harmonic) mean areas [m^2] of each element between ``edges`` (ascending).

        The vectorised :meth:`mean_area` and :meth:`harmonic_mean_area`.
        """
        edges = np.asarray(edges, float)
        total, inverse = self.element_integrals(edges)
        lengths = np.diff(edges)
        return total / lengths, lengths / inverse

    def mean_area(self, z0: float, z1: float) -> float:
        """Arithmetic mean of A over [z0, z1] [m^2]: the element area that keeps its mass."""
        return self.integrals(z0, z1)[0] / (z1 - z0)

    def harmonic_mean_area(self, z0: float, z1: float) -> float:
        """Harmonic mean of A over [z0, z1] [m^2]: the element area that keeps its flexibility."""
        return (z1 - z0) / self.integrals(z0, z1)[1]

    def volume(self) -> float:
        """∫ A dz over the whole profile [m^3]."""
        return self.integrals(float(self.z[0]), float(self.z[-1]))[0]


def _extrapolate_ends(
    nodes: NDArray[np.float64], values: NDArray[np.float64], zi: NDArray, ai: NDArray
) -> NDArray[np.float64]:
    """Fill NaN ends of an interpolation by linear extrapolation from the nearest two samples."""
    out = values.copy()
    if len(zi) == 1:
        return np.where(np.isnan(out), ai[0], out)
    for end, (za, zb, aa, ab) in ((0, (zi[0], zi[1], ai[0], ai[1])),
                                  (-1, (zi[-2], zi[-1], ai[-2], ai[-1]))):
        if np.isnan(out[end]):
            out[end] = aa + (ab - aa) * (nodes[end] - za) / (zb - za)
    return out


def nominal_profile(p: ChiselParams) -> AreaProfile:
    """The dataclass's exact A(z) as an :class:`AreaProfile`."""
    return AreaProfile.from_sections(chisel_sections(p))


def area(p: ChiselParams, z: ArrayLike) -> NDArray[np.float64]:
    """Exact cross-section area A(z) [m^2] of the chisel at axial positions ``z`` [m]."""
    z = np.asarray(z, float)
    length = p.total_length_mm * 1e-3
    if np.any((z < 0.0) | (z > length * (1 + 1e-12))):
        raise ValueError(f"z must lie in [0, {length:.6g}] m (clamp to impact face), got {z}")
    return nominal_profile(p).area(z)


def volume_m3(p: ChiselParams) -> float:
    """Analytic volume ∫ A(z) dz of the chisel [m^3]."""
    return nominal_profile(p).volume()
