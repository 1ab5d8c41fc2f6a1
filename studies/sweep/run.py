r"""Running a sweep: serially, on a local Dask cluster of processes, or on an existing scheduler.

All three run the same code: the cases still to do are cut into tasks (one 3D case, or a chunk
of 1D-only cases), and each task is :func:`chisel.studies.sweep.case.run_chunk`, plain data in
and out. Serially the tasks run in this process in design order; on Dask they are submitted to
the cluster and collected as they finish. A worker that dies takes its task with it and the
scheduler gives the task to another worker (``distributed.scheduler.allowed-failures``, 3 by
default); a task lost more often than that is recorded as failed, not cached.

Every result is stored in the :class:`~chisel.studies.sweep.store.CaseStore` as it arrives
and the Parquet table is rewritten (atomically) at most every ``flush_s`` seconds and at the
end. Progress (done / failed / running, estimated time left) goes through logging.

Before any task starts, the peak memory of the largest 3D case (its third certified level) is
estimated by the one memory model (:mod:`chisel.studies.memory`) and compared with each
worker's memory limit.
"""

from __future__ import annotations

import contextlib
import logging
import math
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from chisel.geometry import ChiselParams
from chisel.geometry.cache import code_version
from chisel.geometry.solids import DEFAULT_KIND
from chisel.studies.sweep.case import CODE, CaseOptions, CaseResult, case_key, run_chunk
from chisel.studies.sweep.design import base_dict, design_cases
from chisel.studies.sweep.spec import SweepSpec
from chisel.studies.sweep.store import CaseStore, write_table

log = logging.getLogger(__name__)

#: Thread counts for BLAS, OpenMP and MKL (PARDISO) set in each worker process before it
#: imports numpy; :func:`run_chunk` also limits them with threadpoolctl.
THREAD_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
MAX_CHUNK = 200  #: most 1D-only cases in one task
#: The table is rewritten no sooner than this many times its last write time after it, so
#: rewriting a growing table costs at most ~1/_FLUSH_RATIO of the sweep's wall time.
_FLUSH_RATIO = 20.0


#: The driver's memory per case [bytes]: its peak grew 10 MB from 200 to 800 1D cases (17 kB
#: each: the payload with its key, the result, its table row), rounded up.
DRIVER_BYTES_PER_CASE = 20e3
#: Wall time of one case on one worker [s], for the estimate a refusal prints: a 1D case took
#: 2.6 ms in an 800-case serial run; a 3D case (certified at the spec's default h_mm, rtol)
#: about a minute.
CASE_SECONDS = {"1d": 3e-3, "3d": 60.0}


@dataclass(frozen=True, kw_only=True)
class RunOptions:
    """Where and how a sweep runs (none of this changes a result)."""

    workers: int = 2  #: local worker processes; 0 runs the cases in this process
    scheduler: str | None = None  #: address of an existing scheduler (``tcp://HOST:PORT``)
    memory_limit_gb: float | None = None  #: per local worker (None: Dask's share of the RAM)
    chunk_size: int = 0  #: 1D-only cases per task (0: about 8 tasks per worker)
    flush_s: float = 2.0  #: least time between two rewrites of the table [s]
    cache_dir: str | None = None  #: mesh cache of the workers (None: ``$CHISEL_CACHE``)
    #: bound of the driver's memory [GB] (None: half the machine's available memory)
    max_memory_gb: float | None = None

    def __post_init__(self) -> None:
        if self.workers < 0:
            raise ValueError(f"workers must be >= 0, got {self.workers}")
        if self.chunk_size < 0:
            raise ValueError(f"chunk_size must be >= 0, got {self.chunk_size}")
        if self.memory_limit_gb is not None and not self.memory_limit_gb > 0:
            raise ValueError(f"memory_limit_gb must be > 0 GB, got {self.memory_limit_gb}")


