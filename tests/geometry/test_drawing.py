"""The drawing-faithful chisel: sliced areas against hand-computed ones, its profile, bad input."""

from __future__ import annotations

import math

import pytest
from chisel.geometry import ChiselParams
from chisel.geometry.drawing import drawing_solid
from chisel.geometry.slicing import section_area_mm2
from tolerances import HAND_AREA_REL, PROFILE_VOLUME_REL


@pytest.fixture(scope="module")
def solid(chisel):
    return drawing_solid(chisel)


@pytest.fixture(scope="module")
def profile(drawing_profile):
    return drawing_profile


def _lens(big: float, small: float, c: float) -> float:
    """Area common to a circle of radius ``big`` at 0 and one of ``small`` at distance c."""
    a1 = small**2 * math.acos((c**2 + small**2 - big**2) / (2 * c * small))
    a2 = big**2 * math.acos((c**2 + big**2 - small**2) / (2 * c * big))
    k = math.sqrt((-c + small + big) * (c + small - big) * (c - small + big) * (c + small + big))
    return a1 + a2 - 0.5 * k


def test_groove_overlap_is_the_disk_less_four_lenses(solid, chisel):
    # 218 mm from the clamp = 12.9 mm below the impact face: the drive grooves (down to 20 mm,
    # ball end from 18.25 mm) and the locking grooves (6..22 mm, balls 6..8 and 20..22 mm) both
    # run at full section here.
    z = chisel.total_length_mm - 12.9
    radius = 5.0
    drive = _lens(radius, 1.75, radius - 1.5 + 1.75)
    lock = _lens(radius, 2.0, radius - 1.5 + 2.0)
    expected = math.pi * radius**2 - 2 * drive - 2 * lock
    assert section_area_mm2(solid, z) == pytest.approx(expected, rel=HAND_AREA_REL)


def test_rounded_hexagon_area(solid):
    # s = 15 mm across flats, r = 1 mm: each 120° corner loses r^2 (tan 30° - pi/6).
    expected = math.sqrt(3) / 2 * 15.0**2 - 6 * 1.0**2 * (1 / math.sqrt(3) - math.pi / 6)
    assert section_area_mm2(solid, 100.0) == pytest.approx(expected, rel=HAND_AREA_REL)


def test_mid_blade_is_the_hexagon_scaled_half_way(solid, chisel):
    hexagon = math.sqrt(3) / 2 * 15.0**2 - 6 * (1 / math.sqrt(3) - math.pi / 6)
    half_width = 15.0 / math.sqrt(3) - 1.0 / math.sin(math.radians(60)) + 1.0
    sx = 0.5 * (1 + 14.0 / (2 * half_width))  # width 14 mm at the edge
    sy = 0.5 * (1 + 29.2 / 14.0 / 15.0)  # thickness 29.2 / 14 mm at the edge
    assert section_area_mm2(solid, 15.0) == pytest.approx(hexagon * sx * sy, rel=HAND_AREA_REL)


def test_profile_keeps_the_volume_and_finds_the_shoulder(profile, solid, chisel):
    assert profile.profile.volume() == pytest.approx(solid.Volume() * 1e-9, rel=PROFILE_VOLUME_REL)
    shoulder = (chisel.tip_length_mm + chisel.ram_length_mm) * 1e-3
    assert profile.jumps_m == pytest.approx((shoulder,))
    constant = [s for s in profile.sections if s.constant]
    ram = min(constant, key=lambda s: abs(s.z_bottom_m - chisel.tip_length_mm * 1e-3))
    assert ram.z_top_m == pytest.approx(shoulder)
    assert profile.sections[0].z_bottom_m == 0.0
    assert profile.sections[-1].z_top_m == pytest.approx(chisel.total_length_mm * 1e-3)


@pytest.mark.parametrize(("values", "names"), [
    ({"drive_groove_width_mm": 8.0, "drive_groove_depth_mm": 4.5, "lock_groove_width_mm": 8.0,
      "lock_groove_depth_mm": 4.5}, ("lock_groove_depth_mm", "drive_groove_width_mm")),
    ({"shoulder_fillet_mm": 2.5}, ("shoulder_fillet_mm",)),
    ({"tip_end_width_mm": 40.0}, ("tip_end_width_mm",)),
    ({"drive_groove_length_mm": 57.0}, ("drive_groove_length_mm",)),
    ({"lock_groove_length_mm": 3.0}, ("lock_groove_length_mm", "lock_groove_width_mm")),
    ({"ram_corner_radius_mm": 7.5}, ("ram_corner_radius_mm",)),
])
def test_bad_drawing_names_the_parameters_and_the_range(values, names):
    with pytest.raises(ValueError) as err:
        ChiselParams(**values)
    message = str(err.value)
    assert all(n in message for n in names), message
    assert any(ch.isdigit() for ch in message)
