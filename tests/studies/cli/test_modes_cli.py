"""``chisel modes --model 1d``: the paper's rod beside the converged ones, with its error."""

from __future__ import annotations

import json

import numpy as np
import pytest
from chisel.fem1d import chisel_rod, converged_rod, rod_modes
from chisel.geometry import ChiselParams
from chisel.geometry.source import parametric_source
from chisel.studies.cli import main
from chisel.studies.comparison import RodName
from chisel.studies.modes import ModesOptions, rod_modes_result


def _modes(capsys, *argv: str) -> dict:
    assert main(["modes", "--model", "1d", "--json", *argv]) == 0
    return json.loads(capsys.readouterr().out)


def test_default_is_the_paper_rod_beside_the_converged_rod(capsys):
    data = _modes(capsys)
    p = ChiselParams()
    paper = rod_modes(chisel_rod(p), 4).frequencies_hz
    fine = rod_modes(converged_rod(p), 4).frequencies_hz
    assert data["rods"]["paper"]["frequencies_hz"] == pytest.approx(paper, rel=1e-12)
    assert data["rods"]["nominal"]["frequencies_hz"] == pytest.approx(fine, rel=1e-12)
    assert data["discretisation_rel"] == pytest.approx(paper / fine - 1, rel=1e-9)
    assert data["elements"] == [4, 4, 4, 3] and data["rods"]["paper"]["elements"] == 15
    sliced = np.array(data["rods"]["sliced"]["frequencies_hz"])
    assert np.all(np.abs(sliced / fine - 1) > 1e-3)  # the drawing's real areas, not nominal


def test_coarse_rod_is_an_upper_bound_and_refining_it_lowers_the_error(capsys):
    coarse = _modes(capsys)["discretisation_rel"]
    finer = _modes(capsys, "--elements", "8", "8", "8", "6")["discretisation_rel"]
    for c, f in zip(coarse, finer, strict=True):
        # consistent-mass linear elements: Rayleigh-Ritz upper bounds, error ~ h^2
        assert c > f > 0
        assert c / f == pytest.approx(4, rel=0.2)


def test_a_longer_chisel_gets_a_warning_and_a_larger_error(capsys):
    default = _modes(capsys)["discretisation_rel"][3]
    assert main(["modes", "--model", "1d", "--json", "--set", "ram_length_mm=300"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["discretisation_rel"][3] > default
    assert "off the converged rod on mode 4" in err


def test_converged_rods_follow_the_element_length(drawing_source):
    half = rod_modes_result(drawing_source, ModesOptions(model="1d", element_length_mm=0.5))
    full = rod_modes_result(drawing_source, ModesOptions(model="1d"))
    for rod in (RodName.NOMINAL, RodName.SLICED):
        h, f = half.rods[rod], full.rods[rod]
        assert h.elements > 1.9 * f.elements
        # upper bounds that fall with h: the finer rod is lower in every mode
        assert np.all(h.frequencies_hz < f.frequencies_hz)
        # both converged: linear elements err by ~(kh)^2/24, 8e-5 on mode 4 at 1 mm
        np.testing.assert_allclose(h.frequencies_hz, f.frequencies_hz, rtol=1e-4)
    assert parametric_source(ChiselParams()).kind == "drawing"


@pytest.mark.parametrize("argv", [["--elements", "4", "4", "0", "3"],
                                  ["--element-length-mm", "0"], ["--n-axial", "0"],
                                  ["--n-axial", "99"]])
def test_bad_1d_options_exit_2(capsys, argv):
    assert main(["modes", "--model", "1d", *argv]) == 2
    assert "error" in capsys.readouterr().err
