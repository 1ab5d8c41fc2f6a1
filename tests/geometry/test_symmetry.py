"""Mirror symmetry: the planes found on a B-rep (against OpenCascade's own boolean), the reduced
solid, and a reduced mesh unfolded to the whole solid's."""

from __future__ import annotations

import pytest
from chisel.geometry import ChiselParams
from chisel.geometry.solids import KINDS
from chisel.geometry.source import parametric_source
from chisel.geometry.symmetry import PLANES, mirror_planes, mirrored_mesh, planes_of, symmetry_tag

P = ChiselParams()
#: the common of a solid and its mirror image has the solid's volume to the boolean's
#: round-off when it is symmetric (the drawing's lofted blade: 8e-9); 1e-6 is far below any
#: asymmetry a part has (a 1° rotation of the drawing: 1.7e-3)
BOOLEAN_VOLUME_REL = 1e-6
#: a mirrored quadratic mesh's volume is twice its half's per plane, to round-off
MIRRORED_VOLUME_REL = 1e-12


def _boolean_planes(shape) -> tuple[str, ...]:
    """The planes by OpenCascade's boolean: vol(S ∩ mirror(S)) = vol(S)."""
    volume = shape.Volume()
    return tuple(p for p, name in zip(PLANES, ("YZ", "XZ"), strict=True)
                 if abs(shape.intersect(shape.mirror(name)).Volume() / volume - 1)
                 <= BOOLEAN_VOLUME_REL)


@pytest.mark.parametrize("kind", [k for k in KINDS if k != "nominal"])
def test_the_parametric_solids_have_the_planes_they_declare(kind):
    shape = parametric_source(P, kind).shape
    assert mirror_planes(shape) == _boolean_planes(shape) == PLANES
    assert parametric_source(P, kind).mirror_planes == PLANES


def test_the_nominal_solid_has_the_planes_it_declares():
    # its boolean against the mirror image takes 9 s: the face signatures against the declared
    shape = parametric_source(P, "nominal").shape
    assert mirror_planes(shape) == PLANES


def test_a_turned_or_one_sided_solid_has_only_the_planes_the_boolean_finds(tmp_path):
    import cadquery as cq
    from step_fixtures import other_chisel, write

    turned = parametric_source(P, "drawing").shape.rotate(cq.Vector(), cq.Vector(0, 0, 1), 1.0)
    assert mirror_planes(turned) == _boolean_planes(turned) == ()
    from chisel.geometry.source import step_source

    other = step_source(write(other_chisel(), tmp_path / "other.step"), P)
    found = other.mirror_planes
    assert found == _boolean_planes(other.cad.shape)
    assert len(found) == 1, found  # the open flat on one side of its shank


@pytest.fixture(scope="module")
def quarter(tmp_path_factory):
    from chisel.geometry.graded_mesh import graded_mesh

    return graded_mesh(parametric_source(P, "drawing"), h_mm=6.0, mirror_planes=PLANES,
                       cache_dir=tmp_path_factory.mktemp("meshes"))


def test_a_reduced_mesh_unfolds_into_a_whole_checked_symmetric_mesh(quarter):
    from chisel.fem3d.mesh import skfem_mesh
    from chisel.geometry.graded_mesh import quadratic_volume_mm3
    from chisel.geometry.mesh import check_mesh
    from chisel.geometry.tetmesh import triangle_areas

    assert planes_of(quarter) == PLANES
    whole = mirrored_mesh(quarter)
    assert planes_of(whole) == () and set(whole.tags) == {"clamp", "impact", "lateral"}
    assert whole.n_tets == 4 * quarter.n_tets
    volume = quadratic_volume_mm3(whole)
    assert volume == pytest.approx(4 * quadratic_volume_mm3(quarter), rel=MIRRORED_VOLUME_REL)
    check_mesh(whole, cad_volume_mm3=whole.info["cad_volume_mm3"], mesh_volume_mm3=volume)
    for tag in ("clamp", "impact"):
        assert triangle_areas(whole.points_mm, whole.tags[tag]).sum() == pytest.approx(
            4 * triangle_areas(quarter.points_mm, quarter.tags[tag]).sum(),
            rel=MIRRORED_VOLUME_REL)
    # every node's mirror image about each plane is a node (the point set is symmetric)
    points = {tuple(x) for x in whole.points_mm}
    for axis in (0, 1):
        image = whole.points_mm.copy()
        image[:, axis] *= -1.0
        assert {tuple(x) for x in image} == points
    # the shared nodes are those on the planes, once each
    corners = quarter.points_mm[:quarter.info["quadratic_vertices"]]
    on_x, on_y = corners[:, 0] == 0.0, corners[:, 1] == 0.0
    assert whole.info["quadratic_vertices"] == (4 * len(corners) - 2 * on_x.sum()
                                                - 2 * on_y.sum() + (on_x & on_y).sum())
    skfem_mesh(whole)  # its mid-edge nodes are its edges' (raises otherwise)
    assert quarter.tags[symmetry_tag("x")].size and quarter.tags[symmetry_tag("y")].size
