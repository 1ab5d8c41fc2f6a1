"""Where the rod needs the solid's help: the regions around every change of section.

On a :class:`~chisel.geometry.slicing.SlicedProfile` a *feature* is a section whose area
varies (a taper, a fillet, a groove end, a blade), a jump of A(z) (a shoulder, a flat groove
end), and the clamp face z = 0. Around a feature the stress is not uniform over the section;
it becomes uniform again within about a diameter of the feature (the slowest decaying
end-mode of a cylinder falls as exp(−2.7 z / r)). A :class:`Region` is a feature extended by
:data:`MARGIN_DIAMETERS` equivalent diameters d = 2√(A/π) into the prismatic sections on each
side (at most to the solid's ends); regions that overlap are merged, so each region's ends are
sections of prismatic parts (or the clamp face, or the free end) and the regions are
independent static problems (:mod:`chisel.fem3d.junction`).

A region is *round* when every section in it is a disk (J = A²/2π,
:func:`chisel.geometry.meridian.is_round`) centred on the axis (centroid within
:data:`CENTRE_REL` × √A of it): it is then solved axisymmetrically on its meridian.
Its :func:`fingerprint` (a :class:`RegionSignature`) identifies its cached compliance: its A(z)
and J(z) relative to its bottom, the rest of its sections' second moments and their centroids
(I_xx − I_yy, I_xy, x̄, ȳ in the solid's frame), the solid's jumps and breaks in it and whether
it is clamped. Two regions are the same if their signatures agree to :data:`SIGNATURE_REL`, not
to the last digit: the same region sliced in two solids differs by OCC's tolerances, and an
exact hash of its numbers would miss. The second moments tell a part's orientation from
another's wherever they are anisotropic (a flat blade, a loft from a hexagon to it), the
centroids an eccentric part; what they cannot see is the turn of a part whose second moments
are isotropic (a hexagon, a square) against an abrupt neighbour, which the signature would
take for the same region.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from chisel.geometry.meridian import Meridian, is_round, meridian_of
from chisel.geometry.sections import AreaProfile
from chisel.geometry.slicing import SlicedProfile
from numpy.typing import NDArray

#: Prismatic length kept on each side of a feature, in equivalent diameters of that section:
#: the slowest end-mode of a cylinder decays by exp(−5.4) per diameter.
MARGIN_DIAMETERS = 1.5
#: A centroid this far off the axis, × √A of its section, is off it (OCC round-off ~1e-12).
CENTRE_REL = 1e-6
#: Two regions whose signatures agree to this are one region (:meth:`RegionSignature.matches`):
#: the drawing's shoulder fillet, moved up with a longer ram, slices 1e-5 apart (OCC's Boolean
#: tolerance), and a region's compliance, 0.2–0.6 % of the rod's frequencies, moves them by
#: about 1e-4 × that: below 1e-6.
SIGNATURE_REL = 1e-4
SIGNATURE_POINTS = 64  #: the fixed grid of a signature, along the region


@dataclass(frozen=True, kw_only=True)
class Region:
    """A part of the solid solved alone for its extra compliance [SI, z from the clamp]."""

    name: str  #: ``clamp end`` or ``junction@<z of its lowest feature in mm>mm``
    z_lo: float  #: bottom [m]
    z_hi: float  #: top [m]
    clamped: bool  #: it holds the clamp face
    round: bool  #: every section in it is a disk on the axis
    features: tuple[tuple[float, float], ...]  #: the features it holds, (z_bottom, z_top) [m]

    @property
    def length(self) -> float:
        """z_hi − z_lo [m]."""
        return self.z_hi - self.z_lo


def _diameter(area: float) -> float:
    return 2.0 * math.sqrt(area / math.pi)


def features(sliced: SlicedProfile) -> list[tuple[float, float]]:
    """The clamp, every varying section and every jump, as (z_bottom, z_top) [m], ascending."""
    out = [(0.0, 0.0)]
    out += [(s.z_bottom_m, s.z_top_m) for s in sliced.sections if not s.constant]
    out += [(z, z) for z in sliced.jumps_m]
    return sorted(out)


def _margin(sliced: SlicedProfile, z: float, side: int) -> float:
    """How far a feature ending at ``z`` reaches into the section on ``side`` (±1) [m]."""
    probe = z + side * 1e-9
    section = next((s for s in sliced.sections if s.z_bottom_m <= probe <= s.z_top_m), None)
    if section is None:
        return 0.0
    return MARGIN_DIAMETERS * _diameter(section.mean_area_m2)


def find_regions(sliced: SlicedProfile) -> tuple[Region, ...]:
    """The independent regions of ``sliced`` (module docstring), clamp upward."""
    length = sliced.length_m
    spans = []
    for lo, hi in features(sliced):
        spans.append([max(0.0, lo - _margin(sliced, lo, -1)),
                      min(length, hi + _margin(sliced, hi, +1)), [(lo, hi)]])
    merged = [spans[0]]
    for span in spans[1:]:
        if span[0] <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], span[1])
            merged[-1][2] += span[2]
        else:
            merged.append(span)
    regions = []
    for lo, hi, held in merged:
        clamped = bool(lo == 0.0)
        regions.append(Region(
            name="clamp end" if clamped else f"junction@{1e3 * held[0][0]:.1f}mm", z_lo=lo,
            z_hi=hi, clamped=clamped, features=tuple((a, b) for a, b in held),
            round=is_round(sliced.profile, sliced.polar_moment, lo, hi)
            and centred(sliced, lo, hi)))
    return tuple(regions)


def centred(sliced: SlicedProfile, z_lo: float, z_hi: float) -> bool:
    """Whether every sampled section in [z_lo, z_hi] [m] has its centroid on the axis (to
    :data:`CENTRE_REL` × √A)."""
    z = sliced.sample_z_m
    inside = (z >= z_lo) & (z <= z_hi)
    if not inside.any():
        z, inside = np.array([0.5 * (z_lo + z_hi)]), np.array([True])
    offset = np.hypot(*sliced.moments_at(z[inside])[:, 2:].T)
    return bool(np.all(offset <= CENTRE_REL * np.sqrt(sliced.profile.area(z[inside]))))


def region_meridian(sliced: SlicedProfile, region: Region, *, clamped: bool) -> Meridian:
    """The meridian of round ``region``, z from its bottom [m]."""
    if not region.round:
        raise ValueError(f"region {region.name} is not round")
    m = meridian_of(sliced.profile, region.z_lo, region.z_hi, clamped=clamped)
    return Meridian(z=m.z - region.z_lo, r=m.r, clamped=clamped)


@dataclass(frozen=True, kw_only=True)
class RegionSignature:
    """What identifies a region's geometry for its cached compliance (module docstring).

    ``coarse`` (a hex SHA-256) holds what must be equal: clamped or not, round or not, the
    number of jumps and breaks, the length to 0.1 mm; ``vector`` what must agree to a
    tolerance (:meth:`matches`), every entry scaled to O(1): the length [m], the largest A
    and J, then A/A_max and J/J_max on a fixed grid of :data:`SIGNATURE_POINTS` points and just
    either side of each jump, the rest of the second moments over J_max and the centroid over
    √A_max on the grid, and the jumps' and breaks' heights over the length.
    """

    coarse: str  #: hex SHA-256 of the exact part
    vector: NDArray[np.float64]  #: the toleranced part, (n,)

    def matches(self, other: RegionSignature, rel: float = SIGNATURE_REL) -> bool:
        """Same ``coarse``, and ``vector`` within ``rel`` (its first three entries relative)."""
        if self.coarse != other.coarse or self.vector.shape != other.vector.shape:
            return False
        a, b = self.vector, other.vector
        scales = np.abs(a[:3]) + np.abs(b[:3])
        return bool(np.all(2 * np.abs(a[:3] - b[:3]) <= rel * scales)
                    and np.all(np.abs(a[3:] - b[3:]) <= rel))


def fingerprint(sliced: SlicedProfile, region: Region, *, clamped: bool) -> RegionSignature:
    """The :class:`RegionSignature` of ``region`` of ``sliced`` (relative to its bottom) with
    its bottom ``clamped`` or sliding."""
    lo, length = region.z_lo, region.length
    jumps = np.array([z - lo for z in sliced.jumps_m if lo < z < region.z_hi])
    breaks = np.array([x.z_bottom_m - lo for x in sliced.sections
                       if lo < x.z_bottom_m < region.z_hi])
    grid = lo + length * (np.arange(SIGNATURE_POINTS) + 0.5) / SIGNATURE_POINTS
    eps = 1e-6 * length
    at = np.concatenate([grid, lo + jumps - eps, lo + jumps + eps])
    area, polar = sliced.profile.area(at), sliced.polar_moment.area(at)
    a_max, j_max = float(area.max()), float(polar.max())
    moments = sliced.moments_at(grid) / np.array([j_max, j_max, math.sqrt(a_max),
                                                   math.sqrt(a_max)])
    coarse = (f"clamped={bool(clamped)};round={region.round};jumps={len(jumps)};"
              f"breaks={len(breaks)};length={round(length / 1e-4)}")
    vector = np.concatenate([[length, a_max, j_max], area / a_max, polar / j_max,
                             moments.ravel(), jumps / length, breaks / length])
    return RegionSignature(coarse=hashlib.sha256(coarse.encode()).hexdigest(), vector=vector)


def region_slab(shape: Any, region: Region) -> Any:
    """The part of the cadquery solid ``shape`` [mm, chisel frame] between the region's
    bottom and top, moved so its bottom is z = 0 [mm]."""
    import cadquery as cq

    lo_mm, hi_mm = region.z_lo * 1e3, region.z_hi * 1e3
    box = shape.BoundingBox()
    pad = 1.0 + max(box.xlen, box.ylen)
    below = 1.0 if region.z_lo == 0.0 else 0.0  # keep the end faces of the solid as they are
    above = 1.0 if math.isclose(region.z_hi * 1e3, box.zmax, abs_tol=1e-6) else 0.0
    cutter = cq.Solid.makeBox(2 * pad, 2 * pad, hi_mm - lo_mm + below + above,
                              cq.Vector(box.center.x - pad, box.center.y - pad, lo_mm - below))
    slab = shape.intersect(cutter).clean()
    return slab.translate(cq.Vector(0.0, 0.0, -lo_mm))


@dataclass(frozen=True, kw_only=True)
class SlabEnds:
    """The end planes of a slab for the mesher's tags (:class:`~chisel.geometry.tagging.EndPlanes`):
    ``clamp`` its bottom z = 0, ``impact`` its top."""

    total_length_mm: float  #: slab length [mm]
    clamp_length_mm: float = 0.0  #: only the bottom face is tagged ``clamp``


@dataclass(frozen=True, kw_only=True, eq=False)
class RegionSlab:
    """A region's slab as the graded mesher takes it in place of a solid source
    (:func:`chisel.geometry.graded_mesh.build_graded_mesh` reads a source's ``shape``, ``ends``
    and ``label`` only)."""

    shape: Any  #: the cadquery slab, bottom at z = 0 [mm] (:func:`region_slab`)
    ends: SlabEnds  #: its end planes
    label: str  #: the region's name


def slab_of(shape: Any, region: Region) -> RegionSlab:
    """The slab of ``region`` cut from the solid ``shape`` [mm, chisel frame], ready to mesh."""
    return RegionSlab(shape=region_slab(shape, region), label=region.name,
                      ends=SlabEnds(total_length_mm=region.length * 1e3))


def region_profile(profile: AreaProfile, region: Region) -> AreaProfile:
    """``profile`` restricted to ``region``, z from its bottom [m] (jumps kept)."""
    inner = profile.z[1:-1][(profile.z[1:-1] > region.z_lo) & (profile.z[1:-1] < region.z_hi)]
    z = np.concatenate([[region.z_lo], inner, [region.z_hi]])
    eps = 1e-9 * region.length
    return AreaProfile(z - region.z_lo, profile.area(z[:-1] + eps), profile.area(z[1:] - eps))
