r"""The informed rod of a solid source: slice it, find its regions, get their compliances, build it.

:func:`informed_design` takes any :class:`~chisel.geometry.source.SolidSource` (parametric or
STEP). It finds the regions of its sliced A(z) (:func:`chisel.geometry.junctions.find_regions`)
and gets each one's extra compliance (:mod:`chisel.fem3d.junction`) from the compliance cache
(:class:`chisel.fem3d.junction_cache.ComplianceCache`, beside the mesh cache) or by a static
solve: axisymmetric on its meridian if it is round, else on a graded curved P2 mesh of its
slab. Each region is solved with a sliding bottom (its junctions, tapers and grooves); the
clamp region once more with its bottom clamped. The design starts from the source's sliced
rod (:func:`chisel.fem1d.rods.source_sliced_rod`: the same elements and gauge node) and adds,
one term at a time (:class:`Term`),

1. the lateral inertia (Rayleigh–Love, J(z) sliced on the solid),
2. each region's compliance with a sliding bottom,
3. the clamp: the clamp region's compliance clamped instead of sliding,

so the frequencies after each term split the sliced rod's gap to 3D term by term. The last
is the informed rod (:func:`chisel.fem1d.informed.informed_rod`). ``seconds_per_design`` is the
wall time of one design with every region on disk (regions found, entries read, rod built,
its modes), measured on a second pass.

The informed rod's clamp is the end face z = 0: a chisel clamped up its tip
(``clamp_length_mm`` > 0) is refused, as is a bad option, before any slicing or solve.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from chisel.fem1d import rod_modes
from chisel.fem1d.informed import SeriesCompliance, informed_rod
from chisel.fem1d.rod import FINE_ELEMENT_LENGTH, Rod
from chisel.fem3d.junction import AxisymmetricResolution, RegionCompliance
from chisel.geometry.junctions import Region
from chisel.geometry.slicing import SlicedProfile
from chisel.geometry.source import SolidSource
from numpy.typing import NDArray

if TYPE_CHECKING:
    import cadquery as cq
    from chisel.fem3d.junction_cache import ComplianceCache
    from chisel.geometry.tetmesh import TetMesh

log = logging.getLogger(__name__)

LATERAL_TERM = "lateral inertia"  #: the Rayleigh–Love term's name
CLAMP_TERM = "clamp"  #: the term of the clamp region clamped instead of sliding
#: The slab mesh sizes allowed [mm]: below, a region's P2 solve grows past a few GB; above, the
#: drawing's blade slab at 6 mm has too many mid-edge nodes off their chords to be meshed.
SOLID_H_RANGE_MM = (0.5, 5.0)


@dataclass(frozen=True, kw_only=True)
class InformedOptions:
    """How the regions of the informed rod are solved (validated on construction)."""

    #: the axisymmetric solve of a round region (relative to its smallest radius)
    axisymmetric: AxisymmetricResolution = field(default_factory=AxisymmetricResolution)
    #: target size of the graded curved P2 slab mesh of a non-round region [mm] (also the
    #: node spacing of its ū fit): from 3 to 2.12 mm the drawing's shoulder E·C moved by
    #: 0.8 %, its grooves' by 4 %, its frequencies by <= 0.01 % (bench_informed --checks)
    solid_h_mm: float = 2.12

    def __post_init__(self) -> None:
        lo, hi = SOLID_H_RANGE_MM
        if not lo <= self.solid_h_mm <= hi:
            raise ValueError(f"solid_h_mm must be in [{lo:g}, {hi:g}] mm, got "
                             f"{self.solid_h_mm!r}")

    def method(self, region: Region) -> dict[str, Any]:
        """The solve's settings (part of the cache key)."""
        if region.round:
            a = self.axisymmetric
            return {"solver": "axisymmetric", "degree": a.degree, "h_rel": a.h_rel,
                    "corner_rel": a.corner_rel, "slope": a.slope, "fit_rel": a.fit_rel}
        from chisel.geometry.graded_mesh import Grading, graded_options

        return {"solver": "solid", "mesh": graded_options(self.solid_h_mm, Grading(), 2)}


