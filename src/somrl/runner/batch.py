"""The batch runner: many independent runs of a thesis task, in parallel.

Each run is one call of the compiled ``run_task`` (:mod:`somrl.learner.episodes`; no Python per
step), with its own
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

import numpy as np

from somrl.fields import check_integer
from somrl.learner.config import LearnerConfig
from somrl.learner.episodes import episode_work, run_task, task_arguments
from somrl.learner.presets import configure
from somrl.learner.system import SystemArrays, allocate, init_system, reindex
from somrl.runner.engines import Job, LocalEngine
from somrl.runner.results import BatchResult, check_count, check_run_arguments
from somrl.seeds import generators
from somrl.tasks import Task, get_task
from somrl.tasks.episode import STEP_CAP

__all__ = ["BatchResult", "batch_job", "run_job", "run_batch", "run_snapshots", "evaluate_system", "STEP_CAP", "check_count",
           "check_run_arguments", "kernels_cached"]
# run_task, task_arguments and episode_work are somrl.learner.episodes' (imported above)


def kernels_cached() -> bool:
    """Whether numba's on-disk cache holds the batch kernel (so a first call loads it in about a
    second rather than compiling it for tens of seconds). Best effort: it reads numba's cache index
    through a private attribute, and says ``False`` when it cannot tell."""
    try:
        return os.path.exists(run_task._cache._cache_file._index_path)
    except AttributeError:  # another numba: cannot tell
        return False


def batch_job(task: str | Task, config: LearnerConfig | None = None, *, runs: int = 100, trials: int | None = None,
              seed: int = 0, threads: int | None = None, keep_first: bool = False, first_run: int = 0,
              version: int | None = None, units: int | None = None) -> Job:
    """A batch request resolved and checked once, before anything runs: the task looked up (a name)
    or taken as given, the configuration taken as given or, without one, the task's calibrated one at
    ``version`` and ``units`` (:func:`somrl.learner.presets.configure`), and every run argument checked
    (``threads`` too, though the job does not hold it). The arguments are :func:`run_batch`'s, by
    keyword after the config; :func:`run_job` runs the job, and :func:`run_batch` is the two in one call."""
    task = get_task(task)  # a name looked up; a task passes through
    if config is None:
        config = configure(task, version, units)
    elif version is not None or units is not None:
        raise ValueError("config: give either a config or version/units, not both "
                         "(config.replace(version=..., units=...) changes a config)")
    check_run_arguments(runs, trials, threads, seed)
    check_integer("first_run", first_run, "an integer >= 0", lo=0)
    return Job.make(task, config, runs, trials, seed, first_run=first_run, keep_first=keep_first)


def run_job(job: Job, threads: int | None = None, progress: Callable[[int], None] | None = None) -> BatchResult:
    """Run a :func:`batch_job` on this machine's threads (the engines' one path, :class:`LocalEngine`).
    ``progress(n)`` is called with the number of runs finished."""
    (r,) = LocalEngine(threads).run([job], on_runs=progress)
    return r.batch_result(job)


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
    6 and 6 on the truck) choose the task's calibrated configuration (:func:`somrl.learner.presets.configure`, as the CLI
    does): ``run_batch("two-trailers", version=6, units=6)``.

    Run ``i`` (``first_run <= i < first_run + runs``) uses the generators of
    ``somrl.seeds.run_seeds(seed, i)``. ``progress(n)`` is called with the number of
    runs finished. ``keep_first`` keeps the first run's trained system. The same as
    ``run_job(batch_job(...), threads, progress)``.
    """
    job = batch_job(task, config, runs=runs, trials=trials, seed=seed, threads=threads, keep_first=keep_first,
                    first_run=first_run, version=version, units=units)
    return run_job(job, threads, progress)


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

