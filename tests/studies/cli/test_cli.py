"""The CLI: validation before work, exit codes, nothing written on failure."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import fields
from datetime import UTC, datetime
from importlib.metadata import version

import pytest
from chisel.geometry import ChiselParams
from chisel.studies.cli import main


def test_params_json_lists_units_and_ranges(capsys):
    assert main(["params", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["table"]
    ram = next(r for r in rows if r["name"] == "ram_length_mm")
    assert (ram["unit"], ram["min"], ram["max"]) == ("mm", 0.0, 2000.0)


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "--xi", "0.05", "--set", "ram_length_mm=-1"],
        ["simulate", "--xi", "0.05", "--set", "tip_end_area_mm2=400"],
        ["simulate", "--xi", "1.5"],
        ["simulate", "--alpha", "10"],
        ["simulate", "--xi", "0.05", "--duration-ms", "0"],
        ["simulate", "--xi", "0.05", "--set", "nonsense=1"],
        ["paper", "--set", "channel_area_reduction=0.8"],
    ],
)
def test_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, argv):
    out = tmp_path / "o"
    argv = [*argv, "--csv", str(out / "s.csv"), "--plot", str(out / "s.png")] \
        if argv[0] == "simulate" else [*argv, "--out", str(out)]
    assert main(argv) == 2
    assert "error" in capsys.readouterr().err
    assert not out.exists()


def test_simulate_writes_csv_and_plot(tmp_path, capsys):
    csv, png = tmp_path / "s.csv", tmp_path / "s.png"
    assert main(["simulate", "--alpha", "3153.7", "--beta", "8.86e-7", "--duration-ms", "0.5",
                 "--csv", str(csv), "--plot", str(png), "--json"]) == 0
    lines = csv.read_text().splitlines()
    assert lines[0] == "time [s],strain [m/m]" and len(lines) == 502
    assert png.stat().st_size > 5000
    damping = json.loads(capsys.readouterr().out)["damping"]
    assert (damping["law"], damping["alpha_per_s"], damping["beta_s"]) == (
        "alpha_beta", 3153.7, 8.86e-7)


def test_calibrate_recovers_the_default_from_a_perturbed_start(capsys):
    assert main(["calibrate", "--json", "--set", "ram_length_mm=120",
                 "--set", "lower_shank_length_mm=50", "--set", "tip_end_area_mm2=40"]) == 0
    data = json.loads(capsys.readouterr().out)
    fitted = {p["name"]: p["fitted"] for p in data["fit"]}
    default = ChiselParams()  # the default is this fit
    assert fitted["ram_length_mm"] == pytest.approx(default.ram_length_mm, abs=0.05)
    assert fitted["lower_shank_length_mm"] == pytest.approx(default.lower_shank_length_mm,
                                                            abs=0.05)
    assert fitted["tip_end_area_mm2"] == pytest.approx(default.tip_end_area_mm2, abs=0.05)
    assert data["well_posed"] and data["max_abs_residual"] < 0.02


def test_calibrate_flags_an_ill_posed_fit(capsys):
    # two lengths in series with the same area are indistinguishable to one frequency
    assert main(["calibrate", "--json", "--targets-hz", "5640",
                 "--fit", "ram_length_mm", "lower_shank_length_mm"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert not data["well_posed"] and data["rank"] < 2


def test_unknown_option_exits_nonzero():
    with pytest.raises(SystemExit) as err:
        main(["paper", "--no-such-option"])
    assert err.value.code == 2


def test_module_entry_point_runs_in_a_subprocess():
    done = subprocess.run([sys.executable, "-m", "chisel", "params", "--json"],
                          capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0
    assert json.loads(done.stdout)["table"][0]["name"] == "shank_diameter_mm"


def test_version_names_the_installed_distribution(capsys):
    with pytest.raises(SystemExit) as err:
        main(["--version"])
    assert err.value.code == 0
    assert capsys.readouterr().out.strip() == f"chisel {version('chisel-dynamics')}"


@pytest.mark.parametrize("argv", [["params"], ["paper"], ["calibrate"]])
def test_every_json_carries_the_context_block(tmp_path, capsys, argv):
    extra = ["--out", str(tmp_path)] if argv[0] == "paper" else []
    assert main([*argv, "--json", "--set", "ram_length_mm=150", *extra]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["tool"] == {"name": "chisel", "version": version("chisel-dynamics")}
    created = datetime.fromisoformat(data["created"])
    assert abs((datetime.now(UTC) - created).total_seconds()) < 600  # made by this run
    assert data["parameters"]["ram_length_mm"] == 150.0  # the --set value, not the default
    assert set(data["parameters"]) == {f.name for f in fields(ChiselParams)}
    assert "overrides" not in data["options"] and "func" not in data["options"]


def test_a_users_geometry_module_does_not_shadow_ours(tmp_path):
    # a script folder holding geometry.py and damping/ (common names) must not break chisel
    (tmp_path / "geometry.py").write_text("raise ImportError('user geometry.py imported')\n")
    (tmp_path / "damping").mkdir()
    (tmp_path / "damping" / "__init__.py").write_text("raise ImportError('user damping')\n")
    done = subprocess.run([sys.executable, "-m", "chisel", "paper", "--json", "--out", "o"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["table1"][0]["mode"] == 1


@pytest.mark.parametrize(("given", "expected"), [(None, "False"), ("1", "True")])
def test_commands_run_with_numpy_huge_pages_off_unless_asked(given, expected):
    import os

    env = {k: v for k, v in os.environ.items() if k != "NUMPY_MADVISE_HUGEPAGE"}
    env |= {} if given is None else {"NUMPY_MADVISE_HUGEPAGE": given}
    # numpy is imported with the command's module (its parser), reading the variable then:
    # the previous value its switch returns is the state it was imported with
    code = ("import contextlib, io, sys\nfrom chisel.studies.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
            "    main(['compare', '--help'])\n"
            "assert 'numpy' in sys.modules\n"
            "import numpy\nprint(numpy._core.multiarray._set_madvise_hugepage(False))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, check=True, env=env)
    assert done.stdout.strip() == expected
