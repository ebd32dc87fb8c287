"""Where the runs of many batches are computed: this machine's cores, or a Dask cluster.

A *job* is one batch, ``(task, config, runs, trials, seed)`` -- a cell of a grid, or of a
calibration screen. Its runs are independent (run ``i`` depends only on ``(seed, i)``,
:mod:`somrl.seeds`), so an engine may compute them anywhere, in any order and in any
grouping, and the results are bitwise those of :func:`somrl.runner.run_batch`. A run of any method is
run through the method's base class (:class:`somrl.method.Method`: ``prepare`` and ``run_one``).

* :class:`LocalEngine`: one pool of threads (the compiled runner releases the GIL) over the runs
  of every job, the most expensive first, so the cores stay busy to the end.
* :class:`DaskEngine` (the ``[cluster]`` extra, ``dask.distributed``): the runs, in chunks, are
  tasks on a cluster's workers -- a scheduler at an address, or a ``LocalCluster`` started for
  the session. Workers only compute and return arrays; the caller (e.g. the result store) is
  the only writer. A chunk lost with its worker is recomputed by Dask on another.

Both call ``on_job(index, result)`` as each job completes (in completion order) and
``on_runs(n)`` with the number of runs finished so far. :func:`run_many` runs a list of batches
on an engine and returns them as :class:`~somrl.runner.batch.BatchResult`.
"""

from __future__ import annotations

import math
import os
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from somrl.learner.config import LearnerConfig
from somrl.peers import config_from_dict
from somrl.runner import estimate
from somrl.runner.pool import run_threads
from somrl.runner.results import BatchResult, check_count, check_run_arguments
from somrl.tasks import Task, get_task

__all__ = ["Job", "JobResult", "ENGINES", "LocalEngine", "DaskEngine", "make_engine", "compute_runs",
           "load_kernels", "run_many"]

ENGINES = ("local", "dask")


@dataclass(frozen=True)
class Job:
    """One batch of runs: ``runs`` runs of ``trials`` trials of ``task`` with ``config``, a
    :class:`~somrl.learner.LearnerConfig` or another method's configuration (:mod:`somrl.peers`).
    Its runs are runs ``first_run .. first_run + runs - 1`` of a batch seeded with ``seed``;
    ``keep_first``: keep what its first run's ``run_one`` returns (Hougen's trained system;
    :class:`LocalEngine` only)."""

    task: Task
    config: LearnerConfig
    runs: int
    trials: int
    seed: int
    first_run: int = 0
    keep_first: bool = False

    @classmethod
    def make(cls, task: Task | str, config: LearnerConfig, runs: int, trials: int | None, seed: int,
             first_run: int = 0, keep_first: bool = False) -> Job:
        task = get_task(task)
        return cls(task, config, int(runs), task.trials if trials is None else int(trials), int(seed),
                   int(first_run), bool(keep_first))

    def cost(self) -> float:
        """A relative cost of one run (the method's ``cost``), to start the longest first."""
        return self.config.cost(self.task, self.trials)


@dataclass
class JobResult:
    """A job's outcomes, ``success[run, trial]`` and ``lengths[run, trial]``, and the seconds its
    runs took to compute, summed (``compute_seconds``: the job's cost on one core, the runs' own CPU time for
    a compiled method, :func:`run_clock`), and from its
    first run's start (or submission, on a cluster) to its last run's end on the caller's clock
    (``wall_seconds``)."""

    success: np.ndarray
    lengths: np.ndarray
    compute_seconds: float
    wall_seconds: float
    first_system: object | None = None  # with Job.keep_first: what the first run's run_one returned

    def batch_result(self, job: Job) -> BatchResult:
        """The job's outcomes as a :class:`~somrl.runner.results.BatchResult` (with the first run's
        system where the job kept it)."""
        return BatchResult(job.task.name, job.config, job.seed, self.success, self.lengths, self.first_system,
                           compute_seconds=self.compute_seconds)


def run_clock(config) -> Callable[[], float]:
    """The clock a run's compute seconds are read on: the thread's CPU time for a compiled method (its runs
    hold their thread, so a busy machine does not inflate their cost), else the wall clock (SB3's runs work in
    a process of their own, whose time the calling thread does not spend)."""
    return time.thread_time if getattr(config, "compiled", False) else time.perf_counter


