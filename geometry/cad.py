"""The chisel as a cadquery solid (millimetres, axis z, clamp face at z = 0), and areas on it.

Built from :class:`~chisel.geometry.params.ChiselParams` only. The default kind ``"drawing"`` is
:func:`chisel.geometry.drawing.drawing_solid`; the rest of this docstring is the ``"nominal"``
solid. The upper shank's channels are two
symmetric open, flat-bottomed grooves on ±x, ``channel_width_mm`` wide, as deep as
:func:`chisel.geometry.features.channel_depth_mm`, running the whole upper shank and out through the
impact face. The tip is the ruled loft of :func:`chisel.geometry.solids.tip_stations`. The cylinder
variants are stacks of cylinders (:func:`chisel.geometry.solids.variant_sections`).

The clamp region is the end face z = 0 plus, when ``clamp_length_mm`` > 0, the lateral faces
of the solid with z <= ``clamp_length_mm``; a face boundary is put at that height (a loft
station, or a seam between stacked cylinders) so both meshers can resolve it.

cadquery is imported inside the functions; importing this module is cheap.
"""

from __future__ import annotations

import itertools
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from chisel.geometry.drawing import drawing_solid
from chisel.geometry.features import channel_depth_mm
from chisel.geometry.params import MM, ChiselParams
from chisel.geometry.sections import AreaProfile, chisel_sections
from chisel.geometry.solids import (
    DEFAULT_KIND,
    check_kind,
    hexagon_vertices_mm,
    tip_stations,
    variant_profile,
    variant_sections,
)

#: Slices closer than this to a planar face of the solid are moved off it [mm] (section steps
#: and the end faces; OCC sections exactly on a face are ill-defined).
PLANE_OFFSET_MM = 1e-6


def _prism(polygon_mm: np.ndarray, z0: float, z1: float) -> Any:
    import cadquery as cq

    pts = [cq.Vector(float(x), float(y), z0) for x, y in polygon_mm]
    face = cq.Face.makeFromWires(cq.Wire.makePolygon(pts, close=True))
    return cq.Solid.extrudeLinear(face, cq.Vector(0.0, 0.0, z1 - z0))


def _cylinder(area_mm2: float, z0: float, z1: float) -> Any:
    import cadquery as cq

    radius = float(np.sqrt(area_mm2 / np.pi))
    return cq.Solid.makeCylinder(radius, z1 - z0, cq.Vector(0.0, 0.0, z0))


def _tip(p: ChiselParams) -> Any:
    import cadquery as cq

    st = tip_stations(p)
    wires = [
        cq.Wire.makePolygon([cq.Vector(float(x), float(y), float(z)) for x, y in poly], close=True)
        for z, poly in zip(st.z_mm, st.polygons_mm, strict=True)
    ]
    return cq.Solid.makeLoft(wires, True)


def _grooved_shank(p: ChiselParams, z0: float, z_groove: float, z1: float) -> Any:
    """Shank cylinder z0..z1 with the two grooves cut from z_groove up through z1."""
    import cadquery as cq

    radius = p.shank_diameter_mm / 2.0
    shank = _cylinder(np.pi * radius**2, z0, z1)
    depth = channel_depth_mm(p)
    if depth == 0.0:
        return shank
    height = (z1 - z_groove) + radius  # runs out through the impact face
    bottom = radius - depth  # groove floor's distance from the axis
    for x0 in (bottom, -bottom - (depth + radius)):
        box = cq.Solid.makeBox(depth + radius, p.channel_width_mm, height,
                               cq.Vector(x0, -p.channel_width_mm / 2.0, z_groove))
        shank = shank.cut(box)
    return shank


def _chisel(p: ChiselParams) -> Any:
    upper, lower, ram, _ = ((s.z_bottom / MM, s.z_top / MM) for s in chisel_sections(p))
    hexagon = _prism(hexagon_vertices_mm(p.ram_across_flats_mm), *ram)
    shank = _grooved_shank(p, lower[0], upper[0], upper[1])
    return _tip(p).fuse(hexagon, shank)


