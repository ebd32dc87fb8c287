"""How the runner runs one method: prepare a batch for a task, then run one run of it.

Every method's configuration is plain data with the same two methods, which the engines
(:mod:`somrl.runner.engines`) call through the two functions here: ``prepare(task)`` once per batch
and ``run_one(prepared, seed, run, trials, success_row, length_row)`` for each run. Hougen's learner
(:meth:`somrl.learner.LearnerConfig.run_one`: the compiled trial loop of :mod:`somrl.learner.episodes`)
and each peer (:class:`somrl.peers.base.PeerConfig`) implement them alike, so the runner asks no
configuration what it is. Either way run ``run`` of a batch seeded with ``seed`` draws the streams
of :func:`somrl.seeds.generators`, so it depends only on ``(seed, run)``.
"""

from __future__ import annotations

__all__ = ["prepare", "run_one"]


def prepare(config, task):
    """What every run of a batch of ``config`` on ``task`` shares, computed once per batch."""
    return config.prepare(task)


def run_one(config, prepared, seed: int, run: int, trials: int, success_row, length_row):
    """Run ``run`` of a batch of ``config`` seeded with ``seed``, ``trials`` trials, from
    :func:`prepare`'s ``prepared``; its outcomes go into the rows ``success_row``/``length_row``
    (what the method returns besides, e.g. the learner's trained system, is passed on)."""
    return config.run_one(prepared, seed, run, trials, success_row, length_row)
