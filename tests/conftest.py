"""Shared fixtures, and how the suite runs on several pytest-xdist workers.

``make test`` runs ``pytest -n 2 --dist loadgroup`` (the Makefile; ``-n 0``: one process).
Each module is one xdist group, so its fixtures are built once, on one worker; the modules that
use one of :data:`SHARED_FIXTURES` form one group, so that session fixture is built once too.
The modules of :data:`LONGEST_FIRST` are handed out first, so no long module starts last and
leaves the other worker idle (the order changes no result). Each worker runs BLAS, OpenMP and
MKL (PARDISO) on one thread, as do the processes it starts, so two workers use the two cores
without oversubscribing them.
"""

from __future__ import annotations

import os
import subprocess
import sys

import chisel.geometry.mesh as mesh_module
import pytest
from chisel.geometry import ChiselParams
from chisel.geometry.source import parametric_source

#: Session fixtures worth building once per run: every module using one joins its xdist group.
SHARED_FIXTURES = ("drawing_source", "drawing_profile")
#: The longest test modules, longest first (measured with ``--durations``), run before the rest.
LONGEST_FIRST = ("test_sweep_dask.py", "test_study.py", "test_compare.py", "test_areas.py",
                 "test_measurement3d.py", "test_step.py", "test_step_certified.py",
                 "test_identify.py", "test_cache.py")
#: Threads per xdist worker, exported before the workers start (and so before numpy loads).
WORKER_THREADS = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


def _distributed(config: pytest.Config) -> bool:
    """True in the controller or a worker of an ``-n N`` (N > 0) run."""
    return bool(getattr(config.option, "numprocesses", None)) or "PYTEST_XDIST_WORKER" in os.environ


def pytest_configure(config: pytest.Config) -> None:
    """One BLAS/OpenMP/MKL thread per xdist worker (a value already set is kept); the groups
    handed out in collection order (xdist would sort them by their number of tests)."""
    if _distributed(config):
        for name, value in WORKER_THREADS.items():
            os.environ.setdefault(name, value)
        config.option.loadscopereorder = False


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """The longest modules first; one xdist group per module (or per shared fixture)."""
    if not _distributed(config):
        return
    rank = {name: k for k, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable within a module
    group = {}
    for item in items:
        shared = [f for f in SHARED_FIXTURES if f in item.fixturenames]
        if shared or item.path.name not in group:
            group[item.path.name] = shared[0] if shared else item.path.name
    for item in items:
        item.add_marker(pytest.mark.xdist_group(group[item.path.name]))


@pytest.fixture(autouse=True)
def _own_mesh_cache(tmp_path_factory, monkeypatch):
    """``$CHISEL_CACHE`` of every test: a fresh directory, never the user's cache."""
    monkeypatch.setenv("CHISEL_CACHE", str(tmp_path_factory.mktemp("chisel-cache")))


@pytest.fixture(scope="session")
def shared_mesh_cache(tmp_path_factory):
    """A mesh cache shared by the whole run, all xdist workers included.

    Its entries are keyed on everything that makes the mesh, and a second process asking for an
    entry being built waits for it (:mod:`chisel.geometry.cache`), so sharing it changes no mesh.
    """
    base = tmp_path_factory.getbasetemp()
    root = base.parent if "PYTEST_XDIST_WORKER" in os.environ else base
    path = root / "shared-mesh-cache"
    path.mkdir(exist_ok=True)
    return path


@pytest.fixture(scope="session")
def chisel() -> ChiselParams:
    """The default chisel."""
    return ChiselParams()


@pytest.fixture(scope="session")
def nominal_mesh(chisel, shared_mesh_cache):
    """The nominal chisel meshed by gmsh at h = 6 mm (deterministic, ~5k tets, seconds)."""
    return mesh_module.mesh_solid(parametric_source(chisel, "nominal"), h_mm=6.0, mesher="gmsh",
                                  cache_dir=shared_mesh_cache)


@pytest.fixture(scope="session")
def drawing_source(chisel):
    """The default drawing-faithful solid as a source, its A(z) sliced (slow: share it)."""
    source = parametric_source(chisel)
    assert source.sliced.samples > 0
    return source


@pytest.fixture(scope="session")
def drawing_profile(drawing_source):
    """A(z) sliced on the default drawing-faithful solid."""
    return drawing_source.sliced


@pytest.fixture
def counted(monkeypatch):
    """Count the real mesher runs behind ``mesh_solid``."""
    calls = []
    real = mesh_module.build_mesh

    def build(*args, **kwargs):
        calls.append(kwargs)
        return real(*args, **kwargs)

    monkeypatch.setattr(mesh_module, "build_mesh", build)
    return calls


@pytest.fixture
def live_pid():
    """The pid of a live process of this host (to hold a lock the test did not take)."""
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
    yield proc.pid
    proc.kill()
    proc.wait()
