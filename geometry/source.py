"""The one input of every model: a solid source, the parametric chisel or a solid read from STEP.

A :class:`SolidSource` is what the rods, the meshers, the 3D models and the studies take. It
is made by :func:`parametric_source` (a solid kind of :mod:`chisel.geometry.solids` built from
:class:`~chisel.geometry.params.ChiselParams`) or :func:`step_source` (a STEP file read and put
in the chisel frame by :func:`chisel.geometry.step.read_cad`, the material from the
parameters). Either way the solid is in the chisel frame: millimetres, axis z, clamp face at
z = 0, impact face at z = L.

What a source cannot answer is a property of the source, stated once here
(:data:`STEP_LIMITS`, :data:`CYLINDER_LIMITS`): a STEP solid has no :class:`ChiselParams`
dimensions, so the paper's rod, the paper reproduction, calibration, the nominal area
assumptions, the error budget's simpler solids and the 3D gauge foil on the hexagonal ram's flat
are not defined for it; the cylinders of the error budget are not the chisel.
:meth:`SolidSource.limits` lists them with the reason; every caller reports that list rather
than a reason of its own.

The cadquery solid (:attr:`SolidSource.shape`) and its sliced A(z)
(:attr:`SolidSource.sliced`, kept in the slice cache) are made on first use (OpenCascade costs
~0.5 GB and seconds), so a source is cheap to build and to validate.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from enum import StrEnum
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

from chisel.geometry.params import MM, ChiselParams
from chisel.geometry.sections import chisel_sections, gauge_z
from chisel.geometry.solids import CHISEL_KINDS, DEFAULT_KIND, check_kind

if TYPE_CHECKING:
    from chisel.geometry.slicing import SlicedProfile
    from chisel.geometry.step import CadSolid


class Capability(StrEnum):
    """What a study can ask of a source beyond its solid."""

    PAPER = "paper"  #: the paper reproduced: Tables 1, 2, 4, eq. 5.3/5.4, Fig. 6
    CALIBRATION = "calibration"  #: dimensions fitted to target frequencies
    NOMINAL_AREAS = "nominal_areas"  #: the paper's rod and its nominal area assumptions
    ERROR_BUDGET = "error_budget"  #: the simpler solids (uniform, stepped cylinder)
    GAUGE_3D = "gauge_3d"  #: the 3D gauge foil on the hexagonal ram's +y flat


#: What a STEP solid cannot answer, and why: the one place these reasons are written.
STEP_LIMITS = {
    Capability.PAPER: "the paper's tables are its 15-element rod built from ChiselParams "
                      "dimensions, which a STEP solid does not have",
    Capability.CALIBRATION: "calibration fits ChiselParams dimensions; a STEP solid's "
                            "dimensions are fixed by its file",
    Capability.NOMINAL_AREAS: "the nominal areas are the paper's assumptions on ChiselParams "
                              "sections; a STEP solid's rod already has its sliced areas, so "
                              "there is no assumption to measure",
    Capability.ERROR_BUDGET: "the uniform and stepped cylinders are built from ChiselParams "
                             "sections",
    Capability.GAUGE_3D: "the study's 3D gauge panel puts the foil on the +y flat of the "
                         "parametric hexagonal ram; `chisel simulate --model 3d --cad FILE` "
                         "puts it at the solid's gauge, where its surface must be flat",
}
#: What a cylinder of the error budget cannot answer, and why.
CYLINDER_LIMITS = {
    Capability.PAPER: "the paper's tables are the chisel's, not a cylinder's",
    Capability.CALIBRATION: "calibration fits the chisel's dimensions to the paper's Table 1",
    Capability.NOMINAL_AREAS: "a cylinder's area law is exact: there is no assumption to "
                              "measure",
    Capability.ERROR_BUDGET: "the error budget is the chisel's",
    Capability.GAUGE_3D: "a cylinder has no hexagonal ram flat for the foil",
}


@dataclass(frozen=True, kw_only=True)
class Limit:
    """One thing a source cannot answer."""

    capability: Capability  #: what
    why: str  #: the reason, in words


@dataclass(frozen=True, kw_only=True)
class SourceDescription:
    """A source as results record it (numbers and names only, no solid)."""

    kind: str  #: a parametric kind, or ``step``
    label: str  #: the solid's name in messages and reports
    length_mm: float  #: clamp face to impact face [mm]
    gauge_z_mm: float  #: gauge height above the clamp face [mm]
    step: dict[str, Any] | None  #: the STEP file as read (:meth:`CadSolid.to_dict`), or None
    limits: tuple[Limit, ...]  #: what the source cannot answer

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return asdict(self) | {"limits": [{"capability": str(x.capability), "why": x.why}
                                          for x in self.limits]}


@dataclass(frozen=True, kw_only=True, eq=False)
class SolidSource:
    """A chisel solid in the chisel frame [mm]: parametric (``cad`` None) or read from STEP.

    Build one with :func:`parametric_source` or :func:`step_source`.
    """

    params: ChiselParams  #: the material always; the dimensions of a parametric solid
    kind: str = DEFAULT_KIND  #: the parametric solid, or ``step``
    cad: CadSolid | None = None  #: the STEP solid (None: parametric)
    #: cache directory of its sliced profile (None: :func:`chisel.geometry.cache.cache_root`)
    cache_dir: str | None = None

    @property
    def is_step(self) -> bool:
        """Whether the solid was read from STEP."""
        return self.cad is not None

    @property
    def mesh_kind(self) -> str:
        """The solid's name in mesh cache keys: the kind, or ``step:<file digest>``."""
        return f"step:{self.cad.digest}" if self.cad is not None else self.kind

    @property
    def label(self) -> str:
        """The solid's name in messages: the kind, or the STEP file's name."""
        return self.cad.path.name if self.cad is not None else self.kind

    @property
    def ends(self) -> Any:
        """The end planes (:class:`chisel.geometry.tagging.EndPlanes`) the tags come from."""
        return self.cad if self.cad is not None else self.params

    @property
    def length_mm(self) -> float:
        """Clamp face to impact face [mm]."""
        return self.ends.total_length_mm

    @property
    def volume_mm3(self) -> float:
        """The solid's volume for estimates [mm^3]: a STEP solid's B-rep volume, a parametric
        solid's area law (:func:`chisel.geometry.solids.variant_profile`: no CAD work; the
        drawing's is its nominal law, within 1 % of its B-rep)."""
        if self.cad is not None:
            return self.cad.volume_mm3
        from chisel.geometry.solids import variant_profile

        return variant_profile(self.params, self.kind).volume() / MM**3

    @property
    def gauge_z_mm(self) -> float:
        """Gauge height above the clamp face [mm]: the parametric gauge (``gauge_ram_fraction``
        along the ram) or, on a STEP solid, ``gauge_from_impact_mm`` below its impact face
        (0: mid-length)."""
        if self.cad is None:
            return gauge_z(self.params) / MM
        below = self.params.gauge_from_impact_mm
        return self.length_mm / 2.0 if not below else self.length_mm - below

    @property
    def gauge_span_mm(self) -> tuple[float, float]:
        """The heights a gauge foil may cover [mm]: a parametric solid's ram (its flats), a
        STEP solid's whole length."""
        if self.cad is not None:
            return 0.0, self.length_mm
        ram = next(s for s in chisel_sections(self.params) if s.name == "ram")
        return ram.z_bottom / MM, ram.z_top / MM

    @property
    def radius_mm(self) -> float:
        """An upper bound of the solid's distance from its axis [mm] (no meshing): the
        parametric sections' circumradii (shank, rounded hexagon's corners), a STEP solid's
        bounding box."""
        if self.cad is not None:
            box = self.cad.shape.BoundingBox()
            return math.hypot(max(abs(box.xmin), abs(box.xmax)),
                              max(abs(box.ymin), abs(box.ymax)))
        p = self.params
        return max(p.shank_diameter_mm / 2.0, p.ram_across_flats_mm / math.sqrt(3.0))

    @property
    def impact_radius_mm(self) -> float:
        """An upper bound of the impact face's reach from the axis [mm]: the shank's radius
        (a parametric solid's impact end), :attr:`radius_mm` on a STEP solid."""
        return self.radius_mm if self.cad is not None else self.params.shank_diameter_mm / 2.0

    @property
    def gauge_mm(self) -> tuple[float, float, float]:
        """The gauge point on the axis [mm]."""
        return (0.0, 0.0, self.gauge_z_mm)

    @cached_property
    def shape(self) -> Any:
        """The cadquery solid, axis z, clamp face at z = 0 [mm] (built on first use)."""
        if self.cad is not None:
            return self.cad.shape
        from chisel.geometry.cad import build_solid

        return build_solid(self.params, self.kind)

    @cached_property
    def mirror_planes(self) -> tuple[str, ...]:
        """The planes x = 0, y = 0 the solid is mirror-symmetric about
        (:mod:`chisel.geometry.symmetry`): both for a parametric solid, by construction (its
        features come in pairs on ±x and ±y; tested on the B-rep), those found on a STEP
        solid's B-rep."""
        from chisel.geometry.symmetry import PLANES, mirror_planes

        return PLANES if self.cad is None else mirror_planes(self.cad.shape)

    @cached_property
    def sliced(self) -> SlicedProfile:
        """A(z) sliced on the solid's B-rep and the sections found on it (on first use),
        through the slice cache (:class:`chisel.geometry.cache.SliceCache` in ``cache_dir``):
        a solid sliced before is not built again."""
        from chisel.geometry.cache import SliceCache, slice_key
        from chisel.geometry.slicing import sliced_profile

        cache, key = SliceCache(self.cache_dir), slice_key(self.params, kind=self.mesh_kind)
        sliced = cache.load(key)
        if sliced is None:
            sliced = sliced_profile(self.shape, self.length_mm)
            cache.store(key, sliced)
        return sliced

    def limits(self) -> tuple[Limit, ...]:
        """What this source cannot answer, with the reason (none for the chisel's own solids)."""
        if self.cad is not None:
            table = STEP_LIMITS
        else:
            table = {} if self.kind in CHISEL_KINDS else CYLINDER_LIMITS
        return tuple(Limit(capability=c, why=w) for c, w in table.items())

    def supports(self, capability: Capability) -> bool:
        """Whether ``capability`` is defined for this source."""
        return all(x.capability != capability for x in self.limits())

    def describe(self) -> SourceDescription:
        """The source as results record it."""
        return SourceDescription(kind="step" if self.is_step else self.kind, label=self.label,
                                 length_mm=self.length_mm, gauge_z_mm=self.gauge_z_mm,
                                 step=None if self.cad is None else self.cad.to_dict(),
                                 limits=self.limits())


