"""``chisel identify`` and ``chisel synth`` in-process: JSON schema, failures, files written;
once in a subprocess: what ``identify`` imports."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from chisel.studies.cli import main
from tolerances import LAB_CSV_FN_REL, STRAIN_UNIT_PEAK_REL


@pytest.fixture(scope="module")
def records(tmp_path_factory):
    d = tmp_path_factory.mktemp("rec")
    paths = [d / "a.csv", d / "b.tdms"]
    for seed, p in enumerate(paths):
        assert main(["synth", str(p), "--seed", str(seed), "--duration-ms", "5",
                     "--quiet"]) == 0
    return paths


def test_identify_imports_no_scipy_but_linalg(records):
    # their imports were most of identify's 1 s start-up budget (docs/identification.md)
    code = ("import sys; from chisel.studies.cli import main; "
            f"main(['identify', {str(records[0])!r}, '--quiet']); "
            "print([m for m in sys.modules if m.startswith(('scipy.signal', 'scipy.stats', "
            "'scipy.optimize', 'scipy.special', 'scipy.fft', 'scipy.sparse'))])")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == "[]"


def test_single_file_json_schema(records, capsys, tmp_path):
    png = tmp_path / "fig10.png"
    assert main(["identify", str(records[1]), "--json", "--plot", str(png)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"file", "record", "modes", "rayleigh"} <= set(data)
    assert {"length_s", "sample_rate_hz", "noise_rms", "clipped"} <= set(data["record"])
    assert len(data["modes"]) == 2
    for m in data["modes"]:
        assert {"f_hz", "fn_hz", "xi", "xi_std", "method"} <= set(m)
        assert m["method"] == "fit" and m["fn_hz"] > m["f_hz"]
    assert {"alpha", "beta"} <= set(data["rayleigh"])
    assert png.stat().st_size > 10_000
    assert 0.0 < data["overlay"]["r2"] <= 1.0


def test_several_files_with_one_bad(records, capsys, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,strain [m/m]\n0,nan\n")
    png = tmp_path / "ov.png"
    rc = main(["identify", str(records[0]), str(bad), str(records[1]), "--json",
               "--method", "logdec", "--plot", str(png)])
    assert rc == 1  # some failed, the rest identified
    data = json.loads(capsys.readouterr().out)
    assert len(data["records"]) == 2
    assert [f["file"] for f in data["failed"]] == [str(bad)]
    assert "bad.csv" in data["failed"][0]["error"]
    assert data["summary"]["records"] == 2
    assert data["joint"]["records"] == 2 and len(data["joint"]["modes"]) == 2
    assert {m["method"] for r in data["records"] for m in r["modes"]} == {"logdec"}
    written = sorted(p.name for p in tmp_path.glob("ov-*.png"))
    assert written == ["ov-a_csv.png", "ov-b_tdms.png"]  # nothing for the bad file


def test_tdms_group_and_channel(records, capsys):
    assert main(["identify", str(records[1]), "--group", "Measurement", "--channel", "Strain",
                 "--modes", "1", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["file"].endswith("[Measurement/Strain]") and data["rayleigh"] is None
    assert main(["identify", str(records[1]), "--channel", "Nope", "--json"]) == 2
    assert "no channel 'Nope'" in json.loads(capsys.readouterr().out)["error"]


def test_bad_option_exits_2_before_work(records, capsys):
    assert main(["identify", str(records[0]), "--modes", "0"]) == 2
    assert "--modes" in capsys.readouterr().err


@pytest.mark.parametrize(("opts", "message"), [
    (["--hum-hz", "nan"], "--hum-hz"), (["--fmin", "9000", "--fmax", "5000"], "--fmax"),
    (["--fs", "-1"], "--fs"), (["--encoding", "klingon"], "--encoding) must be a text"),
    (["--units", "volt"], "--units) must be a strain unit"),
    (["--skip-rows", "-1"], "--skip-rows")])
def test_bad_options_are_refused_before_any_file_is_read(capsys, opts, message):
    assert main(["identify", "missing.csv", *opts]) == 2
    err = capsys.readouterr().err
    assert message in err and "missing.csv" not in err


def test_all_files_bad_exits_2_and_names_each(tmp_path, capsys):
    empty, flat = tmp_path / "empty.csv", tmp_path / "flat.csv"
    empty.write_text("")
    flat.write_text("time_s,strain [m/m]\n" + "".join(f"{i * 1e-5},0.0\n" for i in range(100)))
    assert main(["identify", str(empty), str(flat), str(tmp_path), "--json"]) == 2
    failed = json.loads(capsys.readouterr().out)["failed"]
    reasons = [f["error"] for f in failed]
    assert "empty.csv: empty file" in reasons[0]
    assert "flat.csv: the strain is constant" in reasons[1]
    assert "is a directory" in reasons[2]


def test_default_reports_every_mode_and_draws_the_diagram(records, capsys, tmp_path):
    png = tmp_path / "stab.png"
    assert main(["identify", str(records[0]), "--json", "--plot-stab", str(png)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["modes"]) == 2  # the replica holds two modes; no --modes given
    assert data["stabilisation"]["png"] == str(png) and png.stat().st_size > 10_000


def test_help_states_the_exit_status(capsys):
    with pytest.raises(SystemExit):
        main(["identify", "--help"])
    assert "exit status: 0 all files identified, 1 some failed" in capsys.readouterr().out


@pytest.fixture(scope="module")
def decay():
    """(time [s], strain [-]) of a two-mode synthetic record (5 ms, 250 kS/s)."""
    from chisel.damping.synthetic import RecordSpec, SyntheticMode, generate

    modes = (SyntheticMode(frequency_hz=5690.0, xi=0.02, amplitude=1e-4),
             SyntheticMode(frequency_hz=15900.0, xi=0.03, amplitude=5e-5))
    rec = generate(RecordSpec(modes=modes, duration=5e-3, snr_db=50.0, seed=4))
    return rec.time, rec.strain


def _lab_csv(path, decay, head, *, preamble="", encoding="utf-8"):
    """The record in µm/m, as a lab's DAQ software writes it."""
    t, y = decay
    body = "".join(f"{a:.8e};{b * 1e6:.6f}\n" for a, b in zip(t, y, strict=True))
    path.write_bytes((preamble + head + "\n" + body).encode(encoding))
    return path