def load_kernels(config, prepared, seed: int) -> None:
    """One untimed trial of run 0 of a compiled method, so that the seconds measured after it are
    the runs' own and not the loading (or compiling) of its kernels. A run depends only on
    ``(seed, run)``, so this changes no outcome. A method that is not compiled (SB3) is left alone."""
    if getattr(config, "compiled", False):
        config.run_one(prepared, seed, 0, 1, np.zeros(1, dtype=np.bool_), np.zeros(1, dtype=np.int64))


def compute_runs(task: dict, config: dict, trials: int, seed: int, first: int, count: int, method: str
                 ) -> tuple[np.ndarray, np.ndarray, float]:
    """Runs ``first .. first + count - 1`` of a job, one after another on one thread:
    ``(success, lengths, seconds)``, the seconds without the kernels' loading (:func:`run_clock`'s). Plain arguments
    (dicts and a method name, :mod:`somrl.peers`), so a cluster's workers can run it."""

    t = Task.from_dict(task)
    cfg = config_from_dict(method, config)
    prepared = cfg.prepare(t)
    success = np.zeros((count, trials), dtype=np.bool_)
    lengths = np.zeros((count, trials), dtype=np.int64)
    load_kernels(cfg, prepared, seed)
    clock = run_clock(cfg)
    t0 = clock()
    for k in range(count):
        cfg.run_one(prepared, seed, first + k, trials, success[k], lengths[k])
    return success, lengths, clock() - t0


class _Assembler:
    """Collects the pieces of each job and hands over each job once it is whole."""

    def __init__(self, jobs: Sequence[Job], on_job, on_runs) -> None:
        self.jobs = list(jobs)
        self.success = [np.zeros((j.runs, j.trials), dtype=np.bool_) for j in self.jobs]
        self.lengths = [np.zeros((j.runs, j.trials), dtype=np.int64) for j in self.jobs]
        self.left = [j.runs for j in self.jobs]
        self.compute = [0.0] * len(self.jobs)
        self.started = [math.inf] * len(self.jobs)
        self.on_job, self.on_runs = on_job, on_runs
        self.done_runs = 0
        self.first: list = [None] * len(self.jobs)
        expect = getattr(on_runs, "expect", None)  # a progress display: told the total first
        if expect is not None:
            expect(sum(j.runs for j in self.jobs))
        self.results: list[JobResult | None] = [None] * len(self.jobs)

    def start(self, b: int) -> None:
        self.started[b] = min(self.started[b], time.perf_counter())

    def add(self, b: int, first: int, n: int, seconds: float, success: np.ndarray | None = None,
            lengths: np.ndarray | None = None) -> None:
        """Runs ``first .. first + n - 1`` of job ``b`` are in: copied from ``success``/``lengths``
        if given (a cluster's results), else already written in place (the local pool)."""
        if success is not None:
            self.success[b][first:first + n] = success
            self.lengths[b][first:first + n] = lengths
        self.compute[b] += seconds
        self.left[b] -= n
        self.done_runs += n
        estimate.run_done(self.jobs[b], n, seconds)
        if self.on_runs:
            self.on_runs(self.done_runs)
        if self.left[b] == 0:
            started = self.started[b] if math.isfinite(self.started[b]) else time.perf_counter() - seconds
            result = JobResult(self.success[b], self.lengths[b], self.compute[b], time.perf_counter() - started,
                               self.first[b])
            self.results[b] = result
            if self.on_job:
                self.on_job(b, result)


