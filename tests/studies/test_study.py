"""The default study: --quick end to end, report numbers from results.json, resume, cache keys."""

from __future__ import annotations

import json
import re
from dataclasses import replace

import numpy as np
import pytest
from chisel.geometry.source import parametric_source
from chisel.studies.cli import main
from chisel.studies.convergence.certified import CertifyOptions
from chisel.studies.damping_law import DampingLawOptions
from chisel.studies.steps import StepCache, step_key
from chisel.studies.study import StudyOptions, step_inputs

NUMBER = re.compile(r"(?<![A-Za-z_\d.])[-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")
LINK = re.compile(r"\]\([^)]*\)")


@pytest.fixture(scope="module")
def mesh_cache(shared_mesh_cache):
    """The run's shared mesh cache: the quick study's levels are test_compare's too."""
    return shared_mesh_cache


@pytest.fixture(scope="module")
def quick(tmp_path_factory, mesh_cache):
    """One uninterrupted ``chisel study --quick``: its output directory."""
    out = tmp_path_factory.mktemp("quick")
    assert main(["study", "--quick", "--quiet", "--out", str(out),
                 "--mesh-cache", str(mesh_cache)]) == 0
    return out


def _leaves(obj, strings, numbers):
    if isinstance(obj, dict):
        for v in obj.values():
            _leaves(v, strings, numbers)
    elif isinstance(obj, list):
        for v in obj:
            _leaves(v, strings, numbers)
    elif isinstance(obj, str):
        strings.append(obj)
    elif isinstance(obj, int | float) and not isinstance(obj, bool):
        numbers.append(float(obj))


def _printed_from(token: str, values: np.ndarray) -> bool:
    """True if some value prints as ``token`` at its precision: as itself, as a percentage
    (× 100), or converted from SI (m → mm × 1e3, m² → mm² × 1e6)."""
    mantissa = token.lower().split("e")[0]
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    exponent = int(token.lower().split("e")[1]) if "e" in token.lower() else 0
    x = abs(float(token))
    half = 0.5 * 10.0 ** (exponent - decimals) * (1 + 1e-9)
    candidates = np.abs(np.concatenate([values, 100.0 * values, 1e3 * values, 1e6 * values]))
    return bool(np.any(np.abs(candidates - x) <= half))


@pytest.mark.slow
def test_quick_study_writes_the_report_pictures_and_results(quick):
    results = json.loads((quick / "results.json").read_text())
    compare = results["compare"]
    assert len(compare["axial"]) == 4 and all(a["mac"] > 0.9 for a in compare["axial"])
    assert all(a["f3d_error_hz"] > 0 for a in compare["axial"])  # certified: every mode a bar
    kinds = [m["kind"] for m in results["renders"]["modes"]]
    assert kinds.count("axial") == 4 and kinds.count("bending") == 2
    for m in results["renders"]["modes"]:
        assert (quick / m["png"]).stat().st_size > 10_000
    assert (quick / "paraview" / "modes.pvd").exists() and (quick / "convergence_3d.png").exists()
    figures = [f for f in results["figures"].values() if f is not None]
    assert len(figures) == 6  # fig6, gauge strain, 1D and 3D convergence, 3D panel, A(z)
    html = (quick / "report.html").read_text()
    assert html.count("data:image/png;base64,") == len(kinds) + len(figures)
    assert "src=\"renders" not in html
    assert html.count('<iframe title="Turn, pick and animate') == 1  # the mode viewer, inlined
    assert (quick / results["figures"]["fig6_3d"]).stat().st_size > 10_000  # the 3D panel
    assert [g["impact"]["eccentric_mm"] for g in results["gauge_3d"]] == [0.0, 1.0]
    assert results["gauge_3d"][0]["mesh"]["n_dofs"] == compare["mesh"]["dofs"]  # finest level
    assert results["paper"] is not None and results["source"]["limits"] == []
    assert not list(quick.glob(".*.md")) and not list(quick.glob(".*.json")), "temporary files"


@pytest.mark.slow
def test_every_number_in_the_report_comes_from_results_json(quick):
    results = json.loads((quick / "results.json").read_text())
    strings, numbers = [], []
    _leaves(results, strings, numbers)
    text = LINK.sub("]", (quick / "report.md").read_text())
    for s in sorted((s for s in strings if len(s) > 20), key=len, reverse=True):
        text = text.replace(s, " ")  # sentences stored verbatim in results.json
    values = np.array(numbers)
    tokens = NUMBER.findall(text)
    assert len(tokens) > 200
    missing = [t for t in tokens if not _printed_from(t, values)]
    assert not missing, f"numbers in report.md not in results.json: {missing[:20]}"


