"""Issue 12: every failure a clear one-line error with the right exit status, before work."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import meshio
import numpy as np
import pytest
from chisel.fem3d.mesh import box_tet_mesh
from chisel.fem3d.modal import ModalSolveError
from chisel.geometry import ChiselParams, make_params
from chisel.geometry.tetmesh import read_vtu
from chisel.studies.cli import _failure, main
from chisel.studies.report.output import LOCK_NAME
from lockfiles import write_lock


@pytest.fixture
def files(tmp_path):
    """Bad inputs of every kind, by name."""
    box = box_tet_mesh(width_mm=10, depth_mm=12, length_mm=100, cells=(1, 1, 4))
    good = box.write_vtu(tmp_path / "box.vtu")
    text = good.read_bytes()
    (tmp_path / "truncated.vtu").write_bytes(text[: len(text) // 2])
    m = meshio.read(good)
    m.points[3, 1] = np.nan
    meshio.write(tmp_path / "nan.vtu", m, file_format="vtu")
    m = meshio.read(good)
    m.points *= 1e-3
    meshio.write(tmp_path / "metres.vtu", m, file_format="vtu")
    (tmp_path / "binary.toml").write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe\x00")
    (tmp_path / "both.toml").write_text("ram_length_mm = 120\n[chisel]\ntip_length_mm = 25\n")
    (tmp_path / "bom.toml").write_bytes("\ufeffram_length_mm = 120\n".encode())
    (tmp_path / "confdir.toml").mkdir()
    (tmp_path / "a_file").write_text("x")
    return tmp_path


def _run(argv, capsys):
    status = main(argv)
    err = capsys.readouterr().err.strip()
    return status, err


BAD_INPUT = [
    (["params", "--config", "{d}/confdir.toml"], "confdir.toml: is a directory"),
    (["params", "--config", "{d}/binary.toml"], "binary.toml: not UTF-8"),
    (["params", "--config", "{d}/both.toml"], "ambiguous"),
    (["params", "--set", "tip_end_area_mm2=1e-6"], "tip end thickness"),
    (["params", "--set", "poisson_ratio=0.5"], "poisson_ratio must be in (-1, 0.5)"),
    (["modes", "--model", "3d", "--mesh", "{d}/truncated.vtu"], "truncated.vtu: cannot be read"),
    (["modes", "--model", "3d", "--mesh", "{d}/nan.vtu"], "nan.vtu: 1 point(s) with NaN"),
    (["modes", "--model", "3d", "--mesh", "{d}/metres.vtu"], "--mesh-units m"),
    (["modes", "--model", "3d", "--mesh", "{d}/box.vtu", "--mesh-units", "m"], "--mesh-units mm"),
    (["mesh", "--h-mm", "0.05", "--out", "{d}/o/m.vtu"], "nodes"),
    (["mesh", "--h-mm", "3", "--max-memory-gb", "0.1", "--out", "{d}/o/m.vtu"], "GB"),
    (["mesh", "--max-memory-gb", "nan", "--out", "{d}/o/m.vtu"], "--max-memory-gb must be > 0"),
    (["mesh", "--out", "{d}/a_file/m.vtu"], "a_file is not a directory"),
    (["modes", "--model", "3d", "--h-mm", "0.2"], "P2 DOFs"),
    (["compare", "--h0-mm", "0.2"], "P2 DOFs"),
    (["compare", "--no-certify", "--h-mm", "0.2"], "P2 DOFs"),
    (["compare", "--h-mm", "3"], "--h-mm sizes the one level of --no-certify"),
    (["compare", "--no-certify", "--rtol", "1e-3"], "cannot be combined with --no-certify"),
    (["render", "--h-mm", "0.2", "--out", "{d}/o"], "P2 DOFs"),
    (["study", "--quick", "--h0-mm", "0.2", "--out", "{d}/o"], "P2 DOFs"),
    (["study", "--quick", "--rtol", "0.5", "--out", "{d}/o"], "--rtol must be in (0, 0.1)"),
    (["study", "--quick", "--out", "{d}/a_file"], "a_file: is not a directory"),
    (["study", "--quick", "--set", "poisson_ratio=0.5", "--out", "{d}/o"], "poisson_ratio"),
    (["simulate", "--xi", "0.01", "--duration-ms", "1e9", "--csv", "{d}/o/s.csv", "--plot",
      "{d}/o/s.png"], "samples"),
    (["simulate", "--xi", "0.01", "--csv", "{d}/o/s.csv", "--plot", "{d}/confdir.toml"],
     "--plot"),
    (["paper", "--out", "{d}/a_file"], "a_file: is not a directory"),
]


@pytest.mark.parametrize(("argv", "message"), BAD_INPUT,
                         ids=[" ".join(a[:3]) + f" [{i}]" for i, (a, _) in enumerate(BAD_INPUT)])
def test_bad_input_is_one_line_exit_2_before_work_writing_nothing(files, capsys, argv, message):
    status, err = _run([a.format(d=files) for a in argv], capsys)
    assert status == 2, err
    assert err.startswith(f"chisel {argv[0]}: error: ") and "\n" not in err, err
    assert message in err
    assert not (files / "o").exists(), "wrote output"


def test_a_memory_refusal_states_the_estimate(files, capsys):
    status, err = _run(["mesh", "--h-mm", "0.05", "--out", str(files / "m.vtu")], capsys)
    assert status == 2 and "~6.59e+08 nodes" in err and "--max-memory-gb" in err, err


def test_a_utf8_bom_config_is_accepted(files, capsys):
    assert make_params(files / "bom.toml").ram_length_mm == 120.0
    assert main(["params", "--config", str(files / "bom.toml"), "--json"]) == 0


def test_poisson_range_is_one_definition(chisel):
    from chisel.fem3d.forms import Material

    with pytest.raises(ValueError, match=r"poisson_ratio must be in \(-1, 0.5\)"):
        ChiselParams(poisson_ratio=0.5)
    with pytest.raises(ValueError, match=r"poisson_ratio must be in \(-1, 0.5\)"):
        Material(youngs_modulus=2e11, poisson_ratio=0.5, density=7850.0)
    assert Material.from_params(chisel.with_values(poisson_ratio=0.4999)).poisson_ratio < 0.5


def test_the_thinnest_tip_end_accepted_can_be_built():
    from chisel.geometry.cad import chisel_solid
    from chisel.geometry.params import MIN_TIP_END_THICKNESS_MM

    width = ChiselParams().tip_end_width_mm
    thin = ChiselParams(tip_end_area_mm2=MIN_TIP_END_THICKNESS_MM * width)
    assert chisel_solid(thin, "nominal").isValid()
    with pytest.raises(ValueError, match="tip_end_area_mm2"):
        ChiselParams(tip_end_area_mm2=0.99 * MIN_TIP_END_THICKNESS_MM * width)


def test_read_vtu_turns_meshio_sys_exit_into_a_value_error(files):
    with pytest.raises(ValueError, match=r"truncated\.vtu"):
        read_vtu(files / "truncated.vtu")  # meshio calls sys.exit(1) here


def test_a_mesh_in_metres_is_read_with_mesh_units_m(files, capsys):
    assert main(["modes", "--model", "3d", "--order", "1", "--mesh", str(files / "metres.vtu"),
                 "--mesh-units", "m", "--n-axial", "1", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    mm = read_vtu(files / "metres.vtu", units="m")
    np.testing.assert_allclose(mm.points_mm, read_vtu(files / "box.vtu").points_mm, rtol=1e-12)
    assert 1e3 < data["axial"][0]["f_hz"] < 2e4  # a 100 mm steel bar, not 1000x off


def test_an_internal_failure_is_exit_1_and_traceback_only_when_verbose(files, capsys,
                                                                      monkeypatch):
    import chisel.fem3d as fem3d

    def fail(*args, **kwargs):
        raise ModalSolveError("residual 1e-2 above the bound")

    monkeypatch.setattr(fem3d, "find_axial_modes", fail)
    argv = ["modes", "--model", "3d", "--mesh", str(files / "box.vtu")]
    status, err = _run(argv, capsys)
    assert status == 1 and err.count("\n") == 0 and "ModalSolveError" in err, err
    status, err = _run([*argv, "--verbose"], capsys)
    assert status == 1 and "Traceback" in err and "residual 1e-2" in err


@pytest.mark.parametrize(("err", "status"), [
    (OSError(errno.ENOSPC, "No space left on device", "out/x.png"), 1),
    (PermissionError(errno.EACCES, "Permission denied", "out/x.png"), 2),
    (FileNotFoundError(errno.ENOENT, "No such file or directory", "rec.csv"), 2),
    (ModalSolveError("no convergence"), 1), (ZeroDivisionError("division by zero"), 1),
    (MemoryError(), 1), (ValueError("h_mm must be > 0"), 2),
])
def test_failures_are_classified_bad_input_or_internal(err, status):
    got, text = _failure(err)
    assert got == status and text and "\n" not in text
    if isinstance(err, OSError):
        assert err.filename in text


def test_a_second_study_on_the_same_out_says_who_holds_it(tmp_path, capsys, live_pid):
    out = tmp_path / "out"
    out.mkdir()
    write_lock(out / LOCK_NAME, live_pid, "chisel study")
    status, err = _run(["study", "--quick", "--out", str(out)], capsys)
    assert status == 2 and f"pid {live_pid} on " in err and "since 2026-01-01" in err, err
    assert sorted(p.name for p in out.iterdir()) == [LOCK_NAME], "the study started"


def test_a_stale_lock_is_taken_over_and_stale_temporaries_removed(tmp_path):
    from chisel.studies.report.output import output_lock

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (tmp_path / ".cache").mkdir()
    write_lock(tmp_path / LOCK_NAME, dead.pid, "chisel study")
    stale = [tmp_path / ".fig6.tmp-abcd1234.png", tmp_path / ".cache" / ".paper-1.tmp-x_y9zzzz.npz",
             tmp_path / f".{LOCK_NAME}.tmp-00000000"]
    kept = [tmp_path / ".gitignore", tmp_path / ".fig6.png", tmp_path / "x.tmp-abcd1234.png"]
    for p in stale + kept:
        p.write_text("x")
    with output_lock(tmp_path):
        assert json.loads((tmp_path / LOCK_NAME).read_text())["pid"] == os.getpid()
        assert not any(p.exists() for p in stale) and all(p.exists() for p in kept)
    assert not (tmp_path / LOCK_NAME).exists()


def _foreground_sigint() -> None:
    """In the child before it starts: SIGINT's default action, as in a terminal's foreground
    job (a runner started in the background hands its children SIGINT ignored)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _interrupted(args: list[str], markers: tuple[str, ...],
                 check: Callable[[], bool] = lambda: True) -> tuple[int, str]:
    """Run ``chisel *args``, send SIGINT once a stderr line holds one of ``markers`` (past the
    imports: a signal inside OCP's import is its own) and ``check()`` holds; (exit code,
    stderr)."""
    proc = subprocess.Popen([sys.executable, "-m", "chisel", *args], stderr=subprocess.PIPE,
                            text=True, preexec_fn=_foreground_sigint)
    lines = []
    for line in proc.stderr:
        lines.append(line)
        if any(m in line for m in markers):
            break
    assert check(), "".join(lines)
    proc.send_signal(signal.SIGINT)
    _, rest = proc.communicate(timeout=300)
    return proc.returncode, "".join(lines) + rest


