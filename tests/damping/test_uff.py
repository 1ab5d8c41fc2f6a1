"""UFF through pyuff: dataset 58 records (synth, simulate, identify) and 55 modes (modes --uff)."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest
import tolerances as tol
from chisel.damping.readers import read_csv
from chisel.damping.records import read_record
from chisel.damping.uff import (
    SI_UNITS,
    read_modes_55,
    read_record_58,
    write_modes_55,
    write_record_58,
)
from chisel.fem3d.mesh import box_tet_mesh
from chisel.studies.cli import main


def _json(argv: list[str]) -> dict:
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        assert main(argv) == 0
    return json.loads(buffer.getvalue())


@pytest.mark.parametrize("rate", [1e6, 51234.5])
def test_58_round_trip_keeps_values_and_units(tmp_path, rate):
    strain = np.random.default_rng(1).normal(size=300) * 1e-4
    path = write_record_58(tmp_path / "r.uff", strain, sample_rate=rate, start_time=-2e-3,
                           node=7)
    back = read_record_58(path)
    np.testing.assert_allclose(back.samples, strain, rtol=tol.UFF58_REL, atol=0.0)
    # the header's abscissa step is printed with 6 significant digits
    assert back.sample_rate == pytest.approx(rate, rel=tol.UFF55_REL)
    assert back.start_time == -2e-3 and back.units == "m/m" and "node 7, dir 3" in back.name
    text = path.read_text().splitlines()
    assert text[1].split()[0] == "164" and int(text[2].split()[0]) == SI_UNITS


def test_synth_uff_is_identified_like_its_csv(tmp_path):
    for suffix in (".uff", ".csv"):
        assert main(["synth", str(tmp_path / f"r{suffix}"), "--duration-ms", "5", "--quiet"]) == 0
    uff, csv = read_record(tmp_path / "r.uff"), read_csv(tmp_path / "r.csv")
    assert uff.sample_rate == csv.sample_rate == 250e3
    # the CSV holds 11 significant digits, the UFF 12: identify sees the same record
    np.testing.assert_allclose(uff.samples, csv.samples, rtol=1e-10, atol=0.0)
    truth = _json(["synth", str(tmp_path / "again.uff"), "--duration-ms", "5", "--json"])
    found = _json(["identify", str(tmp_path / "r.uff"), "--json"])
    assert found["file"].startswith(str(tmp_path / "r.uff"))
    np.testing.assert_allclose([m["f_hz"] for m in found["modes"]],
                               [m["f_hz"] for m in truth["modes"]][:len(found["modes"])],
                               rtol=tol.UFF_IDENTIFY_REL)


def test_simulate_writes_the_strain_as_58(tmp_path):
    out = tmp_path / "s"
    data = _json(["simulate", "--xi", "0.06", "--duration-ms", "0.5", "--csv",
                  str(out / "s.csv"), "--plot", str(out / "s.png"), "--uff", str(out / "s.uff"),
                  "--json"])
    back, csv = read_record_58(data["uff"]), read_csv(out / "s.csv")
    assert back.sample_rate == csv.sample_rate
    np.testing.assert_allclose(back.samples, csv.samples, rtol=1e-9, atol=1e-9 * csv.samples.max())


def test_58_that_is_not_a_strain_is_refused(tmp_path):
    import pyuff

    path = write_record_58(tmp_path / "a.uff", np.ones(100), sample_rate=1e3)
    sets = pyuff.UFF(str(path)).read_sets()
    sets[1]["ordinate_spec_data_type"], sets[1]["ordinate_axis_units_lab"] = 12, "m/s^2"
    path.unlink()
    pyuff.UFF(str(path)).write_sets(sets, mode="add")
    with pytest.raises(ValueError, match="a strain"):
        read_record(path)
    with pytest.raises(ValueError, match="--group applies to TDMS"):
        read_record(path, group="g")


@pytest.fixture(scope="module")
def modes_uff(tmp_path_factory):
    d = tmp_path_factory.mktemp("m")
    mesh = box_tet_mesh(width_mm=10, depth_mm=12, length_mm=100, cells=(2, 2, 12))
    vtu = mesh.write_vtu(d / "prism.vtu")
    data = _json(["modes", "--model", "3d", "--mesh", str(vtu), "--n-axial", "1",
                  "--uff", str(d / "modes.uff"), "--vtu", str(d / "pv"), "--json"])
    return mesh, data


def test_55_round_trip_keeps_frequencies_damping_shapes_and_units(modes_uff):
    from chisel.studies.report.paraview import read_mode_collection

    mesh, data = modes_uff
    back = read_modes_55(data["uff"])
    assert back.units_code == SI_UNITS
    np.testing.assert_allclose(back.frequencies_hz, [r["f_hz"] for r in data["modes"]],
                               rtol=tol.UFF55_REL)
    omega = 2 * np.pi * back.frequencies_hz
    np.testing.assert_allclose(back.damping_ratios, 3153.7 / (2 * omega) + 8.86e-7 * omega / 2,
                               rtol=2 * tol.UFF55_REL)
    np.testing.assert_array_equal(back.modal_masses, 1.0)
    np.testing.assert_allclose(back.coordinates_m, mesh.points_mm * 1e-3, rtol=tol.UFF55_REL,
                               atol=1e-12)
    pvd = read_mode_collection(data["vtu"])
    for k, entry in enumerate(pvd):
        scale = np.abs(entry.displacement).max()
        np.testing.assert_allclose(back.shapes[k], entry.displacement, rtol=0,
                                   atol=tol.UFF55_REL * scale)
    assert back.descriptions[0].startswith(f"mode 1: {data['modes'][0]['kind']}")


def test_55_records_follow_the_format_spec(modes_uff):
    """Records 6 and 8 of the first dataset 55, read by column as the UFF spec lays them out
    (not through pyuff's reader)."""
    _, data = modes_uff
    lines = open(data["uff"]).read().splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.split() == ["55"])
    record6 = [int(lines[start + 6][i:i + 10]) for i in range(0, 60, 10)]
    assert record6 == [1, 2, 2, 8, 2, 3]  # structural, normal modes, 3 DOF, displ., real, 3
    record7 = [int(lines[start + 7][i:i + 10]) for i in range(0, 40, 10)]
    assert record7 == [2, 4, 1, 1]  # 2 integers, 4 reals, load case 1, mode 1
    freq, mass, xi, _ = (float(lines[start + 8][i:i + 13]) for i in range(0, 52, 13))
    assert freq == pytest.approx(data["modes"][0]["f_hz"], rel=tol.UFF55_REL) and mass == 1.0
    assert 0 < xi < 1


def test_55_checks_its_shapes(tmp_path):
    with pytest.raises(ValueError, match="do not match"):
        write_modes_55(tmp_path / "x.uff", node_ids=np.arange(1, 4),
                       coordinates_m=np.zeros((3, 3)), frequencies_hz=np.ones(2),
                       damping_ratios=np.zeros(2), shapes=np.zeros((2, 4, 3)),
                       descriptions=("a", "b"), header=("", "", ""))