class LocalEngine:
    """The runs of every job in one pool of ``threads`` threads (default: all cores), the most
    expensive job's first; a job is handed over as soon as its last run is done."""

    name = "local"

    def __init__(self, threads: int | None = None) -> None:
        self.threads = (os.cpu_count() or 1) if threads is None else check_count("threads", threads)

    def __enter__(self) -> LocalEngine:
        return self

    def __exit__(self, *exc) -> None:
        pass

    def run(self, jobs: Sequence[Job], on_job: Callable[[int, JobResult], None] | None = None,
            on_runs: Callable[[int], None] | None = None) -> list[JobResult]:
        acc = _Assembler(jobs, on_job, on_runs)
        prepared = [job.config.prepare(job.task) for job in acc.jobs]
        for job, p in zip(acc.jobs, prepared):
            job.config.compile_ahead(job.task, p, self.threads)
            load_kernels(job.config, p, job.seed)
        estimate.plan(acc.jobs, self.threads)
        clocks = [run_clock(job.config) for job in acc.jobs]
        order = sorted(((b, i) for b, job in enumerate(acc.jobs) for i in range(job.runs)),
                       key=lambda bi: -acc.jobs[bi[0]].cost())

        def one(b: int, i: int) -> tuple[int, int, float]:
            acc.start(b)
            job = acc.jobs[b]
            clock = clocks[b]
            t0 = clock()
            out = job.config.run_one(prepared[b], job.seed, job.first_run + i, job.trials, acc.success[b][i],
                                     acc.lengths[b][i])
            if job.keep_first and i == 0:
                acc.first[b] = out
            return b, i, clock() - t0

        run_threads(one, order, self.threads, on_done=lambda k, bis: acc.add(bis[0], bis[1], 1, bis[2]))
        return acc.results  # type: ignore[return-value]

    def map(self, fn: Callable, calls: Sequence[tuple]) -> list:
        """``[fn(*args) for args in calls]``, computed on the pool's threads (``fn`` should be a
        compiled kernel's caller that releases the GIL), in the order of ``calls``."""
        return run_threads(fn, calls, self.threads)


class DaskEngine:
    """The runs of every job as tasks on a Dask cluster (``dask.distributed``).

    ``scheduler``: the address of a running scheduler (``tcp://host:8786``); ``None`` starts a
    ``LocalCluster`` of ``workers`` single-threaded worker processes (default: all cores) for the
    session. ``chunk``: runs per task (default: about 16 tasks per worker thread, a job's runs
    never split finer than needed). ``timeout``: seconds to reach the scheduler and hear it answer before giving up (8).
    """

    name = "dask"

    def __init__(self, scheduler: str | None = None, workers: int | None = None, chunk: int | None = None,
                 timeout: float = 8.0) -> None:
        for name, value in (("workers", workers), ("chunk", chunk)):
            if value is not None:
                check_count(name, value)
        self.scheduler, self.workers, self.chunk, self.timeout = scheduler, workers, chunk, float(timeout)
        self.client = None
        self._cluster = None

    def __enter__(self) -> DaskEngine:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ValueError("engine: 'dask' needs dask.distributed; install the cluster extra: "
                             "pip install 'somrl[cluster]'") from None
        if self.scheduler is None:
            self._cluster = LocalCluster(n_workers=self.workers or os.cpu_count() or 1, threads_per_worker=1,
                                         processes=True, dashboard_address=None)
            self.client = Client(self._cluster)
        else:
            self.client = self._connect(Client)
        return self

    def _connect(self, client_class):
        """A client of the scheduler at ``self.scheduler``, or a one-line error within ``timeout``
        seconds: Dask's own timeout covers reaching the address, not a peer that accepts the
        connection and then answers as something else (an HTTP server: the handshake waits forever,
        or reads a message length of exabytes), so the connection runs in a daemon thread that is
        abandoned when it does not answer in time."""

        box: dict = {}

        def connect() -> None:
            try:
                box["client"] = client_class(self.scheduler, timeout=max(1.0, self.timeout - 1.0))
            except BaseException as e:  # OSError, TimeoutError, ValueError, MemoryError from a foreign peer
                box["error"] = e

        thread = threading.Thread(target=connect, name="somrl-dask-connect", daemon=True)
        thread.start()
        thread.join(self.timeout)
        if "client" in box:
            return box["client"]
        if "error" in box:
            raise ValueError(f"scheduler: cannot reach a Dask scheduler at {self.scheduler} "
                             f"({type(box['error']).__name__})")
        raise ValueError(f"scheduler: no Dask scheduler answered at {self.scheduler} within {self.timeout:g} s")

    def __exit__(self, *exc) -> None:
        if self.client is not None:
            self.client.close()
        if self._cluster is not None:
            self._cluster.close()
        self.client = self._cluster = None

    def n_workers(self) -> int:
        return max(1, sum(w.get("nthreads", 1) for w in self.client.scheduler_info()["workers"].values()))

    def run(self, jobs: Sequence[Job], on_job: Callable[[int, JobResult], None] | None = None,
            on_runs: Callable[[int], None] | None = None) -> list[JobResult]:
        from distributed import as_completed as dask_completed

        if self.client is None:
            raise RuntimeError("DaskEngine: use it in a `with` block")
        acc = _Assembler(jobs, on_job, on_runs)
        if any(j.keep_first for j in acc.jobs):
            raise ValueError("keep_first: a cluster's runs stay on its workers; the local engine keeps the first")
        total = sum(j.runs for j in acc.jobs)
        # about 16 tasks per worker: few enough to keep the scheduler's overhead negligible,
        # enough (longest first) for the last ones to be short
        chunk = self.chunk or max(1, math.ceil(total / (16 * self.n_workers())))
        estimate.plan(acc.jobs, self.n_workers())
        pieces = []
        for b, job in enumerate(acc.jobs):
            for first in range(0, job.runs, chunk):
                pieces.append((job.cost() * min(chunk, job.runs - first), b, first, min(chunk, job.runs - first)))
        pieces.sort(key=lambda piece: -piece[0])
        futures = {}
        for rank, (_, b, first, count) in enumerate(pieces):
            job = acc.jobs[b]
            acc.start(b)
            f = self.client.submit(compute_runs, job.task.to_dict(), job.config.to_dict(), job.trials, job.seed,
                                   job.first_run + first, count, job.config.method, priority=len(pieces) - rank, retries=2,
                                   pure=False)
            futures[f] = (b, first)
        try:
            for f in dask_completed(list(futures)):
                success, lengths, seconds = f.result()
                b, first = futures[f]
                acc.add(b, first, success.shape[0], seconds, success, lengths)
        except BaseException:
            self.client.cancel(list(futures))
            raise
        return acc.results  # type: ignore[return-value]

    def map(self, fn: Callable, calls: Sequence[tuple]) -> list:
        """``[fn(*args) for args in calls]``, each call a task on the cluster (``fn`` importable
        on the workers, its arguments plain data), in the order of ``calls``."""
        if self.client is None:
            raise RuntimeError("DaskEngine: use it in a `with` block")
        futures = [self.client.submit(fn, *args, retries=2, pure=False) for args in calls]
        try:
            return self.client.gather(futures)
        except BaseException:
            self.client.cancel(futures)
            raise


