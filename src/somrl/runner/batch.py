"""The compiled batch runner: many independent runs of a thesis task, in parallel.

Each run is one call of the compiled ``run_task`` (no Python per step), with its own
random generators (:mod:`somrl.seeds`: the learner's, the start stream and the sensing
stream derived from it); runs are spread over threads (the kernel releases the GIL). A run's
results depend only on the seed and its index, so they are bitwise identical whatever the
number of threads, and identical to driving :class:`somrl.Agent` through
:class:`somrl.env.TruckBackingEnv` step by step with the same seeds: both call the same
compiled ``act``/``end_trial`` and the same episode (:mod:`somrl.tasks.episode`).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit

from somrl.codes import CRITIC_TASK
from somrl.fields import check_integer
from somrl.learner.config import KernelParams, LearnerConfig, configure
from somrl.learner.system import (
    SystemArrays,
    act_arrays,
    allocate,
    end_trial,
    init_system,
    reindex,
    system_bounds,
)
from somrl.runner.pool import run_threads
from somrl.seeds import generators, run_seeds
from somrl.tasks.episode import (
    STEP_CAP,
    Plant,
    advance,
    begin_random,
    episode_arrays,
    run_over,
    trial_measure,
)
from somrl.tasks.kernels import RUNNING, SUCCESS
from somrl.tasks.tasks import Task, get_task
from somrl.thesis import ULTIMATE_TRIALS, ultimate_rates
from somrl.views import borrowed, borrowed_record

__all__ = ["BatchResult", "run_batch", "run_snapshots", "evaluate_system", "STEP_CAP"]

@njit(cache=True, nogil=True)
def run_task(
    p: KernelParams,
    s: SystemArrays,
    rng_start,
    rng_sense,
    plant: Plant,
    trials: int,
    learn: bool,
    success_out: np.ndarray,
    length_out: np.ndarray,
    work: tuple,
) -> None:
    """Run ``trials`` trials of a task (``plant``, :meth:`Task.kernel_params`) with a learning system
    ``s`` made ready by the caller (``init_system``, or ``reindex`` after setting its weights), each
    trial an episode of :mod:`somrl.tasks.episode` (see the module docstring).

    ``work``: the episode's work arrays (:func:`episode_work`), which the caller allocates and keeps
    alive. The trial loop runs on borrowed views of every array and record (:mod:`somrl.views`:
    without them, reference counting costs more than the step itself).
    """
    p, s, plant = borrowed_record(p), borrowed_record(s), borrowed_record(plant)
    rng_start, rng_sense = borrowed(rng_start), borrowed(rng_sense)
    state, true_inputs, inputs, values, mem = borrowed_record(work)
    success_out, length_out = borrowed(success_out), borrowed(length_out)
    tp = plant.params
    lengths, start_lo, start_hi = plant.lengths, plant.start_lo, plant.start_hi
    in_w, out_w, elig, last_t, log, fired, counters, xq = s.in_w, s.out_w, s.elig, s.last_t, s.log, s.fired, \
        s.counters, s.xq
    order, keys, cert = s.order, s.keys, s.cert
    for trial in range(trials):
        if run_over(tp, mem, trial, success_out, length_out):
            break
        begin_random(tp, lengths, start_lo, start_hi, rng_start, values, state, true_inputs, inputs, mem, rng_sense)
        t = 0
        status = RUNNING
        while status == RUNNING:
            a = act_arrays(p, in_w, out_w, elig, last_t, log, fired, counters, xq, order, keys, cert, inputs, learn)
            t += 1
            status = advance(tp, lengths, state, true_inputs, inputs, mem, a, t, rng_sense)
        success_out[trial] = status == SUCCESS
        length_out[trial] = t
        if learn:
            end_trial(p, s, status == SUCCESS, 0.0 if p.critic == CRITIC_TASK else trial_measure(tp, state, t))


def episode_work(targs: tuple) -> tuple:
    """The work arrays of one run's episodes (:func:`somrl.tasks.episode.episode_arrays`) for
    ``run_task``, whose trial loop borrows them: one set per run, never shared between threads.
    ``targs``: :func:`task_arguments`."""
    bounds_lo, _, plant = targs
    return episode_arrays(plant.lengths, bounds_lo.shape[0], plant.params.plant)


@dataclass
class BatchResult:
    """Outcomes of a batch: ``success[run, trial]`` (bool) and ``lengths[run, trial]`` (steps)."""

    task: str
    config: LearnerConfig
    seed: int
    success: np.ndarray
    lengths: np.ndarray
    first_system: SystemArrays | None = None
    compute_seconds: float | None = None  # the runs' compute time, summed (from an engine or a store)
    returns: np.ndarray | None = None  # returns[run, trial]: the sum of an environment's rewards (run_env)

    @property
    def runs(self) -> int:
        return self.success.shape[0]

    @property
    def trials(self) -> int:
        return self.success.shape[1]

    def success_rate_by_trial(self) -> np.ndarray:
        """Percent success on each trial, averaged over runs."""
        return 100.0 * self.success.mean(axis=0)

    def ultimate_success_rate(self, last: int = ULTIMATE_TRIALS) -> float:
        """Mean success over the last ``last`` trials of each run, averaged over runs, percent (§5.1)."""
        return float(ultimate_rates(self.success, last).mean())

    def block_rates(self, block: int = ULTIMATE_TRIALS) -> list[tuple[int, int, float]]:
        """``(first_trial, last_trial, percent)`` for consecutive blocks of trials (1-based); by default
        blocks of the ultimate rate's trials (§5.1), so that the last block of a run of a multiple of
        that many trials is its ultimate rate."""
        out = []
        for start in range(0, self.trials, block):
            stop = min(start + block, self.trials)
            out.append((start + 1, stop, float(100.0 * self.success[:, start:stop].mean())))
        return out

    def to_json(self, **extra) -> dict:
        """The batch as plain data, ``somrl train --json``'s schema: the summary (ultimate rate, the
        rates over blocks of :meth:`block_rates`, per-trial rate) and every run's outcomes (success as a string of 0/1 per run, trial
        lengths), with the config exactly (it rebuilds the same learner). ``extra`` fields go first."""
        return {**extra, "task": self.task, "version": self.config.version, "units": self.config.units,
                "runs": self.runs, "trials": self.trials, "seed": self.seed,
                "ultimate_success_rate": self.ultimate_success_rate(),
                "success_rate_by_block": [{"first": a, "last": b, "percent": r} for a, b, r in self.block_rates()],
                "success_rate_by_trial": self.success_rate_by_trial().tolist(),
                "success_by_run": ["".join("1" if b else "0" for b in row) for row in self.success],
                "lengths_by_run": self.lengths.tolist(), "mean_trial_length": float(self.lengths.mean()),
                **({} if self.returns is None else {"returns_by_run": self.returns.tolist()}),
                "config": self.config.to_dict()}

    @staticmethod
    def success_from_json(data: dict) -> np.ndarray:
        """``success[run, trial]`` from :meth:`to_json`'s data; ``ValueError`` if it is not that."""
        try:
            rows = data["success_by_run"]
            success = np.array([[c == "1" for c in r] for r in rows], dtype=bool)
        except (KeyError, TypeError):
            raise ValueError("not the JSON of a batch (BatchResult.to_json)") from None
        if success.ndim != 2 or success.size == 0:
            raise ValueError("not the JSON of a batch (BatchResult.to_json)")
        return success


