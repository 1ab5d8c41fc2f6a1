"""The chisel's parameters: one frozen dataclass, the only place a dimension is written.

Dimensions a person types are millimetres (fields ending ``_mm``, areas ``_mm2``);
:func:`si` converts them once, and every computation downstream is SI.

The sections, top (free, impact end) to bottom (clamped end), follow the paper's Fig. 3a:
upper shank (10 mm with cut-out channels), lower shank (10 mm cylinder), hexagonal ram,
tapered tip. The Fig. 3a dimensions did not survive in the paper's text; the lengths and the
tip end area below are the result of ``chisel calibrate`` (the 15-element rod fitted to
Table 1, see ``studies/calibrate.py`` and README), rounded to 0.1 mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

MM = 1e-3  #: one millimetre [m]
MM2 = 1e-6  #: one square millimetre [m^2]
#: A forged blade is at most this many times the hexagon bar's across-corners width (a
#: flat chisel is spread to about 1.5x its bar; 2x bounds what the drawing solid accepts).
FORGE_SPREAD_MAX = 2.0


#: The thinnest tip end (tip_end_area_mm2 / tip_end_width_mm) accepted [mm]: a ground chisel
#: edge is a few tenths of a mm thick; 0.01 mm is still 10^5 times OpenCascade's 1e-7 mm
#: tolerance, below which the loft fails (StdFail_NotDone at 7e-8 mm).
MIN_TIP_END_THICKNESS_MM = 0.01


def _p(default: float, unit: str, lo: float, hi: float, doc: str, *, lo_open: bool = True,
       hi_open: bool = False) -> Any:
    """A parameter field with its unit, allowed range and one-line description."""
    meta = {"unit": unit, "min": lo, "max": hi, "doc": doc, "lo_open": lo_open,
            "hi_open": hi_open}
    return field(default=default, metadata=meta)


@dataclass(frozen=True, kw_only=True)
class ChiselParams:
    """Geometry, material and gauge position of the chisel.

    Ranges are checked in ``__post_init__``; cross-parameter limits (channels that would cut the
    shank in two, a tip end larger than the ram, ...) are checked there too, so an invalid chisel
    never reaches a solver or cadquery.
    """

    shank_diameter_mm: float = _p(10.0, "mm", 0.0, 100.0, "shank diameter (SDS-plus: 10 mm)")
    upper_shank_length_mm: float = _p(20.0, "mm", 0.0, 1000.0, "grooved upper shank length")
    lower_shank_length_mm: float = _p(37.4, "mm", 0.0, 1000.0, "plain cylindrical shank length")
    channel_area_reduction: float = _p(
        0.20, "-", 0.0, 0.9, "area fraction removed by the upper shank's channels", lo_open=False
    )
    channel_width_mm: float = _p(4.0, "mm", 0.0, 100.0, "width of each of the two open grooves")
    drive_groove_length_mm: float = _p(
        20.0, "mm", 0.0, 1000.0, "drawing: open drive grooves' length down from the impact face")
    drive_groove_width_mm: float = _p(
        3.5, "mm", 0.0, 10.0, "drawing: drive groove's round-bottom cutter diameter")
    drive_groove_depth_mm: float = _p(1.5, "mm", 0.0, 5.0, "drawing: drive groove depth")
    lock_groove_start_mm: float = _p(
        6.0, "mm", 0.0, 1000.0, "drawing: closed locking grooves' upper end below the impact face")
    lock_groove_length_mm: float = _p(
        16.0, "mm", 0.0, 1000.0, "drawing: locking groove length, end to end")
    lock_groove_width_mm: float = _p(
        4.0, "mm", 0.0, 10.0, "drawing: locking groove (ball track) diameter")
    lock_groove_depth_mm: float = _p(1.5, "mm", 0.0, 5.0, "drawing: locking groove depth")
    ram_corner_radius_mm: float = _p(
        1.0, "mm", 0.0, 100.0, "drawing: hexagon corner radius (0: sharp)", lo_open=False)
    shoulder_fillet_mm: float = _p(
        1.0, "mm", 0.0, 100.0, "drawing: shank-to-ram shoulder fillet radius (0: sharp)",
        lo_open=False)
    ram_across_flats_mm: float = _p(15.0, "mm", 0.0, 200.0, "hexagonal ram, inscribed diameter")
    ram_length_mm: float = _p(143.5, "mm", 0.0, 2000.0, "hexagonal ram length")
    tip_length_mm: float = _p(30.0, "mm", 0.0, 500.0, "tapered tip length (paper: 3 x 10 mm)")
    tip_end_area_mm2: float = _p(29.2, "mm^2", 0.0, 1e5, "tip cross-section area at the clamp")
    tip_end_width_mm: float = _p(14.0, "mm", 0.0, 200.0, "tip edge width at the clamp end")
    gauge_ram_fraction: float = _p(
        0.5, "-", 0.0, 1.0, "gauge position along the ram, from its top", lo_open=False
    )
    gauge_from_impact_mm: float = _p(
        0.0, "mm", 0.0, 5000.0, "--cad chisel: gauge distance below the impact face "
        "(0: mid-length); the parametric chisel's is gauge_ram_fraction", lo_open=False)
    clamp_length_mm: float = _p(
        0.0, "mm", 0.0, 500.0, "jaw length up the tip (0: clamp the end face)", lo_open=False
    )
    youngs_modulus_pa: float = _p(2.1e11, "Pa", 0.0, 1e13, "Young's modulus E")
    density_kg_m3: float = _p(7850.0, "kg/m^3", 0.0, 1e5, "density rho")
    poisson_ratio: float = _p(0.3, "-", -1.0, 0.5, "Poisson ratio nu (< 0.5: compressible, "
                              "as the 3D solid needs)", hi_open=True)

    def __post_init__(self) -> None:
        for f in fields(self):
            check_range(f.name, getattr(self, f.name), f.metadata)
        self._check_consistency()

    def _check_consistency(self) -> None:
        from chisel.geometry.drawing import check_drawing
        from chisel.geometry.features import channel_depth_mm, hexagon_area_mm2

        channel_depth_mm(self)  # raises if the grooves would cut the shank in two
        ram = hexagon_area_mm2(self.ram_across_flats_mm)
        if self.tip_end_area_mm2 >= ram:
            raise ValueError(
                f"tip_end_area_mm2 must be < the ram's hexagon area {ram:.4g} mm^2 "
                f"(the tip tapers toward the clamp), got {self.tip_end_area_mm2}"
            )
        widest = FORGE_SPREAD_MAX * self.ram_across_flats_mm * 2.0 / math.sqrt(3.0)
        if self.tip_end_width_mm > widest:
            raise ValueError(
                f"tip_end_width_mm must be <= {FORGE_SPREAD_MAX:g} x the ram's across-corners "
                f"width = {widest:.4g} mm (wider cannot be forged from the hexagon bar), "
                f"got {self.tip_end_width_mm}"
            )
        thickness = self.tip_end_area_mm2 / self.tip_end_width_mm
        if thickness < MIN_TIP_END_THICKNESS_MM:
            raise ValueError(
                f"tip_end_area_mm2 / tip_end_width_mm (the tip end thickness, {thickness:.4g} mm) "
                f"must be >= {MIN_TIP_END_THICKNESS_MM} mm (thinner edges cannot be built): "
                f"raise tip_end_area_mm2 = {self.tip_end_area_mm2:g} or lower tip_end_width_mm")
        if thickness > self.tip_end_width_mm:
            raise ValueError(
                f"tip_end_area_mm2 / tip_end_width_mm (the tip end thickness, {thickness:.4g} mm) "
                f"must be <= tip_end_width_mm {self.tip_end_width_mm} mm: a flat chisel edge"
            )
        if self.shank_diameter_mm > self.ram_across_flats_mm:
            raise ValueError(
                f"shank_diameter_mm must be <= ram_across_flats_mm {self.ram_across_flats_mm} mm, "
                f"got {self.shank_diameter_mm}"
            )
        if self.clamp_length_mm >= self.tip_length_mm:
            raise ValueError(
                f"clamp_length_mm must be < tip_length_mm {self.tip_length_mm} mm, "
                f"got {self.clamp_length_mm}"
            )
        check_drawing(self)

    @property
    def total_length_mm(self) -> float:
        """Overall length, impact face to clamp face [mm]."""
        return (
            self.upper_shank_length_mm
            + self.lower_shank_length_mm
            + self.ram_length_mm
            + self.tip_length_mm
        )

    def with_values(self, **values: Any) -> ChiselParams:
        """A copy with some fields replaced (validated like the original)."""
        return replace(self, **values)


def check_range(name: str, value: Any, meta: Any) -> None:
    """Raise ``ValueError`` naming ``name`` unless ``value`` lies in its declared range."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number [{meta['unit']}], got {value!r}")
    lo, hi = meta["min"], meta["max"]
    hi_open = meta.get("hi_open", False)
    below = value <= lo if meta["lo_open"] else value < lo
    above = value >= hi if hi_open else value > hi
    if below or above:
        left, right = "(" if meta["lo_open"] else "[", ")" if hi_open else "]"
        raise ValueError(
            f"{name} must be in {left}{lo:g}, {hi:g}{right} {meta['unit']}, got {value!r}"
        )


