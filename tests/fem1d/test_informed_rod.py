"""The informed rod (fem1d/informed.py): each of its corrections against an exact answer.

* lateral inertia against Rayleigh–Love's closed form and the exact Pochhammer–Chree branch;
* the rod: ν = 0 and no compliances is the sliced rod, M and K stay symmetric positive
  definite, its static end compliance is the rod's plus the regions', lumped and spread
  compliances of a short step agree in the long-wave limit.

The compliances themselves are tested in tests/fem3d/test_junction.py, the regions in
tests/geometry/test_junctions.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from chisel.fem1d import rayleigh_love_hz, rod_modes, uniform_rod
from chisel.fem1d.informed import SeriesCompliance, element_compliances, informed_rod
from chisel.fem3d.junction import axisymmetric_compliance
from chisel.geometry.meridian import Meridian
from chisel.geometry.sections import AreaProfile
from scipy.optimize import brentq
from scipy.special import jv
from tolerances import (
    LONG_WAVE_RATIO_ABS,
    LOVE_FE_REL,
    LOVE_PC_SLOPE_ABS,
    PC_FIRST_ORDER_REL,
    SAME_ROD_REL,
    SPREAD_LUMPED_REL,
    STATIC_COMPLIANCE_REL,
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