@dataclass(frozen=True, kw_only=True)
class RegionResult:
    """A region and its compliances (E-normalised, z from the region's bottom)."""

    region: Region  #: where it is
    sliding: RegionCompliance  #: bottom free to contract
    clamped: RegionCompliance | None  #: bottom clamped (the clamp region only)
    method: str  #: ``axisymmetric`` or ``solid``
    computed: bool  #: solved now (False: read from the cache)

    def to_dict(self) -> dict[str, Any]:
        """JSON form: where, how, and E·C [1/m] sliding and clamped."""
        r = self.region
        return {"name": r.name, "z_m": [r.z_lo, r.z_hi], "round": r.round, "method": self.method,
                "e_c_sliding": self.sliding.total,
                "e_c_clamped": None if self.clamped is None else self.clamped.total,
                "rod_flexibility": self.sliding.rod_flexibility, "dofs": self.sliding.dofs,
                "computed": self.computed}


def check_informed(source: SolidSource) -> None:
    """Refuse (``ValueError``) a source the informed rod does not model: clamped up its tip."""
    length = source.params.clamp_length_mm
    if not source.is_step and length:
        raise ValueError(f"the informed rod needs clamp_length_mm = 0 (its clamp is the end "
                         f"face z = 0), got {length:g} mm")


def slab_mesher(shape: cq.Shape | Callable[[], cq.Shape], region: Region, h_mm: float
                ) -> Callable[[], TetMesh]:
    """A function meshing the region's slab once (graded, curved P2), on first call; ``shape``
    is the solid or a function returning it."""
    from chisel.geometry.graded_mesh import build_graded_mesh
    from chisel.geometry.junctions import slab_of

    made: list[TetMesh] = []

    def mesh() -> TetMesh:
        if not made:
            solid = shape() if callable(shape) else shape
            made.append(build_graded_mesh(slab_of(solid, region), h_mm=h_mm))
        return made[0]

    return mesh


def _solve(sliced: SlicedProfile, region: Region, *, clamped: bool, poisson_ratio: float,
           options: InformedOptions, mesh: Callable[[], TetMesh] | None
           ) -> RegionCompliance:
    from chisel.fem3d.junction import axisymmetric_compliance, solid_compliance
    from chisel.geometry.junctions import region_meridian, region_profile

    if region.round:
        return axisymmetric_compliance(region_meridian(sliced, region, clamped=clamped),
                                       poisson_ratio=poisson_ratio,
                                       resolution=options.axisymmetric)
    return solid_compliance(mesh(), poisson_ratio=poisson_ratio, clamped=clamped,
                            profile=region_profile(sliced.profile, region),
                            fit_spacing=options.solid_h_mm * 1e-3)


def region_results(shape: cq.Shape | Callable[[], cq.Shape], sliced: SlicedProfile, *,
                   poisson_ratio: float, options: InformedOptions = InformedOptions(),
                   cache_dir: str | Path | None = None,
                   cache: ComplianceCache | None = None) -> tuple[RegionResult, ...]:
    """Every region of ``sliced`` with its compliances, cached.

    ``shape`` is the solid (cadquery, mm, chisel frame), only meshed for a non-round region
    missing from the cache; it may be a function returning it (made on first need).
    ``cache``: a :class:`~chisel.fem3d.junction_cache.ComplianceCache` to reuse (it keeps the
    entries it read), else one in ``cache_dir`` (None: ``$CHISEL_CACHE``).
    """
    from chisel.fem3d.junction_cache import ComplianceCache
    from chisel.geometry.junctions import find_regions, fingerprint

    cache = cache or ComplianceCache(cache_dir)
    out = []
    for region in find_regions(sliced):
        mesh = None if region.round else slab_mesher(shape, region, options.solid_h_mm)
        values, computed = {}, False
        for clamped in (False, True) if region.clamped else (False,):
            signature = fingerprint(sliced, region, clamped=clamped)
            bucket = cache.bucket(signature, poisson_ratio=poisson_ratio,
                                  method=options.method(region))
            value = cache.load(bucket, signature)
            if value is None:
                with cache.building(bucket, signature):
                    value = cache.load(bucket, signature)
                    if value is None:
                        log.info("region %s (clamped=%s): solving", region.name, clamped)
                        value = _solve(sliced, region, clamped=clamped,
                                       poisson_ratio=poisson_ratio, options=options, mesh=mesh)
                        cache.store(bucket, signature, value)
                        computed = True
            values[clamped] = value
        out.append(RegionResult(region=region, sliding=values[False],
                                clamped=values.get(True), computed=computed,
                                method="axisymmetric" if region.round else "solid"))
    return tuple(out)


