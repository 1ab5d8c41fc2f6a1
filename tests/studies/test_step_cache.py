"""The data-only step cache: round trips, no code on load, faults, kills."""

from __future__ import annotations

import dataclasses
import json
import logging
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import MappingProxyType

import numpy as np
import pytest
import tolerances as tol
from chisel.fem3d.mesh import box_tet_mesh
from chisel.studies.codec import decode, encode
from chisel.studies.report.output import LOCK_NAME
from chisel.studies.steps import StepCache

HERE = Path(__file__).parents[1]
STUDY = HERE / "reliability_study.py"
SEEDS = (1, 2, 3)  #: kill-test seeds
VARYING = ("computed", "rejected")  #: results that say what was recomputed, not what was found


def _load_study():
    import importlib.util

    spec = importlib.util.spec_from_file_location("reliability_study", STUDY)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _same(a, b, rel: float = 0.0, abs_: float = 0.0) -> bool:
    """Equality of nested results (types too; arrays elementwise, NaN equal to NaN), floats
    to ``rel``/``abs_`` (0: exact)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and (
            np.allclose(a, b, rtol=rel, atol=abs_, equal_nan=True) if a.dtype.kind in "fc"
            else np.array_equal(a, b))
    if isinstance(a, float):
        return bool(np.isclose(a, b, rtol=rel, atol=abs_, equal_nan=True))
    if isinstance(a, dict | MappingProxyType):
        return list(a) == list(b) and all(_same(a[k], b[k], rel, abs_) for k in a)
    if isinstance(a, list | tuple):
        return len(a) == len(b) and all(_same(x, y, rel, abs_)
                                        for x, y in zip(a, b, strict=True))
    if dataclasses.is_dataclass(a):
        return all(_same(getattr(a, f.name), getattr(b, f.name), rel, abs_)
                   for f in dataclasses.fields(a))
    return a == b


def _recomputed_same(a: dict, b: dict) -> bool:
    """Results equal to what recomputing a step reproduces (RECOMPUTED_REL, _ABS)."""
    return _same(_strip(a), _strip(b), tol.RECOMPUTED_REL, tol.RECOMPUTED_ABS)


def _roundtrip(value):
    structure, arrays = encode(value)
    text = json.dumps(structure, allow_nan=True)
    return decode(json.loads(text), [np.array(a) for a in arrays])


@pytest.mark.parametrize("value", [
    None, True, 3, -0.0, float("nan"), float("inf"), 1 + 2j, "text", [1, (2, 3.5)],
    {1: "int key", (2, "a"): [None], "s": {"nested": np.float32(2.5)}},
    np.arange(6, dtype=np.int32).reshape(2, 3), np.array([1 + 1j, np.nan]), np.int64(7),
    np.bool_(True), MappingProxyType({"a": np.zeros(2)}), Path("renders/x.png"),
], ids=lambda v: type(v).__name__)
def test_codec_roundtrips_values_and_their_types(value):
    assert _same(_roundtrip(value), value)


def test_codec_roundtrips_nested_frozen_dataclasses_with_meshes():
    from chisel.studies.convergence.nested import LevelModes
    from chisel.studies.report.modeset import ModeSet
    from chisel.studies.report.render import RenderSet

    mesh = box_tet_mesh(width_mm=4, depth_mm=5, length_mm=20, cells=(1, 1, 3))
    modes = ModeSet(mesh=mesh, frequencies_hz=np.array([1.0, 2.0, 3.0]),
                    kinds=("axial", "torsional", "bending"),
                    axial_energy_fractions=np.array([0.9, 0.0, 0.1]),
                    damping_ratios=np.array([0.1, 0.05, 0.04]),
                    shapes_m=np.ones((3, mesh.n_points, 3)), damping_law="Rayleigh")
    renders = RenderSet(modes=modes, picked=(0, 2))
    value = {"renders": renders, "levels": [LevelModes(dofs=9, axial_hz=np.ones(2))]}
    back = _roundtrip(value)
    assert _same(back, value)
    assert isinstance(back["renders"].mesh.tags, MappingProxyType)
    with pytest.raises(dataclasses.FrozenInstanceError):
        back["levels"][0].dofs = 1


@dataclasses.dataclass
class _Outside:
    x: int = 1


@pytest.mark.parametrize("value", [_Outside(), np.array([object()]), {1, 2}, b"bytes"],
                         ids=["dataclass outside chisel", "object array", "set", "bytes"])
def test_codec_refuses_what_is_not_data(value):
    with pytest.raises(TypeError, match="codec"):
        encode(value)


@pytest.mark.parametrize("name", ["os:system", "subprocess:Popen", "chisel.geometry:make_params",
                                  "chiselx.evil:Thing", "collections:OrderedDict"])
def test_decoding_never_resolves_anything_but_a_chisel_dataclass(name):
    structure = {"t": "dataclass", "cls": name, "v": {}}
    with pytest.raises(ValueError, match="codec"):
        decode(structure, [])


def test_an_old_pickle_entry_is_ignored_and_never_unpickled(tmp_path):
    marker = tmp_path / "ran"

    class Payload:
        def __reduce__(self):
            return (Path.touch, (marker,))

    cache = StepCache(tmp_path)
    value, key = cache.run("x", lambda: {"a": 1.0}, inputs={}, code=("chisel.studies.steps",))
    (tmp_path / f"x-{key}.pkl").write_bytes(pickle.dumps(Payload()))
    for entry in tmp_path.glob("x-*.[jn]*"):
        entry.unlink()
    again = StepCache(tmp_path)
    assert again.run("x", lambda: {"a": 1.0}, inputs={}, code=("chisel.studies.steps",))[0] \
        == value
    assert again.computed == ["x"] and not marker.exists()


def _flip(path: Path, position: int) -> None:
    data = bytearray(path.read_bytes())
    data[position % len(data)] ^= 0x5A
    path.write_bytes(bytes(data))


def _number_position(text: str, rng: np.random.Generator) -> int:
    """A byte inside a number of the entry's structure (the float a silent flip would change)."""
    start = text.index('"structure"')
    digits = [i for i in range(start, len(text)) if text[i].isdigit()]
    return int(rng.choice(digits))


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """One uncorrupted run of the reliability study: (module, out dir, results)."""
    study = _load_study()
    out = tmp_path_factory.mktemp("clean")
    return study, out, study.run(out)


