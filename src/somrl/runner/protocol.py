"""The method protocol: how the runner runs any method -- prepare a batch for a task, then run one run of it.

Every method's configuration is plain data with the same two methods, which the engines
(:mod:`somrl.runner.engines`) call: ``prepare(task)`` once per batch and ``run_one(prepared, seed, run,
trials, success_row, length_row)`` for each run. Hougen's learner
(:meth:`somrl.learner.LearnerConfig.run_one`: the compiled trial loop of :mod:`somrl.learner.episodes`)
and each peer (:class:`somrl.peers.base.PeerConfig`) implement them alike, so the runner asks no
configuration what it is. Either way run ``run`` of a batch seeded with ``seed`` draws the streams
of :func:`somrl.seeds.generators`, so it depends only on ``(seed, run)``.
"""

from __future__ import annotations

from typing import Any, ClassVar, Protocol, runtime_checkable

__all__ = ["Method"]


@runtime_checkable
class Method(Protocol):
    """A method's configuration as the runner uses it (a frozen dataclass: its ``to_dict`` is the
    result store's key). ``method`` is its name in the registry (:data:`somrl.peers.METHODS`)."""

    method: ClassVar[str]
    compiled: ClassVar[bool]

    def prepare(self, task) -> Any:
        """What every run of a batch on ``task`` shares, computed once per batch."""

    def run_one(self, prepared, seed: int, run: int, trials: int, success_row, length_row) -> Any:
        """Run ``run`` of a batch seeded with ``seed``, ``trials`` trials, from :meth:`prepare`'s
        ``prepared``; its outcomes go into the rows ``success_row``/``length_row`` (what it returns
        besides, e.g. the learner's trained system, is passed on)."""

    def to_dict(self) -> dict: ...