@dataclass(frozen=True, kw_only=True)
class SweepRun:
    """The outcome of :func:`run_sweep`."""

    results: tuple[CaseResult, ...]  #: one per case, by design index
    computed: int  #: cases computed in this run
    loaded: int  #: cases loaded from the cache
    lost: int  #: cases whose task the cluster lost (recorded failed, not cached)
    seconds: float  #: wall time [s]
    workers: int  #: worker threads used (1 serially)
    table: Path  #: the Parquet table

    @property
    def failed(self) -> int:
        """Cases recorded as failed."""
        return sum(r.status != "ok" for r in self.results)


def case_options(spec: SweepSpec, run: RunOptions, index: int) -> CaseOptions:
    """The options of case ``index``: 3D only if the spec asks for it on that case."""
    run_3d = spec.with_3d and (spec.cases_3d is None or index < spec.cases_3d)
    return CaseOptions(n_axial=spec.n_axial, run_3d=run_3d, h_mm=spec.h_mm, rtol=spec.rtol,
                       damping=spec.damping, cache_dir=run.cache_dir,
                       run_informed=spec.with_informed, informed=spec.informed)


def case_payloads(spec: SweepSpec, base: ChiselParams) -> list[dict[str, Any]]:
    """Every case as data ``{index, key, values, params, kind}`` (no validation of the chisel)."""
    out, code = [], code_version(*CODE)
    for case in design_cases(spec):
        params = base_dict(base) | {k: v for k, v in case.values.items() if k != "kind"}
        kind = str(case.values.get("kind", DEFAULT_KIND))
        options = case_options(spec, RunOptions(), case.index)
        out.append({"index": case.index, "values": dict(case.values), "params": params,
                    "kind": kind, "key": case_key(params, kind, options, code=code)})
    return out


def estimated_case_gb(spec: SweepSpec, payloads: Sequence[dict[str, Any]]) -> float:
    """Estimated peak memory of the largest 3D case [GB] (0 without 3D): the third certified
    level's P2 solve (:func:`chisel.studies.memory.check_certified`'s model)."""
    from chisel.geometry.mesh import estimate_graded_dofs
    from chisel.geometry.source import parametric_source
    from chisel.studies.convergence.certified import H_RATIO
    from chisel.studies.memory import solve_gb

    worst = 0.0
    for case in payloads:
        if not case_options(spec, RunOptions(), case["index"]).run_3d:
            continue
        try:
            source = parametric_source(ChiselParams(**case["params"]), case["kind"])
        except ValueError:
            continue  # an invalid chisel fails at once, with no mesh
        third = estimate_graded_dofs(source, h_mm=spec.h_mm / H_RATIO**2)
        worst = max(worst, solve_gb(third, 2))
    return worst


def check_size(spec: SweepSpec, run: RunOptions) -> None:
    """Refuse a design whose case records do not fit this process's memory bound, before any
    case is made; the message gives the count and the estimated memory and time."""
    from chisel.studies.memory import memory_bound

    count = spec.case_count
    need = count * DRIVER_BYTES_PER_CASE / 1e9
    bound = memory_bound(run.max_memory_gb)
    if need <= bound:
        return
    n_3d = count if spec.cases_3d is None else min(count, spec.cases_3d)
    seconds = (count * CASE_SECONDS["1d"]
               + (n_3d * CASE_SECONDS["3d"] if spec.with_3d else 0.0)) / max(run.workers, 1)
    raise ValueError(f"the design has {count:.3g} cases: their records alone need ~{need:.3g} GB "
                     f"> --max-memory-gb {bound:.3g} GB, and they would take ~{seconds / 3600:.3g} "
                     f"h on {max(run.workers, 1)} worker(s); sweep fewer values or samples")


def check_memory(need_gb: float, limits_gb: Sequence[float], *, h_mm: float) -> None:
    """Refuse (``ValueError``) if a 3D case of ``need_gb`` exceeds any worker's limit."""
    if need_gb > 0 and min(limits_gb) < need_gb:
        raise ValueError(f"a 3D case at h_mm = {h_mm:g} mm needs about {need_gb:.2f} GB, but a "
                         f"worker's memory limit is {min(limits_gb):.2f} GB: give the workers "
                         "more memory (--memory-limit-gb) or fewer of them, or a coarser h_mm")


