"""The 1D-vs-3D comparison: MAC, shape sampling, area hybrids, and ``chisel modes/compare``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import tolerances as tol
from chisel.fem1d import rayleigh_love_hz, rod_modes, uniform_rod
from chisel.fem3d.mesh import box_tet_mesh
from chisel.geometry import AreaProfile, nominal_profile
from chisel.studies.areas import hybrid_profile
from chisel.studies.cli import main
from chisel.studies.compare import CompareOptions, compare, rod_shapes_at
from chisel.studies.comparison import RodName
from chisel.studies.convergence.certified import CertifyOptions
from chisel.studies.numerics import mac, mac_matrix
from chisel.studies.study import QUICK_INFORMED

#: the cheapest certified sequence that still gives every axial mode a bar (the quick study's;
#: its informed rod too, QUICK_INFORMED, so the run solves the drawing's regions once)
COARSE = CertifyOptions(rtol=1e-2, h0_mm=12.0)


def test_mac_is_one_for_parallel_and_zero_for_orthogonal_shapes():
    a = np.array([1.0, 2.0, 3.0])
    assert mac(a, -2.5 * a) == pytest.approx(1.0)
    assert mac(a, np.array([3.0, 0.0, -1.0])) == pytest.approx(0.0)
    m = mac_matrix(np.eye(3), np.eye(3)[:, :2])
    np.testing.assert_allclose(m, np.eye(3)[:, :2])


def test_rod_shapes_are_sampled_along_z_with_the_3d_sign():
    """Fixed–free rod mode n is sin((2n−1)πz/2L) in z from the clamp, positive toward +z."""
    length = 0.2
    rod = uniform_rod(length=length, area=1e-4, youngs_modulus=2.1e11, density=7850.0,
                      n_elements=200)
    modes = rod_modes(rod, 3)
    z = np.linspace(0.0, length, 57)
    sampled = rod_shapes_at(rod, modes.shapes, z)
    for n in range(3):
        exact = np.sin((2 * n + 1) * math.pi * z / (2 * length))
        assert mac(sampled[:, n], exact) > 1 - 1e-6
    assert sampled[-1, 0] < 0  # the impact end moves along −z for the rod's u > 0 (toward clamp)


def test_hybrid_profile_replaces_only_the_named_sections(chisel):
    nominal = nominal_profile(chisel)
    bigger = AreaProfile(nominal.z, 1.1 * nominal.area_lo, 1.1 * nominal.area_hi)
    same = hybrid_profile(chisel, bigger, [])
    assert same.volume() == pytest.approx(nominal.volume(), rel=1e-12)
    ram = hybrid_profile(chisel, bigger, ["ram"])
    z = np.linspace(0.001, chisel.total_length_mm * 1e-3 - 0.001, 300)
    ratio = ram.area(z) / nominal.area(z)
    in_ram = (z > 0.030) & (z < 0.1735)
    np.testing.assert_allclose(ratio[in_ram], 1.1)
    np.testing.assert_allclose(ratio[(z < 0.0299) | (z > 0.1736)], 1.0)


def test_rayleigh_love_formula():
    assert rayleigh_love_hz(100.0, wavenumber=10.0, polar_gyration_radius=0.01,
                            poisson_ratio=0.3) == pytest.approx(100.0 / math.sqrt(1.0009))


@pytest.fixture(scope="module")
def compared(drawing_source, shared_mesh_cache):
    """The drawing's rods against its coarse certified 3D solid (the quick study's levels,
    meshed once for the run)."""
    return compare(drawing_source, CompareOptions(certify=COARSE, budget=False,
                                                  mesh_cache=str(shared_mesh_cache),
                                                  informed=QUICK_INFORMED))


@pytest.mark.slow
def test_default_chisel_axial_modes_pair_by_mac(compared):
    data = compared.to_dict()
    assert len(data["axial"]) == 4
    diagonal = np.diag(compared.mac_matrix)
    assert np.all(diagonal >= 0.9), diagonal
    assert np.all(compared.mac_matrix - np.diag(diagonal) < 0.5)
    for row in data["axial"]:
        assert abs(row["rods"]["sliced"]["gap"]) < 0.02 and row["mac"] >= 0.9
        assert row["f3d_error_hz"] > 0 and row["rods"]["sliced"]["gap_error"] > 0
    for row in data["damping"]["rows"]:
        assert row["xi_3d_projected"] == pytest.approx(row["xi_3d"], rel=1e-9)
    law = data["damping"]["law"]
    assert (law["law"], law["alpha_per_s"]) == ("paper", 3153.7)
    assert set(data["mesh"]) >= {"nodes", "tets", "order", "dofs"}
    assert data["mesh"]["dofs"] == data["certified"]["levels"][-1]["dofs"]  # the finest level
    assert data["source"]["limits"] == [] and data["error_budget"] is None


@pytest.mark.slow
def test_the_paper_rods_gap_is_the_product_of_its_steps(compared):
    for row in compared.axial:
        steps = np.prod([1.0 + t.rel[row.mode - 1] for t in compared.gap_split()])
        assert steps == pytest.approx(1.0 + row.gap(RodName.PAPER), rel=1e-12)


@pytest.mark.slow
def test_default_compare_measures_the_area_assumptions_on_the_drawing(compared):
    data = compared.to_dict()
    m = data["areas"]
    together = np.array(m["together"]["rel_change"])
    assert np.all(np.abs(together) > 1e-3)  # real features, not the CAD checked against itself
    assert [e["section"] for e in m["effects"]] == ["upper_shank", "lower_shank", "ram", "tip"]
    f3, f_all = np.array(m["f3d_hz"]), np.array(m["together"]["f1d_hz"])
    assert f3 == pytest.approx(compared.f3d_hz, rel=1e-12)
    assert f_all == pytest.approx(compared.rod_hz(RodName.SLICED), rel=1e-12)  # one sliced rod
    assert m["remainder_rel"] == pytest.approx(f3 / f_all - 1, rel=1e-12)
    gap = f3 - np.array(m["f1d_nominal_hz"])
    assert m["together"]["share_of_gap"] == pytest.approx((f_all - m["f1d_nominal_hz"]) / gap)


@pytest.fixture
def box_vtu(tmp_path):
    mesh = box_tet_mesh(width_mm=10, depth_mm=12, length_mm=100, cells=(2, 2, 10))
    return mesh.write_vtu(tmp_path / "box.vtu")


def test_cli_modes_3d_json_lists_every_mode(box_vtu, capsys):
    assert main(["modes", "--model", "3d", "--mesh", str(box_vtu), "--n-axial", "1",
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["mesh"]["order"] == 2 and data["mesh"]["dofs"] > 0
    assert len(data["modes"]) == data["count_below_cutoff"] + 2
    for row in data["modes"]:
        assert {"f_hz", "kind", "axial_energy_fraction", "residual"} <= set(row)
    first = data["modes"][data["axial"][0]["mode"] - 1]
    assert first["kind"] == "axial"
    assert first["f_hz"] == pytest.approx(5.172e3 / 0.4, rel=tol.CLI_ROD_REL)  # c / 4L


def test_cli_modes_1d(capsys):
    assert main(["modes", "--model", "1d", "--json"]) == 0
    rods = json.loads(capsys.readouterr().out)["rods"]
    assert [len(rods[r]["frequencies_hz"]) for r in ("paper", "nominal", "sliced")] == [4] * 3


@pytest.mark.parametrize("argv, message", [
    (["compare", "--no-certify", "--h-mm", "0"], "h_mm must be > 0"),
    (["compare", "--xi", "1.5"], "--xi must be in [0, 1)"),
    (["compare", "--damping", "missing.json"], "cannot read JSON"),
    (["modes", "--model", "3d", "--mesh", "missing.vtu"], "no such file"),
    (["modes", "--model", "3d", "--n-axial", "0"], "--n-axial must be >= 1"),
])
def test_cli_bad_input_exits_2_before_work(argv, message, capsys):
    assert main(argv) == 2
    assert message in capsys.readouterr().err