def parametric_source(params: ChiselParams, kind: str = DEFAULT_KIND, *,
                      cache_dir: str | Path | None = None) -> SolidSource:
    """The parametric solid ``kind`` of ``params`` (:func:`chisel.geometry.cad.chisel_solid`),
    its sliced profile cached in ``cache_dir`` (None: the default cache)."""
    if params.gauge_from_impact_mm:
        raise ValueError(
            f"gauge_from_impact_mm applies to a --cad FILE.step chisel only, got "
            f"{params.gauge_from_impact_mm:g} mm without --cad; the parametric chisel's gauge "
            "is gauge_ram_fraction (in [0, 1] along the ram)")
    return SolidSource(params=params, kind=check_kind(kind),
                       cache_dir=None if cache_dir is None else str(cache_dir))


def step_source(path: str | Path, params: ChiselParams, *, units: str | None = None,
                axis: str = "principal", clamp_end: str = "min",
                cache_dir: str | Path | None = None) -> SolidSource:
    """The solid of STEP file ``path`` (read and checked by
    :func:`chisel.geometry.step.read_cad`), the material and gauge from ``params``, its sliced
    profile cached in ``cache_dir`` (None: the default cache).

    Raises ``ValueError`` naming the file if it cannot be read or is no chisel, and if
    ``gauge_from_impact_mm`` does not lie inside the solid; both before any slicing or meshing.
    """
    from chisel.geometry.step import read_cad

    source = SolidSource(params=params, kind="step",
                         cad=read_cad(path, units=units, axis=axis, clamp_end=clamp_end),
                         cache_dir=None if cache_dir is None else str(cache_dir))
    below, length = params.gauge_from_impact_mm, source.length_mm
    if below and not below < length:
        raise ValueError(
            f"gauge_from_impact_mm must be in (0, {length:.6g}) mm for --cad {path} (its "
            f"length along the axis; 0: mid-length), got {below:g}")
    return source

