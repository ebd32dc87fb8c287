"""How the runner runs one method: prepare a batch for a task, then run one run of it.

Every method's configuration is plain data. The engines (:mod:`somrl.runner.engines`) run a batch
of any method through the two functions here: :func:`prepare` once per batch and :func:`run_one`
for each run. Hougen's learner (:class:`~somrl.learner.LearnerConfig`) is run by the compiled batch
runner (:func:`somrl.runner.batch.run_one`); a peer (:mod:`somrl.peers`) by its own ``prepare``
and ``run_one`` (the protocol of :class:`somrl.peers.base.PeerConfig`). Either way run ``run`` of a
batch seeded with ``seed`` draws the streams of :func:`somrl.seeds.generators`, so it depends
only on ``(seed, run)``.
"""

from __future__ import annotations

from somrl.learner.config import LearnerConfig
from somrl.runner.batch import run_one as run_learner
from somrl.runner.batch import task_arguments

__all__ = ["prepare", "run_one"]


def prepare(config, task):
    """What every run of a batch of ``config`` on ``task`` shares (computed once per batch): for
    Hougen's learner, its kernel parameters and the task's arguments
    (:func:`somrl.runner.batch.task_arguments`); for a peer, its own ``prepare(task)``."""
    if isinstance(config, LearnerConfig):
        p = config.task_params(task)
        return p, task_arguments(task, p)
    return config.prepare(task)


def run_one(config, prepared, seed: int, run: int, trials: int, success_row, length_row) -> None:
    """Run ``run`` of a batch of ``config`` seeded with ``seed``, ``trials`` trials, from
    :func:`prepare`'s ``prepared``; its outcomes go into the rows ``success_row``/``length_row``."""
    if isinstance(config, LearnerConfig):
        p, targs = prepared
        run_learner(p, targs, seed, run, trials, success_row, length_row)
        return
    config.run_one(prepared, seed, run, trials, success_row, length_row)
