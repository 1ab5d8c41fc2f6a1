"""Exact cross-section areas A(z) sliced on a B-rep solid (OCC), and the sections they form.

The solid is in the chisel frame: millimetres, axis z, clamp face at z = 0, impact face at
z = L. One slice is the OCC Boolean common of the solid with a bounded plane z = const, its area
from ``BRepGProp.SurfaceProperties`` (exact on the B-rep up to OCC's integration, ~1e-9).

:func:`sliced_profile` samples A(z) where it matters:

* **breaks**: the z-extents of every face of the solid (A(z) is smooth between them);
* **jumps**: breaks where a planar face normal to z lies inside the solid (a shoulder with no
  fillet, a flat groove end): A jumps there, and the profile keeps the jump;
* between breaks, an interval whose ends and middle agree is constant (three slices); else A is
  interpolated through :data:`POLY_POINTS` Chebyshev-Lobatto slices, the interval halved until
  the interpolant predicts two further slices to :data:`PROFILE_REL` (intervals no shorter than
  :data:`MIN_SPACING_MM`), and the interpolant tabulated every :data:`DENSE_MM`; slices sit
  :data:`PLANE_OFFSET_MM` inside each break.

The polar moment of each slice about its centroid, J = I_xx + I_yy (OCC's surface inertia),
is sampled and interpolated with the areas (the halving follows A alone) into J(z), the
rod's lateral inertia (Rayleigh–Love). The rest of each slice's second moments and its
centroid, (I_xx − I_yy, I_xy, x̄, ȳ), are kept at the samples: they tell a disk on the axis
from one off it, and a part's orientation from another's, where A and J cannot
(:mod:`chisel.geometry.junctions` keys a region's cached compliance on them).

The sections are the runs of intervals of constant area (to :data:`CONSTANT_REL`) and the runs
of intervals where it varies, split at every jump.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from chisel.geometry.params import MM
from chisel.geometry.sections import AreaProfile
from numpy.typing import NDArray

#: Slices keep this far off a break [mm]: a plane within 1e-6 mm of a groove ball's tangent
#: point made OCC's common return nothing on a solid read back from STEP.
PLANE_OFFSET_MM = 1e-4
POLY_POINTS = 5  #: Chebyshev-Lobatto slices per varying interval (degree 4 interpolation)
PROFILE_REL = 1e-4  #: interpolation error at the check slices that stops the halving
MIN_SPACING_MM = 0.5  #: no interval is halved below this length [mm]
DENSE_MM = 0.05  #: the interpolant is tabulated at this spacing into the piecewise-linear A(z)
CONSTANT_REL = 1e-7  #: an interval whose samples agree to this is of constant area
_BREAK_DECIMALS = 6  #: breaks equal to 1e-6 mm are one break
_END_TOL_MM = 1e-5  #: a face this close to z = 0 or z = L is an end face, not a step [mm]


def section_area_mm2(shape: Any, z_mm: float, box: Any = None) -> float:
    """Area of the section of ``shape`` by the plane z = ``z_mm`` [mm^2] (0 outside it).

    ``box`` is ``shape.BoundingBox()`` (pass it when slicing many times: it costs a slice).
    """
    return section_properties_mm(shape, z_mm, box)[0]


def section_properties_mm(shape: Any, z_mm: float, box: Any = None) -> tuple[float, float]:
    """(area [mm^2], polar moment about its centroid J = I_xx + I_yy [mm^4]) of the section
    of ``shape`` by the plane z = ``z_mm`` (0, 0 outside it)."""
    moments = section_moments_mm(shape, z_mm, box)
    return float(moments[0]), float(moments[1])


def section_moments_mm(shape: Any, z_mm: float, box: Any = None) -> np.ndarray:
    """[A [mm^2], J [mm^4], I_xx − I_yy [mm^4], I_xy [mm^4], x̄ [mm], ȳ [mm]] of the section of
    ``shape`` by the plane z = ``z_mm`` (zeros outside it), (6,): OCC's surface properties of
    the section face, the second moments about its centroid (x̄, ȳ)
    (``GProp_GProps.MatrixOfInertia``: I_xx = ∫y² dA is its (1, 1) entry, −∫xy dA its
    (1, 2))."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.BRepGProp import BRepGProp
    from OCP.gp import gp_Dir, gp_Pln, gp_Pnt
    from OCP.GProp import GProp_GProps

    box = shape.BoundingBox() if box is None else box
    plane = gp_Pln(gp_Pnt(0.0, 0.0, float(z_mm)), gp_Dir(0.0, 0.0, 1.0))
    face = BRepBuilderAPI_MakeFace(plane, box.xmin - 1.0, box.xmax + 1.0,
                                   box.ymin - 1.0, box.ymax + 1.0).Face()
    common = BRepAlgoAPI_Common(shape.wrapped, face)
    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(common.Shape(), props)
    area = float(props.Mass())
    if area <= 0.0:
        return np.zeros(6)
    inertia, centre = props.MatrixOfInertia(), props.CentreOfMass()
    ixx, iyy = inertia.Value(1, 1), inertia.Value(2, 2)
    return np.array([area, ixx + iyy, ixx - iyy, -inertia.Value(1, 2), centre.X(), centre.Y()])


