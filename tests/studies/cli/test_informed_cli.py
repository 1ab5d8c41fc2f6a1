"""The informed rod on the command line: ``modes --rod``, ``compare`` and ``calibrate --rod``.

Cheap solids throughout: the uniform cylinder (round regions, axisymmetric solves) and a STEP
cylinder, one graded 3D level; the calibration fits one length of the drawing chisel to one
target (its regions solved once, at the quick study's slab size, in the run's shared cache).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import tolerances as tol
from chisel.fem1d import rayleigh_love_hz
from chisel.geometry import ChiselParams
from chisel.geometry.source import parametric_source
from chisel.studies.cli import main
from chisel.studies.informed import InformedOptions, informed_hz
from step_fixtures import cylinder, write

COMPARE = ["compare", "--json", "--no-certify", "--h-mm", "8", "--no-budget", "--n-axial", "2"]


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_modes_rod_informed_on_a_uniform_cylinder_is_rayleigh_love(capsys):
    """On a uniform cylinder the informed rod is the sliced rod with Love's term and the
    clamp's stiffening; away from the clamp (mode 4's short wave) Love's term dominates."""
    data = _json(capsys, ["modes", "--model", "1d", "--rod", "converged", "informed",
                          "--kind", "uniform_cylinder", "--json"])
    assert data["rod"] == ["converged", "informed"] and data["rods"]["paper"] is None
    sliced = np.array(data["rods"]["sliced"]["frequencies_hz"])
    terms = data["informed"]["terms"]
    assert [t["name"] for t in terms][:2] == ["areas", "lateral inertia"]
    love = np.array(terms[1]["frequencies_hz"]) / sliced
    p = ChiselParams()
    radius, length = p.shank_diameter_mm / 2e3, p.total_length_mm * 1e-3
    k = (2 * np.arange(1, 5) - 1) * math.pi / (2 * length)
    expected = [rayleigh_love_hz(1.0, wavenumber=x, polar_gyration_radius=radius / math.sqrt(2),
                                 poisson_ratio=p.poisson_ratio) for x in k]
    assert love == pytest.approx(expected, rel=tol.LOVE_SLICED_REL)
    informed = data["rods"]["informed"]["frequencies_hz"]
    assert informed == pytest.approx(terms[-1]["frequencies_hz"], rel=1e-12)


def test_modes_rod_names_are_checked_before_work(capsys):
    assert main(["modes", "--model", "3d", "--rod", "informed"]) == 2
    assert "--rod" in capsys.readouterr().err
    assert main(["modes", "--model", "1d", "--rod", "informed", "--region-h-mm", "9"]) == 2
    assert "--region-h-mm must be in [0.5, 5] mm, got 9.0" in capsys.readouterr().err
    assert main(["modes", "--model", "1d", "--rod", "informed", "--kind", "nominal",
                 "--set", "clamp_length_mm=5"]) == 2
    assert "clamp_length_mm = 0" in capsys.readouterr().err


def test_compare_json_carries_the_informed_rod_for_parametric_and_step(tmp_path, capsys):
    """The same schema for a parametric and a STEP source: the informed rod in ``rods``, in
    every axial row with its gap, its terms and regions, the gap split from the sliced rod."""
    step = write(cylinder(), tmp_path / "cylinder.step")
    parametric = _json(capsys, [*COMPARE, "--kind", "uniform_cylinder"])
    read = _json(capsys, [*COMPARE, "--cad", str(step)])
    for data in (parametric, read):
        assert data["rods"]["informed"]["elements"] > 0
        assert all(row["rods"]["informed"]["gap"] is not None for row in data["axial"])
        assert data["gap_split_from"] == "sliced" and data["gap_split"][-1]["name"] == "remainder"
        assert {r["method"] for r in data["informed"]["regions"]} == {"axisymmetric"}
    assert set(parametric) == set(read)
    assert set(parametric["informed"]) == set(read["informed"])
    assert set(parametric["axial"][0]["rods"]) == set(read["axial"][0]["rods"])
    assert main([c for c in COMPARE if c != "--json"] + ["--cad", str(step)]) == 0
    text = capsys.readouterr().out
    assert "the informed rod is within" in text and "term by term" in text


@pytest.mark.parametrize("argv, message", [
    (["compare", "--no-informed", "--region-h-mm", "3"], "--no-informed"),
    (["compare", "--region-h-mm", "0.1"], "--region-h-mm must be in [0.5, 5] mm"),
    (["calibrate", "--rod", "informed", "--elements", "4", "4", "4", "3"], "--elements"),
    (["calibrate", "--kind", "nominal"], "--kind picks the solid"),
    (["calibrate", "--rtol", "1e-3"], "need --verify-3d"),
    (["calibrate", "--region-h-mm", "3"], "needs --rod informed"),
])
def test_informed_bad_input_exits_2(argv, message, capsys):
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_calibrate_rod_informed_meets_its_target_with_the_informed_rod(shared_mesh_cache,
                                                                        monkeypatch, capsys):
    """One length fitted to one target: the fixed point's informed rod, solved again on the
    fitted chisel, meets the target (the corrections are the informed rod's own)."""
    monkeypatch.setenv("CHISEL_CACHE", str(shared_mesh_cache))
    target = 5300.0
    data = _json(capsys, ["calibrate", "--json", "--rod", "informed", "--fit", "ram_length_mm",
                          "--targets-hz", str(target), "--region-h-mm", "4"])
    assert data["rod"] == "informed" and data["converged"] and len(data["steps"]) >= 2
    fitted = ChiselParams(ram_length_mm=data["fit"][0]["fitted"])
    f = informed_hz(parametric_source(fitted), n_modes=1,
                    options=InformedOptions(solid_h_mm=4.0))
    assert f[0] == pytest.approx(data["modes"][0]["f_hz"], rel=1e-12)
    assert f[0] == pytest.approx(target, rel=tol.CALIBRATED_INFORMED_REL)
    paper = _json(capsys, ["calibrate", "--json", "--fit", "ram_length_mm", "--targets-hz",
                           str(target)])
    assert data["fit"][0]["fitted"] < paper["fit"][0]["fitted"]  # the informed rod is softer
