"""Sweep specs, designs and the sensitivity analysis (no solver runs here: fast)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from chisel.studies.cli import main
from chisel.studies.sweep.analysis import indices_of
from chisel.studies.sweep.design import design_cases, unit_coordinates, unit_points
from chisel.studies.sweep.spec import load_spec, parse_spec
from tolerances import SALIB_CONF_FACTOR


def _spec(**sweep):
    return {"sweep": {"design": "grid", "parameters": {"ram_length_mm": [120.0, 140.0]}} | sweep}


@pytest.mark.parametrize(("sweep", "key", "words"), [
    ({"parameters": {"ram_lenght_mm": [120.0]}}, "sweep.parameters.ram_lenght_mm",
     "unknown parameter"),
    ({"design": "lhs", "samples": 8, "parameters": {"ram_length_mm": {"min": 1.0, "max": 1.0}}},
     "sweep.parameters.ram_length_mm", "empty range"),
    ({"design": "lhs", "samples": 8, "parameters": {"ram_length_mm": {"min": 9.0, "max": 1.0}}},
     "sweep.parameters.ram_length_mm", "min = 9.0 > max = 1.0"),
    ({"parameters": {"ram_length_mm": []}}, "sweep.parameters.ram_length_mm", "empty list"),
    ({"parameters": {"ram_length_mm": {"min": 1.0, "max": 2.0}}},
     "sweep.parameters.ram_length_mm", "needs a list"),
    ({"design": "sobol", "samples": 8, "parameters": {"ram_length_mm": [1.0, 2.0]}},
     "sweep.parameters.ram_length_mm", "needs a range"),
    ({"design": "lhs", "samples": 0, "parameters": {"ram_length_mm": {"min": 1.0, "max": 2.0}}},
     "sweep.samples", ">= 1"),
    ({"design": "sobol", "samples": 48, "parameters": {"ram_length_mm": {"min": 1, "max": 2}}},
     "sweep.samples", "power of 2"),
    ({"samples": 4}, "sweep.samples", "not used"),
    ({"parameters": {"ram_length_mm": [-5.0]}}, "sweep.parameters.ram_length_mm", "-5.0"),
    ({"parameters": {"kind": ["drawing", "cube"]}}, "sweep.parameters.kind", "'cube'"),
    ({"desing": "grid"}, "sweep.desing", "unknown key"),
    ({"models": ["3d"]}, "sweep.models", "'1d'"),
    ({"damping": {"alpha": 1.0}}, "sweep.damping", "alpha and beta"),
    ({"analysis": {"map": ["ram_length_mm", "tip_length_mm"]}}, "sweep.analysis.map", "two"),
])
def test_bad_spec_is_refused_naming_the_key(sweep, key, words):
    with pytest.raises(ValueError) as err:
        parse_spec(_spec(**sweep))
    assert key in str(err.value) and words in str(err.value), str(err.value)


def test_cli_refuses_a_bad_spec_before_any_case(tmp_path, capsys):
    spec = tmp_path / "bad.toml"
    spec.write_text('[sweep]\ndesign = "lhs"\nsamples = 0\n'
                    '[sweep.parameters]\nram_length_mm = { min = 120.0, max = 160.0 }\n')
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "0"]) == 2
    assert "sweep.samples" in capsys.readouterr().err
    assert not out.exists()  # nothing written, no case run


def test_grid_is_the_full_product_in_order():
    spec = parse_spec(_spec(parameters={"ram_length_mm": [120.0, 140.0],
                                        "kind": ["drawing", "stepped_cylinder"],
                                        "tip_length_mm": [25.0, 30.0, 35.0]}))
    cases = design_cases(spec)
    assert len(cases) == 12
    assert cases[0].values == {"ram_length_mm": 120.0, "kind": "drawing", "tip_length_mm": 25.0}
    assert cases[-1].values == {"ram_length_mm": 140.0, "kind": "stepped_cylinder",
                                "tip_length_mm": 35.0}
    assert len({tuple(c.values.values()) for c in cases}) == 12


def test_lhs_puts_one_point_in_each_stratum():
    spec = parse_spec({"sweep": {"design": "lhs", "samples": 16, "seed": 4, "parameters": {
        "ram_length_mm": {"min": 120.0, "max": 160.0}, "tip_length_mm": {"min": 20, "max": 40}}}})
    u = unit_coordinates(spec, design_cases(spec))
    for j in range(2):
        assert sorted(np.floor(u[:, j] * 16).astype(int)) == list(range(16))
    values = np.array([c.values["ram_length_mm"] for c in design_cases(spec)])
    assert values.min() >= 120.0 and values.max() <= 160.0


def test_saltelli_rows_differ_from_a_in_one_column():
    spec = parse_spec({"sweep": {"design": "sobol", "samples": 8, "parameters": {
        "ram_length_mm": {"min": 120.0, "max": 160.0}, "tip_length_mm": {"min": 20, "max": 40},
        "density_kg_m3": {"min": 7000, "max": 8000}}}})
    rows = unit_points(spec).reshape(8, 5, 3)  # per base point: A, AB1, AB2, AB3, B
    for a, *ab, b in rows:
        for i, abi in enumerate(ab):
            assert np.array_equal(abi[np.arange(3) != i], a[np.arange(3) != i])
            assert abi[i] == b[i]


@pytest.mark.parametrize(("design", "samples"), [("sobol", 1024), ("lhs", 2000)])
def test_indices_of_a_linear_model_match_the_analytic_ones(design, samples):
    """y = u1 + 2 u2 with u uniform: S1 = ST = (1, 4) / 5, independent of SALib's method."""
    spec = parse_spec({"sweep": {"design": design, "samples": samples, "parameters": {
        "ram_length_mm": {"min": 100.0, "max": 200.0}, "tip_length_mm": {"min": 20, "max": 40}}}})
    x = unit_coordinates(spec, design_cases(spec))
    found = indices_of(spec, x, x[:, 0] + 2 * x[:, 1], "y")
    exact = np.array([0.2, 0.8])
    err = np.abs(np.array(found.first) - exact)
    assert np.all(err <= SALIB_CONF_FACTOR * np.array(found.first_conf)), (found.first, err)
    if design == "sobol":
        err = np.abs(np.array(found.total) - exact)
        assert np.all(err <= SALIB_CONF_FACTOR * np.array(found.total_conf)), found.total


