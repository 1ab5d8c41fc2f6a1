"""Any chisel from a STEP file: read, check, and put in the chisel frame (mm, axis z, clamp at 0).

:func:`read_cad` returns a :class:`CadSolid`, every check done before any slicing or meshing:

* **one closed solid**: a file with no solid (an open surface model), several bodies, an
  invalid B-rep or an open shell is refused;
* **units**: the file's own length unit where it names one (OCC then converts to mm), else
  ``units`` (``mm`` or ``m``); a length outside :data:`LENGTH_RANGE_MM` is refused, saying what it
  would be in the other unit;
* **axis**: the principal axis of least inertia (through the centroid), or the global ``x``,
  ``y`` or ``z`` axis, snapped onto the normal of the largest planar face within
  :data:`SNAP_DEG` of it (an off-axis flat tilts the principal axis off the end faces); the
  solid must be at least :data:`ELONGATION_MIN` times longer along it than across;
* **clamp end**: the end (z_min or z_max along the axis) whose planar end faces normal to the
  axis have the smaller total area (``"min"``, the chisel's edge) or the larger (``"max"``); an
  end with no such face cannot be clamped.

The solid is then rotated and moved so the axis is z, the centroid axis x = y = 0, the clamp end
at z = 0 and the other end at z = L.
"""

from __future__ import annotations

import hashlib
import math
import re
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

UNITS = ("mm", "m")  #: length units accepted for a file that names none
AXES = ("principal", "x", "y", "z")  #: axis choices
CLAMP_ENDS = ("min", "max")  #: clamp the end of smaller or of larger planar end-face area
LENGTH_RANGE_MM = (20.0, 5000.0)  #: a hand-held tool's length [mm]
ELONGATION_MIN = 3.0  #: length / largest transverse extent below which no axis is taken
SNAP_DEG = 2.0  #: an axis this close to a planar face's normal is snapped onto it [deg]
_UNIT_RE = re.compile(r"LENGTH_UNIT\s*\(\s*\)\s*NAMED_UNIT\s*\(\s*\*\s*\)\s*SI_UNIT\s*\(\s*"
                      r"(\.\w+\.|\$)\s*,\s*\.METRE\.\s*\)", re.IGNORECASE)
_PREFIX = {"$": "m", ".MILLI.": "mm", ".CENTI.": "cm", ".KILO.": "km", ".MICRO.": "um"}
_END_TOL_MM = 1e-6  #: a planar face within this of an end lies on it [mm]
_ROUND_OFF = 1e-12  #: relative rotations and shifts below this are round-off


@dataclass(frozen=True, kw_only=True)
class CadSolid:
    """A chisel read from STEP, in the chisel frame [mm]."""

    path: Path  #: the file
    shape: Any  #: cadquery ``Solid``, axis z, clamp face at z = 0 [mm]
    units: str  #: the file's length unit, or the one given
    units_from_file: bool  #: the file named its unit
    axis: str  #: one of :data:`AXES`
    axis_direction: tuple[float, float, float]  #: the axis in the file's frame (unit vector)
    clamp_end: str  #: one of :data:`CLAMP_ENDS`
    total_length_mm: float  #: clamp face to the far end [mm]
    clamp_area_mm2: float  #: planar end-face area at z = 0 [mm^2]
    impact_area_mm2: float  #: planar end-face area at z = L [mm^2] (0: no planar face)
    volume_mm3: float  #: B-rep volume [mm^3]
    digest: str  #: SHA-256 of the file's bytes and the frame options
    clamp_length_mm: float = 0.0  #: the clamp is the end face only

    def to_dict(self) -> dict[str, Any]:
        """The solid's description for JSON (no shape)."""
        return {"file": str(self.path), "units": self.units,
                "units_from_file": self.units_from_file, "axis": self.axis,
                "axis_direction": list(self.axis_direction), "clamp_end": self.clamp_end,
                "length_m": self.total_length_mm * 1e-3, "volume_m3": self.volume_mm3 * 1e-9,
                "clamp_area_m2": self.clamp_area_mm2 * 1e-6,
                "impact_area_m2": self.impact_area_mm2 * 1e-6}


def _check_options(path: Path, units: str | None, axis: str, clamp_end: str) -> None:
    if path.suffix.lower() not in (".step", ".stp"):
        raise ValueError(f"--cad {path}: the file name must end in .step or .stp")
    if not path.is_file():
        raise ValueError(f"--cad {path}: no such file")
    for name, value, allowed in (("--cad-units", units, UNITS), ("--axis", axis, AXES),
                                 ("--clamp-end", clamp_end, CLAMP_ENDS)):
        if value is not None and value not in allowed:
            raise ValueError(f"{name} must be one of {', '.join(allowed)}, got {value!r}")