def _entries(out: Path) -> list[Path]:
    return sorted((out / ".cache").glob("*-*.json")) + sorted((out / ".cache").glob("*-*.npz"))


def _strip(results: dict) -> dict:
    return {k: v for k, v in results.items() if k not in VARYING}


def test_every_kind_of_entry_is_cached_data_only(clean):
    out = clean[1]
    names = {p.name.rsplit("-", 1)[0] for p in _entries(out)}
    assert names == {"paper", "converge-1d", "renders", "conv3d-p1-level0", "conv3d-p1-level1",
                     "conv3d-p1-level2", "conv3d-p2-level0", "conv3d-p2-level1"}
    assert not list((out / ".cache").glob("*.pkl"))
    for npz in (out / ".cache").glob("*.npz"):
        with np.load(npz, allow_pickle=False) as data:  # raises if any array needs pickle
            [data[k] for k in data.files]


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["json-number", "json-any", "npz", "truncate", "empty"])
def test_a_damaged_entry_is_recomputed_and_the_results_equal_a_clean_run(
        clean, tmp_path, caplog, kind):
    study, out, reference = clean
    rng = np.random.default_rng(len(kind))
    for entry in _entries(out):
        if (entry.suffix == ".json") != kind.startswith("json"):
            continue
        work = tmp_path / entry.stem / kind
        (work / ".cache").mkdir(parents=True)
        for p in (out / ".cache").iterdir():
            (work / ".cache" / p.name).write_bytes(p.read_bytes())
        target = work / ".cache" / entry.name
        data = target.read_bytes()
        if kind == "json-number":  # one digit changed: still valid JSON, a silent change
            i = _number_position(data.decode(), rng)
            target.write_bytes(data[:i] + str((int(chr(data[i])) + 1) % 10).encode()
                               + data[i + 1:])
        elif kind == "truncate":
            target.write_bytes(data[: len(data) // 2])
        elif kind == "empty":
            target.write_bytes(b"")
        else:
            _flip(target, int(rng.integers(len(data))))
        caplog.clear()
        with caplog.at_level(logging.WARNING, logger="chisel.studies.steps"):
            results = study.run(work)
        assert _recomputed_same(results, reference), entry.name
        step = entry.name.rsplit("-", 1)[0]
        if kind != "json-any" and kind != "npz":  # a flip may hit bytes no reader uses
            assert results["rejected"] == [step], (entry.name, results["rejected"])
            assert any("recomputing" in r.message for r in caplog.records)
        assert set(results["rejected"]) <= {step}
        assert study.run(work)["computed"] == [], "the recomputed entry is sound again"


def _killed_run(out: Path, delay_s: float) -> int:
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    proc = subprocess.Popen([sys.executable, str(STUDY), str(out)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(delay_s)
    proc.send_signal(signal.SIGKILL)
    return proc.wait()


@pytest.fixture(scope="module")
def uninterrupted_seconds(tmp_path_factory):
    out = tmp_path_factory.mktemp("timed")
    start = time.perf_counter()
    subprocess.run([sys.executable, str(STUDY), str(out)], check=True)
    return time.perf_counter() - start


@pytest.mark.slow
@pytest.mark.parametrize("seed", SEEDS)
def test_a_study_killed_at_a_random_point_resumes_to_the_same_results(
        clean, tmp_path, uninterrupted_seconds, seed):
    study, _, reference = clean
    delay = float(np.random.default_rng(seed).uniform(0.2, 1.0) * uninterrupted_seconds)
    _killed_run(tmp_path, delay)
    resumed = study.run(tmp_path)
    assert _recomputed_same(resumed, reference)
    assert resumed["rejected"] == []  # a killed write leaves no entry, never a bad one
    stray = [p for p in tmp_path.rglob(".*") if p.name != ".cache"]
    assert stray == [], f"left behind: {stray}"
    assert not (tmp_path / LOCK_NAME).exists()
