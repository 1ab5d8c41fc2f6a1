"""Convergence studies: observed orders against theory and analytic references."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import tolerances as tol
from chisel.fem1d import rod_modes, uniform_rod
from chisel.studies.cli import main
from chisel.studies.convergence.richardson import analyse, extrapolated, observed_order
from chisel.studies.convergence.rod import convergence_1d

E, RHO, L, A = 2.1e11, 7850.0, 0.2, 1e-4


def _uniform_sweep(counts):
    """Fixed-free uniform rod: FE frequencies per level and the exact (2n−1)c/(4L)."""
    f = np.array([rod_modes(uniform_rod(length=L, area=A, youngs_modulus=E, density=RHO,
                                        n_elements=n), 4).frequencies_hz for n in counts])
    exact = (2 * np.arange(1, 5) - 1) / (4 * L) * math.sqrt(E / RHO)
    return f, exact


def test_uniform_rod_error_has_order_two_against_the_analytic_frequencies():
    counts = np.array([8, 16, 32, 64])
    f, exact = _uniform_sweep(counts)
    for k in range(4):
        rate = np.polyfit(np.log(L / counts), np.log(f[:, k] / exact[k] - 1.0), 1)[0]
        assert rate == pytest.approx(2.0, abs=tol.ORDER_ABS), f"observed rate {rate}"


def test_richardson_on_the_uniform_rod_lands_within_its_error_estimate():
    counts = [8, 16, 32, 64]
    f, exact = _uniform_sweep(counts)
    res = analyse(model="1d", level_labels=[str(n) for n in counts], dofs=counts,
                  h=[L / n for n in counts], frequencies_hz=f, theory_order=2.0)
    np.testing.assert_allclose(res.observed_order, 2.0, atol=tol.ORDER_ABS)
    actual = np.abs(res.extrapolated_hz - exact)
    assert np.all(actual < np.abs(f[-1] - exact)), "extrapolation did not improve on the finest"
    assert np.all(actual <= res.extrapolation_error_hz), (actual, res.extrapolation_error_hz)


def test_analyse_recovers_a_synthetic_power_law_exactly():
    h = np.array([0.4, 0.2, 0.1])
    f = 100.0 + 3.0 * h[:, None] ** np.array([1.5, 3.0])  # two "modes", orders 1.5 and 3
    res = analyse(model="x", level_labels=["a", "b", "c"], dofs=[1, 8, 64], h=h,
                  frequencies_hz=f, theory_order=2.0)
    np.testing.assert_allclose(res.observed_order, [1.5, 3.0], rtol=1e-10)
    np.testing.assert_allclose(res.extrapolated_hz, 100.0, rtol=1e-12)


def test_non_monotone_sequence_has_no_order():
    h = np.array([4.0, 2.0, 1.0])
    p = observed_order(h, np.array([10.0, 9.0, 9.5]))
    assert np.isnan(p[0])
    assert extrapolated(h, np.array([10.0, 9.0, 9.5]), p)[0] == 9.5


def test_chisel_1d_sweep_has_order_two_and_measures_the_paper_rod(chisel):
    res = convergence_1d(chisel, levels=5)
    np.testing.assert_allclose(res.observed_order, 2.0, atol=tol.ORDER_ABS,
                               err_msg=f"observed rates {res.observed_order}")
    assert res.dofs[0] == 15 and res.level_labels[0].startswith("x1")
    paper_error = res.relative_errors[0]
    # consistent mass: FE frequencies bound the exact ones from above, error grows with mode
    assert np.all(paper_error > 0.0) and np.all(np.diff(paper_error) > 0.0), paper_error
    first = res.first_converged_level
    assert np.all(np.abs(res.relative_errors[first, range(4)]) < 1e-3)
    assert np.all(np.abs(res.relative_errors[first - 1, range(4)]) >= 1e-3)


def test_sweep_rejects_too_few_levels(chisel):
    with pytest.raises(ValueError, match="levels must be >= 3"):
        convergence_1d(chisel, levels=2)


def test_converge_cli_writes_table_csv_and_png(tmp_path, capsys):
    assert main(["converge", "--model", "1d", "--levels", "4", "--json",
                 "--out", str(tmp_path)]) == 0
    data = json.loads(capsys.readouterr().out)
    sweep = data["sweeps"][0]
    assert sweep["model"] == "1d" and len(sweep["levels"]) == 4
    assert (tmp_path / "convergence.png").stat().st_size > 10_000
    lines = (tmp_path / "convergence.csv").read_text().splitlines()
    assert len(lines) == 1 + 4 * 4 and lines[0].startswith("model,level,dofs")


def test_converge_cli_bad_input_exits_2_and_writes_nothing(tmp_path, capsys):
    assert main(["converge", "--model", "1d", "--modes", "0", "--out", str(tmp_path / "o")]) == 2
    assert "--modes" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


# --- 3D: orders against theory on a clamped prism with an analytic smooth mode ---


def _prism(cells=(1, 1, 6)):
    from chisel.fem3d.mesh import box_tet_mesh

    return box_tet_mesh(width_mm=10.0, depth_mm=10.0, length_mm=230.0, cells=cells)


@pytest.mark.slow
@pytest.mark.parametrize(("order", "levels"), [(1, 4), (2, 3)])
def test_3d_eigenvalue_order_is_2p_for_a_smooth_mode(order, levels):
    """ν = 0: the clamped prism's first axial mode is exactly u_z = sin(πz/2L), f = c/4L."""
    from chisel.fem3d.forms import Material
    from chisel.studies.convergence.nested import refinement_sweep

    material = Material(youngs_modulus=E, poisson_ratio=0.0, density=RHO)
    res = refinement_sweep(_prism(), material, order=order, levels=levels, n_axial=1)
    exact = math.sqrt(E / RHO) / (4 * 0.23)
    rate = np.polyfit(np.log(res.h), np.log(res.frequencies_hz[:, 0] / exact - 1.0), 1)[0]
    assert rate == pytest.approx(2 * order, abs=tol.ORDER_ABS), f"observed rate {rate}"
    assert res.observed_order[0] == pytest.approx(2 * order, abs=tol.ORDER_ABS)
    assert abs(res.extrapolated_hz[0] - exact) <= max(res.extrapolation_error_hz[0],
                                                      tol.RICHARDSON_FLOOR_REL * exact)


