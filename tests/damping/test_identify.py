"""Damping identification against known truth: synthetic records, fem1d, hand formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest
from chisel.damping import RayleighCoefficients, rayleigh_coefficients, timefit
from chisel.damping.decay import decay_estimates, hilbert_envelope, log_decrement, ratio_decrement
from chisel.damping.identify import IdentifyOptions, ModeEstimate, fit_rayleigh, identify, summarize
from chisel.damping.rayleighfit import CONSISTENT_P, xi_sigma
from chisel.damping.records import RawRecord, Record, prepare
from chisel.damping.spectrum import detect_peaks
from chisel.damping.synthetic import RecordSpec, SyntheticMode, generate, modal_signal
from chisel.fem1d import chisel_rod, gauge_strain_response
from chisel.fem1d.modal import rod_modes
from chisel.studies.overlay import overlay, paper_replica_spec
from scipy.stats import chi2 as chi2_dist
from tolerances import (
    BANDPASS_XI_REL,
    CALIBRATION_MIN_FRACTION,
    IDENT_EXACT_REL,
    NOISE_COLOUR_ABS,
    OVERLAY_R2_MIN,
    PEAK_BIN_ABS,
    RATIO_DECREMENT_REL,
    SIGMA_BOUND,
)

FS = 250e3


def _prepared(spec: RecordSpec) -> tuple[Record, object]:
    rec = generate(spec)
    raw = RawRecord(source="synthetic", samples=rec.strain, sample_rate=spec.sample_rate,
                    start_time=rec.time[0])
    return prepare(raw), rec


def test_peak_interpolation_on_off_bin_sinusoid():
    t = np.arange(5000) / FS
    for f in (5000.0, 5012.3, 5031.0):  # on a bin, off a bin, near a bin's edge
        (p,) = detect_peaks(np.sin(2 * np.pi * f * t), FS, f_min=500.0)
        assert abs(p.frequency_hz - f) / p.resolution_hz < PEAK_BIN_ABS


@pytest.mark.slow
def test_fit_is_exact_on_a_noiseless_record():
    modes = (SyntheticMode(frequency_hz=5690.0, xi=0.03, amplitude=1e-4, phase=0.3),
             SyntheticMode(frequency_hz=15900.0, xi=0.05, amplitude=-5e-5))
    spec = RecordSpec(modes=modes, snr_db=None, bits=None, pretrigger=0.0, duration=5e-3,
                      full_scale=1.0)
    record, _ = _prepared(spec)
    res = identify(record, IdentifyOptions(hum_hz=None))
    for m, truth in zip(res.modes, modes, strict=True):
        assert m.fn_hz == pytest.approx(truth.frequency_hz, rel=IDENT_EXACT_REL)
        assert m.f_hz == pytest.approx(truth.damped_frequency_hz, rel=IDENT_EXACT_REL)
        assert m.xi == pytest.approx(truth.xi, rel=IDENT_EXACT_REL)


def test_ratio_decrement_is_eq_5_3_exactly_on_one_mode():
    t = np.arange(5000) / FS
    y = modal_signal((SyntheticMode(frequency_hz=5690.0, xi=0.0616, amplitude=1.0),), t)
    for i, k in ((1, 3), (2, 1), (3, 4)):
        assert ratio_decrement(y, i=i, k=k) == pytest.approx(0.0616, rel=RATIO_DECREMENT_REL)


@pytest.mark.parametrize("xi", [0.02, 0.06])
def test_band_pass_estimators_on_one_mode(xi):
    t = np.arange(5000) / FS
    f = 5690.0
    y = modal_signal((SyntheticMode(frequency_hz=f, xi=xi, amplitude=1.0),), t)
    fd = f * math.sqrt(1 - xi**2)
    for est in (log_decrement, hilbert_envelope):
        got = est(y, FS, fd, noise=0.0, others=[], xi_guess=xi)
        assert got.xi == pytest.approx(xi, rel=BANDPASS_XI_REL), est.__name__


def test_decay_estimates_are_both_estimators_on_one_band_pass():
    t = np.arange(5000) / FS
    y = modal_signal((SyntheticMode(frequency_hz=5690.0, xi=0.02, amplitude=1.0),
                      SyntheticMode(frequency_hz=15900.0, xi=0.03, amplitude=0.5)), t)
    args = dict(noise=1e-6, others=[15900.0], xi_guess=0.02)
    both = decay_estimates(y, FS, 5690.0, **args)
    assert both == {"hilbert": hilbert_envelope(y, FS, 5690.0, **args),
                    "logdec": log_decrement(y, FS, 5690.0, **args)}
    assert decay_estimates(y[:20], FS, 5690.0, **args) == {"hilbert": None, "logdec": None}


@pytest.mark.slow
def test_xi_std_is_calibrated_over_seeds():
    hits = []
    for seed in range(20):
        record, rec = _prepared(paper_replica_spec(snr_db=40.0, seed=seed, duration=5e-3))
        res = identify(record, IdentifyOptions(n_modes=1))
        truth = rec.spec.modes[0].xi
        hits.append(abs(res.modes[0].xi - truth) <= 2 * res.modes[0].xi_std)
    assert np.mean(hits) >= CALIBRATION_MIN_FRACTION, f"{np.mean(hits):.2f} within 2 sigma"


def test_noise_colour_from_the_residual_matches_an_ma1_spectrum():
    fs, n, f0 = 250e3, 20000, 5690.0
    w = np.random.default_rng(3).standard_normal(n + 1)
    noise = 1e-6 * (w[1:] + 0.5 * w[:-1])  # MA(1): rho_1 = 0.5 / 1.25 = 0.4
    sigma, omega = 0.01 * 2 * math.pi * f0, 2 * math.pi * f0
    t = np.arange(n) / fs
    seg = timefit.segment(1e-4 * np.exp(-sigma * t) * np.sin(omega * t) + noise, fs, hum_hz=50.0)
    f = np.array([f0, 60e3, 110e3])
    ratio = timefit._colour([seg], np.array([sigma, omega]), f) ** 2
    np.testing.assert_allclose(ratio, 1 + 0.8 * np.cos(2 * math.pi * f / fs), atol=NOISE_COLOUR_ABS)


def test_paper_replica_fit_beats_raw_a1_a7():
    record, rec = _prepared(paper_replica_spec(snr_db=40.0, seed=7))
    res = identify(record)
    truth = rec.spec.modes[0].xi
    fit_err = abs(res.modes[0].xi - truth)
    paper_err = abs(ratio_decrement(record.signal) - truth)
    assert fit_err <= SIGMA_BOUND * res.modes[0].xi_std
    assert paper_err > 3 * fit_err, f"paper a1/a7 error {paper_err:.2e}, fit {fit_err:.2e}"
    assert all(m.xi_sys == 0.0 for m in res.modes)  # complete model: a later start moves xi by
    # its noise only (damping/systematic.py)
    # eq. 1.2 the paper's way: xi_1 and the damped omega_1*, omega_2*
    w1, w2 = (2 * math.pi * m.f_hz for m in res.modes)
    expected = rayleigh_coefficients(res.modes[0].xi, w1, w2)
    assert res.rayleigh.paper.alpha == pytest.approx(expected.alpha, rel=1e-12)
    assert res.rayleigh.paper.beta == pytest.approx(expected.beta, rel=1e-12)


def _estimates(coeffs: RayleighCoefficients, fn_hz, xi_offsets=(0.0, 0.0, 0.0), std=1e-4):
    out = []
    for f, dx in zip(fn_hz, xi_offsets, strict=True):
        xi = float(coeffs.damping_ratios(2 * math.pi * f)) + dx
        out.append(ModeEstimate(f * math.sqrt(1 - xi**2), math.nan, f, xi, std, "fit"))
    return tuple(out)


def test_rayleigh_least_squares_recovers_and_tests_consistency():
    coeffs = RayleighCoefficients(3153.7, 8.86e-7)
    fn = (5690.0, 15900.0, 26800.0)
    fit = fit_rayleigh(_estimates(coeffs, fn))
    assert fit.coefficients.alpha == pytest.approx(coeffs.alpha, rel=1e-9)
    assert fit.coefficients.beta == pytest.approx(coeffs.beta, rel=1e-9)
    assert fit.consistent is True
    off = fit_rayleigh(_estimates(coeffs, fn, xi_offsets=(0.0, 0.0, 0.01)))
    assert off.consistent is False  # a 0.01 offset at xi_std 1e-4 is 100 sigma
    assert fit_rayleigh(_estimates(coeffs, fn[:2], (0.0, 0.0))).consistent is None


def test_the_rayleigh_verdict_says_what_was_tested():
    coeffs = RayleighCoefficients(3153.7, 8.86e-7)
    fn = (5690.0, 15900.0, 26800.0)
    test = fit_rayleigh(_estimates(coeffs, fn, xi_offsets=(0.0, 0.0, 0.01))).test
    assert test.dof == 1 and test.threshold == CONSISTENT_P
    assert test.statistic > chi2_dist.isf(CONSISTENT_P, 1) and test.p_value < CONSISTENT_P
    assert test.reason is None
    assert "chi2 = " in test.sentence and "on 1 dof" in test.sentence
    assert "not explained by any one Rayleigh law" in test.sentence
    two = fit_rayleigh(_estimates(coeffs, fn[:2], (0.0, 0.0))).test
    assert two.consistent is None and math.isnan(two.statistic)
    assert "two modes" in two.reason and "nothing to test" in two.sentence
    blind = fit_rayleigh(_estimates(coeffs, fn, std=math.nan)).test
    assert blind.consistent is None and "no xi standard error" in blind.reason


def _rayleigh_modes(coeffs, fn_hz, amplitudes):
    return tuple(SyntheticMode(frequency_hz=f, xi=float(coeffs.damping_ratios(2 * math.pi * f)),
                               amplitude=a) for f, a in zip(fn_hz, amplitudes, strict=True))


def _noise_free(modes) -> Record:
    spec = RecordSpec(modes=modes, snr_db=None, bits=None, pretrigger=0.0, duration=5e-3,
                      full_scale=1.0)
    return _prepared(spec)[0]


def test_noise_free_exact_rayleigh_sinusoids_are_consistent():
    # xi_std is the round-off's here (~1e-16 of xi); sigma_i are floored at the fit's resolution
    coeffs = RayleighCoefficients(3153.7, 8.86e-7)
    modes = _rayleigh_modes(coeffs, (5620.0, 17100.0, 26650.0, 39430.0), (1e-4, 5e-5, 3e-5, 2e-5))
    res = identify(_noise_free(modes), IdentifyOptions(hum_hz=None))
    assert len(res.modes) == 4 and res.rayleigh.consistent is True, res.rayleigh.test.sentence


def test_noise_free_xi_off_any_rayleigh_law_are_inconsistent():
    xi = (0.01, 0.03, 0.12, 0.02)  # no alpha/(2 omega) + beta omega/2 passes through these
    modes = tuple(SyntheticMode(frequency_hz=f, xi=x, amplitude=a) for f, x, a in
                  zip((5620.0, 17100.0, 26650.0, 39430.0), xi, (1e-4, 5e-5, 3e-5, 2e-5),
                      strict=True))
    res = identify(_noise_free(modes), IdentifyOptions(hum_hz=None))
    assert len(res.modes) == 4
    assert res.rayleigh.consistent is False and res.rayleigh.test.p_value < CONSISTENT_P


def test_noise_free_fem_record_with_an_exact_rayleigh_law_is_consistent(chisel):
    """`chisel simulate --alpha --beta` then `chisel identify`: every mode of the rod follows
    the law exactly, but the fit's window starts inside the rod's unresolved high modes (xi
    0.3-1.5 above 100 kHz, dying within ~20 us), which bias the heavy modes' xi far beyond their
    noise-free xi_std. The later-start refit (damping/systematic.py) measures that bias."""
    rod = chisel_rod(chisel)
    coeffs = RayleighCoefficients(3153.7, 8.86e-7)
    sim = gauge_strain_response(rod, coeffs, duration=2e-3, sample_rate=1e6, impulse=-0.02)
    res = identify(prepare(RawRecord(source="fem1d", samples=sim.strain, sample_rate=1e6)))
    assert len(res.modes) >= 4 and res.rayleigh.test.dof >= 2
    assert res.rayleigh.consistent is True, res.rayleigh.test.sentence
    fe_hz = rod_modes(rod).omega / (2 * math.pi)
    sigma, _ = xi_sigma(res.modes)
    errors = []
    for m, s in zip(res.modes, sigma, strict=True):
        truth = float(coeffs.damping_ratios(2 * math.pi * fe_hz[np.argmin(abs(fe_hz - m.fn_hz))]))
        errors.append(abs(m.xi - truth))
        assert errors[-1] <= SIGMA_BOUND * s, (m, truth)  # sigma_i covers the actual error
    assert max(e / m.xi_std for e, m in zip(errors, res.modes, strict=True)) > SIGMA_BOUND


def test_hum_offset_and_close_modes():
    modes = (SyntheticMode(frequency_hz=5690.0, xi=0.01, amplitude=1e-4),
             SyntheticMode(frequency_hz=5900.0, xi=0.01, amplitude=7e-5))
    spec = RecordSpec(modes=modes, snr_db=60.0, duration=10e-3, hum_amplitude=3e-5,
                      dc_offset=2e-5, seed=3)
    record, _ = _prepared(spec)
    res = identify(record)
    for m, truth in zip(res.modes, modes, strict=True):
        assert abs(m.xi - truth.xi) <= SIGMA_BOUND * m.xi_std
        assert abs(m.f_hz - truth.damped_frequency_hz) <= SIGMA_BOUND * m.f_std_hz


def test_too_low_sample_rate_and_too_short_record():
    modes = (SyntheticMode(frequency_hz=5690.0, xi=0.02, amplitude=1e-4),
             SyntheticMode(frequency_hz=15900.0, xi=0.02, amplitude=5e-5))
    low, _ = _prepared(RecordSpec(modes=modes, sample_rate=25e3, duration=20e-3, seed=1))
    with pytest.raises(ValueError, match=r"synthetic: modes up to 17000 Hz .*Nyquist 12500"):
        identify(low, IdentifyOptions(f_max_hz=17e3))
    res = identify(low, IdentifyOptions(n_modes=3))  # mode 2 is aliased to 9.1 kHz
    assert len(res.modes) == 2  # --modes N is at most N: fewer found is a warning
    assert any("mode(s) 3 not found" in w for w in res.warnings)
    short, _ = _prepared(RecordSpec(modes=modes[:1], duration=0.3e-3, seed=1))  # 1.7 periods
    with pytest.raises(ValueError, match="periods of its lowest mode"):
        identify(short, IdentifyOptions(n_modes=1))


def test_summary_over_records():
    results = [identify(_prepared(paper_replica_spec(snr_db=50.0, seed=s, duration=5e-3))[0])
               for s in range(3)]
    summary = summarize(results)
    xi = [r.modes[0].xi for r in results]
    assert summary["modes"][0]["xi"]["mean"] == pytest.approx(np.mean(xi), rel=1e-12)
    assert summary["modes"][0]["xi"]["std"] == pytest.approx(np.std(xi, ddof=1), rel=1e-12)
    assert summary["rayleigh"]["alpha"]["n"] == 3


def test_overlay_recovers_impulse_and_shift_of_a_fem1d_record(chisel):
    rod = chisel_rod(chisel)
    coeffs = RayleighCoefficients(3153.7, 8.86e-7)
    sim = gauge_strain_response(rod, coeffs, duration=3e-3, sample_rate=FS, impulse=-0.02)
    lag = 10  # the record starts 10 samples after the impact
    record = Record(source="fem1d", signal=sim.strain[lag:], sample_rate=FS, trigger_time=0.0,
                    pretrigger_samples=0, dc_offset=0.0, noise_rms=0.0, clipped_samples=0,
                    analysis_start=0)
    ov = overlay(record, coeffs, chisel)
    assert ov.r2 > OVERLAY_R2_MIN
    assert ov.impulse == pytest.approx(-0.02, rel=1e-4)
    assert ov.shift == pytest.approx(lag / FS, abs=0.01 / FS)
