"""A rod from areas sliced on a solid: element boundaries at the sections, about 1 mm elements.

:func:`sliced_rod` discretises a :class:`~chisel.geometry.slicing.SlicedProfile`: each section
found on the profile (constant or varying area, split at every area jump) gets its own elements,
so no element straddles a jump, and the elements get the exact means of the sliced A(z)
(:func:`chisel.fem1d.rod.rod_from_profile`), each at most ``element_length`` long (default
:data:`chisel.fem1d.rod.FINE_ELEMENT_LENGTH`, 1 mm).
"""

from __future__ import annotations

import numpy as np
from chisel.fem1d.rod import FINE_ELEMENT_LENGTH, Rod, elements_for, rod_from_profile
from chisel.geometry.slicing import SlicedProfile


def sliced_rod(sliced: SlicedProfile, *, youngs_modulus: float, density: float,
               element_length: float = FINE_ELEMENT_LENGTH, gauge: float | None = None) -> Rod:
    """The fixed–free rod of ``sliced`` (clamp at z = 0), a node at the gauge.

    Each section found on the profile gets ⌈length / ``element_length``⌉ equal elements (the
    one holding the gauge at least two, split at it); ``gauge`` is the gauge's z [m] (None:
    the middle node stands in).
    """
    sections = sorted(sliced.sections, key=lambda s: -s.z_top_m)  # top (impact) first
    bounds = [sections[0].z_top_m] + [s.z_bottom_m for s in sections]
    lengths = [s.z_top_m - s.z_bottom_m for s in sections]
    counts = [max(n, 2) if gauge is not None and s.z_bottom_m < gauge < s.z_top_m else n
              for n, s in zip(elements_for(lengths, element_length), sections, strict=True)]
    return rod_from_profile(sliced.profile, section_bounds=bounds,
                            elements_per_section=counts,
                            gauge=gauge, youngs_modulus=youngs_modulus, density=density,
                            section_names=[s.name for s in sections])


def rod_mass_kg(rod: Rod) -> float:
    """ρ Σ Ā_e l_e: the rod's mass [kg] (its mass areas keep each element's volume)."""
    return float(rod.density * np.sum(rod.mass_area * rod.lengths))
