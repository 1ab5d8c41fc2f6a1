"""Files as labs write them: CSV units, delimiters, columns; TDMS channel choice."""

from __future__ import annotations

import numpy as np
import pytest
from chisel.damping.readers import read_csv
from chisel.damping.records import read_record
from tolerances import UNIT_REL

T = (np.arange(200) / 1e5).tolist()  #: 100 kS/s
YA = 1e-4 * np.sin(2 * np.pi * 5e3 * np.array(T))  #: strain [-]
Y = YA.tolist()
P = {"wf_increment": 1e-5}


def _pairs():
    return zip(T, Y, strict=True)


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_semicolon_decimal_comma_and_units_from_the_header(tmp_path):
    body = "".join(f"{a * 1e3:.5f};{b * 1e6:.6f}\n".replace(".", ",") for a, b in _pairs())
    raw = read_csv(_write(tmp_path, "eu.csv", "Zeit [ms];Dehnung [µε]\n" + body))
    assert raw.sample_rate == pytest.approx(1e5, rel=1e-6)
    np.testing.assert_allclose(raw.samples, np.round(YA * 1e6, 6) * 1e-6, rtol=UNIT_REL)


@pytest.mark.parametrize(("head", "scale"), [
    ("t_s,eps [strain]", 1.0), ("time (s),eps [m/m]", 1.0), ("time [s],e [um/m]", 1e-6),
    ("t_ms,e (mm/m)", 1e-3), ("time [s],strain_ue", 1e-6), ("time [µs],µε", 1e-6),
    ("time [s],e [\u03bcm/m]", 1e-6), ("time [s],e [\u03bc\u03b5]", 1e-6),
    ("time [s],e [\u00b5m / m]", 1e-6), ("time [s],e [microstrain]", 1e-6)])
def test_units_are_converted(tmp_path, head, scale):
    tfac = {"t_ms": 1e3, "time [µs]": 1e6}.get(head.split(",")[0], 1.0)
    body = "".join(f"{a * tfac!r},{b / scale!r}\n" for a, b in _pairs())
    raw = read_csv(_write(tmp_path, "u.csv", head + "\n" + body))
    assert raw.sample_rate == pytest.approx(1e5, rel=1e-9)
    np.testing.assert_allclose(raw.samples, Y, rtol=UNIT_REL)


@pytest.mark.parametrize(("head", "where"), [("time,strain", "column 2 'strain' has no strain"),
                                             ("t_s,Strain", "column 2 'Strain' has no strain"),
                                             ("", "no header")])
def test_a_strain_without_a_unit_is_refused_unless_units_gives_it(tmp_path, head, where):
    body = "".join(f"{a!r},{b * 1e6!r}\n" for a, b in _pairs())  # µm/m, as labs write it
    path = _write(tmp_path, "nounit.csv", (head + "\n" if head else "") + body)
    with pytest.raises(ValueError, match=rf"nounit\.csv: {where}.*--units") as err:
        read_csv(path)
    assert "\n" not in str(err.value)
    np.testing.assert_allclose(read_csv(path, units="um/m").samples, Y, rtol=UNIT_REL)
    np.testing.assert_allclose(read_csv(path, units="µε").samples, Y, rtol=UNIT_REL)


def test_units_that_contradict_the_header_are_refused(tmp_path):
    body = "".join(f"{a!r},{b * 1e3!r}\n" for a, b in _pairs())
    path = _write(tmp_path, "mm.csv", "time [s],strain [mm/m]\n" + body)
    np.testing.assert_allclose(read_csv(path, units="mm/m").samples, Y, rtol=UNIT_REL)
    with pytest.raises(ValueError, match=r"mm\.csv: --units um/m disagrees with the unit 'mm/m'"):
        read_csv(path, units="um/m")
    volts = _write(tmp_path, "v.csv", "time [s],bridge [V]\n" + body)  # already scaled to mm/m
    raw = read_csv(volts, units="mm/m")
    np.testing.assert_allclose(raw.samples, Y, rtol=UNIT_REL)
    assert "column 'bridge [V]': unit 'V' is no strain unit; --units mm/m used" in raw.notes
    with pytest.raises(ValueError, match=r"mm\.csv: units \(--units\) must be a strain unit: "
                                         r"m/m .*um/m.*; got 'volt'"):
        read_csv(path, units="volt")