def _identify_json(capsys, *argv) -> tuple[int, dict, str]:
    code = main(["identify", *map(str, argv), "--json"])
    out, err = capsys.readouterr()
    return code, json.loads(out), err


def test_windows_file_with_a_preamble_is_identified(decay, tmp_path, capsys):
    pre = "Date: 2026-03-01\r\nChannel: Gauge 1\r\nSample rate: 250000 Hz\r\n\r\n"
    path = _lab_csv(tmp_path / "win.csv", decay, "Zeit [s];Dehnung [µm/m]", preamble=pre,
                    encoding="cp1252")
    code, data, _ = _identify_json(capsys, path)
    assert code == 0
    notes = data["record"]["notes"]
    assert "decoded as cp1252" in notes and any("3 preamble lines skipped" in n for n in notes)
    assert [m["fn_hz"] for m in data["modes"]] == pytest.approx([5690.0, 15900.0],
                                                                rel=LAB_CSV_FN_REL)
    # µm/m read as 1e-6: the peak is the synthetic record's ~1e-4 strain, not ~100
    assert data["record"]["peak"] == pytest.approx(np.max(np.abs(decay[1])),
                                                   rel=STRAIN_UNIT_PEAK_REL)


def test_greek_mu_is_the_micro_sign(decay, tmp_path, capsys):
    peaks = []
    for name, mu in (("micro.csv", "\u00b5"), ("greek.csv", "\u03bc")):
        path = _lab_csv(tmp_path / name, decay, f"time [s];strain [{mu}m/m]")
        code, data, _ = _identify_json(capsys, path)
        assert code == 0
        peaks.append(data["record"]["peak"])
    assert peaks[0] == peaks[1]


def test_unitless_header_is_refused_in_one_line_unless_units(decay, tmp_path, capsys):
    path = _lab_csv(tmp_path / "nounit.csv", decay, "time;strain")
    code, data, err = _identify_json(capsys, path)
    assert code == 2
    assert "\n" not in data["error"] and data["error"].startswith(f"{path}: column 2 'strain'")
    assert "--units" in data["error"]
    assert "Traceback" not in err
    code, data, _ = _identify_json(capsys, path, "--units", "um/m")
    assert code == 0  # and the peak in strain, not µm/m taken as m/m
    assert data["record"]["peak"] == pytest.approx(np.max(np.abs(decay[1])),
                                                   rel=STRAIN_UNIT_PEAK_REL)


def test_encoding_and_skip_rows_options(decay, tmp_path, capsys):
    le = _lab_csv(tmp_path / "le.csv", decay, "time [s];strain [µm/m]", encoding="utf-16-le")
    assert _identify_json(capsys, le)[0] == 2  # UTF-16 without a byte-order mark: not guessed
    assert _identify_json(capsys, le, "--encoding", "utf-16-le")[0] == 0
    kv = _lab_csv(tmp_path / "kv.csv", decay, "time [s];strain [µm/m]",
                  preamble="Samples;Rate\n1750;250000\n")
    code, data, _ = _identify_json(capsys, kv)
    assert code == 2 and "data row 2 is not numeric" in data["error"]
    code, data, _ = _identify_json(capsys, kv, "--skip-rows", "2")
    assert code == 0 and any("--skip-rows" in n for n in data["record"]["notes"])


def test_csv_options_are_refused_for_tdms(records, capsys):
    code, data, _ = _identify_json(capsys, records[1], "--units", "um/m")
    assert code == 2 and "--units apply to CSV files only" in data["error"]


def test_text_output_states_the_rayleigh_test(records, tmp_path, capsys):
    assert main(["identify", str(records[0]), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "Rayleigh law not tested (two modes: a two-parameter law fits any two xi" in out
    assert "consistent: None" not in out
    # the user's path: a noise-free record of the rod with an exact Rayleigh law
    sim = tmp_path / "sim.csv"
    assert main(["simulate", "--alpha", "3153.7", "--beta", "8.86e-7", "--csv", str(sim),
                 "--plot", str(tmp_path / "sim.png"), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["identify", str(sim), "--quiet"]) == 0
    line = next(ln for ln in capsys.readouterr().out.splitlines()
                if ln.startswith("Rayleigh test:"))
    assert "dof of the xi residuals" in line and ": consistent with one Rayleigh law" in line
