"""Certified 3D frequencies: singular edges, graded curved meshes, error bars."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import tolerances as tol
from chisel.geometry import ChiselParams
from chisel.geometry.source import parametric_source
from chisel.studies.convergence.certified import richardson_bound
from chisel.studies.convergence.richardson import observed_order

#: A stubby clamped cylinder (Ø10 × 25 mm): singular clamp rim, cheap meshes (the drawing's
#: grooves shortened to fit its 10 mm shank; the cylinder kinds do not use them).
SHORT = ChiselParams(ram_length_mm=10.0, tip_length_mm=5.0, upper_shank_length_mm=5.0,
                     lower_shank_length_mm=5.0, drive_groove_length_mm=5.0,
                     lock_groove_start_mm=1.0, lock_groove_length_mm=6.0)


def _singular(p, kind):
    from chisel.geometry.cad import chisel_solid
    from chisel.geometry.gmsh_mesh import is_clamp_box
    from chisel.geometry.singular import singular_edges

    return singular_edges(chisel_solid(p, kind), spacing_mm=0.5,
                          is_clamp_face=lambda f: is_clamp_box(f.BoundingBox().zmax, p))


def test_singular_edges_of_the_chisel_are_its_clamp_rim_steps_and_grooves(tmp_path):
    from chisel.geometry.cad import chisel_solid, export_step, import_step
    from chisel.geometry.gmsh_mesh import is_clamp_box
    from chisel.geometry.singular import singular_edges

    p = ChiselParams()
    step = import_step(export_step(chisel_solid(p, "nominal"), tmp_path / "chisel.step"))
    edges = singular_edges(step, spacing_mm=0.5,  # from the STEP: nothing listed by hand
                           is_clamp_face=lambda f: is_clamp_box(f.BoundingBox().zmax, p))
    # the tip's end face is a 6-vertex polygon: 6 rim edges; re-entrant: the shoulder circle,
    # and per groove its floor's two long edges and three end edges (wall, floor, wall)...
    assert edges.count("clamp") == 6
    assert edges.count("reentrant") == 11
    assert np.all(edges.bends_deg[np.array(edges.kinds) == "reentrant"] > 80.0)


def test_singular_edges_of_cylinders_follow_their_steps():
    from chisel.geometry.solids import variant_sections

    assert _singular(SHORT, "uniform_cylinder").count("reentrant") == 0
    sections = variant_sections(ChiselParams(), "stepped_cylinder")
    steps = sum(not math.isclose(a.area_bottom, b.area_top)
                for a, b in itertools.pairwise(sections))
    stepped = _singular(ChiselParams(), "stepped_cylinder")
    assert stepped.count("clamp") == 1
    assert stepped.count("reentrant") == steps > 0  # one re-entrant circle per step


def test_the_order_of_unequal_levels_is_recovered_and_oscillation_rejected():
    h = np.array([6.0, 3.7, 2.1])  # unequal ratios: the order is found by bisection
    p = 1.5  # below the cap ORDER_CAP: the estimate is then exact up to SAFETY
    values = 100.0 + 5.0 * h**p
    assert observed_order(h, values, bracket=(1.0, 8.0))[0] == pytest.approx(p, rel=1e-9)
    error, order, asymptotic = richardson_bound(h, values)
    assert asymptotic and order == pytest.approx(p)
    assert error == pytest.approx(2.0 * 5.0 * h[-1] ** p, rel=1e-9)  # SAFETY × the truth
    assert np.isnan(observed_order(h, np.array([1.0, 0.5, 0.7]), bracket=(1.0, 8.0))[0])
    fast = 100.0 + 5.0 * h**6  # order 6: estimated with the capped order 2, a larger bar
    assert richardson_bound(h, fast)[0] > 2.0 * 5.0 * h[-1] ** 6


def test_equal_ratios_give_the_closed_form_order():
    h = 6.0 / np.sqrt(2.0) ** np.arange(3)
    values = 3.0 + 0.7 * h**2.4
    closed = np.log((values[0] - values[1]) / (values[1] - values[2])) / np.log(np.sqrt(2.0))
    assert observed_order(h, values)[0] == pytest.approx(closed, rel=1e-12)
    assert observed_order(h, values, bracket=(1.0, 8.0))[0] == pytest.approx(2.4, rel=1e-9)


def _mesh(p, h_mm, *, graded=True, kind="uniform_cylinder"):
    from chisel.geometry.graded_mesh import Grading, build_graded_mesh

    return build_graded_mesh(parametric_source(p, kind), h_mm=h_mm,
                             grading=Grading() if graded else None)


@pytest.mark.slow
def test_curved_volume_error_falls_at_h4_and_is_below_1e4():
    from chisel.fem3d.mesh import mesh_volume_m3, skfem_mesh
    from chisel.geometry.cad import chisel_solid

    exact = chisel_solid(SHORT, "uniform_cylinder").Volume() * 1e-9
    hs = np.array([2.83, 2.0, 1.41])  # h = 4 mm (8 edges per circle) is pre-asymptotic
    errors = np.array([abs(mesh_volume_m3(skfem_mesh(_mesh(SHORT, h, graded=False))) / exact - 1)
                       for h in hs])
    straight = abs(mesh_volume_m3(skfem_mesh(_mesh(SHORT, 2.0, graded=False), curved=False))
                   / exact - 1)
    rate = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    assert abs(rate - 4.0) <= tol.CURVED_VOLUME_ORDER_ABS, f"observed rate {rate}"
    assert errors[-1] < tol.CURVED_VOLUME_REL < straight  # and the straight tets are worse


#: det J of the P2 map from our nodes against skfem's isoparametric mapping: the same cubic,
#: evaluated by different sums of ~30 products (measured 2.3e-11 at h = 3 mm on the drawing)
JACOBIAN_REL = 1e-9


def test_p2_jacobians_and_volume_are_skfems_isoparametric_ones():
    from chisel.geometry.graded_mesh import (
        FOLD_CHECK_ORDER,
        jacobian_determinants,
        quadratic_skfem_mesh,
        quadratic_volume_mm3,
    )
    from skfem import Basis, ElementTetP0

    mesh = _mesh(SHORT, 3.0)
    curved = quadratic_skfem_mesh(mesh)
    basis = Basis(curved, ElementTetP0(), intorder=FOLD_CHECK_ORDER)
    det, weights = jacobian_determinants(mesh, FOLD_CHECK_ORDER)
    np.testing.assert_allclose(det, basis.mapping.detDF(basis.X), rtol=JACOBIAN_REL)
    # the rule's weights sum to the reference tet's volume, to round-off
    assert weights.sum() == pytest.approx(1 / 6, rel=1e-14)
    volume = float(Basis(curved, ElementTetP0(), intorder=3).dx.sum())
    assert quadratic_volume_mm3(mesh) == pytest.approx(volume, rel=JACOBIAN_REL)


@pytest.mark.slow
def test_kernels_match_skfem_assembly_on_curved_tets():
    from chisel.fem3d.forms import Material
    from chisel.fem3d.modal import assemble

    mesh = _mesh(SHORT, 6.0)
    mat = Material.from_params(SHORT)
    fast, ref = (assemble(mesh, mat, method=m) for m in ("kernels", "skfem"))
    assert not fast.mesh.affine
    for a, b in ((fast.stiffness, ref.stiffness), (fast.mass, ref.mass)):
        assert abs(a - b).max() <= tol.KERNEL_CURVED_REL * abs(b).max()


@pytest.mark.slow
def test_certified_path_is_reproducible_on_a_rerun():
    from chisel.fem3d.axial import find_axial_modes
    from chisel.fem3d.forms import Material

    a, b = _mesh(SHORT, 5.0), _mesh(SHORT, 5.0)
    assert np.array_equal(a.points_mm, b.points_mm) and np.array_equal(a.tets, b.tets)
    mat = Material.from_params(SHORT)
    fa, fb = (find_axial_modes(m, mat, n_axial=1).axial_frequencies_hz for m in (a, b))
    np.testing.assert_allclose(fa, fb, rtol=tol.RERUN_REL)


@pytest.fixture(scope="module")
def short_cylinder(tmp_path_factory):
    """Reference, the certified run (graded h = 6, 4.24, 3) and uniform solves, ν = 0.3."""
    from axisymmetric import clamped_cylinder_hz
    from chisel.fem3d.axial import find_axial_modes
    from chisel.fem3d.forms import Material
    from chisel.fem3d.mesh import skfem_mesh
    from chisel.geometry.graded_mesh import graded_mesh
    from chisel.studies.convergence.certified import CertifyOptions, certify_axial

    cache = tmp_path_factory.mktemp("mesh-cache")
    mat = Material.from_params(SHORT)
    reference = clamped_cylinder_hz(radius=0.005, length=0.025, youngs_modulus=mat.youngs_modulus,
                                    poisson_ratio=mat.poisson_ratio, density=mat.density)
    options = CertifyOptions(h0_mm=6.0, rtol=1e-3, n_axial=1, max_levels=3)
    certified = certify_axial(parametric_source(SHORT, "uniform_cylinder"), options=options,
                              cache_dir=cache).frequencies

    def solve(mesh, curved=True):
        found = find_axial_modes(skfem_mesh(mesh, curved=curved), mat, n_axial=1)
        return found.modes.n_dofs, float(found.axial_frequencies_hz[0])

    finest = graded_mesh(parametric_source(SHORT, "uniform_cylinder"),
                         h_mm=certified.levels[-1].h_mm, cache_dir=cache)
    return {"reference": float(reference[0]), "certified": certified,
            "graded": [(lv.dofs, float(lv.axial_hz[0])) for lv in certified.levels],
            "straight": solve(finest, curved=False),
            "uniform": [solve(_mesh(SHORT, h, graded=False)) for h in (4.0, 2.0)]}


def _order_in_h(rows, reference):
    n, f = np.array(rows).T
    return -3.0 * np.polyfit(np.log(n), np.log(np.abs(f - reference)), 1)[0]


@pytest.mark.slow
def test_graded_refinement_converges_faster_than_uniform(short_cylinder):
    ref = short_cylinder["reference"]
    graded = _order_in_h(short_cylinder["graded"][1:], ref)
    uniform = _order_in_h(short_cylinder["uniform"], ref)
    assert graded >= uniform + tol.GRADED_ORDER_MARGIN, f"orders {graded}, {uniform}"


@pytest.mark.slow
def test_curved_p2_is_closer_to_the_reference_than_straight_p2(short_cylinder):
    ref = short_cylinder["reference"]
    (n, curved), (n_straight, straight) = short_cylinder["graded"][-1], short_cylinder["straight"]
    assert n == n_straight and abs(curved - ref) < abs(straight - ref)


@pytest.mark.slow
def test_certified_interval_contains_the_independent_reference(short_cylinder):
    result = short_cylinder["certified"]
    assert len(result.levels) == 3 and result.stop_reason  # max_levels = 3 stopped it
    f, error = result.frequencies_hz[0], result.errors_hz[0]
    assert abs(f - short_cylinder["reference"]) <= error
    assert error < 0.01 * f  # a real bound, not a vacuous one
    assert abs(result.levels[-1].volume_rel_error) < tol.CURVED_VOLUME_REL * 10  # h = 3 mm


@pytest.mark.slow
def test_certified_interval_contains_the_exact_answer_at_zero_poisson_ratio(tmp_path):
    from dataclasses import replace

    from chisel.studies.convergence.certified import CertifyOptions, certify_axial

    p = replace(SHORT, poisson_ratio=0.0)  # ν = 0: the rod is exact, f = √(E/ρ) / (4L)
    exact = math.sqrt(p.youngs_modulus_pa / p.density_kg_m3) / (4.0 * p.total_length_mm * 1e-3)
    options = CertifyOptions(h0_mm=8.0, rtol=1e-3, n_axial=1, max_levels=3)
    result = certify_axial(parametric_source(p, "uniform_cylinder"), options=options,
                           cache_dir=tmp_path).frequencies
    f, error = result.frequencies_hz[0], result.errors_hz[0]
    assert abs(f - exact) <= error, f"{f} ± {error} Hz misses the exact {exact} Hz"
    assert error < tol.CERTIFIED_EXACT_BAR_REL * f  # a real bound, not a vacuous one


@pytest.mark.parametrize("argv", [["modes", "--model", "1d", "--rtol", "1e-4"],
                                  ["modes", "--model", "3d", "--rtol", "1e-4", "--h-mm", "3"],
                                  ["modes", "--model", "3d", "--rtol", "0.5"]])
def test_bad_rtol_requests_exit_2_before_any_work(argv, capsys):
    from chisel.studies.cli import main

    assert main(argv) == 2
    assert "rtol" in capsys.readouterr().err


@pytest.mark.parametrize(("argv", "rtol"), [
    (["compare"], "study"),  # certified by default, at the study's request
    (["compare", "--rtol", "2e-4"], 2e-4),
    (["compare", "--no-certify"], None),
    (["compare", "--cad", "chisel.step"], "study"),  # a STEP chisel is certified too
    (["compare", "--cad", "chisel.step", "--rtol", "5e-3"], 5e-3),
])
def test_compare_certifies_by_default(argv, rtol):
    from chisel.studies.cli import build_parser
    from chisel.studies.cli.compare import compare_options
    from chisel.studies.compare import STUDY_RTOL
    from chisel.studies.convergence.certified import CertifyOptions

    options = compare_options(build_parser(argv).parse_args(argv), 6.0)
    if rtol is None:
        assert options.h_mm == 3.0  # one graded level, no error bar
    else:
        assert options.h_mm is None
        assert options.certify.rtol == (STUDY_RTOL if rtol == "study" else rtol)
        assert options.certify.h0_mm == CertifyOptions().h0_mm
    coarse = [*argv, "--h0-mm", "12"]
    if rtol is None:  # nothing certified: the level option is refused, not ignored
        with pytest.raises(ValueError, match="--no-certify"):
            compare_options(build_parser(coarse).parse_args(coarse), 6.0)
    else:
        assert compare_options(build_parser(coarse).parse_args(coarse), 6.0).certify.h0_mm == 12.0


@pytest.mark.parametrize("argv", [["modes", "--model", "3d", "--h0-mm", "4"],
                                  ["modes", "--model", "1d", "--max-levels", "3"],
                                  ["compare", "--no-certify", "--max-levels", "3"]])
def test_level_options_without_certification_exit_2(argv, capsys):
    from chisel.studies.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "shape the certified 3D sequence" in err and len(err.strip().splitlines()) == 1


def test_compare_refuses_an_rtol_it_cannot_honour(capsys):
    from chisel.studies.cli import main

    assert main(["compare", "--rtol", "1e-4", "--no-certify"]) == 2
    assert "cannot be combined with --no-certify" in capsys.readouterr().err


def _row(f3d, error, rods):
    from chisel.studies.comparison import AxialRow, RodName

    return AxialRow(mode=1, f3d_hz=f3d, f3d_error_hz=error,
                    rods_hz=dict(zip(RodName, (*rods, None), strict=True)), mac=1.0,
                    mode_index_3d=9,
                    modes_3d=(9,), axial_energy_fraction=1.0, neighbours_3d=(None, None))


def test_gap_sign_is_resolved_only_when_the_interval_excludes_zero():
    from chisel.studies.comparison import RodName

    low, high = _row(990.0, 2.0, (1000.0, None, 1000.0)), _row(1003.0, 5.0, (1000.0, None, 1000.0))
    assert low.gap(RodName.PAPER) == pytest.approx(-0.01)
    assert low.gap_error(RodName.PAPER) == pytest.approx(0.002)
    assert low.sign_resolved(RodName.SLICED) and not high.sign_resolved(RodName.SLICED)
    assert low.gap(RodName.NOMINAL) is None and low.sign_resolved(RodName.NOMINAL) is None
    assert _row(990.0, None, (1000.0, None, 1000.0)).gap_error(RodName.PAPER) is None


@pytest.mark.slow
def test_calculix_c3d10_on_the_curved_mesh_matches_our_curved_p2(tmp_path):
    from chisel.fem3d.calculix import run_ccx, write_inp
    from chisel.fem3d.forms import Material
    from chisel.fem3d.mesh import skfem_mesh
    from chisel.fem3d.modal import solve_modes

    m = skfem_mesh(_mesh(SHORT, 4.0))
    mat = Material.from_params(SHORT)
    ours = solve_modes(m, mat, n_modes=6).frequencies_hz
    ccx = run_ccx(write_inp(tmp_path / "cyl.inp", m, mat, order=2, n_modes=6)).frequencies_hz
    np.testing.assert_allclose(ccx, ours, rtol=tol.CALCULIX_CURVED_SIZED_REL)


@pytest.mark.slow
def test_certified_text_and_json_carry_every_level_and_error_bar(short_cylinder):
    import json

    from chisel.studies.cli.modes import certified_text

    certified = short_cylinder["certified"]
    data = json.loads(json.dumps(certified.to_dict()))  # JSON-clean
    assert [lv["dofs"] for lv in data["levels"]] == [n for n, _ in short_cylinder["graded"]]
    text = certified_text(certified)
    assert f"{data['errors_hz'][0]:.2f}" in text and data["stop_reason"] in text


@pytest.mark.parametrize(("planes", "words"), [
    ((), ""), (("x",), "the half beyond x = 0"),
    (("x", "y"), "the quarter beyond x = 0 and y = 0")])
def test_the_text_says_what_the_levels_were_solved_on(planes, words):
    from chisel.studies.cli.modes import certified_text
    from chisel.studies.convergence.certified import CertifiedLevel, estimate

    levels = tuple(CertifiedLevel(h_mm=h, dofs=1000 * (k + 1), axial_hz=np.array([100 + h**2]),
                                  mesh_seconds=0.0, solve_seconds=0.0, volume_rel_error=0.0)
                   for k, h in enumerate(6.0 / np.sqrt(2.0) ** np.arange(3)))
    result = estimate(levels, 1e-1, "max_levels", planes)
    assert result.solved_on == words and result.to_dict()["mirror_planes"] == list(planes)
    assert certified_text(result).endswith(f"3 levels{' on ' + words if words else ''}, 0 s")
