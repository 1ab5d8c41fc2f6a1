"""Sweeps on Dask: same numbers as serially, killed workers, interrupted runs, failed cases.

Cheap by design: one LocalCluster for the module, 1D for almost every case, and one 3D case of
the nominal solid certified from a coarse level (h0 = 12 mm, 9k–29k P2 DOFs), meshed once for
every run.
"""

from __future__ import annotations

import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from chisel.geometry import ChiselParams
from chisel.geometry.source import parametric_source
from chisel.studies.cli import main
from chisel.studies.sweep.case import CaseResult
from chisel.studies.sweep.run import THREAD_ENV, RunOptions, run_sweep
from chisel.studies.sweep.spec import parse_spec
from chisel.studies.sweep.store import CaseStore, read_table
from tolerances import SWEEP_1D_REL, SWEEP_3D_REL

SMALL_TOML = """[sweep]
design = "grid"
models = ["1d", "3d"]
h_mm = 12.0
cases_3d = 1
[sweep.parameters]
ram_length_mm = [130.0, 145.0, 160.0]
tip_length_mm = [25.0, 35.0]
kind = ["nominal"]
"""
SMALL = {"sweep": {"design": "grid", "models": ["1d", "3d"], "h_mm": 12.0, "cases_3d": 1,
                   "parameters": {"ram_length_mm": [130.0, 145.0, 160.0],
                                  "tip_length_mm": [25.0, 35.0], "kind": ["nominal"]}}}
ONE_D = ("f15_hz", "f1d_hz", "xi_15", "xi_1d")
THREE_D = ("f3d_hz", "f3d_error_hz", "gap15_rel", "gap1d_rel", "xi_3d", "neighbour_hz")
INTERRUPTED = 600  #: cases of the interrupted sweep
#: Each of its cases made this much slower [s] (a 1D case takes ~3 ms), so that Ctrl-C lands
#: mid-run on a fast machine and on a loaded one (0.01 s let a CI run finish all 600 before
#: the poll saw ten): 600 cases then take at least 30 s; the test stops it after ten.
CASE_DELAY_S = 0.05
#: The interrupted sweep: ``chisel sweep`` with every case delayed by CASE_DELAY_S, and
#: SIGINT handled as in a terminal (a runner started in the background passes it ignored)
SLOW_SWEEP = ("import signal, sys, time; signal.signal(signal.SIGINT, signal.default_int_handler); "
              "import chisel.studies.sweep.case as c; real = c.run_case; "
              "c.run_case = lambda *a, **k: (time.sleep({delay}), real(*a, **k))[1]; "
              "from chisel.studies.cli import main; sys.exit(main(sys.argv[1:]))")


@pytest.fixture(scope="module")
def meshes(tmp_path_factory) -> str:
    """One mesh cache for every sweep here, so serial and Dask runs solve the same meshes."""
    return str(tmp_path_factory.mktemp("sweep-meshes"))


@pytest.fixture(scope="module")
def serial(tmp_path_factory, meshes):
    """The small sweep (6 cases, the first with 3D from h0 = 12 mm) run in this process."""
    out = tmp_path_factory.mktemp("sweep-serial")
    return run_sweep(parse_spec(SMALL), ChiselParams(), out=out,
                     run=RunOptions(workers=0, cache_dir=meshes))


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster of 2 worker processes (one thread each) and a client on it, per module."""
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None, env=THREAD_ENV) as c, Client(c) as client:
        yield client


def assert_same(a, b) -> None:
    """Two runs' results agree: 1D to SWEEP_1D_REL, 3D to SWEEP_3D_REL."""
    assert [r.index for r in a] == [r.index for r in b]
    for x, y in zip(a, b, strict=True):
        assert (x.status, x.values, x.key, x.dofs_3d) == (y.status, y.values, y.key, y.dofs_3d)
        assert x.neighbour_kind == y.neighbour_kind
        for name, tol in [(n, SWEEP_1D_REL) for n in ONE_D] + [(n, SWEEP_3D_REL)
                                                               for n in THREE_D]:
            u, v = getattr(x, name), getattr(y, name)
            assert len(u) == len(v), name
            for p, q in zip(u, v, strict=True):
                assert math.isclose(p, q, rel_tol=tol, abs_tol=tol * 1e-3), (name, p, q)
        assert math.isclose(x.mass_kg, y.mass_kg, rel_tol=SWEEP_1D_REL)


