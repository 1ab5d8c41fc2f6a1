"""The area assumptions measured on the drawing-faithful chisel: real, consistent, and honest."""

from __future__ import annotations

import numpy as np
import pytest
from chisel.geometry.source import parametric_source
from chisel.studies.areas import ASSUMPTIONS, measure_area_assumptions
from tolerances import CAD_AREA_REL, HAND_AREA_REL, PROFILE_VOLUME_REL


@pytest.fixture(scope="module")
def measured(drawing_source):
    return measure_area_assumptions(drawing_source)


def test_the_table_is_not_trivially_zero_and_adds_up(measured):
    together = np.array(measured.together.rel_change)
    assert np.max(np.abs(together)) > 1e-3  # the real features move the rod's frequencies
    individual = sum(np.array(e.rel_change) for e in measured.effects)
    interaction = together - individual
    assert interaction == pytest.approx(np.array(measured.interaction_rel), abs=1e-15)
    assert np.all(np.abs(interaction) <= np.array(measured.interaction_bound_rel))
    assert [e.section for e in measured.effects] == list(ASSUMPTIONS)


def test_nominal_solid_reads_zero(chisel):
    """The nominal solid is the paper's assumptions made solid: nothing to measure there."""
    result = measure_area_assumptions(parametric_source(chisel, "nominal"), n_modes=2)
    assert np.max(np.abs(result.together.rel_change)) <= CAD_AREA_REL
    assert result.shank.real_mean_reduction == pytest.approx(0.2, rel=CAD_AREA_REL)


def test_shank_tip_and_mass_are_reported_against_the_assumptions(measured, chisel):
    shank = measured.shank
    assert shank.assumed_reduction == 0.2
    assert 0.0 < shank.real_mean_reduction < shank.max_reduction < 0.5
    tip = measured.tip
    rounded = (np.sqrt(3) / 2 * 15.0**2 - 6 * (1 / np.sqrt(3) - np.pi / 6)) * 1e-6
    assert tip.real_m2[-1] == pytest.approx(rounded, rel=HAND_AREA_REL)  # the ram's own section
    # the forged blade is a flattened hexagon: its edge is 0.76 of width x thickness
    assert tip.real_m2[0] / tip.linear_m2[0] == pytest.approx(0.76, abs=0.01)
    mass = measured.mass_kg
    assert mass["rod_sliced"] == pytest.approx(mass["cad"], rel=PROFILE_VOLUME_REL)
    assert abs(mass["rod_nominal"] / mass["cad"] - 1) > 1e-3