def _stacked_cylinders(p: ChiselParams, kind: str) -> Any:
    """Cylinders per section, the lowest split at ``clamp_length_mm`` (no face merging)."""
    pieces = []
    for s in variant_sections(p, kind):
        z0, z1 = s.z_bottom / MM, s.z_top / MM
        cuts = [z0, p.clamp_length_mm, z1] if z0 < p.clamp_length_mm < z1 else [z0, z1]
        pieces += [_cylinder(s.area_top / MM**2, a, b) for a, b in itertools.pairwise(cuts)]
    return pieces[0].fuse(*pieces[1:]) if len(pieces) > 1 else pieces[0]


def chisel_solid(p: ChiselParams, kind: str = DEFAULT_KIND) -> Any:
    """The solid of variant ``kind`` as a cadquery ``Solid`` [mm].

    Raises
    ------
    ValueError
        If ``kind`` is unknown, or OCC returns an invalid or multi-part solid.
    """
    check_kind(kind)
    if kind == "drawing":
        shape = drawing_solid(p)
    else:
        shape = _chisel(p) if kind == "nominal" else _stacked_cylinders(p, kind)
    solids = shape.Solids()
    if len(solids) != 1 or not solids[0].isValid():
        raise ValueError(f"kind {kind!r}: OCC built {len(solids)} solid(s), valid: "
                         f"{[s.isValid() for s in solids]}; expected one valid solid")
    return solids[0]


def section_area_mm2(shape: Any, z_mm: float) -> float:
    """Area of the planar section of ``shape`` at height ``z_mm`` [mm^2] (0 outside it).

    The plane is used as given: keep it off planar faces (see :data:`PLANE_OFFSET_MM`).
    """
    import cadquery as cq

    section = cq.Workplane().add(shape).section(float(z_mm))
    return float(sum(f.Area() for f in section.faces().vals()))


def check_samples(samples_per_section: int) -> None:
    """Raise ``ValueError`` unless ``samples_per_section`` is an integer >= 2."""
    if isinstance(samples_per_section, bool) or not isinstance(samples_per_section, int) \
            or samples_per_section < 2:
        raise ValueError(f"samples_per_section must be an integer >= 2, got "
                         f"{samples_per_section!r}")


def sliced_areas(p: ChiselParams, *, kind: str = DEFAULT_KIND, samples_per_section: int = 8,
                 shape: Any = None) -> tuple[np.ndarray, np.ndarray]:
    """Section areas sliced on the solid: (z [m], A [m^2]), ``samples_per_section`` per section.

    The samples span each section, its ends moved inward by :data:`PLANE_OFFSET_MM`.
    """
    check_samples(samples_per_section)
    sections = sorted(variant_sections(p, kind), key=lambda s: s.z_bottom)
    shape = chisel_solid(p, kind) if shape is None else shape
    z = np.concatenate([np.linspace(s.z_bottom / MM + PLANE_OFFSET_MM,
                                    s.z_top / MM - PLANE_OFFSET_MM, samples_per_section)
                        for s in sections])
    return z * MM, np.array([section_area_mm2(shape, float(zi)) for zi in z]) * MM**2


def measured_profile(p: ChiselParams, *, kind: str = DEFAULT_KIND,
                     samples_per_section: int = 8, shape: Any = None) -> AreaProfile:
    """A(z) [m^2] sliced on the solid.

    ``"drawing"``: :func:`chisel.geometry.slicing.sliced_profile` (the features' own breaks,
    ``samples_per_section`` unused); other kinds: :func:`sliced_areas`, linear within a
    section, jumping between them.
    """
    if kind == "drawing":
        from chisel.geometry.slicing import sliced_profile

        shape = chisel_solid(p, kind) if shape is None else shape
        return sliced_profile(shape, p.total_length_mm).profile
    z, a = sliced_areas(p, kind=kind, samples_per_section=samples_per_section, shape=shape)
    return _joined(p, kind, z, a)


def _joined(p: ChiselParams, kind: str, z: np.ndarray, a: np.ndarray) -> AreaProfile:
    breaks = [s.z_bottom for s in variant_sections(p, kind) if s.z_bottom > 0.0]
    return AreaProfile.from_samples(z, a, breaks=breaks)


def face_areas_mm2(shape: Any, p: ChiselParams) -> dict[str, float]:
    """CAD areas of the tagged regions [mm^2]: ``clamp`` (z <= clamp_length) and ``impact``."""
    tol = 1e-6 * p.total_length_mm
    areas = {"clamp": 0.0, "impact": 0.0}
    for face in shape.Faces():
        box = face.BoundingBox()
        if box.zmax <= p.clamp_length_mm + tol:
            areas["clamp"] += face.Area()
        elif box.zmin >= p.total_length_mm - tol:
            areas["impact"] += face.Area()
    return areas


