"""Static compliance of a region against the rod (fem3d/junction.py) and its cache.

* a step's and a clamp's compliance against an independent axisymmetric solve
  (tests/axisymmetric.py: tensor meshes, P4, the work of the load) at two resolutions, and
  against themselves at two resolutions and two lengths;
* the 3D slab solve on a prism in uniform stress (exact) and against the axisymmetric solve;
* the compliance cache: a round trip, a key per ν, a corrupt entry deleted.
"""

from __future__ import annotations

import numpy as np
import pytest
from axisymmetric import step_compliance
from chisel.fem3d.junction import AxisymmetricResolution, axisymmetric_compliance
from chisel.geometry.junctions import MARGIN_DIAMETERS
from chisel.geometry.meridian import Meridian
from chisel.geometry.sections import AreaProfile
from tolerances import (
    COMPLIANCE_MESH_REL,
    COMPLIANCE_REFERENCE_REL,
    MARGIN_DECAY_REL,
    SOLID_COARSE_REL,
    UNIFORM_STRESS_REL,
)

NU = 0.3
RADIUS = 5e-3
STEP = {"radii": (7.88e-3, 5e-3), "lengths": (0.03, 0.03)}  #: the stepped cylinder's shoulder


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
    from chisel.geometry.graded_mesh import Grading, build_graded_mesh
    from chisel.geometry.junctions import RegionSlab, SlabEnds

    def slab(shape, length_mm, h_mm):
        source = RegionSlab(shape=shape, ends=SlabEnds(total_length_mm=length_mm), label="test")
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


def test_compliance_cache_round_trip_and_corrupt_entry(tmp_path):
    """Stored and read back; a bucket per ν; a signature within SIGNATURE_REL finds the
    entry, one farther does not; a damaged entry is deleted, not used."""
    from chisel.fem3d.junction import RegionCompliance
    from chisel.fem3d.junction_cache import ComplianceCache
    from chisel.geometry.junctions import SIGNATURE_REL, RegionSignature

    value = RegionCompliance(z=np.linspace(0.0, 0.01, 5), flexibility=np.arange(5.0),
                             rod_flexibility=3.0, dofs=7, seconds=0.5)
    signature = RegionSignature(coarse="abc", vector=np.array([0.02, 1e-4, 1e-9, 0.5, 1.0]))
    near = RegionSignature(coarse="abc", vector=signature.vector * (1 + 0.5 * SIGNATURE_REL))
    far = RegionSignature(coarse="abc", vector=signature.vector * (1 + 3 * SIGNATURE_REL))
    cache = ComplianceCache(tmp_path)
    bucket = cache.bucket(signature, poisson_ratio=NU, method={"solver": "test"})
    assert bucket != cache.bucket(signature, poisson_ratio=0.29, method={"solver": "test"})
    assert cache.load(bucket, signature) is None
    path = cache.store(bucket, signature, value)
    again = ComplianceCache(tmp_path)
    np.testing.assert_array_equal(again.load(bucket, near).flexibility, value.flexibility)
    assert again.load(bucket, signature).dofs == 7 and again.load(bucket, far) is None
    path.write_bytes(path.read_bytes()[:-20])
    assert ComplianceCache(tmp_path).load(bucket, signature) is None and not path.exists()
