"""The Rayleigh module against hand values and the state-space eigenvalues."""

from __future__ import annotations

import math

import numpy as np
import pytest
import tolerances as tol
from chisel.damping import (
    RayleighCoefficients,
    damped_modes,
    log_decrement_ratio,
    rayleigh_coefficients,
    state_space_eigenvalues,
    xi_from_log_decrement,
)
from chisel.fem1d import chisel_rod, rod_modes
from chisel.studies.paper import PAPER


def test_table2_first_row_by_hand():
    xi, alpha, beta = PAPER["table2"][0]
    c = rayleigh_coefficients(xi, *PAPER["table1_rad_s"][:2])
    assert c.alpha == pytest.approx(alpha, rel=tol.FORMULA_REL)
    assert c.beta == pytest.approx(beta, rel=5e-3)  # the paper prints three digits


def test_equation_5_4_by_hand():
    pm = PAPER["measured"]
    c = rayleigh_coefficients(pm["xi"], pm["omega1"], pm["omega2"])
    assert c.alpha == pytest.approx(pm["alpha"], rel=tol.FORMULA_REL)
    assert c.beta == pytest.approx(pm["beta"], rel=1e-3)  # printed to three digits


def test_damping_ratio_is_exact_at_both_calibration_frequencies():
    c = rayleigh_coefficients(0.03, 1000.0, 7000.0)
    assert c.damping_ratios([1000.0, 7000.0]) == pytest.approx([0.03, 0.03], rel=1e-14)
    assert c.damping_ratios(np.sqrt(7e6)) < 0.03  # the minimum lies between them


def test_damped_frequencies_match_state_space_for_proportional_damping(chisel):
    rod = chisel_rod(chisel)
    M, K = rod.matrices()
    c = RayleighCoefficients(3153.7, 8.86e-7)
    exact = damped_modes(c, rod_modes(rod).omega)
    qr = state_space_eigenvalues(M, K, c.matrix(M, K))
    under = exact.damping_ratios < 1
    assert np.sort(qr[np.abs(qr.imag) > 0].imag) == pytest.approx(
        np.sort(exact.damped_omega[under]), rel=tol.EIG_ROUTES_REL
    )
    w = rod_modes(rod).omega[:4]
    xi = c.damping_ratios(w)
    assert exact.damped_omega[:4] == pytest.approx(w * np.sqrt(1 - xi**2), rel=1e-14)


def test_log_decrement_exact_inversion():
    xi = xi_from_log_decrement(3.2, 3)
    # by hand: δ = ln 3.2 / 3 = 0.3877169; √(4π² + δ²) = √39.6287418 = 6.2951363
    assert xi == pytest.approx(0.3877169 / 6.2951363, rel=1e-6)  # 7 digits carried by hand
    assert xi > math.log(3.2) / (2 * math.pi * 3) * 0.99  # the small-ξ form is 0.2 % above
    assert log_decrement_ratio(xi, 3) == pytest.approx(3.2, rel=1e-13)
    # at large damping the small-ξ form δ/2π is visibly off; the exact one round-trips
    assert xi_from_log_decrement(log_decrement_ratio(0.5, 1), 1) == pytest.approx(0.5, rel=1e-13)


@pytest.mark.parametrize(
    ("args", "message"),
    [((1.2, 1.0, 2.0), "xi must be in"), ((0.1, 1.0, 1.0), "distinct"),
     ((0.1, -1.0, 2.0), "distinct and > 0")],
)
def test_rayleigh_bad_input(args, message):
    with pytest.raises(ValueError, match=message):
        rayleigh_coefficients(*args)


def test_log_decrement_bad_input():
    with pytest.raises(ValueError, match="ratio must be > 1"):
        xi_from_log_decrement(0.9, 3)
