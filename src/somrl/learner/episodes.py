"""Hougen's learner on a task's episodes: one run of the compiled trial loop (``run_task``).

The trial loop is the thesis's whole system on one task: each trial an episode of
:mod:`somrl.tasks.episode`, each step the learner's compiled ``act`` (§4.1-4.2), each trial's end
its ``end_trial`` (eq 4.3, 4.6, 4.10). :meth:`somrl.learner.LearnerConfig.prepare` and
:meth:`~somrl.learner.LearnerConfig.run_one` are its part of the methods' base class
(:class:`somrl.method.Method`), which every runner calls, and both run a run this way; so does the step-by-step
:class:`somrl.Agent` on the environment, with the same compiled functions and the same results.
"""

from __future__ import annotations

import numpy as np

from somrl.codes import CRITIC_TASK
from somrl.learner.packing import KernelParams
from somrl.learner.system import (
    SystemArrays,
    act_arrays,
    allocate,
    end_trial,
    init_system,
    system_bounds,
)
from somrl.seeds import generators
from somrl.tasks import Task
from somrl.tasks.episode import (
    RUNNING,
    SUCCESS,
    Plant,
    advance,
    begin_random,
    new_episode_arrays,
    plant_loop,
    run_over,
    trial_measure,
)
from somrl.views import borrowed, borrowed_record

__all__ = ["run_task", "run_one", "task_arguments", "episode_work"]


@plant_loop(nogil=True)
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
    return new_episode_arrays(plant.params, plant.lengths, bounds_lo.shape[0])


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