@pytest.mark.slow
def test_an_interrupted_study_resumes_and_matches_the_uninterrupted_run(
        quick, tmp_path, mesh_cache, monkeypatch):
    """The run is killed inside the 3D gauge step; the rerun loads every finished step.

    It starts from the quick run's finished 1D and comparison entries (copied: the certified
    comparison is the costly step and is not what a resume is about), so the killed run
    solves the comparison's finest level again for the 3D gauge records; the rerun's records
    equal those the uninterrupted run made on the modes it had.
    """
    import shutil

    import chisel.studies.measurement as measurement

    shutil.copytree(quick / ".cache", tmp_path / ".cache",
                    ignore=shutil.ignore_patterns("gauge-3d-*"))
    real = measurement.panel_records

    def killed(*args, **kwargs):
        raise RuntimeError("killed inside a step")

    args = ["study", "--quick", "--quiet", "--out", str(tmp_path), "--mesh-cache",
            str(mesh_cache)]
    monkeypatch.setattr(measurement, "panel_records", killed)
    assert main(args) == 1  # an internal failure: one line, exit 1
    assert not (tmp_path / "results.json").exists()
    monkeypatch.setattr(measurement, "panel_records", real)
    assert main(args) == 0
    resumed = json.loads((tmp_path / "results.json").read_text())
    loaded, computed = resumed["meta"]["steps_loaded"], resumed["meta"]["steps_computed"]
    assert loaded == ["paper", "converge-1d", "compare"], loaded
    assert computed == ["gauge-3d"], computed
    reference = json.loads((quick / "results.json").read_text())
    for key in ("paper", "convergence_1d", "compare", "gauge_3d"):
        _assert_same(resumed[key], reference[key], key)


def _assert_same(a, b, where):
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            _assert_same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, float):
        assert a == pytest.approx(b, rel=1e-9, abs=1e-12), where
    else:
        assert a == b, where


def _keys(params, options):
    return {name: step_key(name, inputs, ("chisel.studies.study",))
            for name, inputs in step_inputs(parametric_source(params), options).items()}


def test_a_changed_parameter_invalidates_exactly_the_steps_it_affects(chisel):
    options = StudyOptions.preset(quick=True)
    base = _keys(chisel, options)
    poisson = _keys(chisel.with_values(poisson_ratio=0.28), options)
    assert [n for n in base if base[n] != poisson[n]] == ["compare", "gauge-3d"]
    modulus = _keys(chisel.with_values(youngs_modulus_pa=2.0e11), options)
    assert all(base[n] != modulus[n] for n in base)
    finer = _keys(chisel, replace(options, certify=CertifyOptions(rtol=1e-2, h0_mm=10.0)))
    assert [n for n in base if base[n] != finer[n]] == ["compare", "gauge-3d"]
    bound = _keys(chisel, replace(options, max_memory_gb=5.0))  # only a given bound counts
    assert [n for n in base if base[n] != bound[n]] == ["compare", "gauge-3d"]
    law = _keys(chisel, replace(options, damping=DampingLawOptions(alpha=10.0, beta=0.0)))
    assert [n for n in base if base[n] != law[n]] == ["compare", "gauge-3d"]
    levels = _keys(chisel, replace(options, levels_1d=6))
    assert [n for n in base if base[n] != levels[n]] == ["converge-1d"]


def test_step_cache_loads_instead_of_recomputing(tmp_path):
    calls = []
    cache = StepCache(tmp_path)
    value, key = cache.run("x", lambda: calls.append(1) or {"a": np.arange(3)},
                           inputs={"p": 1.0}, code=("chisel.studies.steps",))
    again = StepCache(tmp_path)
    value2, key2 = again.run("x", lambda: calls.append(1), inputs={"p": 1.0},
                             code=("chisel.studies.steps",))
    assert calls == [1] and key == key2 and again.loaded == ["x"] and again.computed == []
    np.testing.assert_array_equal(value2["a"], value["a"])
    _, key3 = again.run("x", lambda: 0, inputs={"p": 2.0}, code=("chisel.studies.steps",))
    assert key3 != key and again.computed == ["x"]
    assert not list(tmp_path.glob(".*")), "temporary files left behind"


def test_study_rejects_bad_options_before_work(tmp_path, capsys):
    assert main(["study", "--quick", "--h0-mm", "-1", "--out", str(tmp_path / "o")]) == 2
    assert "--h0-mm must be > 0" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("changed", [False, True])
def test_report_of_another_chisel_lists_it_and_does_not_call_design_changes_errors(changed):
    from types import SimpleNamespace

    from chisel.geometry import ChiselParams
    from chisel.studies.paper import reproduce_paper
    from chisel.studies.report.markdown import paper_section, parameters_table

    p = ChiselParams(ram_length_mm=160.0) if changed else ChiselParams()
    result = SimpleNamespace(meta=SimpleNamespace(params=p), paper=reproduce_paper(p))
    text = "\n".join([*parameters_table(p, step=False), *paper_section(result)])
    assert ("## The paper reproduced" in text) != changed
    assert ("not errors of the model" in text) == changed
    assert ("| ram_length_mm | 160 | 143.5 | mm | changed |" in text) == changed


