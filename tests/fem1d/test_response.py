"""Free damped response: modal superposition against a time integrator, and its decay."""

from __future__ import annotations

import numpy as np
import pytest
import tolerances as tol
from chisel.damping import RayleighCoefficients, rayleigh_coefficients, xi_from_log_decrement
from chisel.fem1d import chisel_rod, gauge_strain_response, modal_displacements, rod_modes
from scipy.integrate import solve_ivp
from scipy.signal import find_peaks


def test_modal_superposition_equals_solve_ivp(chisel):
    rod = chisel_rod(chisel)
    c = RayleighCoefficients(3153.7, 8.86e-7)
    M, K = rod.matrices()
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros_like(M), np.eye(len(M))], [-Minv @ K, -Minv @ c.matrix(M, K)]])
    v0 = Minv @ np.eye(len(M))[0] * 1e-2  # impulse J = 1e-2 N s on node 1
    t = np.linspace(0, 4e-4, 401)
    ivp = solve_ivp(lambda _, y: A @ y, (0, t[-1]), np.r_[np.zeros(len(M)), v0],
                    t_eval=t, method="DOP853", rtol=1e-10, atol=1e-16)
    exact = modal_displacements(rod, c, t, impulse=1e-2)
    peak = np.abs(exact).max()
    assert np.abs(ivp.y[: len(M)] - exact).max() < tol.IVP_REL_PEAK * peak


def test_strain_decay_matches_first_mode_damping(chisel):
    rod = chisel_rod(chisel)
    w1 = rod_modes(rod, 1).omega[0]
    c = RayleighCoefficients(0.0, 2 * 0.01 / w1)  # ξ1 = 0.01; ξ2 ≈ 0.03 decays 3x faster
    r = gauge_strain_response(rod, c, duration=12e-3, sample_rate=2e6)
    late = r.time > 5e-3  # higher modes have decayed by > 1e-6 relative to mode 1
    peaks, _ = find_peaks(r.strain[late])
    amp = r.strain[late][peaks]
    k = len(amp) - 1
    xi = xi_from_log_decrement(amp[0] / amp[-1], k)
    assert xi == pytest.approx(0.01, rel=1e-2)  # sampled peaks: 2 MHz, < 0.1 % amplitude error


def test_impact_compresses_the_gauge_first(chisel):
    r = gauge_strain_response(chisel_rod(chisel), rayleigh_coefficients(0.01, 3.5e4, 1.07e5),
                              duration=1e-4)
    # the arriving wave front, not the small dispersive precursor a coarse consistent-mass
    # mesh sends ahead of it: the first sample above 30 % of the peak
    first = r.strain[np.argmax(np.abs(r.strain) > 0.3 * np.abs(r.strain).max())]
    assert first < 0


def test_response_bad_input(chisel):
    with pytest.raises(ValueError, match="duration and sample_rate must be > 0"):
        gauge_strain_response(chisel_rod(chisel), RayleighCoefficients(1.0, 0.0), duration=0)