def series_compliance(result: RegionResult, *, youngs_modulus: float,
                      clamped: bool) -> SeriesCompliance:
    """The region's Δc(z) [m/N] in the solid's frame (``clamped``: the clamped solve)."""
    value = result.clamped if clamped and result.clamped is not None else result.sliding
    return SeriesCompliance(name=result.region.name, z=value.z + result.region.z_lo,
                            cumulative=value.flexibility / youngs_modulus)


@dataclass(frozen=True, kw_only=True)
class Term:
    """One correction added to the rod and what it did."""

    name: str  #: ``areas`` (the sliced rod), :data:`LATERAL_TERM`, a region, :data:`CLAMP_TERM`
    what: str  #: the correction in words
    frequencies_hz: NDArray[np.float64]  #: the rod's frequencies with this term [Hz], (n,)
    compliance_m_per_n: float  #: the term's extra compliance C [m/N] (0: none)

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"name": self.name, "what": self.what,
                "frequencies_hz": self.frequencies_hz.tolist(),
                "compliance_m_per_n": self.compliance_m_per_n}


@dataclass(frozen=True, kw_only=True)
class InformedDesign:
    """The sliced and the informed rod of one solid, and the terms between them."""

    terms: tuple[Term, ...]  #: areas (the sliced rod), lateral inertia, each region, clamp
    regions: tuple[RegionResult, ...]  #: the regions solved
    rod: Rod  #: the informed rod
    seconds_per_design: float  #: regions found, cache read, rod built and solved [s]

    @property
    def sliced_hz(self) -> NDArray[np.float64]:
        """The sliced rod's frequencies [Hz], (n,)."""
        return self.terms[0].frequencies_hz

    @property
    def informed_hz(self) -> NDArray[np.float64]:
        """The informed rod's frequencies [Hz], (n,)."""
        return self.terms[-1].frequencies_hz

    def to_dict(self) -> dict[str, Any]:
        """The ``informed`` object of ``chisel compare --json``."""
        return {"terms": [t.to_dict() for t in self.terms],
                "regions": [r.to_dict() for r in self.regions],
                "elements": len(self.rod.lengths),
                "seconds_per_design": self.seconds_per_design}


def _what(result: RegionResult) -> str:
    r = result.region
    kind = "the clamp region, its bottom sliding" if r.clamped else "a change of section"
    return (f"{kind}, {1e3 * r.z_lo:.1f}-{1e3 * r.z_hi:.1f} mm "
            f"({'axisymmetric' if r.round else '3D slab'} static solve)")


def rod_terms(base: Rod, sliced: SlicedProfile, regions: tuple[RegionResult, ...], *,
              poisson_ratio: float, n_modes: int = 4) -> tuple[Term, ...]:
    """The sliced rod ``base``, then the terms added one by one (module docstring)."""
    e = base.youngs_modulus
    terms = [Term(name="areas", what="the sliced rod (areas sliced on the solid)",
                  frequencies_hz=rod_modes(base, n_modes).frequencies_hz,
                  compliance_m_per_n=0.0)]
    steps: list[tuple[str, str, list[SeriesCompliance], float]] = []
    held: list[SeriesCompliance] = []
    for result in regions:
        c = series_compliance(result, youngs_modulus=e, clamped=False)
        held = [*held, c]
        steps.append((result.region.name, _what(result), held, c.total))
    clamp = next((r for r in regions if r.region.clamped and r.clamped is not None), None)
    if clamp is not None:
        swapped = [series_compliance(r, youngs_modulus=e, clamped=r is clamp) for r in regions]
        steps.append((CLAMP_TERM, "the clamp region clamped instead of sliding", swapped,
                      swapped[regions.index(clamp)].total
                      - series_compliance(clamp, youngs_modulus=e, clamped=False).total))
    rod = informed_rod(base, polar_moment=sliced.polar_moment, poisson_ratio=poisson_ratio)
    terms.append(Term(name=LATERAL_TERM, what="lateral inertia (Rayleigh–Love, ν²J)",
                      frequencies_hz=rod_modes(rod, n_modes).frequencies_hz,
                      compliance_m_per_n=0.0))
    for name, what, corrections, total in steps:
        rod = informed_rod(base, polar_moment=sliced.polar_moment, poisson_ratio=poisson_ratio,
                           corrections=corrections)
        terms.append(Term(name=name, what=what,
                          frequencies_hz=rod_modes(rod, n_modes).frequencies_hz,
                          compliance_m_per_n=total))
    return tuple(terms)


