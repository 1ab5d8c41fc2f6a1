"""A family of STEP chisels written with plain cadquery: solids the informed rod never saw.

Each member is built along +z from its working end (z = 0, the face the study clamps) to its
impact face, in millimetres, with nothing from ``chisel.geometry``: other lengths, bars
(hexagon, octagon, round), shank diameters, groove layouts, shoulders and tips, varied on
purpose. ``python benchmarks/chisel_family.py DIR`` writes ``<name>.step`` for each.

=================== ======= ===================================================================
name                L [mm]  features
=================== ======= ===================================================================
long_hex_flat       330     sharp hexagon AF 13, a hexagonal shank AF 9 turned 30° (a hex
                            shank), sharp shoulder, flat blade (ruled) to a 16 × 4 edge
short_round_point   160     round Ø16 bar, Ø10 shank with two closed ball-ended grooves, sharp
                            step, conical point to a Ø5 end
octagon_collar      240     octagon AF 15, a round Ø20 × 6 collar, Ø12 plain shank, flat blade
                            (ruled) to an 18 × 3.5 edge
hex_point_sds       300     hexagon AF 14 with 1 mm corner radii, Ø10 SDS-like shank (two open
                            and two closed round-bottomed grooves), 1 mm shoulder fillet,
                            pyramidal point to an AF 5 hexagon
round_chamfer_flat  230     round Ø16 bar, 45° conical shoulder to a Ø12 shank, flat blade
                            (smooth loft) from the circle to a 20 × 3 edge
spade_hex           250     sharp hexagon AF 15, plain Ø10 shank, a spade blade (ruled) that
                            widens to a 26 × 3 edge
=================== ======= ===================================================================
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from pathlib import Path

import cadquery as cq


def _polygon(n: int, across_flats: float, z: float, *, corner_radius: float = 0.0) -> cq.Wire:
    """A regular ``n``-gon in the plane z [mm]: corners on ±x for n = 4k, else on ±y."""
    radius = across_flats / 2.0 / math.cos(math.pi / n)
    offset = math.pi / n if n % 4 else 0.0
    pts = [cq.Vector(radius * math.cos(offset + 2 * math.pi * k / n),
                     radius * math.sin(offset + 2 * math.pi * k / n), z) for k in range(n)]
    wire = cq.Wire.makePolygon(pts, close=True)
    return wire.fillet2D(corner_radius, wire.Vertices()) if corner_radius else wire


def _six_point_rect(width: float, thickness: float, z: float) -> cq.Wire:
    """A width × thickness rectangle given by 6 vertices (mid-points on the short sides), so
    its vertices pair 1:1 with a hexagon's in a ruled loft [mm]."""
    w, t = width / 2.0, thickness / 2.0
    pts = [(w, 0.0), (w, t), (-w, t), (-w, 0.0), (-w, -t), (w, -t)]
    return cq.Wire.makePolygon([cq.Vector(x, y, z) for x, y in pts], close=True)


def _hexagon_corners_on_x(across_flats: float, z: float) -> cq.Wire:
    radius = across_flats / math.sqrt(3.0)
    pts = [cq.Vector(radius * math.cos(math.radians(60 * k)),
                     radius * math.sin(math.radians(60 * k)), z) for k in range(6)]
    return cq.Wire.makePolygon(pts, close=True)


def _prism(wire: cq.Wire, height: float) -> cq.Solid:
    return cq.Solid.extrudeLinear(cq.Face.makeFromWires(wire), cq.Vector(0, 0, height))


def _cylinder(diameter: float, z0: float, z1: float) -> cq.Solid:
    return cq.Solid.makeCylinder(diameter / 2.0, z1 - z0, cq.Vector(0, 0, z0))


def _capsule(x: float, y: float, radius: float, z0: float, z1: float) -> cq.Solid:
    """A ball-ended cylinder cutter parallel to z from z0 to z1 (its extreme points) [mm]."""
    low, high = z0 + radius, z1 - radius
    cutter = cq.Solid.makeCylinder(radius, high - low, cq.Vector(x, y, low))
    for z in (low, high):
        cutter = cutter.fuse(cq.Solid.makeSphere(radius, cq.Vector(x, y, z),
                                                 angleDegrees1=-90, angleDegrees2=90))
    return cutter


def long_hex_flat() -> cq.Workplane:
    """330 mm: blade 40, hexagon bar 230 (corners on ±x), hexagonal shank AF 9 60 (on ±y)."""
    blade = cq.Solid.makeLoft([_six_point_rect(16.0, 4.0, 0.0), _hexagon_corners_on_x(13.0, 40.0)],
                              True)
    bar = _prism(_hexagon_corners_on_x(13.0, 40.0), 230.0)
    shank = _prism(_polygon(6, 9.0, 270.0), 60.0)
    return cq.Workplane().add(blade.fuse(bar, shank).clean())