def _wait_for_cases(root: Path, n: int, timeout: float = 300.0) -> None:
    """Wait until the store under ``root`` holds at least ``n`` finished cases."""
    start = time.monotonic()
    while len(CaseStore(root).keys()) < n:
        assert time.monotonic() - start < timeout, "sweep made no progress"
        time.sleep(0.02)


@pytest.mark.slow
def test_local_cluster_gives_the_serial_numbers(serial, cluster, meshes, tmp_path):
    assert serial.computed == 6 and serial.failed == 0
    assert [bool(r.f3d_hz) for r in serial.results] == [True] + [False] * 5
    par = run_sweep(parse_spec(SMALL), ChiselParams(), out=tmp_path,
                    run=RunOptions(scheduler=cluster.scheduler.address, cache_dir=meshes))
    assert_same(serial.results, par.results)
    assert par.workers == 2
    workers = {r.worker for r in par.results}
    assert len(workers) == 2 and not any(w.endswith(f":{os.getpid()}") for w in workers)
    rows = read_table(par.table)
    assert sorted(r["index"] for r in rows) == list(range(6))


@pytest.mark.slow
def test_three_d_error_bar_holds_a_finer_solve(serial, meshes):
    """The certified bar of the case contains P2 on the next, finer level (h = 6/sqrt(2) mm)."""
    from chisel.studies.convergence.certified import CertifyOptions, single_level

    case = serial.results[0]
    p = ChiselParams().with_values(**{k: v for k, v in case.values.items() if k != "kind"})
    fine = single_level(parametric_source(p, "nominal"), h_mm=6.0 / 2**0.5,
                        options=CertifyOptions(n_axial=4),
                        cache_dir=meshes).axial.axial_frequencies_hz
    for f, err, ref in zip(case.f3d_hz, case.f3d_error_hz, fine, strict=True):
        assert abs(f - ref) <= err, (f, err, ref)


@pytest.mark.slow
def test_gaps_are_analysed_only_when_every_case_ran_3d(serial):
    from chisel.studies.sweep.analysis import outputs

    spec = parse_spec(SMALL)
    assert {n for n, _ in outputs(spec, serial.results)} == {"f15_hz", "f1d_hz"}
    assert {"f3d_hz", "gap15_rel", "gap1d_rel"} <= {n for n, _ in outputs(spec,
                                                                         serial.results[:1])}
    first = serial.results[0]
    assert first.gap15_rel[3] == pytest.approx(first.f15_hz[3] / first.f3d_hz[3] - 1, rel=1e-12)


def test_an_interrupted_sweep_resumes_from_its_cache(tmp_path):
    ranges = {"ram_length_mm": {"min": 120.0, "max": 160.0},
              "tip_length_mm": {"min": 20.0, "max": 40.0}}
    spec = tmp_path / "s.toml"
    spec.write_text(f'[sweep]\ndesign = "lhs"\nsamples = {INTERRUPTED}\nseed = 2\n'
                    '[sweep.parameters]\nram_length_mm = { min = 120.0, max = 160.0 }\n'
                    'tip_length_mm = { min = 20.0, max = 40.0 }\n')
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-c", SLOW_SWEEP.format(delay=CASE_DELAY_S),
                             "sweep", str(spec), "--out", str(out), "--workers", "0",
                             "--chunk-size", "5", "--quiet"])
    try:
        _wait_for_cases(out / "cases", 10)
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
    finally:
        proc.kill()
    done = CaseStore(out / "cases").keys()
    assert 10 <= len(done) < INTERRUPTED, len(done)
    partial = read_table(out / "cases.parquet")  # the table of the interrupted run is whole
    assert {r["key"] for r in partial} <= done
    run = run_sweep(parse_spec({"sweep": {"design": "lhs", "samples": INTERRUPTED, "seed": 2,
                                          "parameters": ranges}}),
                    ChiselParams(), out=out, run=RunOptions(workers=0))
    assert run.loaded == len(done) and run.computed == INTERRUPTED - len(done)
    assert run.failed == 0
    rows = read_table(run.table)
    assert sorted(r["index"] for r in rows) == list(range(INTERRUPTED))
    assert len({r["key"] for r in rows}) == INTERRUPTED


