"""The solid variants and their exact 1D area laws (no cadquery here: pure numpy).

Four solids are derived from one :class:`~chisel.geometry.params.ChiselParams`, with no number of
their own:

* ``"drawing"`` (the default): the chisel as it is made, :mod:`chisel.geometry.drawing` (SDS-plus
  grooves, rounded hexagon, shoulder fillet, forged blade). Its sections and 1D law here are the
  paper's nominal ones (what the paper would assume for it); its exact A(z) is sliced on the
  solid (:mod:`chisel.geometry.slicing`).
* ``"nominal"``: the paper's assumptions made solid, the four sections as features built to the
  nominal areas (upper shank with two flat grooves removing ``channel_area_reduction``,
  cylinder, sharp hexagonal ram, tip tapered linearly); its A(z) is
  :func:`chisel.geometry.sections.nominal_profile`.
* ``"stepped_cylinder"``: each section a plain cylinder whose area is that section's mean
  nominal area (the tip: the mean of its linear taper, (A_end + A_ram) / 2). No grooves, no
  taper, so its piecewise-constant 1D model is exact. It isolates the section steps.
* ``"uniform_cylinder"``: the chisel's total length with the shank diameter, for the lateral
  inertia (Love/Rayleigh) correction against the analytic rod.

The tip of the chisel is a loft from the ram hexagon (corners on ±x) to a flat edge
``tip_end_width_mm`` wide along x and ``tip_end_area_mm2 / tip_end_width_mm`` thick along y,
given as a 6-vertex polygon (mid-points of the short sides) so its vertices pair 1:1 with the
hexagon's. A ruled loft between two polygons has an area quadratic along the axis; the loft
therefore runs through stations, each the pairwise interpolation of the end polygons scaled to
the target (linear) area, placed by bisection until the ruled area between neighbours deviates
from the linear law by at most :data:`TIP_AREA_REL`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from chisel.geometry.params import ChiselParams
from chisel.geometry.sections import AreaProfile, Section, chisel_sections, nominal_profile
from numpy.typing import NDArray

KINDS = ("drawing", "nominal", "stepped_cylinder", "uniform_cylinder")  #: solid variants
DEFAULT_KIND = "drawing"  #: the solid every command builds unless told otherwise
EXACT_KINDS = KINDS[1:]  #: variants whose A(z) is :func:`variant_profile` exactly
CHISEL_KINDS = KINDS[:2]  #: the chisel's own solids: four sections, the gauge on the ram
TIP_AREA_REL = 5e-4  #: largest relative deviation of the lofted tip area from its linear law
_MAX_STATIONS = 200  #: bisection guard: a tip needing more stations is a bug, not a geometry


def check_kind(kind: str) -> str:
    """Return ``kind`` if it names a solid variant, else raise ``ValueError`` listing them."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)}; got {kind!r}")
    return kind


def _cylinder_sections(p: ChiselParams, kind: str) -> tuple[Section, ...]:
    """Constant-area sections of a cylinder variant, top to bottom (SI)."""
    nominal = chisel_sections(p)
    if kind == "uniform_cylinder":
        shank = next(s for s in nominal if s.name == "lower_shank").area_top
        return (Section("cylinder", 0.0, nominal[0].z_top, shank, shank),)
    means = [0.5 * (s.area_bottom + s.area_top) for s in nominal]
    return tuple(
        Section(s.name, s.z_bottom, s.z_top, a, a) for s, a in zip(nominal, means, strict=True)
    )


def variant_sections(p: ChiselParams, kind: str = DEFAULT_KIND) -> tuple[Section, ...]:
    """The sections of solid ``kind``, top (impact) to bottom (clamp), SI (nominal areas)."""
    if check_kind(kind) in ("drawing", "nominal"):
        return chisel_sections(p)
    return _cylinder_sections(p, kind)


def variant_profile(p: ChiselParams, kind: str = DEFAULT_KIND) -> AreaProfile:
    """The 1D area law A(z) [m^2] of solid ``kind`` (z [m] from the clamp face).

    Exact for :data:`EXACT_KINDS`; for ``"drawing"`` the paper's nominal law of that chisel.
    """
    if check_kind(kind) in ("drawing", "nominal"):
        return nominal_profile(p)
    return AreaProfile.from_sections(_cylinder_sections(p, kind))


def hexagon_vertices_mm(across_flats_mm: float) -> NDArray[np.float64]:
    """Regular hexagon with corners on ±x, counter-clockwise from +x, (6, 2) [mm]."""
    radius = across_flats_mm / math.sqrt(3.0)
    angles = np.radians(60.0 * np.arange(6))
    return radius * np.column_stack([np.cos(angles), np.sin(angles)])


def tip_end_vertices_mm(p: ChiselParams) -> NDArray[np.float64]:
    """The tip's end rectangle as 6 vertices paired with :func:`hexagon_vertices_mm`, (6, 2)."""
    half_w = p.tip_end_width_mm / 2.0
    half_t = p.tip_end_area_mm2 / p.tip_end_width_mm / 2.0
    return np.array([[half_w, 0.0], [half_w, half_t], [-half_w, half_t],
                     [-half_w, 0.0], [-half_w, -half_t], [half_w, -half_t]])


def polygon_area(v: NDArray[np.float64]) -> float:
    """Shoelace area of a counter-clockwise polygon (n, 2)."""
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


@dataclass(frozen=True, kw_only=True)
class TipStations:
    """Loft stations of the tip: polygons whose area follows the linear taper."""

    z_mm: NDArray[np.float64]  #: station heights from the clamp face [mm], ascending, (n,)
    polygons_mm: NDArray[np.float64]  #: station polygons [mm], (n, 6, 2)
    max_rel_error: float  #: largest deviation of the ruled loft's area from A(z) [-]


def _station(p: ChiselParams, t: float) -> NDArray[np.float64]:
    """The interpolated end polygon at fraction ``t`` up the tip, scaled to the linear area."""
    rect, hexagon = tip_end_vertices_mm(p), hexagon_vertices_mm(p.ram_across_flats_mm)
    v = (1.0 - t) * rect + t * hexagon
    target = (1.0 - t) * polygon_area(rect) + t * polygon_area(hexagon)
    return v * math.sqrt(target / polygon_area(v))


def _ruled_mid_error(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    """Relative area deviation at the middle of a ruled loft a→b (where it is largest)."""
    mid = polygon_area(0.5 * (a + b))
    linear = 0.5 * (polygon_area(a) + polygon_area(b))
    return abs(mid / linear - 1.0)


def tip_stations(p: ChiselParams) -> TipStations:
    """Stations for the tip loft; one sits at ``clamp_length_mm`` when that is > 0.

    A ruled segment's area is s(1-s)(2M - A0 - A1) off the linear law (s the fraction along
    it), largest at its middle, so each segment is halved until its middle is within
    :data:`TIP_AREA_REL`.
    """
    length = p.tip_length_mm
    ts = sorted({0.0, 1.0, p.clamp_length_mm / length})
    polys = {t: _station(p, t) for t in ts}
    worst, i = 0.0, 0
    while i < len(ts) - 1:
        t0, t1 = ts[i], ts[i + 1]
        error = _ruled_mid_error(polys[t0], polys[t1])
        if error > TIP_AREA_REL and len(ts) < _MAX_STATIONS:
            tm = 0.5 * (t0 + t1)
            polys[tm] = _station(p, tm)
            ts.insert(i + 1, tm)
            continue
        worst, i = max(worst, error), i + 1
    return TipStations(z_mm=np.array(ts) * length,
                       polygons_mm=np.array([polys[t] for t in ts]), max_rel_error=worst)
