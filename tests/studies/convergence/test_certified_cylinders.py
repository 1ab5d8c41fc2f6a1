"""The error budget's cylinders, certified as the budget certifies them, against an independent
axisymmetric P4 solve of the same solid (tests/axisymmetric.py: scikit-fem in (r, z), nothing
of ours): every error bar must contain the reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
from axisymmetric import stepped_cylinder_hz
from chisel.geometry import ChiselParams
from chisel.geometry.solids import variant_sections
from chisel.geometry.source import parametric_source

pytestmark = pytest.mark.slow
P = ChiselParams()


def _reference(kind: str, **resolution) -> np.ndarray:
    sections = sorted(variant_sections(P, kind), key=lambda s: s.z_bottom)
    return stepped_cylinder_hz(
        z_mm=[sections[0].z_bottom * 1e3] + [s.z_top * 1e3 for s in sections],
        radii_mm=[math.sqrt(s.area_top / math.pi) * 1e3 for s in sections],
        youngs_modulus=P.youngs_modulus_pa, poisson_ratio=P.poisson_ratio,
        density=P.density_kg_m3, **resolution)


@pytest.fixture(scope="module", params=[(kind, symmetry) for kind in ("uniform_cylinder",
                                                                      "stepped_cylinder")
                                         for symmetry in (True, False)])
def certified(request, tmp_path_factory):
    """(kind, the certified frequencies at the budget's request, the axisymmetric reference):
    on the quarter as the budget solves them, and whole."""
    from chisel.studies.compare import BUDGET_H0_MM, BUDGET_RTOL
    from chisel.studies.convergence.certified import CertifyOptions, certify_frequencies

    kind, symmetry = request.param
    result = certify_frequencies(
        parametric_source(P, kind),
        options=CertifyOptions(rtol=BUDGET_RTOL, h0_mm=BUDGET_H0_MM, symmetry=symmetry),
        cache_dir=tmp_path_factory.mktemp("meshes"))
    assert result.mirror_planes == (("x", "y") if symmetry else ())
    return kind, result, _reference(kind)


def test_every_bar_of_the_budget_cylinders_holds_the_reference(certified):
    kind, result, reference = certified
    distance = np.abs(result.frequencies_hz - reference)
    assert np.all(distance <= result.errors_hz), (kind, distance, result.errors_hz)
    # the bars say which term of the budget dominates only if they are below its request
    assert np.all(result.errors_hz <= result.rtol * result.frequencies_hz), kind