def test_more_than_two_columns_need_an_explicit_choice(tmp_path):
    body = "".join(f"{i},{a!r},{b!r},{3 * b!r}\n" for i, (a, b) in enumerate(_pairs()))
    path = _write(tmp_path, "wide.csv", "index,time [s],gauge1 [m/m],gauge2 [m/m]\n" + body)
    with pytest.raises(ValueError, match=r"wide\.csv: 4 columns .*--time-column"):
        read_csv(path)
    raw = read_csv(path, time_column="time", strain_column="gauge2")
    np.testing.assert_allclose(raw.samples, 3 * YA, rtol=UNIT_REL)
    assert read_csv(path, time_column=2, strain_column=3).sample_rate == pytest.approx(1e5)
    assert read_csv(path, time_column="Time [s]", strain_column="gauge1 [m/m]").samples[5] == Y[5]
    with pytest.raises(ValueError, match=r"no column 'gauge9'"):
        read_csv(path, time_column="time", strain_column="gauge9")


def test_an_index_column_is_never_taken_as_time(tmp_path):
    body = "".join(f"{i},{b!r}\n" for i, b in enumerate(Y))
    path = _write(tmp_path, "idx.csv", "n,strain [m/m]\n" + body)
    with pytest.raises(ValueError, match=r"idx\.csv: the first column is a sample index"):
        read_csv(path)
    assert read_csv(path, sample_rate=1e5).samples.size == len(Y)
    bare = _write(tmp_path, "bare.csv", body)  # no header: integer steps of 1 are an index
    with pytest.raises(ValueError, match="sample index"):
        read_csv(bare)


def test_unknown_strain_unit_is_refused_listing_the_known_ones_in_ascii(tmp_path):
    body = "".join(f"{a!r},{b!r}\n" for a, b in _pairs())
    with pytest.raises(ValueError, match=r"u\.csv: unknown strain unit 'V'") as err:
        read_csv(_write(tmp_path, "u.csv", "time [s],bridge [V]\n" + body))
    assert all(u in str(err.value) for u in ("m/m", "mm/m", "um/m", "ue", "U+03BC"))


def _tdms(path, channels):
    from nptdms import ChannelObject, TdmsWriter

    with TdmsWriter(str(path)) as w:
        w.write_segment([ChannelObject("G", name, data, properties=props)
                         for name, data, props in channels])
    return path


def test_tdms_picks_the_one_strain_channel_and_says_so(tmp_path):
    path = _tdms(tmp_path / "two.tdms", [("Voltage", YA * 2600, {**P, "unit_string": "V"}),
                                          ("ch1", YA * 1e6, {**P, "unit_string": "µm/m"})])
    raw = read_record(path)
    assert raw.source.endswith("[G/ch1]")
    assert "chosen: the only one that says strain" in raw.notes[0]
    np.testing.assert_allclose(raw.samples, Y, rtol=UNIT_REL)


@pytest.mark.parametrize(("channels", "message"), [
    ([("Strain", YA, {"wf_increment": 0.0})], "wf_increment is 0.0"),
    ([("Strain", np.array(["a"] * 100), P)], "not numbers"),
    ([("A", YA, P), ("B", YA, P)], "0 of them say"),
])
def test_bad_tdms_is_refused_naming_the_file(tmp_path, channels, message):
    path = _tdms(tmp_path / "bad.tdms", channels)
    with pytest.raises(ValueError, match=message) as err:
        read_record(path)
    assert "bad.tdms" in str(err.value)


def test_a_directory_is_refused(tmp_path):
    with pytest.raises(ValueError, match="is a directory"):
        read_record(tmp_path)


#: what NI/LabVIEW-style DAQ software writes before the table
PREAMBLE = "Date: 2026-03-01\nChannel: Gauge 1\n\nOperator: M. Müller\n\n"


def _lab_file(tmp_path, name, head, *, preamble=PREAMBLE, encoding="utf-8", delim=","):
    body = "".join(f"{a!r}{delim}{b * 1e6!r}\n" for a, b in _pairs())  # strain in µm/m
    path = tmp_path / name
    path.write_bytes((preamble + head + "\n" + body).encode(encoding))
    return path