def short_round_point() -> cq.Workplane:
    """160 mm: cone 35 (Ø5 → Ø16), bar 75, Ø10 shank 50 with two closed ball-ended grooves."""
    cone = cq.Solid.makeCone(2.5, 8.0, 35.0, cq.Vector(0, 0, 0))
    solid = cone.fuse(_cylinder(16.0, 35.0, 110.0), _cylinder(10.0, 110.0, 160.0)).clean()
    for sy in (1.0, -1.0):  # 1.5 deep, Ø4 ball track from 8 to 26 mm below the impact face
        solid = solid.cut(_capsule(0.0, sy * (5.0 - 1.5 + 2.0), 2.0, 134.0, 152.0))
    return cq.Workplane().add(solid.clean())


def octagon_collar() -> cq.Workplane:
    """240 mm: blade 32, octagon bar 144, collar Ø20 × 6, Ø12 shank 58."""
    octagon = _polygon(8, 15.0, 32.0)
    edge = cq.Wire.makePolygon([cq.Vector(x, y, 0.0) for x, y in
                                [(9, 0), (9, 1.75), (0, 1.75), (-9, 1.75), (-9, 0),
                                 (-9, -1.75), (0, -1.75), (9, -1.75)]], close=True)
    blade = cq.Solid.makeLoft([edge, octagon], True)
    bar = _prism(octagon, 144.0)
    solid = blade.fuse(bar, _cylinder(20.0, 176.0, 182.0), _cylinder(12.0, 182.0, 240.0))
    return cq.Workplane().add(solid.clean())


def hex_point_sds() -> cq.Workplane:
    """300 mm: point 50 (AF 5 → AF 14), rounded hexagon bar 190, Ø10 SDS-like shank 60."""
    point = cq.Solid.makeLoft([_polygon(6, 5.0, 0.0, corner_radius=0.35),
                               _polygon(6, 14.0, 50.0, corner_radius=1.0)], True)
    bar = _prism(_polygon(6, 14.0, 50.0, corner_radius=1.0), 190.0)
    solid = point.fuse(bar, _cylinder(10.0, 240.0, 300.0)).clean()
    rim = [e for e in solid.Edges() if e.geomType() == "CIRCLE"
           and abs(e.Center().z - 240.0) < 1e-6 and abs(e.radius() - 5.0) < 1e-6]
    solid = solid.fillet(1.0, rim)
    for sx in (1.0, -1.0):  # open drive grooves, Ø3.5, 1.5 deep, 20 mm down from the top
        solid = solid.cut(_capsule(sx * (5.0 - 1.5 + 1.75), 0.0, 1.75, 280.0, 303.0))
    for sy in (1.0, -1.0):  # closed locking grooves, Ø4, 1.5 deep, 6 .. 22 mm below the top
        solid = solid.cut(_capsule(0.0, sy * (5.0 - 1.5 + 2.0), 2.0, 278.0, 294.0))
    return cq.Workplane().add(solid.clean())


def round_chamfer_flat() -> cq.Workplane:
    """230 mm: blade 35 (smooth loft), Ø16 bar 130, 45° cone 2 mm to Ø12, shank 63."""
    edge = cq.Wire.makePolygon([cq.Vector(x, y, 0.0) for x, y in
                                [(10, -1.5), (10, 1.5), (-10, 1.5), (-10, -1.5)]], close=True)
    circle = cq.Wire.makeCircle(8.0, cq.Vector(0, 0, 35.0), cq.Vector(0, 0, 1))
    blade = cq.Solid.makeLoft([edge, circle], False)
    shoulder = cq.Solid.makeCone(8.0, 6.0, 2.0, cq.Vector(0, 0, 165.0))
    solid = blade.fuse(_cylinder(16.0, 35.0, 165.0), shoulder, _cylinder(12.0, 167.0, 230.0))
    return cq.Workplane().add(solid.clean())


def spade_hex() -> cq.Workplane:
    """250 mm: spade 40 (AF 15 hexagon → 26 × 3 edge), hexagon bar 150, Ø10 shank 60."""
    blade = cq.Solid.makeLoft([_six_point_rect(26.0, 3.0, 0.0), _hexagon_corners_on_x(15.0, 40.0)],
                              True)
    bar = _prism(_hexagon_corners_on_x(15.0, 40.0), 150.0)
    solid = blade.fuse(bar, _cylinder(10.0, 190.0, 250.0))
    return cq.Workplane().add(solid.clean())


#: name → builder, in the order of the module table
FAMILY: dict[str, Callable[[], cq.Workplane]] = {
    "long_hex_flat": long_hex_flat, "short_round_point": short_round_point,
    "octagon_collar": octagon_collar, "hex_point_sds": hex_point_sds,
    "round_chamfer_flat": round_chamfer_flat, "spade_hex": spade_hex}


def write_family(directory: str | Path, *, names: list[str] | None = None) -> dict[str, Path]:
    """Write ``<name>.step`` for each member (all by default) into ``directory``, unless a
    file is already there; name → path."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = {}
    for name in names or list(FAMILY):
        path = out / f"{name}.step"
        if not path.exists():
            shape = FAMILY[name]()
            if not shape.val().isValid():
                raise ValueError(f"{name}: invalid solid")
            tmp = out / f".{name}.tmp.step"
            cq.exporters.export(shape, str(tmp), exportType="STEP")
            tmp.replace(path)
        paths[name] = path
    return paths


if __name__ == "__main__":
    for path in write_family(sys.argv[1] if len(sys.argv) > 1 else ".").values():
        print(path)