def task_arguments(task: Task, p: KernelParams) -> tuple:
    """The task for a system ``p``: the input bounds in the system's units (for ``init_system``) and
    the plant (for ``run_task``: :meth:`Task.kernel_params`)."""
    bounds = task.input_bounds
    return (*system_bounds(p, bounds[:, 0], bounds[:, 1]), task.kernel_params())


def run_one(p: KernelParams, targs: tuple, seed: int, run: int, trials: int, success_out: np.ndarray,
            length_out: np.ndarray) -> SystemArrays:
    """Run ``run`` of a batch seeded with ``seed``: a fresh system (its generators from
    :func:`somrl.seeds.generators`) learning for ``trials`` trials; its outcomes go into the
    rows ``success_out``/``length_out``. ``targs``: :func:`task_arguments`. Every runner (the
    batch's threads, the engines of :mod:`somrl.runner.engines`) computes a run this way."""
    s = allocate(p)
    rng_agent, rng_start, rng_sense = generators(seed, run)
    bounds_lo, bounds_hi, plant = targs
    init_system(rng_agent, p, bounds_lo, bounds_hi, s)
    run_task(p, s, rng_start, rng_sense, plant, trials, True, success_out, length_out, episode_work(targs))
    return s


def check_count(name: str, value) -> int:
    return check_integer(name, value, "an integer >= 1", lo=1)


def check_run_arguments(runs=None, trials=None, threads=None, seed=None) -> None:
    """The checks of :func:`run_batch` on its counts and seed (``None``: not given), for callers
    that want them before any other work, e.g. before they train anything."""
    for name, value in (("runs", runs), ("trials", trials), ("threads", threads)):
        if value is not None:
            check_count(name, value)
    if seed is not None:
        run_seeds(seed, 0)