def file_units(path: Path) -> str | None:
    """The length unit the STEP file names (``mm``, ``m``, ...), or None."""
    found = _UNIT_RE.search(path.read_text(errors="replace"))
    return _PREFIX.get(found.group(1).upper(), found.group(1)) if found else None


@contextmanager
def _occ_messages_off() -> Iterator[None]:
    """Mute OpenCascade's console printers (its STEP parser prints its own errors to stdout;
    ours is the one line the user gets)."""
    from OCP.Message import Message

    messenger = Message.DefaultMessenger_s()
    printers = messenger.Printers()
    saved = [printers.Value(i) for i in range(1, printers.Size() + 1)]
    for printer in saved:
        messenger.RemovePrinter(printer)
    try:
        yield
    finally:
        for printer in saved:
            messenger.AddPrinter(printer)


def _one_solid(path: Path) -> Any:
    import cadquery as cq

    try:
        with _occ_messages_off():
            shapes = cq.importers.importStep(str(path)).vals()
    except Exception as err:  # OCC reports unreadable files with its own exception types
        raise ValueError(f"--cad {path}: not a readable STEP file ({err})") from None
    solids = [s for v in shapes for s in v.Solids()]
    if not solids:
        faces = sum(len(v.Faces()) for v in shapes)
        raise ValueError(f"--cad {path}: holds no closed solid ({faces} faces: a surface model)")
    if len(solids) > 1:
        raise ValueError(f"--cad {path}: holds {len(solids)} bodies; one solid chisel expected")
    solid = solids[0]
    if not solid.isValid() or not all(s.Closed() for s in solid.Shells()) \
            or solid.Volume() <= 0.0:
        raise ValueError(f"--cad {path}: the solid is not a valid closed solid (open shell or "
                         "bad B-rep)")
    return solid


def _scale(path: Path, solid: Any, units: str | None) -> tuple[Any, str, bool]:
    """The solid in mm, its unit and whether the file named it; checks the size."""
    named = file_units(path)
    unit = named or units or "mm"
    solid = solid if named or unit == "mm" else solid.scale(1000.0)
    box = solid.BoundingBox()
    size = max(box.xlen, box.ylen, box.zlen)
    lo, hi = LENGTH_RANGE_MM
    if not lo <= size <= hi:
        source = "the file's unit" if named else ("--cad-units " + unit)
        other = size / 1000.0 if unit == "m" else size * 1000.0
        raise ValueError(
            f"--cad {path}: the solid is {size:.6g} mm long in {source} ({unit}); a chisel is "
            f"{lo:g}-{hi:g} mm (in the other unit it would be {other:.6g} mm)")
    return solid, unit, named is not None


def _principal_axis(solid: Any) -> tuple[tuple[float, float, float], Any]:
    """Unit axis of least inertia and the centroid (``gp_Pnt``)."""
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(solid.wrapped, props)
    principal = props.PrincipalProperties()
    moments = principal.Moments()
    axes = (principal.FirstAxisOfInertia(), principal.SecondAxisOfInertia(),
            principal.ThirdAxisOfInertia())
    d = axes[min(range(3), key=lambda i: moments[i])]
    return (d.X(), d.Y(), d.Z()), props.CentreOfMass()


def _snap_to_planar_face(solid: Any, direction: tuple[float, float, float]) -> tuple:
    """The normal of the largest planar face within :data:`SNAP_DEG` of ``direction``, or it.

    An off-axis feature (a flat, a groove) tilts the principal axis a little off the end faces'
    normal; the end faces define the axis the clamp and the impact act along.
    """
    d = np.asarray(direction, float)
    best, area = d, 0.0
    for face in solid.Faces():
        if face.geomType() != "PLANE":
            continue
        n = np.array(face.normalAt().toTuple())
        if abs(n @ d) >= math.cos(math.radians(SNAP_DEG)) and face.Area() > area:
            best, area = n * np.sign(n @ d), face.Area()
    return tuple(float(c) for c in best)