def worker_limits_gb(client: Any) -> list[float]:
    """Each worker's memory limit [GB] (no limit: the host's total memory)."""
    import psutil

    workers = client.scheduler_info()["workers"].values()
    total = psutil.virtual_memory().total / 1e9
    return [w["memory_limit"] / 1e9 if w.get("memory_limit") else total for w in workers]


@contextlib.contextmanager
def _quiet_distributed() -> Iterator[None]:
    """Hold distributed's own INFO chatter (cluster start and stop) back for the block."""
    logger = logging.getLogger("distributed")
    saved = logger.level
    logger.setLevel(logging.WARNING)
    try:
        yield
    finally:
        logger.setLevel(saved)


@contextlib.contextmanager
def dask_client(run: RunOptions) -> Iterator[Any]:
    """A client of ``run.scheduler``, of a new LocalCluster, or None (serial)."""
    if run.scheduler is None and run.workers == 0:
        yield None
        return
    from distributed import Client, LocalCluster

    if run.scheduler is not None:
        with Client(run.scheduler, timeout="20s") as client:
            client.wait_for_workers(1, timeout=60)
            yield client
        return
    limit = "auto" if run.memory_limit_gb is None else f"{run.memory_limit_gb}GB"
    with _quiet_distributed(), LocalCluster(
            n_workers=run.workers, threads_per_worker=1, processes=True, memory_limit=limit,
            dashboard_address=None, env=THREAD_ENV, silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as client:
        yield client


def make_tasks(spec: SweepSpec, run: RunOptions, pending: list[dict[str, Any]],
               threads: int) -> list[list[dict[str, Any]]]:
    """Cut the cases to compute into tasks: each 3D case alone, 1D-only ones in chunks."""
    three = [[c] for c in pending if case_options(spec, run, c["index"]).run_3d]
    one = [c for c in pending if not case_options(spec, run, c["index"]).run_3d]
    size = run.chunk_size or min(MAX_CHUNK, max(1, math.ceil(len(one) / (8 * threads))))
    return three + [one[i:i + size] for i in range(0, len(one), size)]


def _execute(tasks: list[list[dict]], spec: SweepSpec, run: RunOptions,
             client: Any) -> Iterator[tuple[list[dict], list[dict] | BaseException]]:
    """Yield (task, its results or the exception that lost it) as tasks finish."""
    if client is None:
        for task in tasks:
            yield task, run_chunk(task, case_options(spec, run, task[0]["index"]))
        return
    from distributed import as_completed

    futures = {client.submit(run_chunk, task, case_options(spec, run, task[0]["index"]),
                             key=f"chisel-sweep-{task[0]['key']}-{task[0]['index']}-{len(task)}"
                             ): task  # the index too: equal cases (same key) are two tasks
               for task in tasks}
    for future in as_completed(futures):
        try:
            yield futures[future], future.result()
        except Exception as err:  # the cluster lost this task (e.g. KilledWorker)
            yield futures[future], err
        future.release()


class _Progress:
    """Counts done / failed / running and logs them with the estimated time left."""

    def __init__(self, total: int, loaded: int, threads: int) -> None:
        self.total, self.threads = total, threads
        self.done, self.failed, self.computed = loaded, 0, 0
        self.start, self.last = time.perf_counter(), 0.0

    def update(self, results: Sequence[CaseResult], pending_tasks: Sequence[int]) -> None:
        """Count ``results`` (just finished); ``pending_tasks``: case counts of the rest."""
        self.done += len(results)
        self.computed += len(results)
        self.failed += sum(r.status != "ok" for r in results)
        now = time.perf_counter()
        if now - self.last < 0.5 and self.done < self.total:
            return
        self.last = now
        running = sum(sorted(pending_tasks)[-self.threads:]) if pending_tasks else 0
        rate = self.computed / max(now - self.start, 1e-9)
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        log.info("%d done, %d failed, %d running, ETA %s", self.done, self.failed, running,
                 "-" if not math.isfinite(eta) else f"{eta:.0f} s",
                 extra={"progress": ("sweep", self.done, self.total)})


def _lost(task: list[dict], err: BaseException) -> list[CaseResult]:
    """Failed results for the cases of a task the cluster lost."""
    text = f"lost by the cluster: {type(err).__name__}: {err}".replace("\n", " ")
    return [CaseResult(key=c["key"], index=c["index"], values=c["values"], status="failed",
                       error=text) for c in task]


def _limits(client: Any) -> tuple[list[float], int]:
    """The workers' memory limits [GB] and thread count (this process if serial)."""
    if client is None:
        import psutil

        return [psutil.virtual_memory().available / 1e9], 1
    threads = sum(w["nthreads"] for w in client.scheduler_info()["workers"].values())
    return worker_limits_gb(client), threads


def _collect(tasks: list[list[dict]], spec: SweepSpec, run: RunOptions, client: Any,
             store: CaseStore, results: dict[int, CaseResult], progress: _Progress) -> int:
    """Run ``tasks``, storing each result and updating ``results``; return the cases lost."""
    remaining = {id(t): len(t) for t in tasks}
    last_flush, lost, write_s = time.perf_counter(), 0, 0.0
    for task, outcome in _execute(tasks, spec, run, client):
        remaining.pop(id(task))
        if isinstance(outcome, BaseException):
            finished = _lost(task, outcome)
            lost += len(finished)
        else:
            finished = [CaseResult.from_dict(d) for d in outcome]
            store.store(finished)
        results.update({r.index: r for r in finished})
        progress.update(finished, list(remaining.values()))
        if time.perf_counter() - last_flush > max(run.flush_s, _FLUSH_RATIO * write_s):
            started = time.perf_counter()
            write_table(results.values(), store.root.parent / "cases.parquet",
                        n_axial=spec.n_axial)
            last_flush = time.perf_counter()
            write_s = last_flush - started
    return lost


def run_sweep(spec: SweepSpec, base: ChiselParams, *, out: str | Path,
              run: RunOptions = RunOptions()) -> SweepRun:
    """Run every case of ``spec`` around ``base`` not already in ``OUT/cases``.

    Writes ``OUT/cases/<hash>.json`` per finished task and ``OUT/cases.parquet``; returns the
    results of every case (computed, loaded or lost) by design index.
    """
    out = Path(out)
    start = time.perf_counter()
    check_size(spec, run)
    payloads = case_payloads(spec, base)
    store = CaseStore(out / "cases")
    results = {c["index"]: r for c in payloads if (r := store.load(c["key"])) is not None}
    pending = [c for c in payloads if c["index"] not in results]
    need = estimated_case_gb(spec, pending)
    table = out / "cases.parquet"
    with dask_client(run) as client:
        limits, threads = _limits(client)
        check_memory(need, limits, h_mm=spec.h_mm)
        tasks = make_tasks(spec, run, pending, threads)
        log.info("sweep: %d cases (%d from the cache), %d tasks on %d worker thread(s)",
                 len(payloads), len(results), len(tasks), threads)
        progress = _Progress(len(payloads), len(results), threads)
        try:
            lost = _collect(tasks, spec, run, client, store, results, progress)
        finally:
            write_table(results.values(), table, n_axial=spec.n_axial)
    return SweepRun(results=tuple(results[i] for i in sorted(results)),
                    computed=len(payloads) - store.loaded - lost, loaded=store.loaded,
                    lost=lost, seconds=time.perf_counter() - start, workers=threads,
                    table=table)


__all__ = ["RunOptions", "SweepRun", "case_payloads", "check_memory", "check_size",
           "estimated_case_gb", "run_sweep"]