#: The last statement of every complete STEP file (ISO 10303-21)
STEP_END = b"END-ISO-10303-21;"


def export_step(shape: Any, path: str | Path) -> Path:
    """Write ``shape`` as STEP (mm) to ``path``.

    Raises
    ------
    OSError
        If the file written is not complete (OpenCascade's writer does not report a write
        that a full disk or a file-size limit cut short).
    """
    import errno

    import cadquery as cq

    path = Path(path)
    cq.exporters.export(cq.Workplane().add(shape), str(path), exportType="STEP")
    with path.open("rb") as f:
        f.seek(max(0, path.stat().st_size - 4 * len(STEP_END)))
        if STEP_END not in f.read():
            raise OSError(errno.EFBIG, "STEP file cut short (disk full or a file-size limit?)",
                          str(path))
    return path


def export_stl(shape: Any, path: str | Path, *, tolerance_mm: float = 0.01) -> Path:
    """Write ``shape`` as STL (mm, chord tolerance ``tolerance_mm``) to ``path``."""
    import cadquery as cq

    cq.exporters.export(cq.Workplane().add(shape), str(path), exportType="STL",
                        tolerance=tolerance_mm, angularTolerance=0.1)
    return Path(path)


def import_step(path: str | Path) -> Any:
    """The first solid of a STEP file (mm)."""
    import cadquery as cq

    return cq.importers.importStep(str(path)).val()


@dataclass(frozen=True, kw_only=True)
class AreaCheck:
    """Areas sliced on the solid against the 1D law of the same variant (SI)."""

    kind: str  #: solid variant
    volume_m3: float  #: CAD solid volume [m^3]
    analytic_volume_m3: float  #: ∫ A dz of the variant's 1D law [m^3]
    length_m: float  #: impact face to clamp face [m]
    sections: tuple[dict[str, Any], ...]  #: per section: name, z_min_m, z_max_m, areas [m^2]
    worst_z_m: float  #: sample height of the largest area mismatch [m]
    worst_rel_error: float  #: sliced / nominal area - 1 there [-]

    def to_dict(self) -> dict[str, Any]:
        """Plain fields for JSON."""
        return asdict(self)


def area_check(p: ChiselParams, *, kind: str = DEFAULT_KIND, samples_per_section: int = 8,
               shape: Any = None) -> AreaCheck:
    """Slice the solid ``samples_per_section`` times per section and compare with A(z)."""
    shape = chisel_solid(p, kind) if shape is None else shape
    z, a = sliced_areas(p, kind=kind, samples_per_section=samples_per_section, shape=shape)
    measured = _joined(p, kind, z, a)
    nominal = variant_profile(p, kind)
    rel = a / nominal.area(z) - 1.0
    worst = int(np.argmax(np.abs(rel)))
    rows = tuple(
        {"name": s.name, "z_min_m": s.z_bottom, "z_max_m": s.z_top,
         "nominal_area_m2": nominal.mean_area(s.z_bottom, s.z_top),
         "measured_area_m2": measured.mean_area(s.z_bottom, s.z_top)}
        for s in variant_sections(p, kind))
    return AreaCheck(kind=kind, volume_m3=shape.Volume() * MM**3,
                     analytic_volume_m3=nominal.volume(), length_m=p.total_length_mm * MM,
                     sections=rows, worst_z_m=float(z[worst]), worst_rel_error=float(rel[worst]))


def build_solid(p: ChiselParams, kind: str) -> Any:
    """The CAD solid ``kind`` of ``p``; a ``ValueError`` naming the parameters if OpenCascade
    cannot build it (its ``StdFail_NotDone`` and kin name nothing)."""
    try:
        return chisel_solid(p, kind)
    except (ValueError, ImportError):
        raise
    except Exception as err:  # OCP's exception types derive from Exception only
        default = asdict(ChiselParams())
        changed = {k: v for k, v in asdict(p).items() if v != default[k]}
        raise ValueError(f"the CAD kernel cannot build the {kind} solid with "
                         f"{changed or 'the default parameters'} ({type(err).__name__}: "
                         f"{err})") from None
