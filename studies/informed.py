r"""The informed rod of a solid: slice it, find its regions, get their compliances, build it.

:func:`region_results` finds the regions of a sliced solid
(:func:`chisel.geometry.junctions.find_regions`) and gets each one's extra compliance
(:mod:`chisel.fem3d.junction`) from the cache (:class:`chisel.fem3d.junction_cache.ComplianceCache`)
or by a static solve: axisymmetric on its meridian if it is round, else on a graded curved P2
mesh of its slab. Each region is solved with a sliding bottom (its junctions, tapers and
grooves); the clamp region once more with its bottom clamped. :func:`informed_design` builds
the sliced rod, then adds, one term at a time,

1. the lateral inertia (Rayleigh–Love, J(z) sliced on the solid),
2. each region's compliance with a sliding bottom,
3. the clamp: the clamp region's compliance clamped instead of sliding,

and reports the frequencies after each term (the term-by-term split of the 1D–3D gap) and the
wall time of a design with every region cached (regions, cache look-ups, rod, modes).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from chisel.fem1d import rod_modes
from chisel.fem1d.informed import SeriesCompliance, informed_rod
from chisel.fem1d.rod import Rod
from chisel.fem1d.sliced import sliced_rod
from chisel.fem3d.junction import AxisymmetricResolution, RegionCompliance
from chisel.geometry.junctions import Region
from chisel.geometry.slicing import SlicedProfile
from numpy.typing import NDArray

log = logging.getLogger(__name__)

CLAMP_TERM = "clamp"  #: the term of the clamp region clamped instead of sliding


@dataclass(frozen=True, kw_only=True)
class InformedOptions:
    """How the regions are solved."""

    axisymmetric: AxisymmetricResolution = field(default_factory=AxisymmetricResolution)
    #: target size of the graded curved P2 slab mesh of a non-round region [mm] (also the
    #: node spacing of its ū fit): from 3 to 2.12 mm the drawing's shoulder E·C moved by
    #: 0.8 %, its grooves' by 4 %, its frequencies by <= 0.01 %; on the stepped cylinder's
    #: regions the slab path is 1-3 % below the axisymmetric one (bench_informed --checks)
    solid_h_mm: float = 2.12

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
    computed: bool  #: solved now (False: loaded from the cache)


def _solve(shape: Any, sliced: SlicedProfile, region: Region, *, clamped: bool,
           poisson_ratio: float, options: InformedOptions, mesh: Any) -> RegionCompliance:
    from chisel.fem3d.junction import axisymmetric_compliance, solid_compliance
    from chisel.geometry.junctions import region_meridian, region_profile

    if region.round:
        return axisymmetric_compliance(region_meridian(sliced, region, clamped=clamped),
                                       poisson_ratio=poisson_ratio,
                                       resolution=options.axisymmetric)
    return solid_compliance(mesh(), poisson_ratio=poisson_ratio, clamped=clamped,
                            profile=region_profile(sliced.profile, region),
                            fit_spacing=options.solid_h_mm * 1e-3)


def slab_mesher(shape: Any, region: Region, h_mm: float) -> Any:
    """A function meshing the region's slab once (graded, curved P2), on first call."""
    from chisel.geometry import ChiselParams
    from chisel.geometry.graded_mesh import SolidSource, build_graded_mesh
    from chisel.geometry.junctions import SlabEnds, region_slab

    made: list[Any] = []

    def mesh() -> Any:
        if not made:
            slab = region_slab(shape() if callable(shape) else shape, region)
            source = SolidSource(params=ChiselParams(), kind=f"region:{region.name}",
                                 ends=SlabEnds(total_length_mm=region.length * 1e3),
                                 label=region.name, gauge_mm=(0.0, 0.0, 0.0),
                                 build=lambda: slab)
            made.append(build_graded_mesh(source, h_mm=h_mm))
        return made[0]

    return mesh


def region_results(shape: Any, sliced: SlicedProfile, *, poisson_ratio: float,
                   options: InformedOptions = InformedOptions(),
                   cache_dir: str | Path | None = None,
                   cache: Any = None) -> tuple[RegionResult, ...]:
    """Every region of ``sliced`` with its compliances, cached.

    ``shape`` is the solid (cadquery, mm, chisel frame), only meshed for a non-round region
    missing from the cache; it may be a function returning it (made on first need).
    ``cache``: a :class:`~chisel.fem3d.junction_cache.ComplianceCache` to reuse (it keeps the
    entries it read), else one on ``cache_dir``.
    """
    from chisel.fem3d.junction_cache import ComplianceCache
    from chisel.geometry.junctions import find_regions, fingerprint

    cache = cache or ComplianceCache(cache_dir)
    out = []
    for region in find_regions(sliced):
        mesh = None if region.round else slab_mesher(shape, region, options.solid_h_mm)
        values, computed = {}, False
        for clamped in (False, True) if region.clamped else (False,):
            key = cache.key(fingerprint(sliced, region, clamped=clamped),
                            poisson_ratio=poisson_ratio, method=options.method(region))
            value = cache.load(key)
            if value is None:
                log.info("region %s (clamped=%s): solving", region.name, clamped)
                value = _solve(shape, sliced, region, clamped=clamped,
                               poisson_ratio=poisson_ratio, options=options, mesh=mesh)
                cache.store(key, value)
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

    name: str  #: ``areas`` (the sliced rod), ``lateral inertia``, a region, :data:`CLAMP_TERM`
    frequencies_hz: NDArray[np.float64]  #: the rod's frequencies with this term [Hz]
    compliance_m_per_n: float  #: the term's extra compliance C [m/N] (0: none)


