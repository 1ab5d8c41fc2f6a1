"""The paper reproduced: every key of `chisel paper --json` and its acceptance bounds."""

from __future__ import annotations

import json
import math

import pytest
import tolerances as tol
from chisel.studies.cli import main
from chisel.studies.paper import PAPER, reproduce_paper


def test_paper_json_holds_every_key(tmp_path, capsys):
    assert main(["paper", "--json", "--out", str(tmp_path)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"table1", "table2", "table4", "logdec", "measured"} <= set(data)
    assert [set(r) >= {"mode", "f_hz", "omega_rad_s"} for r in data["table1"]] == [True] * 4
    assert [set(r) >= {"xi", "alpha", "beta"} for r in data["table2"]] == [True] * 3
    assert set(data["logdec"]) >= {"ratio", "k", "xi"}
    assert set(data["measured"]) >= {"xi", "omega1", "omega2", "alpha", "beta"}
    assert (tmp_path / "fig6.png").stat().st_size > 10_000
    for row in data["table1"]:
        assert row["f_hz"] == pytest.approx(row["paper_f_hz"], rel=tol.TABLE1_REL)
        assert row["omega_rad_s"] == pytest.approx(2 * math.pi * row["f_hz"], rel=1e-15)


def test_table2_and_eq54_within_a_tenth_of_a_percent():
    r = reproduce_paper()
    for (xi, alpha, beta), c in zip(PAPER["table2"], r.table2, strict=True):
        assert c.alpha == pytest.approx(alpha, rel=1e-3), xi
        assert float(f"{c.beta:.3g}") == beta  # the paper's beta has three digits
    assert r.measured.alpha == pytest.approx(PAPER["measured"]["alpha"], rel=1e-3)
    assert r.measured.beta == pytest.approx(PAPER["measured"]["beta"], rel=1e-3)
    assert r.logdec_xi == pytest.approx(0.0616, abs=5e-5)


def test_table4_is_our_model_with_eq54_and_the_paper_is_flagged():
    r = reproduce_paper()
    xi = r.measured.damping_ratios(2 * math.pi * r.frequencies_hz)
    assert r.damped_hz == pytest.approx(r.frequencies_hz * (1 - xi**2) ** 0.5, rel=1e-12)
    # the paper's Table 4 implies far more damping than eq. 5.4 gives (its own inconsistency)
    assert all(r.paper_table4_implied_xi > r.damped_ratios + 0.02)
    assert "Table 4 does not follow" in r.to_dict()["discrepancies"][0]