def test_a_failing_case_is_recorded_and_the_others_run(tmp_path):
    spec = parse_spec({"sweep": {"design": "grid", "parameters": {
        "clamp_length_mm": [0.0, 10.0, 35.0], "ram_length_mm": [130.0, 150.0]}}})
    run = run_sweep(spec, ChiselParams(), out=tmp_path, run=RunOptions(workers=0))
    status = [r.status for r in run.results]
    assert status == ["ok", "ok", "ok", "ok", "failed", "failed"]
    rows = read_table(run.table)
    assert "clamp_length_mm must be < tip_length_mm" in rows[4]["error"]
    assert all(r["error"] == "" and math.isfinite(r["f15_hz_1"]) for r in rows[:4])
    again = run_sweep(spec, ChiselParams(), out=tmp_path, run=RunOptions(workers=0))
    assert again.loaded == 6 and again.computed == 0  # a case's own failure is its result


def test_a_three_d_case_too_big_for_the_workers_is_refused(tmp_path):
    spec = parse_spec({"sweep": {"design": "grid", "models": ["1d", "3d"], "h_mm": 4.0,
                                 "parameters": {"ram_length_mm": [130.0, 150.0]}}})
    with pytest.raises(ValueError, match=r"worker's memory limit is 0\.30 GB"):
        run_sweep(spec, ChiselParams(), out=tmp_path,
                  run=RunOptions(workers=1, memory_limit_gb=0.3))
    assert not CaseStore(tmp_path / "cases").keys()  # refused before any case ran


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_a_hand_started_cluster_gives_the_serial_numbers(serial, meshes, tmp_path):
    """``dask scheduler`` + ``dask worker`` on loopback, driven by ``chisel sweep --scheduler``."""
    dask = [sys.executable, "-m", "dask"]  # the `dask` command of this interpreter
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], stderr=subprocess.DEVNULL)]
    try:
        procs.append(subprocess.Popen([*dask, "worker", address, "--nworkers", "2", "--nthreads",
                                       "1", "--no-dashboard"], stderr=subprocess.DEVNULL))
        spec = tmp_path / "s.toml"
        spec.write_text(SMALL_TOML)
        out = tmp_path / "out"
        assert main(["sweep", str(spec), "--out", str(out), "--scheduler", address,
                     "--mesh-cache", meshes, "--quiet"]) == 0
    finally:
        for p in procs[::-1]:
            p.terminate()
            p.wait(timeout=30)
    store = CaseStore(out / "cases")
    missing = CaseResult(key="", index=-1, values={}, status="missing")
    loaded = [store.load(r.key) or missing for r in serial.results]
    assert_same(serial.results, loaded)
    assert all(r.worker and not r.worker.endswith(f":{os.getpid()}") for r in loaded)


def test_equal_cases_on_a_cluster_each_get_their_row(cluster, tmp_path):
    """Two cases with the same key (a Sobol column of one level repeats its base points)."""
    spec = parse_spec({"sweep": {"design": "grid", "parameters": {
        "ram_length_mm": [130.0, 130.0, 150.0]}}})
    run = run_sweep(spec, ChiselParams(), out=tmp_path,
                    run=RunOptions(scheduler=cluster.scheduler.address, chunk_size=1))
    assert [r.index for r in run.results] == [0, 1, 2] and run.failed == 0
    assert run.results[0].key == run.results[1].key
    assert run.results[0].f1d_hz == run.results[1].f1d_hz


ONE_D_GRID = {"sweep": {"design": "grid", "parameters": {
    "ram_length_mm": [120.0 + 1.0 * i for i in range(40)],
    "tip_length_mm": [22.0 + 0.3 * i for i in range(50)]}}}


@pytest.mark.slow
def test_a_killed_worker_loses_no_case(cluster, tmp_path):
    """Last in the module: the nanny restarts the killed worker; the cluster is not reused."""
    spec = parse_spec(ONE_D_GRID)
    box = {}
    runner = threading.Thread(target=lambda: box.update(run=run_sweep(
        spec, ChiselParams(), out=tmp_path, run=RunOptions(
            scheduler=cluster.scheduler.address, chunk_size=20))))
    runner.start()
    _wait_for_cases(tmp_path / "cases", 20)
    busy = {w: keys for w, keys in cluster.processing().items() if keys}
    assert busy, "no worker was running a task"
    victim = next(iter(busy))
    pid = cluster.run(os.getpid, workers=[victim])[victim]
    os.kill(pid, signal.SIGKILL)
    runner.join(timeout=600)
    run = box["run"]
    assert run.lost == 0 and run.failed == 0 and len(run.results) == 2000
    rows = read_table(run.table)
    assert sorted(r["index"] for r in rows) == list(range(2000))