@pytest.mark.slow
def test_ctrl_c_prints_one_line_and_exits_130(tmp_path):
    out = tmp_path / "out"
    code, err = _interrupted(["study", "--quick", "--out", str(out), "--mesh-cache",
                              str(tmp_path / "m")], ("graded gmsh", "mesh cache miss"),
                             check=lambda: (out / LOCK_NAME).exists())
    assert code == 130, err
    assert err.strip().splitlines()[-1] == \
        "chisel study: interrupted; rerun the same command to resume"
    assert "Traceback" not in err
    assert not (out / LOCK_NAME).exists()


def test_ctrl_c_in_the_eigen_solve_exits_130(tmp_path):
    """SIGINT while PARDISO/ARPACK run (past assembly): one line, exit 130, no traceback."""
    mesh = box_tet_mesh(width_mm=10, depth_mm=12, length_mm=200, cells=(4, 4, 80))
    path = mesh.write_vtu(tmp_path / "prism.vtu")
    code, err = _interrupted(["modes", "--model", "3d", "--mesh", str(path), "--n-axial", "4"],
                             ("assembled",))
    assert code == 130, err
    assert err.strip().splitlines()[-1] == \
        "chisel modes: interrupted; rerun the same command to resume"
    assert "Traceback" not in err


def test_a_ctrl_c_that_surfaces_as_another_error_is_an_interruption():
    """A SIGINT inside a C extension's import surfaces as ``ImportError: initialization
    failed``; it is still reported as an interruption (130), not an internal failure. (In a
    fresh process: a test runner's worker handles SIGINT its own way.)"""
    code = ("import os, signal, sys, time; import chisel.studies.cli.params as c\n"
            "def run(args, params):\n"
            "    try:\n"
            "        os.kill(os.getpid(), signal.SIGINT); time.sleep(5)\n"
            "    except KeyboardInterrupt:\n"
            "        raise ImportError('initialization failed') from None\n"
            "c.run = run\n"
            "from chisel.studies.cli import main; sys.exit(main(['params']))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60, preexec_fn=_foreground_sigint)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.strip() == "chisel params: interrupted; rerun the same command to resume"


def test_a_closed_stdout_pipe_ends_quietly():
    """``chisel CMD | head -c 10`` on 1 MB of output (past any pipe buffer): the reader goes
    away; no error line, status 141 (128 + SIGPIPE)."""
    code = ("import sys; import chisel.studies.cli.params as c; from chisel.studies.cli import "
            "main; c.run = lambda args, params: print('x' * 10**6) or 0; "
            "sys.exit(main(['params']))")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, bufsize=0)
    proc.stdout.read(10)
    proc.stdout.close()
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 141, err
    assert err == b"", err


