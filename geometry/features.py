"""Closed forms of the parametric chisel's features: the hexagon's area, the grooves' depth.

Pure ``math`` (no numpy), so validating a :class:`~chisel.geometry.params.ChiselParams`, which
uses them, costs no numerical library.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from chisel.geometry.params import ChiselParams


def hexagon_area_mm2(across_flats_mm: float) -> float:
    """Area of a regular hexagon from its inscribed diameter, A = (√3/2) s² [mm^2]."""
    return math.sqrt(3.0) / 2.0 * across_flats_mm**2


def _groove_area(radius: float, width: float, offset: float) -> float:
    """Area of the disk of ``radius`` cut by the strip |y| < width/2, x > offset (0 <= offset < R).

    A flat-bottomed groove of depth ``R - offset``; uses F(y) = ∫ √(R²−y²) dy.
    """
    half = min(width / 2.0, math.sqrt(radius**2 - offset**2))

    def antiderivative(y: float) -> float:
        return 0.5 * (y * math.sqrt(radius**2 - y**2) + radius**2 * math.asin(y / radius))

    return 2.0 * (antiderivative(half) - offset * half)


def channel_depth_mm(p: ChiselParams) -> float:
    """Depth of each of the two opposite open grooves that remove ``channel_area_reduction``.

    Raises
    ------
    ValueError
        If the grooves would have to reach the axis (cutting the shank in two) or are wider
        than the shank.
    """
    radius, width = p.shank_diameter_mm / 2.0, p.channel_width_mm
    if width >= p.shank_diameter_mm:
        raise ValueError(
            f"channel_width_mm must be < shank_diameter_mm {p.shank_diameter_mm} mm, got {width}"
        )
    target = p.channel_area_reduction * math.pi * radius**2 / 2.0  # per groove
    if target == 0.0:
        return 0.0
    most = _groove_area(radius, width, 0.0)
    if target >= most:
        raise ValueError(
            f"channel_area_reduction must be < {2 * most / (math.pi * radius**2):.4f} for "
            f"channel_width_mm = {width} mm: two grooves removing "
            f"{p.channel_area_reduction} of the shank would be deeper than its radius "
            f"{radius} mm and cut it in two"
        )
    lo, hi = 0.0, radius  # the groove's area falls as its floor moves out: bisect (scipy's
    while hi - lo > 1e-13:  # root finders would cost every ChiselParams a 0.5 s import)
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _groove_area(radius, width, mid) > target else (lo, mid)
    return radius - 0.5 * (lo + hi)
