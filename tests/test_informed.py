"""The informed rod: each correction against its exact or much finer answer.

* lateral inertia against Rayleigh–Love's closed form and the exact Pochhammer–Chree branch;
* a step's and a clamp's compliance against an independent axisymmetric solve
  (tests/axisymmetric.py: tensor meshes, P4, the work of the load) at two resolutions, and
  against themselves at two resolutions;
* the 3D slab solve on a prism in uniform stress (exact) and against the axisymmetric solve;
* the rod: ν = 0 and no compliances is the sliced rod, M and K stay symmetric positive
  definite, its static end compliance is the rod's plus the regions', lumped and spread
  compliances of a short step agree;
* the regions, their fingerprints and the compliance cache.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from axisymmetric import step_compliance
from chisel.fem1d import rayleigh_love_hz, rod_modes, uniform_rod
from chisel.fem1d.informed import SeriesCompliance, element_compliances, informed_rod
from chisel.fem3d.junction import AxisymmetricResolution, axisymmetric_compliance
from chisel.geometry.junctions import MARGIN_DIAMETERS
from chisel.geometry.meridian import Meridian
from chisel.geometry.sections import AreaProfile
from scipy.optimize import brentq
from scipy.special import jv
from tolerances import (
    COMPLIANCE_MESH_REL,
    COMPLIANCE_REFERENCE_REL,
    LONG_WAVE_RATIO_ABS,
    LOVE_FE_REL,
    LOVE_PC_SLOPE_ABS,
    MARGIN_DECAY_REL,
    OCC_SECTION_REL,
    PC_FIRST_ORDER_REL,
    SAME_ROD_REL,
    SOLID_COARSE_REL,
    SPREAD_LUMPED_REL,
    STATIC_COMPLIANCE_REL,
    UNIFORM_STRESS_REL,
)

E, RHO, NU = 2.1e11, 7850.0, 0.3
RADIUS = 5e-3
STEP = {"radii": (7.88e-3, 5e-3), "lengths": (0.03, 0.03)}  #: the stepped cylinder's shoulder


def _disk(length: float, radius: float, power: int) -> AreaProfile:
    """A constant law of πr² (power 2) or of the disk's J = πr⁴/2 (power 4) on [0, length]."""
    value = math.pi * radius**2 if power == 2 else math.pi * radius**4 / 2
    return AreaProfile(np.array([0.0, length]), np.array([value]), np.array([value]))


def _pochhammer_chree_speed(ka: float, nu: float) -> float:
    """c/c₀ of the lowest longitudinal Pochhammer–Chree branch of a solid cylinder at ka.

    (2p/a)(q² + k²) J₁(pa) J₁(qa) − (q² − k²)² J₀(pa) J₁(qa) − 4k²pq J₁(pa) J₀(qa) = 0 with
    p² = ω²/c_L² − k², q² = ω²/c_T² − k² (Pochhammer 1876, Chree 1889; Graff, Wave Motion in
    Elastic Solids, §8.1);
    a = k = 1, c₀ = 1 (E = 1, ρ = 1).
    """
    mu = 1.0 / (2 * (1 + nu))
    c_l2, c_t2 = (1 - nu) / ((1 + nu) * (1 - 2 * nu)), mu

    def residual(c: float) -> float:
        w = c * ka
        p = np.sqrt(complex(w**2 / c_l2 - ka**2))
        q = np.sqrt(complex(w**2 / c_t2 - ka**2))
        value = (2 * p * (q**2 + ka**2) * jv(1, p) * jv(1, q)
                 - (q**2 - ka**2) ** 2 * jv(0, p) * jv(1, q)
                 - 4 * ka**2 * p * q * jv(1, p) * jv(0, q))
        return float(value.real)

    return brentq(residual, 0.9, 1.0 + 1e-9, xtol=1e-15)