def test_refinement_is_nested_and_keeps_tags_and_volume():
    from chisel.geometry.refine import predicted_counts, refine_tetmesh

    base = _prism()
    fine = refine_tetmesh(base)
    assert fine.n_tets == 8 * base.n_tets
    assert np.allclose(fine.points_mm[: base.n_points], base.points_mm)
    assert fine.volume_mm3() == pytest.approx(base.volume_mm3(), rel=1e-12)
    for name in base.tags:
        assert len(fine.tags[name]) == 4 * len(base.tags[name])
        assert fine.tag_area_mm2(name) == pytest.approx(base.tag_area_mm2(name), rel=1e-12)
    assert predicted_counts(base, 1)[::2] == (fine.n_points, fine.n_tets)


def test_memory_bound_stops_the_sweep_with_a_message():
    from chisel.fem3d.forms import Material
    from chisel.studies.convergence.nested import predicted_dofs, refinement_sweep
    from chisel.studies.memory import solve_gb

    base = _prism()
    bound = solve_gb(predicted_dofs(base, 1, 1), 1) * 1.0001  # levels 0, 1 fit
    material = Material(youngs_modulus=E, poisson_ratio=0.0, density=RHO)
    res = refinement_sweep(base, material, order=1, levels=4, n_axial=1, max_memory_gb=bound)
    assert len(res.dofs) == 2 and "level 2" in res.stopped and "GB" in res.stopped
    with pytest.raises(ValueError, match="max_memory_gb"):
        refinement_sweep(base, material, order=1, levels=4, n_axial=1, max_memory_gb=0.1)


def test_converge_3d_cli_rejects_bad_options_before_meshing(tmp_path, capsys):
    assert main(["converge", "--model", "3d", "--levels", "1", "--out", str(tmp_path / "o")]) == 2
    assert "levels must be >= 3" in capsys.readouterr().err
    assert main(["converge", "--model", "3d", "--max-memory-gb", "0.1",
                 "--out", str(tmp_path / "o")]) == 2
    assert "--max-memory-gb" in capsys.readouterr().err  # names the option
    assert not (tmp_path / "o").exists()


def test_discretisation_error_scales_to_other_base_sizes_as_h_to_the_p():
    from chisel.studies.convergence.nested import scaled_discretisation

    h = np.array([0.004, 0.002])  # mean edges [m] of a two-level P2 sweep from a 6 mm base
    f = np.array([[1001.0], [1000.25]])  # e(h) = 1e-3 (h/4 mm)^2 → f∞ = 1000 with p = 2
    res = analyse(model="3d-p2", level_labels=["h/1", "h/2"], dofs=[1, 8], h=h,
                  frequencies_hz=f, theory_order=4.0, assumed_order=np.array([2.0]))
    assert res.extrapolated_hz[0] == pytest.approx(1000.0, rel=1e-12)
    e = scaled_discretisation(res, np.array([6.0, 3.0]), base_h_mm=6.0, rate=np.array([2.0]))
    np.testing.assert_allclose(e[:, 0], [1e-3, 2.5e-4], rtol=1e-9)


def test_convergence_figure_plots_the_errors_its_table_prints():
    from chisel.studies.cli.converge import convergence_text
    from chisel.studies.report.figures import error_figure

    dofs = np.array([1000, 8000, 64000])
    p1 = analyse(model="3d P1", level_labels=["a", "b", "c"], dofs=dofs, h=[4.0, 2.0, 1.0],
                 frequencies_hz=np.array([[110.0, 230.0], [102.5, 207.5], [100.6, 201.9]]),
                 theory_order=2.0)
    p2 = analyse(model="3d P2", level_labels=["a", "b"], dofs=dofs[:2], h=[4.0, 2.0],
                 frequencies_hz=np.array([[101.0, 203.0], [100.2, 200.6]]), theory_order=4.0,
                 assumed_order=p1.observed_order)  # two levels: the P1-observed order
    fig = error_figure([p1, p2], title="t")
    plotted = {ln.get_label(): ln.get_ydata() for ln in fig.axes[0].lines
               if " mode " in ln.get_label()}
    for s in (p1, p2):
        text = convergence_text(s)
        for k in range(s.n_modes):
            y = plotted[f"{s.model} mode {k + 1}"]
            np.testing.assert_allclose(y, np.abs(s.relative_errors[:, k]), rtol=1e-12)
            for value in s.relative_errors[:, k]:
                assert f"{100 * value:+.3f} %" in text  # the table prints the same numbers
