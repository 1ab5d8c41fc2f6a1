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

A region is *round* when every section in it is a disk on the axis (J = A²/2π,
:func:`chisel.geometry.meridian.is_round`): it is then solved axisymmetrically on its meridian.
Its :func:`fingerprint` is the SHA-256 of its A(z) and J(z) relative to its bottom, the
solid's breaks in it and whether it is clamped: the key of its cached compliance.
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

#: Prismatic length kept on each side of a feature, in equivalent diameters of that section:
#: the slowest end-mode of a cylinder decays by exp(−5.4) per diameter.
MARGIN_DIAMETERS = 1.5
_DIGITS = 10  #: significant digits of the fingerprint's numbers (OCC round-off is ~1e-12)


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
            round=is_round(sliced.profile, sliced.polar_moment, lo, hi)))
    return tuple(regions)


def region_meridian(sliced: SlicedProfile, region: Region, *, clamped: bool) -> Meridian:
    """The meridian of round ``region``, z from its bottom [m]."""
    if not region.round:
        raise ValueError(f"region {region.name} is not round")
    m = meridian_of(sliced.profile, region.z_lo, region.z_hi, clamped=clamped)
    return Meridian(z=m.z - region.z_lo, r=m.r, clamped=clamped)


def _quantized(values: Any) -> bytes:
    """``values`` to :data:`_DIGITS` significant digits of their largest magnitude, as bytes."""
    v = np.asarray(values, float).ravel()
    scale = float(np.abs(v).max()) if v.size else 1.0
    return np.round(v / (scale or 1.0) * 10.0**_DIGITS).astype(np.int64).tobytes() \
        + f"{scale:.{_DIGITS}g};".encode()


def fingerprint(sliced: SlicedProfile, region: Region, *, clamped: bool) -> str:
    """SHA-256 of ``region``'s geometry (A(z), J(z), breaks, relative to its bottom) and
    whether its bottom is clamped."""
    lo, hi = region.z_lo, region.z_hi
    digest = hashlib.sha256(f"clamped={bool(clamped)};".encode())
    for profile in (sliced.profile, sliced.polar_moment):
        window = region_profile(profile, region)
        for values in (window.z, window.area_lo, window.area_hi):
            digest.update(_quantized(values))
    breaks = [s.z_bottom_m - lo for s in sliced.sections if lo < s.z_bottom_m < hi]
    jumps = [z - lo for z in sliced.jumps_m if lo < z < hi]
    for values in ([hi - lo], breaks, jumps):
        digest.update(_quantized(values))
    return digest.hexdigest()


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


def region_profile(profile: AreaProfile, region: Region) -> AreaProfile:
    """``profile`` restricted to ``region``, z from its bottom [m] (jumps kept)."""
    inner = profile.z[1:-1][(profile.z[1:-1] > region.z_lo) & (profile.z[1:-1] < region.z_hi)]
    z = np.concatenate([[region.z_lo], inner, [region.z_hi]])
    eps = 1e-9 * region.length
    return AreaProfile(z - region.z_lo, profile.area(z[:-1] + eps), profile.area(z[1:] - eps))
