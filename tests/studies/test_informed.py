"""The informed rod in the comparison: a fourth rod, its gap ± bar, and its gap term by term.

The solid is the error budget's stepped cylinder (round: its regions are axisymmetric solves,
a second in all) against one graded level (h = 6 mm, no bar); the options' checks come first.
"""

from __future__ import annotations

import numpy as np
import pytest
import tolerances as tol
from chisel.geometry import ChiselParams
from chisel.geometry.source import parametric_source
from chisel.studies.compare import CompareOptions, compare
from chisel.studies.comparison import REMAINDER, RodName
from chisel.studies.informed import LATERAL_TERM, InformedOptions, informed_design


@pytest.fixture(scope="module")
def stepped(tmp_path_factory):
    """The stepped cylinder's comparison with the informed rod (its own caches)."""
    cache = tmp_path_factory.mktemp("informed-cache")
    return compare(parametric_source(ChiselParams(), "stepped_cylinder"),
                   CompareOptions(h_mm=6.0, budget=False, mesh_cache=str(cache))), cache


def test_the_informed_rod_is_a_fourth_rod_with_its_gap(stepped):
    c, _ = stepped
    informed, sliced = c.rod_hz(RodName.INFORMED), c.rod_hz(RodName.SLICED)
    assert informed == pytest.approx(c.informed.informed_hz, rel=tol.SAME_ROD_REL)
    assert np.all(informed < sliced)  # lateral inertia and the steps' compliance lower f
    for row in c.axial:  # nearer 3D than the sliced rod on every mode
        assert abs(row.gap(RodName.INFORMED)) < abs(row.gap(RodName.SLICED))
        assert row.gap_error(RodName.INFORMED) is None  # one level: no bar
    data = c.to_dict()
    assert data["rods"]["informed"]["elements"] == data["rods"]["sliced"]["elements"]
    assert data["axial"][0]["rods"]["informed"]["gap"] == pytest.approx(
        c.axial[0].gap(RodName.INFORMED), rel=1e-12)


def test_the_gap_splits_term_by_term_into_the_3d_gap(stepped):
    """From the sliced rod (a cylinder has no paper rod): lateral inertia, each region
    sliding, the clamp, the remainder; 1 + gap is the product of 1 + each term."""
    c, _ = stepped
    split = c.gap_split()
    names = [t.name for t in split]
    assert c.split_start is RodName.SLICED
    assert names[0] == LATERAL_TERM and names[-2:] == ["clamp", REMAINDER]
    assert names[1:-2] == [r.region.name for r in c.informed.regions]
    for row in c.axial:
        product = np.prod([1.0 + t.rel[row.mode - 1] for t in split])
        assert product == pytest.approx(1.0 + row.gap(RodName.SLICED), rel=1e-12)
    clamp = split[names.index("clamp")].rel
    assert np.all(clamp > 0)  # a clamped face stops the Poisson contraction: stiffer
    assert c.to_dict()["gap_split_from"] == "sliced"


def test_regions_are_read_from_the_cache_the_second_time(stepped):
    c, cache = stepped
    assert all(r.method == "axisymmetric" for r in c.informed.regions)
    again = informed_design(parametric_source(ChiselParams(), "stepped_cylinder"),
                            cache_dir=cache)
    assert not any(r.computed for r in again.regions)
    np.testing.assert_array_equal(again.informed_hz, c.informed.informed_hz)
    assert again.seconds_per_design < 0.2  # milliseconds: no solve, no slicing


def test_bad_informed_options_name_the_parameter_and_its_range():
    with pytest.raises(ValueError, match=r"solid_h_mm must be in \[0.5, 5\] mm, got 0.1"):
        InformedOptions(solid_h_mm=0.1)
    clamped = parametric_source(ChiselParams(clamp_length_mm=5.0), "nominal")
    with pytest.raises(ValueError, match="clamp_length_mm = 0"):
        informed_design(clamped)
    with pytest.raises(ValueError, match="clamp_length_mm"):
        compare(clamped, CompareOptions(h_mm=6.0, budget=False))  # before any solve
