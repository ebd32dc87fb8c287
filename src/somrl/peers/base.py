"""What every peer shares: its configuration's checks, its published values and the per-run streams.
(The boxes of BOXES and ASE/ACE, :class:`BoxPeer`: version 1's regions,
:func:`somrl.partition.boxes.fixed_region`, or the task's own thresholds.)

A peer, as Hougen's learner, is a :class:`somrl.method.Method`: a frozen dataclass of its parameters
(``to_dict``/``from_dict``, the result store's ``config``) whose ``prepare(task)`` the engines
(:mod:`somrl.runner.engines`) call once per batch and ``run_one(prepared, seed, run, trials,
success_row, length_row)`` for run ``run``. Every method sees
the same episodes as Hougen's learner: the task's compiled episode (:mod:`somrl.tasks.episode`),
and the start and noise streams of :func:`somrl.seeds.generators`, so run ``i`` of every
method starts its trials from the same states. The method's own draws (exploration, initial
weights) come from the run's first stream, the learner's.

Every method is told only the trial's outcome: +1 on success, -1 on failure, and nothing before.
"""

from __future__ import annotations

from functools import partial
from typing import ClassVar

import numpy as np

from somrl.fields import check_choice, check_integer, check_number, describe_fields
from somrl.method import Method
from somrl.seeds import generators
from somrl.thresholds import task_box_table

__all__ = ["PeerConfig", "CompiledPeer", "BoxPeer", "BoxesPrepared", "BOX_DECODERS", "check_positive",
           "check_fraction", "POSITIVE", "POSITIVE_INTEGER", "NON_NEGATIVE", "FRACTION", "one_of"]


def check_positive(name: str, value, integer: bool = False, allow_zero: bool = False) -> None:
    allowed = f"{'an integer' if integer else 'a number'} {'>= 0' if allow_zero else '> 0'}"
    if integer:
        check_integer(name, value, allowed, lo=0 if allow_zero else 1)
    else:
        check_number(name, value, allowed, lo=0, lo_open=not allow_zero)


def check_fraction(name: str, value, closed_top: bool = True) -> None:
    check_number(name, value, f"a number in [0, 1{']' if closed_top else ')'}", lo=0, hi=1, hi_open=not closed_top)


# the kinds of a peer's numeric fields, for its ``field_checks`` (each ``check(name, value)``)
POSITIVE = check_positive
POSITIVE_INTEGER = partial(check_positive, integer=True)
NON_NEGATIVE = partial(check_positive, allow_zero=True)
FRACTION = check_fraction


def one_of(choices, allowed: str | None = None):
    """The check of a field that takes one of ``choices`` (:func:`somrl.fields.check_choice`)."""
    return partial(check_choice, choices=choices, allowed=allowed)


class PeerConfig(Method):
    """A peer's configuration (a frozen dataclass subclasses it): :class:`somrl.method.Method` with its
    fields' checks, its published values and a description of what it sets."""

    field_checks: ClassVar[dict] = {}
    """The checks of the fields, ``{name: check}``, run in this order when the configuration is built:
    ``check(name, value)`` raises the field's ``ValueError`` (:mod:`somrl.fields`), e.g.
    :data:`POSITIVE_INTEGER` or :data:`FRACTION`."""
    published_fields: ClassVar[dict] = {}
    """Its published values where they are not its defaults (BOXES: the 1983 paper's K 20 and DK 0.99)."""

    def __post_init__(self) -> None:
        for name, check in self.field_checks.items():
            check(name, getattr(self, name))

    @classmethod
    def published(cls, entry: str, task, setting: str = "published"):
        """Its defaults with :attr:`published_fields` on top."""
        return cls.from_dict(dict(cls.published_fields))

    def describe(self) -> str:
        """One line: the method and the parameters it sets away from its defaults (``units`` always,
        unless the boxes are the task's), floats to 4 significant digits."""
        defaults = type(self)().to_dict()
        data = self.to_dict()
        shown = {k: v for k, v in data.items() if k != "learn" and (k == "units" or v != defaults.get(k))}
        if data.get("boxes") == "task":
            shown.pop("units", None)
        if not self.learn:
            shown["learn"] = False
        return self.label + (f" ({describe_fields(shown)})" if shown else "")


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
        plant, lo, hi = prepared
        type(self).kernel(plant, lo, hi, *self.kernel_args(), bool(self.learn), *generators(seed, run), trials,
                          success_row, length_row)