def test_an_opencascade_failure_names_the_parameters():
    from dataclasses import asdict

    from chisel.geometry.cad import build_solid

    unchecked = object.__new__(ChiselParams)  # past validation: what OCC alone would see
    for name, value in {**asdict(ChiselParams()), "tip_end_area_mm2": 1e-6}.items():
        object.__setattr__(unchecked, name, value)
    with pytest.raises(ValueError, match=r"cannot build the nominal solid with "
                                         r"\{'tip_end_area_mm2': 1e-06\}.*StdFail_NotDone"):
        build_solid(unchecked, "nominal")


def test_a_full_study_the_machine_cannot_hold_is_refused_before_any_work(tmp_path, monkeypatch,
                                                                        capsys):
    from chisel.studies import memory as guards

    monkeypatch.setattr(guards, "default_max_memory_gb", lambda: 0.6)  # 1.2 GB free
    assert main(["study", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "the third certified level (h = 3 mm" in err and "--max-memory-gb 0.6 GB" in err, err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("option, words", [
    (["--eccentric-mm", "50"], "--eccentric-mm 50 lies outside the impact face"),
    (["--gauge-mm", "1000", "1"], "a 1000 mm foil centred at z = "),
    (["--gauge-mm", "3", "40"], "a 40 mm wide foil is wider than drawing"),
])
def test_a_blow_or_foil_off_the_solid_is_refused_before_meshing(option, words, tmp_path,
                                                               capsys):
    assert main(["simulate", "--model", "3d", *option, "--csv", str(tmp_path / "s.csv")]) == 2
    err = capsys.readouterr().err
    assert words in err, err
    assert not (tmp_path / "s.csv").exists()
    assert not list(Path(os.environ["CHISEL_CACHE"]).glob("mesh-*")), "a mesh was made"


def test_a_mesh_larger_than_its_estimate_is_refused_before_the_solve(monkeypatch, tmp_path,
                                                                     capsys):
    """The estimate before meshing passes (made 1000x too small here); the real DOF count
    after meshing is over the bound: refused, exit 2, with the mesh's own counts."""
    import chisel.geometry.mesh as mesh_module
    from chisel.studies.memory import BASE_GB, GB_PER_DOF, OCC_GB

    real = mesh_module.estimate_graded_dofs
    monkeypatch.setattr(mesh_module, "estimate_graded_dofs",
                        lambda source, h_mm: real(source, h_mm=h_mm) // 1000)
    # above the third level's shrunk estimate (24 DOFs), below the real first level's (the
    # drawing at 12 mm: a few thousand DOFs)
    bound = BASE_GB + OCC_GB + 1000 * GB_PER_DOF[2]
    assert main(["modes", "--model", "3d", "--rtol", "1e-2", "--h0-mm", "12",
                 "--max-memory-gb", str(bound)]) == 2
    err = capsys.readouterr().err
    assert "drawing at h = 12 mm: the mesh has" in err and "vertices" in err, err
    assert "P2 DOFs would need" in err and f"--max-memory-gb {bound:.3g} GB" in err, err


def test_a_sweep_too_big_for_the_machine_is_refused_at_validation(tmp_path, capsys):
    values = ", ".join(f"{100 + 0.01 * i:.2f}" for i in range(1000))
    spec = tmp_path / "big.toml"
    spec.write_text("[sweep]\ndesign = \"grid\"\n[sweep.parameters]\n"
                    + "".join(f"{name} = [{values}]\n" for name in
                              ("ram_length_mm", "upper_shank_length_mm",
                               "lower_shank_length_mm", "tip_length_mm")))
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "the design has 1e+12 cases" in err and "h on 2 worker(s)" in err, err
    assert not (tmp_path / "out").exists()