def test_a_one_d_sweep_writes_the_report_from_its_summary(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\ndesign = "lhs"\nsamples = 64\n[sweep.parameters]\n'
                    'ram_length_mm = { min = 120.0, max = 160.0 }\n'
                    'tip_length_mm = { min = 20.0, max = 40.0 }\n')
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "0", "--json",
                 "--set", "tip_end_area_mm2=25"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data == json.loads((out / "summary.json").read_text())
    assert data["tool"]["version"] and data["parameters"]["tip_end_area_mm2"] == 25.0
    assert data["options"]["workers"] == 0 and data["spec"]["design"] == "lhs"
    assert data["cases"] == {"total": 64, "ok": 64, "failed": 0, "computed": 64, "loaded": 0,
                             "lost": 0}
    assert {i["output"] for i in data["sensitivity"]} >= {"f15_hz_1", "f1d_hz_4"}
    report = (out / "report.md").read_text()
    first = data["sensitivity"][0]["parameters"][0]
    assert f"{first['S1']:.2f} ± {first['S1_conf']:.2f}" in report
    assert "![good_enough](good_enough.png)" in report and (out / "good_enough.png").exists()
    mode4 = data["good_enough"]["modes"][3]
    assert mode4["reference"] == "converged" and mode4["min_error"] > 0.01  # README: +7.6 %


def test_load_spec_names_the_file(tmp_path):
    with pytest.raises(ValueError, match=r"missing\.toml: not found"):
        load_spec(tmp_path / "missing.toml")