@dataclass(frozen=True, kw_only=True)
class InformedDesign:
    """The sliced and the informed rod of one solid, and the terms between them."""

    terms: tuple[Term, ...]  #: areas, lateral inertia, each region, clamp
    regions: tuple[RegionResult, ...]  #: the regions solved
    rod: Rod  #: the informed rod
    seconds_per_design: float  #: regions found, cache read, rod built and solved [s]

    @property
    def sliced_hz(self) -> NDArray[np.float64]:
        """The sliced rod's frequencies [Hz]."""
        return self.terms[0].frequencies_hz

    @property
    def informed_hz(self) -> NDArray[np.float64]:
        """The informed rod's frequencies [Hz]."""
        return self.terms[-1].frequencies_hz


def rod_terms(sliced: SlicedProfile, regions: tuple[RegionResult, ...], *, youngs_modulus: float,
              density: float, poisson_ratio: float, n_modes: int = 4) -> tuple[Term, ...]:
    """The sliced rod, then the terms added one by one (module docstring)."""
    base = sliced_rod(sliced, youngs_modulus=youngs_modulus, density=density)
    terms = [Term(name="areas", frequencies_hz=rod_modes(base, n_modes).frequencies_hz,
                  compliance_m_per_n=0.0)]
    steps: list[tuple[str, list[SeriesCompliance], float]] = []
    held: list[SeriesCompliance] = []
    for result in regions:
        c = series_compliance(result, youngs_modulus=youngs_modulus, clamped=False)
        held = [*held, c]
        steps.append((result.region.name, held, c.total))
    clamp = next((r for r in regions if r.region.clamped and r.clamped is not None), None)
    if clamp is not None:
        swapped = [series_compliance(r, youngs_modulus=youngs_modulus, clamped=True)
                   if r is clamp else series_compliance(r, youngs_modulus=youngs_modulus,
                                                        clamped=False) for r in regions]
        steps.append((CLAMP_TERM, swapped, swapped[regions.index(clamp)].total
                      - series_compliance(clamp, youngs_modulus=youngs_modulus,
                                          clamped=False).total))
    rod = informed_rod(base, polar_moment=sliced.polar_moment, poisson_ratio=poisson_ratio)
    terms.append(Term(name="lateral inertia", frequencies_hz=rod_modes(rod, n_modes).frequencies_hz,
                      compliance_m_per_n=0.0))
    for name, corrections, total in steps:
        rod = informed_rod(base, polar_moment=sliced.polar_moment, poisson_ratio=poisson_ratio,
                           corrections=corrections)
        terms.append(Term(name=name, frequencies_hz=rod_modes(rod, n_modes).frequencies_hz,
                          compliance_m_per_n=total))
    return tuple(terms)


def informed_rod_of(sliced: SlicedProfile, regions: tuple[RegionResult, ...], *,
                    youngs_modulus: float, density: float, poisson_ratio: float,
                    gauge: float | None = None) -> Rod:
    """The informed rod: sliced areas, lateral inertia, every region (the clamp clamped)."""
    base = sliced_rod(sliced, youngs_modulus=youngs_modulus, density=density, gauge=gauge)
    corrections = [series_compliance(r, youngs_modulus=youngs_modulus, clamped=True)
                   for r in regions]
    return informed_rod(base, polar_moment=sliced.polar_moment, poisson_ratio=poisson_ratio,
                        corrections=corrections)


def informed_design(shape: Any, sliced: SlicedProfile, *, youngs_modulus: float, density: float,
                    poisson_ratio: float, n_modes: int = 4,
                    options: InformedOptions = InformedOptions(),
                    cache_dir: str | Path | None = None) -> InformedDesign:
    """The informed rod of the solid ``shape`` (sliced as ``sliced``) and its term split.

    ``seconds_per_design`` is timed on a second pass, every region then on disk (read by a
    new cache object): :func:`region_results`, :func:`informed_rod_of` and its first
    ``n_modes`` modes.
    """
    regions = region_results(shape, sliced, poisson_ratio=poisson_ratio, options=options,
                             cache_dir=cache_dir)
    start = time.perf_counter()
    cached = region_results(shape, sliced, poisson_ratio=poisson_ratio, options=options,
                            cache_dir=cache_dir)
    rod = informed_rod_of(sliced, cached, youngs_modulus=youngs_modulus, density=density,
                          poisson_ratio=poisson_ratio)
    rod_modes(rod, n_modes)
    seconds = time.perf_counter() - start
    terms = rod_terms(sliced, regions, youngs_modulus=youngs_modulus, density=density,
                      poisson_ratio=poisson_ratio, n_modes=n_modes)
    return InformedDesign(terms=terms, regions=regions, rod=rod, seconds_per_design=seconds)