def make_engine(name: str, threads: int | None = None, scheduler: str | None = None):
    """The engine called ``name`` (``ENGINES``). ``threads``: the local pool's threads, or the
    workers of the ``LocalCluster`` a Dask engine starts without a ``scheduler`` (Dask only)."""
    if name not in ENGINES:
        raise ValueError(f"engine: must be one of {', '.join(ENGINES)}, got {name!r}")
    if name == "local":
        if scheduler is not None:
            raise ValueError("scheduler: only with the dask engine")
        return LocalEngine(threads)
    return DaskEngine(scheduler, threads)


def run_many(
    batches: list[tuple[Task | str, LearnerConfig, int, int | None, int]],
    threads: int | None = None,
    progress: Callable[[int], None] | None = None,
    engine=None,
) -> list[BatchResult]:
    """Run many batches ``(task, config, runs, trials, seed)`` with all their runs in one pool.

    The runs of every batch are spread over ``threads`` workers, the most expensive first, so
    that the cores stay busy to the end -- or over a cluster, with ``engine`` a
    :class:`DaskEngine` (entered). Run ``i`` of a batch is exactly run ``i`` of
    :func:`somrl.runner.run_batch` with the same arguments (same generators, same results).
    ``progress(n)`` is called with the number of runs finished; a ``progress`` with an
    ``expect(total)`` method is told the number of runs first (a progress bar's total).
    """
    for _, _, runs, trials, _ in batches:
        check_run_arguments(runs=runs, trials=trials)
    jobs = [Job.make(task, config, runs, trials, seed) for task, config, runs, trials, seed in batches]
    results = (engine or LocalEngine(threads)).run(jobs, on_runs=progress)
    return [r.batch_result(job) for job, r in zip(jobs, results)]
