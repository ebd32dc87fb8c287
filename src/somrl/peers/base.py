"""What every method of the comparison shares: its configuration's protocol and the per-run streams.
(The fixed boxes of BOXES and ASE/ACE are version 1's regions, :func:`somrl.partition.kernels.fixed_region`.)

A method is a frozen dataclass of its parameters (``to_dict``/``from_dict``, the result store's
``config``) with a class attribute ``method`` (the store's method name) and two functions the
engines call (:mod:`somrl.runner.engines`): ``prepare(task)`` once per batch, and
``run_one(prepared, seed, run, trials, success_row, length_row)`` for run ``run``. Every method sees
the same episodes as Hougen's learner: the task's compiled episode (:mod:`somrl.tasks.episode`),
and the start and noise streams of :func:`somrl.seeds.generators`, so run ``i`` of every
method starts its trials from the same states. The method's own draws (exploration, initial
weights) come from the run's first stream, the learner's.

Every method is told only the trial's outcome: +1 on success, -1 on failure, and nothing before.
"""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

import numpy as np

from somrl.fields import check_fields

__all__ = ["PeerConfig", "CompiledPeer", "check_positive", "check_fraction"]


def check_positive(name: str, value, integer: bool = False, allow_zero: bool = False) -> None:
    ok_type = isinstance(value, (int, np.integer)) if integer else isinstance(value, (int, float, np.number))
    lo_ok = (value >= 0) if allow_zero else (value > 0)
    if isinstance(value, bool) or not ok_type or not math.isfinite(value) or not lo_ok:
        kind = "an integer" if integer else "a number"
        raise ValueError(f"{name}: must be {kind} {'>= 0' if allow_zero else '> 0'}, got {value!r}")


def check_fraction(name: str, value, closed_top: bool = True) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) or not math.isfinite(value) \
            or value < 0 or value > 1 or (not closed_top and value == 1):
        raise ValueError(f"{name}: must be a number in [0, 1{']' if closed_top else ')'}, got {value!r}")


class PeerConfig:
    """The protocol of a comparison method's configuration (a frozen dataclass mixes it in)."""

    method: ClassVar[str] = ""
    label: ClassVar[str] = ""

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict):
        return cls(**check_fields(cls, data, "config"))

    def replace(self, **changes):
        return dataclasses.replace(self, **changes)

    def cost(self, task, trials: int) -> float:
        """A relative cost of one run (the engines start the dearest first)."""
        return float(trials)

    def describe(self) -> str:
        """One line: the method and the parameters it sets away from its defaults (``units`` always)."""
        defaults = type(self)().to_dict()
        shown = {k: v for k, v in self.to_dict().items() if k != "learn" and (k == "units" or v != defaults[k])}
        if not self.learn:
            shown["learn"] = False
        return self.label + (" (" + ", ".join(f"{k}={v}" for k, v in shown.items()) + ")" if shown else "")


class CompiledPeer(PeerConfig):
    """A peer whose whole run is one compiled kernel on the task's episode: ``kernel(plant, lo, hi,
    *self.kernel_args(), learn, rng_agent, rng_start, rng_sense, trials, success_row, length_row)``,
    with ``lo``/``hi`` the task's input bounds."""

    compiled: ClassVar[bool] = True  # a run is one compiled kernel (its first call loads it)

    def kernel_args(self) -> tuple:
        raise NotImplementedError

    def prepare(self, task):
        b = task.input_bounds
        return task.kernel_params(), b[:, 0].copy(), b[:, 1].copy()

    def run_one(self, prepared, seed: int, run: int, trials: int, success_row, length_row) -> None:
        from somrl.seeds import generators

        plant, lo, hi = prepared
        type(self).kernel(plant, lo, hi, *self.kernel_args(), bool(self.learn), *generators(seed, run), trials,
                          success_row, length_row)
