"""The one base class of every method somrl runs, as stable-baselines3 has ``BaseAlgorithm``.

Hougen's learning system (:class:`somrl.learner.LearnerConfig`) and every peer (:class:`somrl.peers.base.PeerConfig`:
BOXES, ASE/ACE, SARSA, and stable-baselines3's DQN and PPO) subclass :class:`Method`, and the runner's engines,
the comparison, the tuning and the result store call nothing else of a method. A method is a frozen dataclass
of its parameters:

* its data: ``to_dict`` (the result store's ``config``, part of a cell's key), ``from_dict``, ``replace``;
* its runs: ``prepare(task)`` once per batch, ``run_one(prepared, seed, run, trials, success_row,
  length_row)`` for each run (run ``run`` of a batch seeded with ``seed`` draws the streams of
  :func:`somrl.seeds.generators`, so it depends on ``(seed, run)`` only), and ``cost(task, trials)``, a
  run's relative cost (the engines start the dearest first);
* what it says of itself: ``describe()``, one line;
* its entries in a comparison and a tuning: :meth:`Method.entries` (a peer's name; Hougen's versions,
  ``v1``-``v6``), the settings an entry has (:attr:`Method.settings`), and the configuration an entry enters
  with, as published (:meth:`Method.published`) or with a tuned setting's fields (:meth:`Method.tuned`);
* where it can (:attr:`Method.can_act`), an agent that acts step by step, learns at each trial's end, and
  saves and loads its trained state: :func:`somrl.peers.method_agent` makes it (Hougen's:
  :class:`somrl.Agent`; the peers run whole runs only).

The registry (:mod:`somrl.peers`) names every method by the module and class of its configuration, so the
result store checks a method's name without importing one. One name per method everywhere: the store's
(``method``: ``"hougen"``, ``"boxes"``, ...); a comparison's and a tuning's entries are the class's
:meth:`Method.entries`, a peer's own name and Hougen's versions (``"v2"`` is ``"hougen"`` at version 2).
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

from somrl.fields import check_fields

__all__ = ["Method"]


class Method:
    """The base of every method (see the module docstring); a frozen dataclass subclasses it."""

    method: ClassVar[str] = ""
    """Its name in the registry (:data:`somrl.peers.METHODS`) and in a stored cell."""
    label: ClassVar[str] = ""
    """Its name for a reader (tables, figures)."""
    compiled: ClassVar[bool] = False
    """Whether a run is one compiled kernel (whose first call loads it)."""
    settings: ClassVar[tuple[str, ...]] = ("published", "tuned")
    """The settings its entries take in a comparison (:data:`somrl.runner.compare.SETTINGS`)."""
    can_act: ClassVar[bool] = False
    """Whether it acts step by step, saves and loads (:func:`somrl.peers.method_agent`)."""

    # ---- data
    def to_dict(self) -> dict:
        """Every parameter as plain data: the result store's ``config``."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict):
        """The configuration of :meth:`to_dict`'s data, validated (a refusal names the field)."""
        return cls(**check_fields(cls, data, "config"))

    def replace(self, **changes):
        """This configuration with ``changes`` (validated again)."""
        return dataclasses.replace(self, **changes)

    # ---- runs
    def cost(self, task, trials: int) -> float:
        """A relative cost of one run of ``trials`` trials on ``task``."""
        return float(trials)

    def prepare(self, task):
        """What every run of a batch on ``task`` shares, computed once per batch."""
        raise NotImplementedError

    def compile_ahead(self, task, prepared, threads: int) -> None:
        """Before a local batch's first run, with ``threads`` threads for it: compile what the runs need, where a
        method can do it faster than its first run would (Hougen's learner: on two cores,
        :mod:`somrl.learner.compiling`). Changes no outcome; nothing by default."""

    def run_one(self, prepared, seed: int, run: int, trials: int, success_row, length_row):
        """Run ``run`` of a batch seeded with ``seed``: ``trials`` trials from :meth:`prepare`'s ``prepared``,
        their outcomes into the rows ``success_row``/``length_row``; what it returns besides (Hougen's trained
        system) is passed on."""
        raise NotImplementedError

    def describe(self) -> str:
        """One line: the method and the parameters it sets away from its defaults."""
        raise NotImplementedError

    # ---- entries of a comparison and a tuning
    @classmethod
    def entries(cls) -> tuple[str, ...]:
        """The names it enters a comparison and a tuning under: its own name (Hougen's: its versions)."""
        return (cls.method,)

    @classmethod
    def published(cls, entry: str, task, setting: str = "published"):
        """The configuration the entry ``entry`` enters a comparison on ``task`` with, as published (or with
        another of :attr:`settings` than ``"tuned"``, whose configuration comes from a tuning's file)."""
        raise NotImplementedError

    @classmethod
    def tuned(cls, entry: str, task, fields: dict):
        """The configuration of the entry ``entry`` with a tuned setting's ``fields`` on ``task`` (a peer's:
        its defaults with ``fields``)."""
        return cls.from_dict(fields)

    def entry(self) -> str:
        """The entry this configuration enters under (a peer's: its name; Hougen's: its version)."""
        return self.method
