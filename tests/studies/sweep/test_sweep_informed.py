"""Sweeps of the informed rod: ``models = ["informed"]``, its columns, and the good-enough map
with the paper's rod and the informed rod side by side.

The swept solid is the uniform cylinder (round: its regions are axisymmetric solves, solved
once for every case) and the swept parameter Young's modulus, so every case shares one solid;
the map is drawn from synthetic case results (no solve).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import tolerances as tol
from chisel.geometry import ChiselParams
from chisel.geometry.source import parametric_source
from chisel.studies.informed import informed_hz
from chisel.studies.sweep.analysis import good_enough, outputs
from chisel.studies.sweep.case import CaseResult
from chisel.studies.sweep.plots import map_figure
from chisel.studies.sweep.run import RunOptions, run_sweep
from chisel.studies.sweep.spec import parse_spec
from chisel.studies.sweep.store import read_table

MODULI = [2.0e11, 2.205e11]
SPEC = {"sweep": {"design": "grid", "models": ["informed"],
                  "parameters": {"youngs_modulus_pa": MODULI, "kind": ["uniform_cylinder"]}}}


def test_an_informed_sweep_records_the_informed_rod_of_every_case(tmp_path):
    """Every case's informed rod is the one built alone; the compliances are E-normalised and
    Love's term does not depend on E, so f scales as √E (nothing else moves)."""
    spec = parse_spec(SPEC)
    assert spec.models == ("informed",) and spec.with_informed
    run = run_sweep(spec, ChiselParams(), out=tmp_path / "out",
                    run=RunOptions(workers=0, cache_dir=str(tmp_path / "cache")))
    assert run.failed == 0
    a, b = run.results
    alone = informed_hz(parametric_source(ChiselParams(youngs_modulus_pa=MODULI[0]),
                                          "uniform_cylinder"), cache_dir=tmp_path / "cache")
    assert a.f_informed_hz == pytest.approx(alone, rel=tol.SAME_ROD_REL)
    ratio = np.array(b.f_informed_hz) / np.array(a.f_informed_hz)
    assert ratio == pytest.approx(math.sqrt(MODULI[1] / MODULI[0]), rel=tol.SAME_ROD_REL)
    # a uniform cylinder's rod is nearly exact: the informed terms are fractions of a percent
    assert np.abs(np.array(a.f_informed_hz) / np.array(a.f1d_hz) - 1).max() < 5e-3
    row = read_table(run.table)[0]
    assert row["f_informed_hz_4"] == a.f_informed_hz[3] and math.isnan(row["f3d_hz_1"])
    assert ("f_informed_hz", 0) in outputs(spec, run.results)
    modes = good_enough(spec, run.results)
    assert [m["rod"] for m in modes] == ["paper"] * 4  # no 3D: the informed rod is the reference
    assert {m["reference"] for m in modes} == {"informed"}


def test_bad_informed_sweep_specs_name_the_key():
    with pytest.raises(ValueError, match=r"sweep.region_h_mm must be in \[0.5, 5\] mm"):
        parse_spec({"sweep": {**SPEC["sweep"], "region_h_mm": 9.0}})
    with pytest.raises(ValueError, match=r"sweep\.models must list '1d' and/or 'informed'"):
        parse_spec({"sweep": {**SPEC["sweep"], "models": ["3d"]}})


def _synthetic(ram: float, tip: float, index: int) -> CaseResult:
    """A case whose paper rod is off 3D by (ram − 120) × 2e-4 (+ tip × 1e-5) and whose informed
    rod by 1e-4."""
    f3 = (5000.0, 15000.0)
    paper = tuple(f * (1 + (ram - 120.0) * 2e-4 + 1e-5 * tip) for f in f3)
    informed = tuple(f * (1 + 1e-4) for f in f3)
    return CaseResult(key=f"k{index}", index=index, values={"ram_length_mm": ram,
                                                             "tip_length_mm": tip},
                      status="ok", f15_hz=paper, f1d_hz=paper, f3d_hz=f3, f_informed_hz=informed)


def test_the_good_enough_map_puts_the_informed_rod_beside_the_paper_rod():
    spec = parse_spec({"sweep": {"design": "grid", "models": ["informed", "3d"], "n_axial": 2,
                                 "parameters": {"ram_length_mm": [120.0, 160.0, 200.0],
                                                "tip_length_mm": [20.0, 40.0]}}})
    results = [_synthetic(r, t, i) for i, (r, t) in enumerate(
        (r, t) for r in (120.0, 160.0, 200.0) for t in (20.0, 40.0))]
    modes = good_enough(spec, results)
    assert [(m["rod"], m["reference"]) for m in modes] == [("paper", "3d")] * 2 + \
        [("informed", "3d")] * 2
    assert [m["good_share"] for m in modes] == pytest.approx([2 / 3, 2 / 3, 1.0, 1.0])
    fig = map_figure(spec, results)
    assert fig is not None
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert titles == ["paper's 15-element rod, mode 1", "paper's 15-element rod, mode 2",
                      "informed rod, mode 1", "informed rod, mode 2"]
