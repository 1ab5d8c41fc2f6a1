"""Automatic model order, masking, joint fit, against the truth of seeded records."""

from __future__ import annotations

import numpy as np
import pytest
from chisel.damping import identify as ident
from chisel.damping.identify import IdentifyOptions, identify
from chisel.damping.joint import identify_joint
from chisel.damping.records import RawRecord, Record, prepare
from chisel.damping.subspace import stabilisation
from chisel.damping.synthetic import RecordSpec, SyntheticMode, generate
from tolerances import CLOSE_PAIR_XI_REL, JOINT_STD_GAIN, SIGMA_BOUND

THREE = (SyntheticMode(frequency_hz=5690.0, xi=0.01, amplitude=1e-4),
         SyntheticMode(frequency_hz=15900.0, xi=0.03, amplitude=5e-5),
         SyntheticMode(frequency_hz=26800.0, xi=0.12, amplitude=4e-5))


def _record(modes, **kw) -> Record:
    rec = generate(RecordSpec(modes=modes, **{"duration": 5e-3, "seed": 1, **kw}))
    return prepare(RawRecord(source="synthetic", samples=rec.strain,
                             sample_rate=rec.spec.sample_rate, start_time=rec.time[0]))


def _within(res, modes, bound=SIGMA_BOUND):
    assert len(res.modes) == len(modes), [m.f_hz for m in res.modes]
    for m, truth in zip(res.modes, modes, strict=True):
        assert abs(m.xi - truth.xi) <= bound * m.xi_std, (m, truth)


def test_default_reports_every_mode_including_a_heavy_one():
    res = identify(_record(THREE, snr_db=50.0))
    _within(res, THREE)  # no --modes: all three, none spurious
    assert res.rayleigh is not None and res.rayleigh.dof == 1
    assert not res.warnings


def test_close_pair_three_percent_apart_is_two_modes():
    pair = (SyntheticMode(frequency_hz=5690.0, xi=0.004, amplitude=1e-4),
            SyntheticMode(frequency_hz=5861.0, xi=0.006, amplitude=6e-5))
    rec = _record(pair, snr_db=60.0, duration=10e-3)
    st = stabilisation(rec.signal[rec.fit_start:], rec.sample_rate, f_min=500.0, f_max=20e3)
    for truth in pair:  # the diagram itself separates them (noise may add weak stable poles)
        assert min(abs(m.damped_hz - truth.damped_frequency_hz) for m in st.modes) < 1.0
    res = identify(rec)
    for m, truth in zip(res.modes, pair, strict=True):
        assert m.xi == pytest.approx(truth.xi, rel=CLOSE_PAIR_XI_REL)
    _within(res, pair)


def test_a_weak_heavily_damped_mode_is_found():
    # mode 3 lives ~9 effective samples: below the long window's noise singular values
    weak = (SyntheticMode(frequency_hz=5690.0, xi=0.06, amplitude=1e-4),
            SyntheticMode(frequency_hz=15900.0, xi=0.06, amplitude=3.5e-5),
            SyntheticMode(frequency_hz=26800.0, xi=0.084, amplitude=1e-5))
    _within(identify(_record(weak, snr_db=40.0, duration=10e-3)), weak)


def test_modes_means_at_most_n():
    rec = _record(THREE, snr_db=50.0)
    assert len(identify(rec, IdentifyOptions(n_modes=1)).modes) == 1
    res = identify(rec, IdentifyOptions(n_modes=5))
    assert len(res.modes) == 3
    assert "mode(s) 4, 5 not found" in res.warnings[0]


def test_clipped_peaks_are_masked_not_cut():
    rec = _record(THREE, snr_db=50.0, full_scale=1.0e-4)
    assert rec.clipped and rec.keep.sum() < len(rec.signal)
    _within(identify(rec), THREE)


def test_flat_tops_refilled_by_the_strong_modes_leave_no_spurious_mode():
    # the spline across this record's flat tops alone gives a 4th, spurious mode
    modes = (SyntheticMode(frequency_hz=5690.0, xi=0.02, amplitude=1e-4),
             SyntheticMode(frequency_hz=15900.0, xi=0.03, amplitude=4e-5),
             SyntheticMode(frequency_hz=26800.0, xi=0.04, amplitude=2e-5))
    rec = _record(modes, snr_db=45.0, duration=20e-3, full_scale=0.7e-4, seed=14)
    assert rec.clipped
    _within(identify(rec), modes)


def test_a_long_record_is_analysed_over_a_window_with_a_warning(monkeypatch):
    monkeypatch.setattr(ident, "MAX_FIT_SAMPLES", 1500)
    rec = _record(THREE[:1], snr_db=60.0, duration=20e-3)
    res = identify(rec)
    assert any("the memory bound" in w for w in res.warnings)
    _within(res, THREE[:1])


def test_joint_fit_shares_f_and_xi_and_narrows_the_error_bars():
    recs = [_record(THREE, snr_db=40.0, seed=s) for s in range(3)]
    results = [identify(r) for r in recs]
    joint = identify_joint(results)
    _within(joint, THREE)
    for i, m in enumerate(joint.modes):
        own = [e.xi_std for e in joint.per_record[i] if e is not None]
        assert m.xi_std * JOINT_STD_GAIN < min(own)
    ray = joint.rayleigh
    assert ray.covariance.shape == (2, 2)
    assert ray.covariance[0, 1] == pytest.approx(ray.covariance[1, 0], rel=1e-12)
    assert np.all(np.linalg.eigvalsh(ray.covariance) > 0)
    assert ray.consistent is False  # xi 0.01, 0.03, 0.12 fit no Rayleigh law at 40 dB
    assert joint.fit.amplitudes.shape == (3, 3)


def test_joint_fit_needs_two_records():
    res = identify(_record(THREE[:1], snr_db=50.0))
    with pytest.raises(ValueError, match="2 records or more"):
        identify_joint([res])


@pytest.mark.parametrize(("kw", "message"), [
    ({"hum_hz": float("nan")}, "hum_hz"), ({"f_min_hz": 9e3, "f_max_hz": 5e3}, "above f_min"),
    ({"n_modes": 0}, "n_modes"), ({"f_min_hz": float("nan")}, "f_min_hz")])
def test_bad_options_are_refused(kw, message):
    with pytest.raises(ValueError, match=message):
        IdentifyOptions(**kw)