def _to_frame(solid: Any, direction: tuple[float, float, float], centre: Any) -> Any:
    """``solid`` turned so ``direction`` is z, moved so ``centre`` is on the z axis.

    The new x is the file's x projected off the axis (its y if the axis is x). Rotations and
    shifts below :data:`_ROUND_OFF` are round-off and skipped, so a solid already in the chisel
    frame comes back unchanged (bit for bit: a mesher given it meshes it the same).
    """
    import cadquery as cq
    from OCP.gp import gp_Ax3, gp_Dir, gp_Pnt, gp_Trsf

    n = np.asarray(direction, float)
    for e in np.eye(2, 3):
        x = e - (e @ n) * n
        if np.linalg.norm(x) > 1e-6:
            break
    if not np.allclose(n, (0.0, 0.0, 1.0), atol=_ROUND_OFF):
        trsf = gp_Trsf()
        trsf.SetTransformation(gp_Ax3(gp_Pnt(), gp_Dir(*n), gp_Dir(*x)))
        solid = solid.transformShape(cq.Matrix(trsf))
        centre = centre.Transformed(trsf)
    shift = -np.array([centre.X(), centre.Y()])
    if np.max(np.abs(shift)) <= _ROUND_OFF * max(1.0, solid.BoundingBox().DiagonalLength):
        return solid
    return solid.translate(cq.Vector(float(shift[0]), float(shift[1]), 0.0))


def end_faces(shape: Any, z_min: float, z_max: float) -> tuple[list[Any], list[Any]]:
    """The planar faces normal to z lying within :data:`_END_TOL_MM` of ``z_min``, ``z_max``."""
    ends: tuple[list[Any], list[Any]] = ([], [])
    for face in shape.Faces():
        if face.geomType() != "PLANE" or abs(abs(face.normalAt().z) - 1.0) > 1e-9:
            continue
        box = face.BoundingBox()
        for found, z in zip(ends, (z_min, z_max), strict=True):
            if abs(box.zmin - z) <= _END_TOL_MM and abs(box.zmax - z) <= _END_TOL_MM:
                found.append(face)
    return ends


def _plane_z(faces: list[Any]) -> float:
    return float(np.mean([v.Z for f in faces for v in f.Vertices()]))


def _clamp_first(path: Path, shape: Any, clamp_end: str) -> tuple[Any, float, float, float]:
    """``shape`` flipped so the chosen end face is at z = 0: (shape, L, clamp, impact areas)."""
    import cadquery as cq

    box = shape.BoundingBox()
    low, high = end_faces(shape, box.zmin, box.zmax)
    areas = [sum(f.Area() for f in faces) for faces in (low, high)]
    if not low and not high:
        raise ValueError(f"--cad {path}: no planar end face normal to the axis at either end "
                         "(nothing to clamp)")
    planar = [a for a in areas if a > 0.0]
    if (min(planar) if clamp_end == "min" else max(planar)) != areas[0]:
        shape = shape.rotate(cq.Vector(), cq.Vector(1.0, 0.0, 0.0), 180.0)
        box = shape.BoundingBox()  # the turned solid's own faces: z is now -z
        low, high = end_faces(shape, box.zmin, box.zmax)
        areas = areas[::-1]
    z0 = _plane_z(low)
    top = _plane_z(high) if high else box.zmax
    moved = shape if z0 == 0.0 else shape.translate(cq.Vector(0.0, 0.0, -z0))
    return moved, top - z0, areas[0], areas[1]


def read_cad(path: str | Path, *, units: str | None = None, axis: str = "principal",
             clamp_end: str = "min") -> CadSolid:
    """Read and check the STEP file ``path`` and put its solid in the chisel frame.

    Raises
    ------
    ValueError
        Naming the file and what is wrong (module docstring), before any meshing.
    """
    path = Path(path)
    _check_options(path, units, axis, clamp_end)
    solid, unit, from_file = _scale(path, _one_solid(path), units)
    direction, centre = _principal_axis(solid)
    if axis != "principal":
        direction = tuple(float(axis == a) for a in "xyz")
    direction = _snap_to_planar_face(solid, direction)
    framed = _to_frame(solid, direction, centre)
    box = framed.BoundingBox()
    across = max(box.xlen, box.ylen)
    if box.zlen < ELONGATION_MIN * across:
        raise ValueError(
            f"--cad {path}: not elongated along the {axis} axis ({box.zlen:.4g} mm long, "
            f"{across:.4g} mm across; at least {ELONGATION_MIN:g}x needed)")
    framed, length, clamp, impact = _clamp_first(path, framed, clamp_end)
    digest = hashlib.sha256(path.read_bytes())
    digest.update(f"{units}|{axis}|{clamp_end}".encode())
    return CadSolid(path=path, shape=framed, units=unit, units_from_file=from_file, axis=axis,
                    axis_direction=tuple(float(c) for c in direction), clamp_end=clamp_end,
                    total_length_mm=float(length), clamp_area_mm2=clamp,
                    impact_area_mm2=impact, volume_mm3=float(framed.Volume()),
                    digest=digest.hexdigest())