@pytest.mark.slow
def test_results_json_carries_the_context_block(quick):
    from chisel.geometry import ChiselParams

    results = json.loads((quick / "results.json").read_text())
    assert results["tool"]["name"] == "chisel" and results["created"]
    assert results["parameters"] == {k: v for k, v in vars(ChiselParams()).items()}
    assert results["options"]["quick"] is True


@pytest.fixture(scope="module")
def cad_study(tmp_path_factory, mesh_cache):
    """``study --cad`` on a chisel nobody tuned the code to, at the cheapest settings that still
    certify it (clamped at its shank top, where it converges from 12 mm) and refine its rod:
    (results.json, report.md, out)."""
    from chisel.geometry import ChiselParams
    from chisel.geometry.source import step_source
    from chisel.studies.report import write_report
    from chisel.studies.study import run_study
    from step_fixtures import other_chisel, write

    out = tmp_path_factory.mktemp("cadstudy")
    source = step_source(write(other_chisel(), out / "other.step"),
                         ChiselParams(gauge_from_impact_mm=40.0), clamp_end="max")
    options = StudyOptions.preset(quick=True, n_axial=2, n_bending=0, levels_1d=3,
                                  certify=CertifyOptions(rtol=1e-2, h0_mm=12.0, max_levels=3),
                                  mesh_cache=str(mesh_cache))
    result = run_study(source, options, cache=StepCache(out / ".cache"), out=out)
    write_report(result, out)
    return json.loads((out / "results.json").read_text()), (out / "report.md").read_text(), out


@pytest.mark.slow
def test_cad_study_is_about_that_chisel(cad_study):
    results, report, out = cad_study
    source, compare = results["source"], results["compare"]
    assert source["step"]["file"].endswith("other.step")
    assert len(compare["profile"]["sections"]) == 4
    assert compare["rods"]["sliced"]["mass_kg"] == pytest.approx(compare["cad_mass_kg"],
                                                                 rel=1e-4)
    assert source["gauge_z_mm"] == pytest.approx(260.0 - 40.0)  # gauge_from_impact_mm
    axial = compare["axial"]
    assert len(axial) == 2
    assert all(a["mac"] > 0.9 and abs(a["rods"]["sliced"]["gap"]) < 0.03 for a in axial)
    assert results["convergence_1d"]["levels"][0]["label"].startswith("16 mm")
    assert (out / results["figures"]["area"]).stat().st_size > 10_000
    assert results["paper"] is None and results["gauge_3d"] is None
    assert "# Chisel study of other.step" in report and "this chisel vs the paper's" in report
    assert "## The paper reproduced" not in report and "| ram_length_mm" not in report
    assert all(x["why"] in report for x in source["limits"]) and len(source["limits"]) >= 4
    html = (out / "report.html").read_text()
    figures = [f for f in results["figures"].values() if f is not None]
    assert html.count("data:image/png;base64,") == len(results["renders"]["modes"]) + len(figures)


@pytest.mark.slow
def test_every_number_in_the_cad_report_comes_from_results_json(cad_study):
    results, report, _ = cad_study
    strings, numbers = [], []
    _leaves(results, strings, numbers)
    text = LINK.sub("]", report)
    for s in sorted((s for s in strings if len(s) > 20), key=len, reverse=True):
        text = text.replace(s, " ")
    tokens = NUMBER.findall(text)
    assert len(tokens) > 100
    missing = [t for t in tokens if not _printed_from(t, np.array(numbers))]
    assert not missing, f"numbers in report.md not in results.json: {missing[:20]}"


@pytest.mark.slow
def test_cli_modes_3d_and_compare_on_the_same_step_chisel(cad_study, mesh_cache, monkeypatch,
                                                          capsys):
    """``modes --model 3d --cad`` and ``compare --cad --no-certify`` on the study's STEP file at
    its finest level's size: the same cached mesh, the same modes and rods."""
    results, _, out = cad_study
    monkeypatch.setenv("CHISEL_CACHE", str(mesh_cache))
    step = ["--cad", str(out / "other.step"), "--clamp-end", "max", "--set",
            "gauge_from_impact_mm=40"]
    compare = results["compare"]
    h = str(compare["certified"]["levels"][-1]["h_mm"])
    assert main(["modes", "--model", "3d", *step, "--h-mm", h, "--n-axial", "2", "--json"]) == 0
    modes = json.loads(capsys.readouterr().out)
    study_f3 = [a["f3d_hz"] for a in compare["axial"]]
    assert [a["f_hz"] for a in modes["axial"]] == pytest.approx(study_f3, rel=1e-9)
    assert modes["source"]["step"]["file"] == str(out / "other.step")
    assert modes["mesh"]["dofs"] == compare["mesh"]["dofs"]
    assert main(["compare", *step, "--no-certify", "--h-mm", h, "--n-axial", "2",
                 "--json", "--no-informed"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert [r["f3d_hz"] for r in again["axial"]] == pytest.approx(study_f3, rel=1e-9)
    assert again["rods"]["sliced"] == compare["rods"]["sliced"]