def test_windows_cp1252_file_with_a_preamble(tmp_path):
    path = _lab_file(tmp_path, "win.csv", "Time [s];Strain [µm/m]", encoding="cp1252",
                     delim=";")
    assert b"\xb5" in path.read_bytes()  # µ as Windows writes it: one byte, invalid UTF-8
    raw = read_csv(path)
    np.testing.assert_allclose(raw.samples, Y, rtol=UNIT_REL)
    assert raw.sample_rate == pytest.approx(1e5, rel=1e-9)
    assert "decoded as cp1252" in raw.notes
    assert any("3 preamble lines skipped" in n and "starts on line 6" in n for n in raw.notes)


@pytest.mark.parametrize("encoding", ["utf-8", "utf-8-sig", "utf-16", "utf-16-be", "latin-1"])
def test_encodings_are_detected(tmp_path, encoding):
    if encoding == "utf-16-be":  # with its byte-order mark, as Windows tools write UTF-16
        path = tmp_path / "e.csv"
        text = _lab_file(tmp_path, "tmp.csv", "time [s],strain [µm/m]").read_text("utf-8")
        path.write_bytes(b"\xfe\xff" + text.encode("utf-16-be"))
    else:
        path = _lab_file(tmp_path, "e.csv", "time [s],strain [µm/m]", encoding=encoding)
    np.testing.assert_allclose(read_csv(path).samples, Y, rtol=UNIT_REL)


def test_encoding_option_overrides_detection(tmp_path):
    path = _lab_file(tmp_path, "le.csv", "time [s],strain [µm/m]", encoding="utf-16-le")
    with pytest.raises(ValueError, match=r"le\.csv: holds NUL bytes .*--encoding utf-16-le"):
        read_csv(path)  # no byte-order mark: not guessed
    np.testing.assert_allclose(read_csv(path, encoding="utf-16-le").samples, Y, rtol=UNIT_REL)
    ascii16 = _lab_file(tmp_path, "a16.csv", "time [s],strain [um/m]", preamble="",
                        encoding="utf-16-le")
    with pytest.raises(ValueError, match="NUL bytes"):  # valid UTF-8, were NUL allowed
        read_csv(ascii16)
    win = _lab_file(tmp_path, "win.csv", "time [s],strain [µm/m]", encoding="cp1252")
    with pytest.raises(ValueError, match=r"win\.csv: not valid utf-8 \(--encoding\): byte 0xfc "
                                         r"on line 4"):  # the ü of the preamble's Müller
        read_csv(win, encoding="utf-8")
    with pytest.raises(ValueError, match=r"win\.csv: encoding \(--encoding\) must be a text "
                                         r"encoding .*cp1252.*; got 'klingon'"):
        read_csv(win, encoding="klingon")


def test_skip_rows_forces_where_the_table_starts(tmp_path):
    # a key/value preamble in two numeric-looking rows is a header and a data row to the search
    path = _lab_file(tmp_path, "kv.csv", "time [s],strain [µm/m]",
                     preamble="Samples,Rate\n200,100000\n")
    with pytest.raises(ValueError, match=r"kv\.csv: data row 2 is not numeric.*\(line 3\)"):
        read_csv(path)
    raw = read_csv(path, skip_rows=2)
    np.testing.assert_allclose(raw.samples, Y, rtol=UNIT_REL)
    assert any("2 lines skipped (--skip-rows)" in n for n in raw.notes)
    with pytest.raises(ValueError, match=r"skip_rows \(--skip-rows\) must be an integer >= 0"):
        read_csv(path, skip_rows=-1)


def test_a_preamble_sample_rate_serves_only_a_file_without_time_or_fs(tmp_path):
    body = "".join(f"{b * 1e6!r}\n" for b in Y)
    one = _write(tmp_path, "one.csv", "Sample rate: 100 kHz\nstrain [um/m]\n" + body)
    raw = read_csv(one)
    assert raw.sample_rate == pytest.approx(1e5, rel=1e-12)
    assert any("from the preamble (line 1" in n for n in raw.notes)
    assert read_csv(one, sample_rate=2e5).sample_rate == 2e5  # --fs wins, no disagreement
    timed = _lab_file(tmp_path, "t.csv", "time [s],strain [um/m]", preamble="fs = 50 kHz\n")
    assert read_csv(timed).sample_rate == pytest.approx(1e5, rel=1e-9)  # the time column's
    two = _write(tmp_path, "two.csv", "fs = 100 kHz\nSample rate: 50000 Hz\nstrain [um/m]\n"
                 + body)
    with pytest.raises(ValueError, match=r"two\.csv: the preamble gives 2 different sample"):
        read_csv(two)