def test_pochhammer_chree_first_order_is_rayleigh_love():
    """1 − c/c₀ → ν²π²(a/Λ)² as a/Λ → 0, and Rayleigh–Love's c/c₀ = (1 + ν²k²a²/2)^(−1/2)
    is off the exact branch by O((a/Λ)⁴): its error falls 16× per halving of ka."""
    def love(ka: float) -> float:
        return 1.0 / math.sqrt(1.0 + 0.5 * (NU * ka) ** 2)

    ka = np.array([0.2, 0.1, 0.05])
    exact = np.array([_pochhammer_chree_speed(x, NU) for x in ka])
    first_order = (NU * math.pi * ka / (2 * math.pi)) ** 2  # ν²π²(a/Λ)², Λ = 2π/k
    assert (1 - exact[-1]) / first_order[-1] == pytest.approx(1.0, rel=PC_FIRST_ORDER_REL)
    errors = np.abs(np.array([love(x) for x in ka]) - exact)
    slope = np.polyfit(np.log(ka), np.log(errors), 1)[0]
    assert slope == pytest.approx(4.0, abs=LOVE_PC_SLOPE_ABS), f"observed slope {slope}"


def test_informed_uniform_rod_is_rayleigh_love():
    """The clamped uniform rod with lateral inertia: f/f_rod = (1 + ν²k²J/A)^(−1/2) per mode,
    k = (2n − 1)π/2L (the discretisation cancels in the ratio to the same mesh's rod)."""
    length = 0.2
    rod = uniform_rod(length=length, area=math.pi * RADIUS**2, youngs_modulus=E, density=RHO,
                      n_elements=400)
    love = informed_rod(rod, polar_moment=_disk(length, RADIUS, 4), poisson_ratio=NU)
    ratio = rod_modes(love, 4).frequencies_hz / rod_modes(rod, 4).frequencies_hz
    k = (2 * np.arange(1, 5) - 1) * math.pi / (2 * length)
    expected = [rayleigh_love_hz(1.0, wavenumber=kn, polar_gyration_radius=RADIUS / math.sqrt(2),
                                 poisson_ratio=NU) for kn in k]
    assert ratio == pytest.approx(expected, rel=LOVE_FE_REL)


def test_no_poisson_no_compliance_is_the_sliced_rod():
    rod = uniform_rod(length=0.2, area=1e-4, youngs_modulus=E, density=RHO, n_elements=50)
    same = informed_rod(rod, polar_moment=_disk(0.2, RADIUS, 4), poisson_ratio=0.0)
    for a, b in zip(rod.matrices(), same.matrices(), strict=True):
        np.testing.assert_array_equal(a, b)
    assert rod_modes(same, 4).frequencies_hz == pytest.approx(rod_modes(rod, 4).frequencies_hz,
                                                              rel=SAME_ROD_REL)


def _step_rod_and_compliance(length: float = 0.2) -> tuple:
    """A rod of ``length`` stepping from r 7.88 to 5 mm at mid-length (1 mm elements), and
    its step's compliance."""
    from chisel.fem1d import rod_from_profile

    (r0, r1), (l0, l1) = STEP["radii"], STEP["lengths"]
    meridian = Meridian(z=np.array([0.0, l0, l0, l0 + l1]), r=np.array([r0, r0, r1, r1]),
                        clamped=False)
    c = axisymmetric_compliance(meridian, poisson_ratio=NU)
    half = length / 2
    profile = AreaProfile(np.array([0.0, half, length]), np.pi * np.array([r0, r1]) ** 2,
                          np.pi * np.array([r0, r1]) ** 2)
    n = round(half / 1e-3)
    rod = rod_from_profile(profile, section_bounds=[length, half, 0.0],
                           elements_per_section=[n, n], gauge=None, youngs_modulus=E,
                           density=RHO)
    return rod, SeriesCompliance(name="step", z=c.z + half - l0, cumulative=c.flexibility / E)


def test_spd_and_static_end_compliance():
    """With Love, a positive step and a negative clamp correction, M and K are symmetric
    positive definite, and K⁻¹ at the free end is Σ l/(EÃ) + the compliances' totals."""
    rod, step = _step_rod_and_compliance()
    stiffening = -0.3 * 0.004 / (E * rod.stiffness_area[-1])  # 30 % of the first 4 mm
    clamp = SeriesCompliance(name="clamp", z=np.array([0.0, 0.004]),
                             cumulative=np.array([0.0, stiffening]))
    informed = informed_rod(rod, polar_moment=_disk(0.2, RADIUS, 4), poisson_ratio=NU,
                            corrections=[step, clamp])
    for matrix in informed.matrices():
        np.testing.assert_array_equal(matrix, matrix.T)
        assert scipy.linalg.eigvalsh(matrix)[0] > 0.0
    K = informed.matrices()[1]
    end = np.linalg.solve(K, np.eye(len(K))[0])[0]
    expected = np.sum(rod.lengths / (E * rod.stiffness_area)) + step.total + clamp.total
    assert end == pytest.approx(expected, rel=STATIC_COMPLIANCE_REL)
    assert element_compliances(rod, [step]).sum() == pytest.approx(step.total,
                                                                    rel=STATIC_COMPLIANCE_REL)