def _is_jump(face: Any, z_mm: float, length_mm: float) -> bool:
    if face.geomType() != "PLANE" or not _END_TOL_MM < z_mm < length_mm - _END_TOL_MM:
        return False
    return abs(abs(face.normalAt().z) - 1.0) < 1e-9


def breaks_and_jumps(shape: Any, length_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """Sorted breaks (every face's z-extent, with 0 and L) and the jumps among them [mm]."""
    breaks, jumps = {0.0, round(length_mm, _BREAK_DECIMALS)}, set()
    for face in shape.Faces():
        box = face.BoundingBox()
        for z in (box.zmin, box.zmax):
            if -1e-6 < z < length_mm + 1e-6:
                breaks.add(round(min(max(z, 0.0), length_mm), _BREAK_DECIMALS))
        if box.zmax - box.zmin < 1e-9 and _is_jump(face, box.zmin, length_mm):
            jumps.add(round(box.zmin, _BREAK_DECIMALS))
    return np.array(sorted(breaks)), np.array(sorted(jumps))


class _Slicer:
    """Slices of one shape, counted (the bounding box computed once): (n, 6) arrays of
    :func:`section_moments_mm`."""

    def __init__(self, shape: Any) -> None:
        self.shape, self.box, self.count = shape, shape.BoundingBox(), 0

    def __call__(self, z: np.ndarray) -> np.ndarray:
        self.count += len(z)
        values = np.array([section_moments_mm(self.shape, float(zi), self.box) for zi in z])
        if np.any(values[:, 0] <= 0.0):
            raise RuntimeError(f"OCC section of the solid failed at z = "
                               f"{z[values[:, 0] <= 0.0].tolist()} mm (empty inside the solid)")
        return values


def _polynomial_samples(area: _Slicer, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """The section moments (A first) on [lo, hi] by Chebyshev-Lobatto interpolation, halved
    until it predicts the areas of two check slices."""
    k = np.arange(POLY_POINTS)
    nodes = lo + (hi - lo) * 0.5 * (1.0 - np.cos(np.pi * k / (POLY_POINTS - 1)))
    t = np.polynomial.chebyshev
    x = (2.0 * nodes - lo - hi) / (hi - lo)
    coefficients = t.chebfit(x, area(nodes), POLY_POINTS - 1)

    def fit(z: np.ndarray) -> np.ndarray:
        return t.chebval((2.0 * z - lo - hi) / (hi - lo), coefficients).T

    mid = POLY_POINTS // 2
    checks = np.array([0.5 * (nodes[0] + nodes[1]), 0.5 * (nodes[mid - 1] + nodes[mid])])
    measured = area(checks)[:, 0]
    if np.max(np.abs(fit(checks)[:, 0] - measured) / measured) > PROFILE_REL \
            and hi - lo > 2.0 * MIN_SPACING_MM:
        zm = 0.5 * (lo + hi)
        (z0, a0), (z1, a1) = _polynomial_samples(area, lo, zm), _polynomial_samples(area, zm, hi)
        return np.concatenate([z0, z1[1:]]), np.concatenate([a0, a1[1:]])
    dense = np.linspace(lo, hi, max(int(np.ceil((hi - lo) / DENSE_MM)), 1) + 1)
    return dense, fit(dense)


def _interval_samples(area: _Slicer, a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """(z [mm], :func:`section_moments_mm` (n, 6)) on [a, b]: three slices if constant, else
    :func:`_polynomial_samples`."""
    z = np.array([a + PLANE_OFFSET_MM, 0.5 * (a + b), b - PLANE_OFFSET_MM])
    values = area(z)
    if np.ptp(values[:, 0]) <= CONSTANT_REL * values[:, 0].max():
        return z, values
    return _polynomial_samples(area, float(z[0]), float(z[-1]))


@dataclass(frozen=True, kw_only=True)
class ProfileSection:
    """A section found on the profile: constant area, or varying, between two z [SI]."""

    name: str  #: ``section1`` (at the clamp) upward
    z_bottom_m: float  #: lower end [m]
    z_top_m: float  #: upper end [m]
    constant: bool  #: the area is constant along it
    area_min_m2: float  #: smallest sampled area [m^2]
    area_max_m2: float  #: largest sampled area [m^2]
    mean_area_m2: float  #: (1/l) ∫ A dz [m^2]


@dataclass(frozen=True, kw_only=True)
class SlicedProfile:
    """A(z) sliced on a solid, its sections, and the solid's own length and volume [SI]."""

    profile: AreaProfile  #: piecewise-linear A(z) through the samples, jumps kept [m, m^2]
    #: piecewise-linear J(z) = I_xx + I_yy about each section's centroid, through the same
    #: samples, jumps kept [m, m^4] (an :class:`AreaProfile` of another quantity)
    polar_moment: AreaProfile
    sections: tuple[ProfileSection, ...]  #: clamp upward
    jumps_m: tuple[float, ...]  #: z of the area jumps [m]
    length_m: float  #: solid length along z [m]
    volume_m3: float  #: B-rep volume [m^3]
    samples: int  #: slices taken
    sample_z_m: NDArray[np.float64]  #: z of the tabulated samples [m], ascending, (n,)
    #: I_xx − I_yy [m^4], I_xy [m^4], x̄ [m], ȳ [m] of each sample's section, (n, 4)
    shape_moments: NDArray[np.float64]

    def moments_at(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """:attr:`shape_moments` interpolated linearly at ``z`` [m], (len(z), 4)."""
        return np.column_stack([np.interp(z, self.sample_z_m, self.shape_moments[:, k])
                                for k in range(self.shape_moments.shape[1])])

    def to_dict(self) -> dict[str, Any]:
        """Plain fields for JSON (the profile as its nodes)."""
        return {"length_m": self.length_m, "volume_m3": self.volume_m3,
                "profile_volume_m3": self.profile.volume(), "samples": self.samples,
                "jumps_m": list(self.jumps_m),
                "sections": [asdict(s) for s in self.sections]}


def _runs(z: np.ndarray, a: np.ndarray, breaks: np.ndarray, jumps: np.ndarray) -> list:
    """Group the break intervals into runs of one kind (constant / varying), split at jumps."""
    runs: list[list[Any]] = []
    for z0, z1 in itertools.pairwise(breaks):
        inside = a[(z > z0) & (z < z1)]
        constant = bool(np.ptp(inside) <= CONSTANT_REL * inside.max())
        same = runs and runs[-1][2] == constant and (not constant or math.isclose(
            runs[-1][3], float(inside.mean()), rel_tol=CONSTANT_REL))
        if same and not np.any(np.isclose(jumps, z0, atol=1e-9)):
            runs[-1][1] = z1
        else:
            runs.append([z0, z1, constant, float(inside.mean())])
    return runs


def sliced_profile(shape: Any, length_mm: float) -> SlicedProfile:
    """Slice ``shape`` (chisel frame, mm, z in [0, ``length_mm``]) into a :class:`SlicedProfile`."""
    breaks, jumps = breaks_and_jumps(shape, length_mm)
    keep = np.diff(breaks) > 10.0 * PLANE_OFFSET_MM
    breaks = np.concatenate([breaks[:-1][keep], breaks[-1:]])
    area = _Slicer(shape)
    parts = [_interval_samples(area, float(a), float(b))
             for a, b in itertools.pairwise(breaks)]
    z = np.concatenate([p[0] for p in parts])
    values = np.concatenate([p[1] for p in parts])
    a, j = values[:, 0], values[:, 1]
    profile = AreaProfile.from_samples(z * MM, a * MM**2, breaks=jumps * MM)
    sections = []
    for i, (z0, z1, constant, _) in enumerate(_runs(z, a, breaks, jumps)):
        inside = a[(z > z0) & (z < z1)] * MM**2
        sections.append(ProfileSection(
            name=f"section{i + 1}", z_bottom_m=z0 * MM, z_top_m=z1 * MM, constant=constant,
            area_min_m2=float(inside.min()), area_max_m2=float(inside.max()),
            mean_area_m2=profile.mean_area(z0 * MM, z1 * MM)))
    return SlicedProfile(profile=profile, sections=tuple(sections),
                         polar_moment=AreaProfile.from_samples(z * MM, j * MM**4,
                                                               breaks=jumps * MM),
                         jumps_m=tuple(float(j) * MM for j in jumps), length_m=length_mm * MM,
                         volume_m3=shape.Volume() * MM**3, samples=area.count,
                         sample_z_m=z * MM,
                         shape_moments=values[:, 2:] * np.array([MM**4, MM**4, MM, MM]))


def profile_arrays(sliced: SlicedProfile) -> dict[str, np.ndarray]:
    """``sliced`` as named arrays (a cache entry, :class:`chisel.geometry.cache.SliceCache`)."""
    from chisel.geometry.cache import json_array

    scalars = {"length_m": sliced.length_m, "volume_m3": sliced.volume_m3,
               "samples": sliced.samples, "jumps_m": list(sliced.jumps_m),
               "sections": [asdict(s) for s in sliced.sections]}
    return {"area_z": sliced.profile.z, "area_lo": sliced.profile.area_lo,
            "area_hi": sliced.profile.area_hi, "polar_z": sliced.polar_moment.z,
            "polar_lo": sliced.polar_moment.area_lo, "polar_hi": sliced.polar_moment.area_hi,
            "sample_z_m": sliced.sample_z_m, "shape_moments": sliced.shape_moments,
            "scalars": json_array(scalars)}


def profile_from_arrays(arrays: dict[str, np.ndarray]) -> SlicedProfile:
    """The inverse of :func:`profile_arrays` (``KeyError``/``ValueError`` if malformed)."""
    from chisel.geometry.cache import array_json

    s = array_json(arrays["scalars"])
    return SlicedProfile(
        profile=AreaProfile(arrays["area_z"], arrays["area_lo"], arrays["area_hi"]),
        polar_moment=AreaProfile(arrays["polar_z"], arrays["polar_lo"], arrays["polar_hi"]),
        sections=tuple(ProfileSection(**x) for x in s["sections"]),
        jumps_m=tuple(float(x) for x in s["jumps_m"]), length_m=float(s["length_m"]),
        volume_m3=float(s["volume_m3"]), samples=int(s["samples"]),
        sample_z_m=arrays["sample_z_m"], shape_moments=arrays["shape_moments"])