BOX_DECODERS = ("grid", "task")
"""The values of a box peer's ``boxes`` field (:class:`BoxPeer`)."""


class BoxesPrepared(tuple):
    """What a box peer's ``prepare`` gives: ``(plant, lo, hi)``, as every compiled peer's, with the
    boxes' thresholds as attributes, ``thresholds`` (d, kmax) and ``counts`` (d,) of
    :func:`somrl.partition.kernels.threshold_table` (both empty, ``NO_THRESHOLDS``: the grid of
    ``lo``, ``hi``)."""

    def __new__(cls, plant, lo, hi, thresholds, counts):
        self = super().__new__(cls, (plant, lo, hi))
        self.thresholds = thresholds
        self.counts = counts
        return self

    def __reduce__(self):
        return (type(self), (*self, self.thresholds, self.counts))


class BoxPeer(CompiledPeer):
    """A compiled peer on boxes (BOXES, ASE/ACE), its decoder chosen by its ``boxes`` field:

    * ``"grid"`` (default): version 1's regions, ``units`` equal intervals of each of the task's
      input bounds (:func:`somrl.partition.boxes.fixed_region`);
    * ``"task"``: the task's own boxes, its ``box_table`` (the thresholds of
      :attr:`somrl.tasks.CartPoleTask.box_thresholds`, the 1983 paper's 162 boxes by default;
      :func:`somrl.partition.boxes.threshold_region`); ``units`` is then unused. A task without
      thresholds (the truck's) is a ``ValueError``.

    Its kernel is ``kernel(plant, lo, hi, thresholds, counts, *self.kernel_args(), learn, rng_agent,
    rng_start, rng_sense, trials, success_row, length_row)`` and classifies with
    :func:`somrl.partition.boxes.box_region`, whichever the decoder. ``boxes`` was added after
    results were stored, so :meth:`to_dict` leaves it out at ``"grid"`` and stored keys stay what
    they were.
    """

    field_checks: ClassVar[dict] = {"boxes": one_of(BOX_DECODERS)}
    """The ``boxes`` field's check, which a box peer's own checks follow."""

    def to_dict(self) -> dict:
        d = super().to_dict()
        if d.get("boxes") == "grid":
            del d["boxes"]
        return d

    @classmethod
    def published(cls, entry: str, task, setting: str = "published"):
        """As published: on a task with boxes of its own (the cart-pole's 162, ``task.box_table``) those
        boxes (``boxes="task"``), as BOXES and ASE/ACE were published."""
        fields = dict(cls.published_fields)
        if task.box_table is not None:
            fields["boxes"] = "task"
        return cls.from_dict(fields)

    def box_tables(self, task) -> tuple[np.ndarray, np.ndarray]:
        """``(thresholds, counts)`` of this peer's boxes on ``task`` (see the class docstring)."""
        from somrl.partition.boxes import NO_THRESHOLDS

        return NO_THRESHOLDS if self.boxes == "grid" else task_box_table(task)

    def prepare(self, task):
        plant, lo, hi = super().prepare(task)
        return BoxesPrepared(plant, lo, hi, *self.box_tables(task))

    def run_one(self, prepared, seed: int, run: int, trials: int, success_row, length_row) -> None:
        plant, lo, hi = prepared
        type(self).kernel(plant, lo, hi, prepared.thresholds, prepared.counts, *self.kernel_args(),
                          bool(self.learn), *generators(seed, run), trials, success_row, length_row)
