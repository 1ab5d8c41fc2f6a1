"""Reading, validating and preparing strain records (CSV, TDMS)."""

from __future__ import annotations

import numpy as np
import pytest
from chisel.damping.readers import read_csv
from chisel.damping.records import RawRecord, load_record, prepare, read_record
from chisel.damping.synthetic import RecordSpec, SyntheticMode, generate, write_csv, write_tdms

MODES = (SyntheticMode(frequency_hz=5690.0, xi=0.02, amplitude=1e-4),)


def _record(**kw):
    return generate(RecordSpec(modes=MODES, duration=5e-3, **kw))


def test_csv_round_trip_trigger_dc_and_noise(tmp_path):
    spec_dc = 3e-5
    rec = _record(dc_offset=spec_dc, snr_db=40.0, seed=1)
    path = write_csv(tmp_path / "r.csv", rec)
    r = load_record(path)
    assert r.sample_rate == pytest.approx(250e3, rel=1e-9)
    n_pre = round(rec.spec.pretrigger * rec.spec.sample_rate)
    # the first sample over 5 sigma: within 1/12 period (~4 samples) of the impact at 40 dB
    assert n_pre <= r.pretrigger_samples <= n_pre + 4
    # DC: the mean of 500 noise samples, sigma/sqrt(500) = 4.5e-8 strain
    assert r.dc_offset == pytest.approx(spec_dc, abs=5 * rec.spec.noise_std / np.sqrt(n_pre))
    # noise: std of 500 samples has a relative spread of 1/sqrt(2*500) = 3 %
    assert r.noise_rms == pytest.approx(rec.spec.noise_std, rel=0.15)
    assert not r.clipped


def test_tdms_round_trip_and_channel_choice(tmp_path):
    rec = _record(seed=2)
    path = write_tdms(tmp_path / "r.tdms", rec, group="G", channel="C")
    raw = read_record(path, group="G", channel="C")
    assert raw.sample_rate == pytest.approx(250e3, rel=1e-12)
    np.testing.assert_array_equal(raw.samples, rec.strain)
    assert raw.start_time == pytest.approx(rec.time[0])
    with pytest.raises(ValueError, match=r"r\.tdms.*no channel 'X'; available: G/C"):
        read_record(path, group="G", channel="X")


def test_strain_only_csv_needs_sample_rate_and_units(tmp_path):
    rec = _record(seed=3)
    path = tmp_path / "one.csv"
    np.savetxt(path, rec.strain)
    with pytest.raises(ValueError, match=r"one\.csv: one column .*--fs"):
        read_csv(path)
    with pytest.raises(ValueError, match=r"one\.csv: no header, so the strain column has no "
                                         r"unit.*--units"):
        read_csv(path, sample_rate=250e3)
    raw = read_csv(path, sample_rate=250e3, units="m/m")
    np.testing.assert_array_equal(raw.samples, rec.strain)


def test_clipped_record_is_flagged_and_clipped_peaks_excluded(tmp_path):
    rec = _record(full_scale=6e-5, seed=4)
    assert rec.clipped
    r = load_record(write_csv(tmp_path / "c.csv", rec))
    assert r.clipped
    clipped = np.flatnonzero(np.abs(r.signal + r.dc_offset) >= 6e-5 * (1 - 2**-15) - 1e-12)
    assert r.analysis_start > clipped.max()


def test_a_peak_touching_a_rail_once_is_masked_too():
    y = 1e-5 * np.sin(2 * np.pi * np.arange(2000) / 40.0) * np.exp(-np.arange(2000) / 800.0)
    rail = 0.8 * y.max()
    y = np.minimum(y, rail)  # the first peaks sit on the rail for several samples
    touch = 1500 + int(np.argmax(y[1500:]))
    y[touch] = rail  # a later peak reaches it for one sample only
    r = prepare(RawRecord(source="touch", samples=y, sample_rate=250e3))
    assert r.clip_mask[touch - r.pretrigger_samples]
    assert r.clipped_samples == int(np.sum(y[r.pretrigger_samples:] == rail))


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def _rows(t, y):
    body = "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, y, strict=True))
    return "time_s,strain [m/m]\n" + body


T = np.arange(200) / 1e5
Y = np.sin(2 * np.pi * 5e3 * T)


@pytest.mark.parametrize(("name", "text", "message"), [
    ("empty.csv", "", "empty file"),
    ("header.csv", "time_s,strain [m/m]\n", "a header but no data rows"),
    ("nan.csv", _rows(T, np.where(np.arange(200) == 7, np.nan, Y)), "NaN/inf strain"),
    ("back.csv", _rows(np.where(np.arange(200) == 50, 0.0, T), Y), "not increasing at row 50"),
    ("gap.csv", _rows(np.delete(np.arange(201) / 1e5, 100), Y), "irregular"),
    ("short.csv", _rows(T[:20], Y[:20]), "20 samples; at least 64"),
    ("text.csv", "t,e\n0,1\n1,abc\n", "data row 2 is not numeric"),
    ("flat.csv", _rows(T, np.zeros(200)), "constant"),
])
def test_bad_csv_names_file_and_problem(tmp_path, name, text, message):
    path = _write(tmp_path, name, text)
    with pytest.raises(ValueError, match=message) as err:
        read_csv(path)
    assert name in str(err.value)


def test_fs_disagreeing_with_time_column(tmp_path):
    path = _write(tmp_path, "fs.csv", _rows(T, Y))
    with pytest.raises(ValueError, match=r"fs\.csv: --fs 200000.0 Hz disagrees"):
        read_csv(path, sample_rate=2e5)