def test_too_negative_compliance_is_refused():
    rod = uniform_rod(length=0.2, area=1e-4, youngs_modulus=E, density=RHO, n_elements=10)
    flex = rod.lengths[-1] / (E * 1e-4)
    bad = SeriesCompliance(name="clamp", z=np.array([0.0, 0.02]),
                           cumulative=np.array([0.0, -1.5 * flex]))
    with pytest.raises(ValueError, match="flexibility"):
        informed_rod(rod, polar_moment=None, poisson_ratio=NU, corrections=[bad])


def test_lumped_step_is_the_long_wave_limit_of_the_spread_one():
    """The step's compliance spread by the static ū − u₁ (mostly within a few mm of the jump)
    or lumped in the two elements at the jump: their frequencies differ by O((k·Δz)·kC),
    a quarter as much on a rod twice as long, below SPREAD_LUMPED_REL on a 2 m rod; on the
    chisel's scale the placement matters (the benchmark measures both)."""
    differences = []
    for length in (1.0, 2.0):
        rod, step = _step_rod_and_compliance(length)
        middle = length / 2
        lumped = SeriesCompliance(name="lumped", z=np.array([middle - 1e-3, middle + 1e-3]),
                                  cumulative=np.array([0.0, step.total]))
        spread, one = (rod_modes(informed_rod(rod, polar_moment=None, poisson_ratio=NU,
                                              corrections=[c]), 4).frequencies_hz
                       for c in (step, lumped))
        assert np.all(spread < rod_modes(rod, 4).frequencies_hz)
        differences.append(np.abs(spread / one - 1).max())
    assert differences[0] / differences[1] == pytest.approx(4.0, abs=LONG_WAVE_RATIO_ABS)
    assert differences[1] < SPREAD_LUMPED_REL


@pytest.mark.parametrize("clamped", [False, True])
def test_compliance_against_independent_solve(clamped):
    """A step (sliding bottom) and a clamped cylinder: the production solve (gmsh meridian,
    P3, ū fitted) against the work of the load on graded tensor meshes (P4) at 12 and
    16 cells, which agree with each other to the same tolerance."""
    geometry = STEP if not clamped else {"radii": (RADIUS, RADIUS), "lengths": (0.01, 0.01)}
    references = [step_compliance(**geometry, poisson_ratio=NU, clamped=clamped, cells=n)
                  for n in (12, 16)]
    (r0, r1), (l0, l1) = geometry["radii"], geometry["lengths"]
    meridian = Meridian(z=np.array([0.0, l0, l0, l0 + l1]), r=np.array([r0, r0, r1, r1]),
                        clamped=clamped) if r1 < r0 else Meridian(
        z=np.array([0.0, l0 + l1]), r=np.array([r0, r0]), clamped=clamped)
    ours = axisymmetric_compliance(meridian, poisson_ratio=NU).total
    assert references[0] == pytest.approx(references[1], rel=COMPLIANCE_REFERENCE_REL)
    assert ours == pytest.approx(references[1], rel=COMPLIANCE_REFERENCE_REL)
    assert (ours > 0) != clamped  # a step adds flexibility, a clamp removes some


def test_compliance_is_mesh_and_length_independent():
    """Twice finer meshes, and a clamped cylinder twice as long, give the same compliance."""
    meridian = Meridian(z=np.array([0.0, 0.03, 0.03, 0.06]), r=np.array([7.88e-3, 7.88e-3,
                                                                         5e-3, 5e-3]),
                        clamped=False)
    coarse = axisymmetric_compliance(meridian, poisson_ratio=NU)
    fine = axisymmetric_compliance(meridian, poisson_ratio=NU,
                                   resolution=AxisymmetricResolution().refined())
    assert fine.total == pytest.approx(coarse.total, rel=COMPLIANCE_MESH_REL)
    short, long = (axisymmetric_compliance(Meridian(z=np.array([0.0, length]),
                                                    r=np.array([RADIUS, RADIUS]), clamped=True),
                                           poisson_ratio=NU).total for length in (0.015, 0.03))
    assert long == pytest.approx(short, rel=COMPLIANCE_MESH_REL)
    far = coarse.flexibility[coarse.z < 0.03 - MARGIN_DIAMETERS * 2 * 7.88e-3][1:]
    assert np.abs(far).max() < MARGIN_DECAY_REL * coarse.total  # the region's cut is far enough


