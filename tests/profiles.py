"""Synthetic sliced profiles for the tests: constant sections, no CAD."""

from __future__ import annotations

import math

import numpy as np
from chisel.geometry.sections import AreaProfile


def constant_sections(pieces: list[tuple[float, float, float]], *, hexagon: bool,
            moments: list[tuple[float, float, float, float]] | None = None):
    """A SlicedProfile of constant sections (z_bottom, z_top, radius [m]): disks, or regular
    hexagons of the same area (J = 0.1604 A² instead of A²/2π), sampled at each section's
    ends and middle; ``moments``: each section's (I_xx − I_yy, I_xy, x̄, ȳ) (default zeros:
    isotropic and on the axis)."""
    from chisel.geometry.slicing import ProfileSection, SlicedProfile

    z = np.array([pieces[0][0]] + [p[1] for p in pieces])
    area = np.array([math.pi * p[2] ** 2 for p in pieces])
    polar = area**2 * (5 * math.sqrt(3) / 54 if hexagon else 1 / (2 * math.pi))
    sections = tuple(ProfileSection(name=f"section{i + 1}", z_bottom_m=a, z_top_m=b,
                                    constant=True, area_min_m2=float(s), area_max_m2=float(s),
                                    mean_area_m2=float(s))
                     for i, ((a, b, _), s) in enumerate(zip(pieces, area, strict=True)))
    offset = 1e-7
    sample_z = np.concatenate([[a + offset, 0.5 * (a + b), b - offset] for a, b, _ in pieces])
    rows = moments or [(0.0, 0.0, 0.0, 0.0)] * len(pieces)
    shape = np.repeat(np.array(rows, float), 3, axis=0)
    return SlicedProfile(profile=AreaProfile(z, area, area),
                         polar_moment=AreaProfile(z, polar, polar), sections=sections,
                         jumps_m=tuple(float(x) for x in z[1:-1]), length_m=float(z[-1]),
                         volume_m3=float(np.sum(area * np.diff(z))), samples=0,
                         sample_z_m=sample_z, shape_moments=shape)
