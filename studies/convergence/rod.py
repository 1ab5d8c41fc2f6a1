"""The 1D rod refined: the paper's element counts doubled, or a sliced rod's elements halved.

Level 0 of :func:`convergence_1d` is the paper's 15-element rod, so its relative error against
the extrapolated value is the paper's own discretisation error per mode; :func:`sliced_convergence`
refines a source's sliced rod from :data:`COARSE_ELEMENT_MM` elements. Both are analysed by
:func:`chisel.studies.convergence.richardson.analyse` (linear elements: order 2 in h).
"""

from __future__ import annotations

import logging
from collections.abc import Iterable, Iterator, Sequence

import numpy as np
from chisel.fem1d import PAPER_ELEMENTS, Rod, chisel_rod, rod_modes
from chisel.geometry import MM, ChiselParams
from chisel.geometry.source import SolidSource
from chisel.studies.convergence.richardson import ConvergenceResult, analyse

log = logging.getLogger(__name__)

ORDER_1D = 2.0  #: linear rod elements: frequency error O(h²)
COARSE_ELEMENT_MM = 16.0  #: element length of the coarsest sliced rod [mm]


def convergence_1d(
    params: ChiselParams,
    *,
    levels: int = 7,
    n_modes: int = 4,
    base: Sequence[int] = PAPER_ELEMENTS,
) -> ConvergenceResult:
    """The rod with ``base`` × 2^k elements per section, k = 0 … levels−1.

    Level 0 is the paper's 15-element rod (for the default ``base``), so
    ``result.relative_errors[0]`` is the paper's own discretisation error per mode.

    Returns
    -------
    ConvergenceResult
    """
    if levels < 3:
        raise ValueError(f"levels must be >= 3 (an observed order needs three), got {levels}")
    if n_modes < 1:
        raise ValueError(f"n_modes must be >= 1, got {n_modes}")
    def rods() -> Iterator[tuple[str, Rod]]:
        for k in range(levels):
            counts = [n * 2**k for n in base]
            yield f"x{2**k} ({sum(counts)} el.)", chisel_rod(params, elements_per_section=counts)

    paper = "/".join(map(str, base))
    return rod_sequence_convergence(
        rods(), levels=levels, n_modes=n_modes, option="n_modes",
        notes=(f"level 0 is the paper's {sum(base)}-element rod ({paper} per section); its "
               "relative error against the extrapolated value is inside every 1D-vs-3D "
               "comparison made with it",),
    )


def rod_sequence_convergence(rods: Iterable[tuple[str, Rod]], *, levels: int, n_modes: int,
                             option: str, notes: tuple[str, ...]) -> ConvergenceResult:
    """The lowest ``n_modes`` of each (label, rod) of a refinement sequence, coarsest first,
    analysed by :func:`analyse` (``option`` names ``n_modes`` in the error of a rod too small).
    """
    freqs, dofs, hs, labels = [], [], [], []
    for k, (label, rod) in enumerate(rods):
        if n_modes > rod.n_dofs:
            raise ValueError(f"{option} must be <= {rod.n_dofs} (the coarsest rod), got {n_modes}")
        freqs.append(rod_modes(rod, n_modes).frequencies_hz)
        dofs.append(rod.n_dofs)
        hs.append(float(rod.lengths.max()))
        labels.append(label)
        log.info("level %d/%d: %d elements", k + 1, levels, len(rod.lengths),
                 extra={"progress": ("1D convergence", k + 1, levels)})
    return analyse(model="1d", level_labels=labels, dofs=dofs, h=hs,
                   frequencies_hz=np.array(freqs), theory_order=ORDER_1D, notes=notes)




def sliced_convergence(source: SolidSource, *, levels: int, n_modes: int) -> ConvergenceResult:
    """The sliced rod of ``source`` with elements of :data:`COARSE_ELEMENT_MM` / 2^k,
    k = 0 … levels−1 (no element straddles an area jump of the sliced profile)."""
    from chisel.fem1d.rods import source_sliced_rod

    def rods() -> Iterator[tuple[str, Rod]]:
        for k in range(levels):
            size = COARSE_ELEMENT_MM / 2**k
            rod = source_sliced_rod(source, element_length=size * MM)
            yield f"{size:g} mm ({len(rod.lengths)} el.)", rod

    return rod_sequence_convergence(
        rods(), levels=levels, n_modes=n_modes, option="n_axial",
        notes=("elements of at most the stated length on every section found on the sliced "
               "profile (no element straddles an area jump)",))