def test_solid_compliance_uniform_stress_and_step():
    """The curved P2 slab solve: a sliding prism is in uniform stress (C = 0 to round-off:
    the three in-plane dofs held carry no force); a step's C converges toward the
    axisymmetric value (meshes graded over R = 4 mm, coarse: the chisel's regions use
    R = 16 mm and h/r ≈ 0.4, where the benchmark compares them)."""
    import cadquery as cq
    from chisel.fem3d.junction import solid_compliance
    from chisel.geometry import ChiselParams
    from chisel.geometry.graded_mesh import Grading, SolidSource, build_graded_mesh
    from chisel.geometry.junctions import SlabEnds

    def slab(shape, length_mm, h_mm):
        source = SolidSource(params=ChiselParams(), kind="test", label="test",
                             ends=SlabEnds(total_length_mm=length_mm), gauge_mm=(0.0, 0.0, 0.0),
                             build=lambda: shape)
        return build_graded_mesh(source, h_mm=h_mm, grading=Grading(radius_mm=4.0))

    prism = cq.Solid.makeBox(6.0, 8.0, 12.0, cq.Vector(-3.0, -4.0, 0.0))
    area = AreaProfile(np.array([0.0, 0.012]), np.array([48e-6]), np.array([48e-6]))
    c = solid_compliance(slab(prism, 12.0, 3.0), poisson_ratio=NU, clamped=False, profile=area,
                         fit_spacing=3e-3)
    assert abs(c.total) < UNIFORM_STRESS_REL * c.rod_flexibility
    step = cq.Solid.makeCylinder(4.0, 10.0).fuse(
        cq.Solid.makeCylinder(2.5, 8.0, cq.Vector(0, 0, 10.0))).clean()
    profile = AreaProfile(np.array([0.0, 0.01, 0.018]), np.pi * np.array([4e-3, 2.5e-3]) ** 2,
                          np.pi * np.array([4e-3, 2.5e-3]) ** 2)
    exact = axisymmetric_compliance(Meridian(z=np.array([0.0, 0.01, 0.01, 0.018]),
                                             r=np.array([4e-3, 4e-3, 2.5e-3, 2.5e-3]),
                                             clamped=False), poisson_ratio=NU).total
    errors = [solid_compliance(slab(step, 18.0, h), poisson_ratio=NU, clamped=False,
                               profile=profile, fit_spacing=h * 1e-3).total / exact - 1
              for h in (2.0, 1.5)]
    assert errors[0] < errors[1] < 0.0, f"errors {errors}"  # FE energy: below, converging
    assert abs(errors[1]) < SOLID_COARSE_REL, f"errors {errors}"


def test_regions_margins_merging_and_roundness():
    """A rod of disks with a short neck (jumps 6 mm apart: one region) and a far step, and a
    hexagon: the regions reach MARGIN_DIAMETERS diameters into the prismatic parts, the clamp
    region starts at 0, and only disks are round."""
    from chisel.geometry.junctions import find_regions

    sliced = _sliced([(0.0, 0.05, 8e-3), (0.05, 0.056, 5e-3), (0.056, 0.15, 8e-3),
                      (0.15, 0.2, 5e-3)], hexagon=False)
    regions = find_regions(sliced)
    assert [r.name for r in regions] == ["clamp end", "junction@50.0mm", "junction@150.0mm"]
    assert regions[0].z_lo == 0.0 and regions[0].clamped
    assert regions[0].z_hi == pytest.approx(MARGIN_DIAMETERS * 16e-3)
    assert len(regions[1].features) == 2  # the neck's two jumps, merged
    assert regions[1].z_lo == pytest.approx(0.05 - MARGIN_DIAMETERS * 16e-3)
    assert regions[2].z_hi == pytest.approx(0.15 + MARGIN_DIAMETERS * 10e-3)
    assert all(r.round for r in regions)
    assert not any(r.round for r in find_regions(_sliced([(0.0, 0.2, 8e-3)], hexagon=True)))