def kernels_cached() -> bool:
    """Whether numba's on-disk cache holds the batch kernel (so a first call loads it in about a
    second rather than compiling it for tens of seconds). Best effort: it reads numba's cache index
    through a private attribute, and says ``False`` when it cannot tell."""
    import os

    try:
        return os.path.exists(run_task._cache._cache_file._index_path)
    except AttributeError:  # another numba: cannot tell
        return False


def run_batch(
    task: str | Task,
    config: LearnerConfig | None = None,
    runs: int = 100,
    trials: int | None = None,
    seed: int = 0,
    threads: int | None = None,
    progress: Callable[[int], None] | None = None,
    keep_first: bool = False,
    first_run: int = 0,
    *,
    version: int | None = None,
    units: int | None = None,
) -> BatchResult:
    """Run ``runs`` independent runs of ``trials`` trials (default: the task's) of ``task``.

    ``config``: the learner, as given; without one, ``version`` and ``units`` (default: the task's,
    6 and 6 on the truck) choose the task's calibrated configuration (:func:`somrl.learner.config.configure`, as the CLI
    does): ``run_batch("two-trailers", version=6, units=6)``.

    Run ``i`` (``first_run <= i < first_run + runs``) uses the generators of
    ``somrl.seeds.run_seeds(seed, i)``. ``progress(n)`` is called with the number of
    runs finished. ``keep_first`` keeps the first run's trained system.
    """
    task = get_task(task)
    if config is None:
        config = configure(task, version, units)
    elif version is not None or units is not None:
        raise ValueError("config: give either a config or version/units, not both "
                         "(config.replace(version=..., units=...) changes a config)")
    check_run_arguments(runs, trials, threads, seed)
    trials = task.trials if trials is None else int(trials)
    threads = int(os.cpu_count() or 1) if threads is None else int(threads)
    p = config.task_params(task)
    targs = task_arguments(task, p)
    success = np.zeros((runs, trials), dtype=np.bool_)
    lengths = np.zeros((runs, trials), dtype=np.int64)
    first: list[SystemArrays] = []

    def one(i: int) -> int:
        s = run_one(p, targs, seed, first_run + i, trials, success[i], lengths[i])
        if keep_first and i == 0:
            first.append(s)
        return i

    done = [0]

    def finished(k: int, i: int) -> None:
        done[0] += 1
        if progress:
            progress(done[0])

    run_threads(one, [(i,) for i in range(runs)], threads, on_done=finished)
    return BatchResult(task.name, config, int(seed), success, lengths, first[0] if first else None)


def evaluate_system(
    task: str | Task, config: LearnerConfig, system: SystemArrays, trials: int, seed: int = 0
) -> BatchResult:
    """Run a trained system on ``trials`` trials without learning (env stream of run 0 of ``seed``)."""
    task = get_task(task)
    check_run_arguments(trials=trials, seed=seed)
    p = config.task_params(task)
    fresh = allocate(p)
    if system.out_w.shape != (p.n_units,) or system.in_w.shape != fresh.in_w.shape \
            or system.out_w.dtype != fresh.out_w.dtype:
        raise ValueError(
            f"system: its networks do not fit task {task.name!r} with {config.units} units per input"
        )
    success = np.zeros((1, trials), dtype=np.bool_)
    lengths = np.zeros((1, trials), dtype=np.int64)
    targs = task_arguments(task, p)
    _, rng_start, rng_sense = generators(seed, 0)
    reindex(p, system)  # the caller may have set the weights
    run_task(p, system, rng_start, rng_sense, targs[2], trials, False, success[0], lengths[0], episode_work(targs))
    return BatchResult(task.name, config, int(seed), success, lengths, None)


def run_snapshots(task: str | Task, config: LearnerConfig, after: list[int], seed: int = 0, run: int = 0
                  ) -> list[tuple[int, SystemArrays]]:
    """Copies of run ``run``'s system after each trial count in ``after`` (0 = the initial weights).

    The run is run ``run`` of :func:`run_batch` continued chunk by chunk with the same
    generators, so the snapshots are those of an uninterrupted run.
    """
    task = get_task(task)
    after = list(after)
    if sorted(set(after)) != after or any(a < 0 for a in after):
        raise ValueError(f"after: must be increasing trial counts >= 0, got {after}")
    p = config.task_params(task)
    s = allocate(p)
    rngs = generators(seed, run)
    targs = task_arguments(task, p)
    init_system(rngs[0], p, targs[0], targs[1], s)
    done, out = 0, []
    for a in after:
        n = a - done
        if n > 0:
            reindex(p, s)
            run_task(p, s, rngs[1], rngs[2], targs[2], n, True, np.zeros(n, np.bool_), np.zeros(n, np.int64),
                     episode_work(targs))
            done = a
        out.append((a, type(s)(*(x.copy() for x in s))))
    return out