def informed_rod_of(base: Rod, sliced: SlicedProfile, regions: tuple[RegionResult, ...], *,
                    poisson_ratio: float) -> Rod:
    """The informed rod: ``base`` (the sliced rod), lateral inertia, every region (the clamp
    clamped)."""
    corrections = [series_compliance(r, youngs_modulus=base.youngs_modulus, clamped=True)
                   for r in regions]
    return informed_rod(base, polar_moment=sliced.polar_moment, poisson_ratio=poisson_ratio,
                        corrections=corrections)


def _check_modes(n_modes: int, rod: Rod) -> None:
    if not 1 <= n_modes <= rod.n_dofs:
        raise ValueError(f"n_modes must be in [1, {rod.n_dofs}] (the rod's DOFs), got {n_modes}")


def _sliced_and_regions(source: SolidSource, options: InformedOptions, n_modes: int,
                        element_length: float, cache_dir: str | Path | None
                        ) -> tuple[Rod, tuple[RegionResult, ...]]:
    """(the sliced rod of ``source``, its regions solved or read from the cache), the source
    and ``n_modes`` checked first."""
    from chisel.fem1d.rods import source_sliced_rod

    check_informed(source)
    base = source_sliced_rod(source, element_length=element_length)
    _check_modes(n_modes, base)
    regions = region_results(lambda: source.shape, source.sliced,
                             poisson_ratio=source.params.poisson_ratio, options=options,
                             cache_dir=cache_dir)
    return base, regions


def informed_design(source: SolidSource, *, options: InformedOptions = InformedOptions(),
                    n_modes: int = 4, element_length: float = FINE_ELEMENT_LENGTH,
                    cache_dir: str | Path | None = None) -> InformedDesign:
    """The informed rod of ``source`` and its term split (module docstring).

    ``cache_dir``: the cache directory (None: ``$CHISEL_CACHE``), the compliances in its
    ``junctions`` folder. Raises ``ValueError`` (:func:`check_informed`, or ``n_modes`` above
    the rod's DOFs) before any solve.

    Returns
    -------
    InformedDesign
    """
    from chisel.fem3d.junction_cache import ComplianceCache

    base, regions = _sliced_and_regions(source, options, n_modes, element_length, cache_dir)
    sliced, nu = source.sliced, source.params.poisson_ratio
    start = time.perf_counter()
    cached = region_results(lambda: source.shape, sliced, poisson_ratio=nu, options=options,
                            cache=ComplianceCache(cache_dir))
    rod = informed_rod_of(base, sliced, cached, poisson_ratio=nu)
    rod_modes(rod, n_modes)
    seconds = time.perf_counter() - start
    terms = rod_terms(base, sliced, regions, poisson_ratio=nu, n_modes=n_modes)
    return InformedDesign(terms=terms, regions=regions, seconds_per_design=seconds, rod=rod)


def informed_hz(source: SolidSource, *, n_modes: int = 4,
                options: InformedOptions = InformedOptions(),
                element_length: float = FINE_ELEMENT_LENGTH,
                cache_dir: str | Path | None = None) -> NDArray[np.float64]:
    """The informed rod's first ``n_modes`` frequencies [Hz] (no term split: one rod solved)."""
    base, regions = _sliced_and_regions(source, options, n_modes, element_length, cache_dir)
    rod = informed_rod_of(base, source.sliced, regions, poisson_ratio=source.params.poisson_ratio)
    return rod_modes(rod, n_modes).frequencies_hz
