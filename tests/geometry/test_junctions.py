"""The regions of a sliced solid (geometry/junctions.py) and the section moments they use.

* the regions: margins, merging, roundness (disks on the axis only), their fingerprints (the
  same region elsewhere in a solid keeps its key; another shape, orientation or centroid
  does not);
* OCC's section moments: area, polar moment and centroid of a rectangle and an off-axis disk.
"""

from __future__ import annotations

import math

import pytest
from chisel.geometry.junctions import MARGIN_DIAMETERS
from profiles import constant_sections as _sliced
from tolerances import OCC_SECTION_REL


def test_regions_margins_merging_and_roundness():
    """A rod of disks with a short neck (jumps 6 mm apart: one region) and a far step, and a
    hexagon: the regions reach MARGIN_DIAMETERS diameters into the prismatic parts, the clamp
    region starts at 0, and only disks are round."""
    from chisel.geometry.junctions import find_regions

    sliced = _sliced([(0.0, 0.05, 8e-3), (0.05, 0.056, 5e-3), (0.056, 0.15, 8e-3),
                      (0.15, 0.2, 5e-3)], hexagon=False)
    regions = find_regions(sliced)
    assert [r.name for r in regions] == ["clamp end", "junction@50.0mm", "junction@150.0mm"]
    assert regions[0].z_lo == 0.0 and regions[0].clamped
    assert regions[0].z_hi == pytest.approx(MARGIN_DIAMETERS * 16e-3)
    assert len(regions[1].features) == 2  # the neck's two jumps, merged
    assert regions[1].z_lo == pytest.approx(0.05 - MARGIN_DIAMETERS * 16e-3)
    assert regions[2].z_hi == pytest.approx(0.15 + MARGIN_DIAMETERS * 10e-3)
    assert all(r.round for r in regions)
    assert not any(r.round for r in find_regions(_sliced([(0.0, 0.2, 8e-3)], hexagon=True)))
    eccentric = _sliced([(0.0, 0.1, 8e-3), (0.1, 0.2, 5e-3)], hexagon=False,
                        moments=[(0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 1e-3, 0.0)])
    assert [r.round for r in find_regions(eccentric)] == [True, False]  # a disk off the axis


def test_fingerprint_moves_with_the_region_not_with_its_place():
    """The same step elsewhere in a solid, or 1e-6 off (OCC's tolerances), is the same region;
    another radius, a clamped bottom, a flat part turned by 90° or moved off the axis (same
    A(z) and J(z)) are not."""
    from chisel.geometry.junctions import SIGNATURE_REL, find_regions, fingerprint

    def signature(pieces, **kw):
        s = _sliced(pieces, **kw)
        return fingerprint(s, find_regions(s)[1], clamped=False)

    near = signature([(0.0, 0.1, 8e-3), (0.1, 0.2, 5e-3)], hexagon=False)
    far = signature([(0.0, 0.15, 8e-3), (0.15, 0.25, 5e-3)], hexagon=False)
    noisy = signature([(0.0, 0.1, 8e-3), (0.1, 0.2, 5e-3 * (1 + 1e-6))], hexagon=False)
    other = signature([(0.0, 0.1, 8e-3), (0.1, 0.2, 5.5e-3)], hexagon=False)
    slightly = signature([(0.0, 0.1, 8e-3), (0.1, 0.2, 5e-3 * (1 + 5 * SIGNATURE_REL))],
                         hexagon=False)
    assert near.matches(far) and near.matches(noisy)
    assert not near.matches(other) and not near.matches(slightly)
    sliced = _sliced([(0.0, 0.1, 8e-3), (0.1, 0.2, 5e-3)], hexagon=False)
    assert not fingerprint(sliced, find_regions(sliced)[1], clamped=True).matches(near)
    flat = [(0.0, 0.0, 0.0, 0.0), (2e-10, 0.0, 0.0, 0.0)]
    turned = [(0.0, 0.0, 0.0, 0.0), (-2e-10, 0.0, 0.0, 0.0)]
    moved = [(0.0, 0.0, 0.0, 0.0), (2e-10, 0.0, 0.0, 1e-3)]
    variants = [signature([(0.0, 0.1, 8e-3), (0.1, 0.2, 5e-3)], hexagon=True, moments=m)
                for m in (flat, turned, moved)]
    assert not any(a.matches(b) for i, a in enumerate(variants) for b in variants[i + 1:])


def test_section_polar_moment_about_the_centroid():
    """OCC's section inertia: a 4 × 6 mm rectangle, J = A(b² + h²)/12, its centroid and
    I_xx − I_yy, and a disk off the axis, J = πr⁴/2 about its own centre (not the axis)."""
    import cadquery as cq
    from chisel.geometry.slicing import section_moments_mm, section_properties_mm

    box = cq.Solid.makeBox(4.0, 6.0, 10.0, cq.Vector(1.0, -2.0, 0.0))
    area, polar = section_properties_mm(box, 5.0)
    assert (area, polar) == pytest.approx((24.0, 24.0 * (16.0 + 36.0) / 12.0), rel=OCC_SECTION_REL)
    # I_xx − I_yy = A(h² − b²)/12 with b = 4 along x, h = 6 along y; centroid (3, 1)
    moments = section_moments_mm(box, 5.0)
    assert moments[2:] == pytest.approx([24.0 * (36.0 - 16.0) / 12.0, 0.0, 3.0, 1.0],
                                         rel=OCC_SECTION_REL, abs=1e-9)
    disk = cq.Solid.makeCylinder(3.0, 10.0, cq.Vector(7.0, 2.0, 0.0))
    assert section_properties_mm(disk, 5.0)[1] == pytest.approx(math.pi * 3.0**4 / 2,
                                                                rel=OCC_SECTION_REL)
    assert section_properties_mm(disk, 11.0) == (0.0, 0.0)