def check_param(name: str, value: Any) -> None:
    """Check ``value`` against the range of ChiselParams field ``name`` (one definition for
    every model that takes the same quantity, e.g. the 3D material's Poisson ratio)."""
    meta = {f.name: f.metadata for f in fields(ChiselParams)}
    if name not in meta:
        raise ValueError(f"check_param: unknown parameter {name!r}")
    check_range(name, value, meta[name])


@dataclass(frozen=True)
class SIParams:
    """The chisel in SI units, as every solver sees it (lengths [m], areas [m^2])."""

    shank_diameter: float
    upper_shank_length: float
    lower_shank_length: float
    channel_area_reduction: float
    channel_width: float
    drive_groove_length: float
    drive_groove_width: float
    drive_groove_depth: float
    lock_groove_start: float
    lock_groove_length: float
    lock_groove_width: float
    lock_groove_depth: float
    ram_corner_radius: float
    shoulder_fillet: float
    ram_across_flats: float
    ram_length: float
    tip_length: float
    tip_end_area: float
    tip_end_width: float
    gauge_ram_fraction: float
    gauge_from_impact: float
    clamp_length: float
    youngs_modulus: float
    density: float
    poisson_ratio: float


def si(p: ChiselParams) -> SIParams:
    """Convert the typed parameters to SI, the one place where ``_mm`` fields are scaled."""
    values = {}
    for f in fields(p):
        v = getattr(p, f.name)
        if f.name.endswith("_mm"):
            values[f.name[:-3]] = v * MM
        elif f.name.endswith("_mm2"):
            values[f.name[:-4]] = v * MM2
        else:
            values[f.name.removesuffix("_pa").removesuffix("_kg_m3")] = v
    return SIParams(**values)


def parameter_table(p: ChiselParams | None = None) -> list[dict[str, Any]]:
    """Every parameter: ``{name, unit, default, value, min, max, doc}`` (``chisel params``)."""
    p = p or ChiselParams()
    default = ChiselParams()
    return [
        {
            "name": f.name,
            "unit": f.metadata["unit"],
            "default": getattr(default, f.name),
            "value": getattr(p, f.name),
            "min": f.metadata["min"],
            "max": f.metadata["max"],
            "min_inclusive": not f.metadata["lo_open"],
            "max_inclusive": not f.metadata["hi_open"],
            "doc": f.metadata["doc"],
        }
        for f in fields(ChiselParams)
    ]
