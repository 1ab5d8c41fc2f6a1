"""The rods of a solid source: the paper's, and converged ones with nominal or sliced areas.

* ``paper``: the paper's 4/4/4/3 elements on the chisel's four sections (eq. 3.2), the
  solid's nominal area law (:func:`chisel.geometry.solids.variant_profile`);
* ``nominal``: elements of at most ``element_length`` on the same sections, the same law;
* ``sliced``: the areas sliced on the solid's B-rep (:attr:`SolidSource.sliced`), each section
  found on them with its own elements of at most ``element_length``
  (:func:`chisel.fem1d.sliced.sliced_rod`).

The first two need :class:`~chisel.geometry.ChiselParams` sections, which a STEP solid does
not have (:data:`chisel.geometry.source.Capability.NOMINAL_AREAS`); the sliced rod is defined
for every source. The chisel's solids (``drawing``, ``nominal``) put a node at the gauge; the
cylinders of the error budget have no ram and no gauge node.
"""

from __future__ import annotations

from dataclasses import dataclass

from chisel.fem1d.rod import (
    FINE_ELEMENT_LENGTH,
    PAPER_ELEMENTS,
    Rod,
    elements_for,
    rod_from_profile,
)
from chisel.fem1d.sliced import sliced_rod
from chisel.geometry import MM, ChiselParams, gauge_z, si
from chisel.geometry.solids import CHISEL_KINDS, variant_profile, variant_sections
from chisel.geometry.source import Capability, SolidSource


@dataclass(frozen=True, kw_only=True)
class SourceRods:
    """The rods a source has (None: not defined for it)."""

    paper: Rod | None  #: the paper's 15-element rod, nominal areas
    nominal: Rod | None  #: converged rod, nominal areas
    sliced: Rod  #: converged rod, areas sliced on the solid


def variant_rod(p: ChiselParams, kind: str, counts: tuple[int, ...]) -> Rod:
    """The rod of solid ``kind``'s nominal area law with ``counts`` elements per section."""
    sections = variant_sections(p, kind)
    s = si(p)
    return rod_from_profile(variant_profile(p, kind),
                            section_bounds=[sections[0].z_top] + [x.z_bottom for x in sections],
                            elements_per_section=counts,
                            gauge=gauge_z(p, sections) if kind in CHISEL_KINDS else None,
                            youngs_modulus=s.youngs_modulus, density=s.density,
                            section_names=[x.name for x in sections])


def paper_rod(p: ChiselParams, kind: str) -> Rod:
    """The paper's 4/4/4/3 rod of solid ``kind`` (one section of 15 for a uniform cylinder)."""
    n = len(variant_sections(p, kind))
    return variant_rod(p, kind, PAPER_ELEMENTS if n == len(PAPER_ELEMENTS)
                       else (sum(PAPER_ELEMENTS),))


def nominal_rod(p: ChiselParams, kind: str, *,
                element_length: float = FINE_ELEMENT_LENGTH) -> Rod:
    """The converged rod of solid ``kind``'s nominal law: elements of at most
    ``element_length`` [m] on each section."""
    lengths = [x.length for x in variant_sections(p, kind)]
    return variant_rod(p, kind, elements_for(lengths, element_length))


def source_sliced_rod(source: SolidSource, *,
                      element_length: float = FINE_ELEMENT_LENGTH) -> Rod:
    """The converged rod of the areas sliced on ``source``, a node at its gauge."""
    p = source.params
    return sliced_rod(source.sliced, youngs_modulus=p.youngs_modulus_pa,
                      density=p.density_kg_m3, element_length=element_length,
                      gauge=source.gauge_z_mm * MM)


def source_rods(source: SolidSource, *,
                element_length: float = FINE_ELEMENT_LENGTH) -> SourceRods:
    """Every rod ``source`` has (module docstring)."""
    nominal = source.supports(Capability.NOMINAL_AREAS)
    p, kind = source.params, source.kind
    return SourceRods(
        paper=paper_rod(p, kind) if nominal else None,
        nominal=nominal_rod(p, kind, element_length=element_length) if nominal else None,
        sliced=source_sliced_rod(source, element_length=element_length))
