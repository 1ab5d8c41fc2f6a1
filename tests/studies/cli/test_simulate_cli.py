"""``chisel simulate``: the damping law options, the renamed impulse, the 3D record."""

from __future__ import annotations

import json

import pytest
from chisel.studies.cli import main
from chisel.studies.paper import PAPER


def _run(tmp_path, capsys, *argv):
    csv, png = tmp_path / "s.csv", tmp_path / "s.png"
    code = main(["simulate", *argv, "--csv", str(csv), "--plot", str(png), "--json"])
    captured = capsys.readouterr()
    return code, (json.loads(captured.out) if code == 0 else None), captured.err, csv, png


def test_default_damping_is_the_papers_eq_5_4(tmp_path, capsys):
    code, data, _, _, _ = _run(tmp_path, capsys, "--duration-ms", "0.2")
    assert code == 0
    assert data["damping"]["law"] == "paper"
    assert data["damping"]["alpha_per_s"] == PAPER["measured"]["alpha"]
    assert data["damping"]["beta_s"] == PAPER["measured"]["beta"]


def test_damping_file_from_identify_json(tmp_path, capsys):
    path = tmp_path / "id.json"
    path.write_text(json.dumps({"file": "x.csv", "rayleigh": {"alpha": 1234.5, "beta": 5e-7}}))
    code, data, _, _, _ = _run(tmp_path, capsys, "--damping", str(path), "--duration-ms", "0.2")
    assert code == 0
    assert (data["damping"]["alpha_per_s"], data["damping"]["beta_s"]) == (1234.5, 5e-7)
    assert str(path) in data["damping"]["source"]


@pytest.mark.parametrize("content, message", [
    ("not json", "cannot read JSON"),
    (json.dumps({"modes": []}), "no 'rayleigh' block"),
    (json.dumps({"rayleigh": {"alpha": -1.0, "beta": 1e-7}}), "must be finite numbers >= 0"),
])
def test_bad_damping_file_exits_2_and_writes_nothing(tmp_path, capsys, content, message):
    path = tmp_path / "id.json"
    path.write_text(content)
    code, _, err, csv, png = _run(tmp_path, capsys, "--damping", str(path))
    assert code == 2 and message in err
    assert not csv.exists() and not png.exists()


def test_two_damping_laws_are_refused(tmp_path, capsys):
    code, _, err, _, _ = _run(tmp_path, capsys, "--xi", "0.05", "--alpha", "1", "--beta", "0")
    assert code == 2 and "one damping law" in err


def test_old_impulse_spelling_still_works_with_a_deprecation(tmp_path, capsys):
    code, data, err, _, _ = _run(tmp_path, capsys, "--impulse-ns", "0.02",
                                 "--duration-ms", "0.2")
    assert code == 0 and data["impulse_n_s"] == 0.02
    assert "--impulse-ns is deprecated" in err


@pytest.mark.slow
def test_simulate_3d_writes_the_gauge_record(tmp_path, capsys, monkeypatch, shared_mesh_cache):
    monkeypatch.setenv("CHISEL_CACHE", str(shared_mesh_cache))
    code, data, _, csv, png = _run(
        tmp_path, capsys, "--model", "3d", "--kind", "nominal", "--h-mm", "6",
        "--cutoff-hz", "8000", "--no-cutoff-check", "--duration-ms", "1",
        "--eccentric-mm", "1", "--gauge-mm", "3", "1.5", "--bridge", "quarter")
    assert code == 0
    lines = csv.read_text().splitlines()
    assert lines[0] == "time [s],strain [m/m]" and len(lines) == 1002
    assert png.stat().st_size > 5000
    kinds = {m["kind"] for m in data["modes"]}
    assert "axial" in kinds and "bending" in kinds
    assert all(m["frequency_hz"] < 8000 and m["xi"] > 0 for m in data["modes"])
    assert data["damping"]["law"] == "paper" and data["impact"]["eccentric_mm"] == 1.0


def test_xi_law_uses_the_models_two_frequencies():
    from chisel.damping import rayleigh_coefficients
    from chisel.studies.damping_law import DampingLawOptions, resolve_damping

    law = resolve_damping(DampingLawOptions(xi=0.05), lambda: (3.5e4, 1.05e5))
    expected = rayleigh_coefficients(0.05, 3.5e4, 1.05e5)
    assert law.coefficients == expected
    assert law.coefficients.damping_ratios([3.5e4, 1.05e5]) == pytest.approx([0.05, 0.05])
    d = law.to_dict()
    assert (d["law"], d["xi"], d["omega1_rad_s"], d["omega2_rad_s"]) == ("xi", 0.05, 3.5e4,
                                                                          1.05e5)


def test_damping_file_of_several_records_takes_the_joint_fit_or_the_one_block(tmp_path):
    from chisel.studies.damping_law import read_damping_file

    path = tmp_path / "many.json"
    one = {"rayleigh": {"alpha": 10.0, "beta": 1e-8}}
    path.write_text(json.dumps({"records": [one, {"rayleigh": None}], "summary": None}))
    assert read_damping_file(path).alpha == 10.0
    path.write_text(json.dumps({"records": [one, one]}))
    with pytest.raises(ValueError, match="2 records carry a rayleigh block"):
        read_damping_file(path)
    joint = {"records": 2, "rayleigh": {"alpha": 20.0, "beta": 2e-8}}
    path.write_text(json.dumps({"records": [one, one], "joint": joint}))
    assert read_damping_file(path).alpha == 20.0  # the joint fit of all records