def test_fingerprint_moves_with_the_region_not_with_its_place():
    from chisel.geometry.junctions import find_regions, fingerprint

    near = _sliced([(0.0, 0.1, 8e-3), (0.1, 0.2, 5e-3)], hexagon=False)
    far = _sliced([(0.0, 0.15, 8e-3), (0.15, 0.25, 5e-3)], hexagon=False)
    other = _sliced([(0.0, 0.1, 8e-3), (0.1, 0.2, 5.5e-3)], hexagon=False)
    keys = [fingerprint(s, find_regions(s)[1], clamped=False) for s in (near, far, other)]
    assert keys[0] == keys[1] != keys[2]
    region = find_regions(near)[1]
    assert fingerprint(near, region, clamped=True) != keys[0]


def test_compliance_cache_round_trip_and_corrupt_entry(tmp_path):
    from chisel.fem3d.junction import RegionCompliance
    from chisel.fem3d.junction_cache import ComplianceCache

    value = RegionCompliance(z=np.linspace(0.0, 0.01, 5), flexibility=np.arange(5.0),
                             rod_flexibility=3.0, dofs=7, seconds=0.5)
    cache = ComplianceCache(tmp_path)
    key = cache.key("abc", poisson_ratio=NU, method={"solver": "test"})
    assert key != cache.key("abc", poisson_ratio=0.29, method={"solver": "test"})
    assert cache.load(key) is None
    path = cache.store(key, value)
    again = ComplianceCache(tmp_path).load(key)
    np.testing.assert_array_equal(again.flexibility, value.flexibility)
    assert again.dofs == 7
    path.write_bytes(path.read_bytes()[:-20])
    assert ComplianceCache(tmp_path).load(key) is None and not path.exists()


def _sliced(pieces: list[tuple[float, float, float]], *, hexagon: bool):
    """A SlicedProfile of constant sections (z_bottom, z_top, radius [m]): disks, or regular
    hexagons of the same area (J = 0.1604 A² instead of A²/2π)."""
    from chisel.geometry.slicing import ProfileSection, SlicedProfile

    z = np.array([pieces[0][0]] + [p[1] for p in pieces])
    area = np.array([math.pi * p[2] ** 2 for p in pieces])
    polar = area**2 * (5 * math.sqrt(3) / 54 if hexagon else 1 / (2 * math.pi))
    sections = tuple(ProfileSection(name=f"section{i + 1}", z_bottom_m=a, z_top_m=b,
                                    constant=True, area_min_m2=float(s), area_max_m2=float(s),
                                    mean_area_m2=float(s))
                     for i, ((a, b, _), s) in enumerate(zip(pieces, area, strict=True)))
    return SlicedProfile(profile=AreaProfile(z, area, area),
                         polar_moment=AreaProfile(z, polar, polar), sections=sections,
                         jumps_m=tuple(float(x) for x in z[1:-1]), length_m=float(z[-1]),
                         volume_m3=float(np.sum(area * np.diff(z))), samples=0)


def test_section_polar_moment_about_the_centroid():
    """OCC's section inertia: a 4 × 6 mm rectangle, J = A(b² + h²)/12, and a disk off the
    axis, J = πr⁴/2 about its own centre (not the axis)."""
    import cadquery as cq
    from chisel.geometry.slicing import section_properties_mm

    box = cq.Solid.makeBox(4.0, 6.0, 10.0, cq.Vector(1.0, -2.0, 0.0))
    area, polar = section_properties_mm(box, 5.0)
    assert (area, polar) == pytest.approx((24.0, 24.0 * (16.0 + 36.0) / 12.0), rel=OCC_SECTION_REL)
    disk = cq.Solid.makeCylinder(3.0, 10.0, cq.Vector(7.0, 2.0, 0.0))
    assert section_properties_mm(disk, 5.0)[1] == pytest.approx(math.pi * 3.0**4 / 2,
                                                                rel=OCC_SECTION_REL)
    assert section_properties_mm(disk, 11.0) == (0.0, 0.0)
