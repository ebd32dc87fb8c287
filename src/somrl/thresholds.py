"""The threshold tables of a box decoder, as plain numpy (no numba): what
:func:`somrl.partition.boxes.threshold_region` takes, built and checked where a task defines its boxes
(:class:`somrl.tasks.cart_pole.CartPoleTask`, the 1983 paper's 162 boxes) without loading compiled code.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from somrl.fields import is_number

__all__ = ["threshold_table", "task_box_table"]


def threshold_table(rows, name: str = "thresholds", inputs=None) -> tuple[np.ndarray, np.ndarray]:
    """The arrays :func:`threshold_region` takes, from one sequence of thresholds per input:
    ``(thresholds, counts)``, ``thresholds`` float64 of shape ``(d, kmax)`` (row i holds input i's
    ``counts[i]`` thresholds, padded with NaN), ``counts`` int64 of shape ``(d,)``. An input may have
    no threshold (one box). Each input's thresholds must be finite and strictly increasing; else a
    ``ValueError`` whose message starts with ``name`` (``inputs``: the inputs' names, for the message)."""
    try:
        if not all(is_number(v, finite=False) for row in rows for v in row):
            raise TypeError
        table = [[float(v) for v in row] for row in rows]
    except TypeError:  # a row that is not a sequence, or a value that is not a number (a bool, a string)
        raise ValueError(f"{name}: must be one sequence of numbers per input, got {rows!r}") from None
    if not table:
        raise ValueError(f"{name}: must give the thresholds of at least one input, got {rows!r}")
    for i, row in enumerate(table):
        which = f"input {i}" + (f" ({inputs[i]})" if inputs is not None else "")
        if not all(math.isfinite(v) for v in row):
            raise ValueError(f"{name}: {which}'s thresholds must be finite, got {row}")
        if any(b <= a for a, b in itertools.pairwise(row)):
            raise ValueError(f"{name}: {which}'s thresholds must increase strictly, got {row}")
    kmax = max(len(row) for row in table)
    out = np.full((len(table), kmax), np.nan)
    for i, row in enumerate(table):
        out[i, :len(row)] = row
    return out, np.array([len(row) for row in table], dtype=np.int64)


def task_box_table(task) -> tuple[np.ndarray, np.ndarray]:
    """``task``'s own boxes, ``(thresholds, counts)`` in the inputs' units (``task.box_table``), for
    a method whose ``boxes`` field is ``"task"``; a task without them, or with thresholds for another
    number of inputs, is a ``ValueError`` naming the field."""
    table = task.box_table
    if table is None:
        raise ValueError(f"boxes: 'task' needs a task with box thresholds of its own (box_thresholds); "
                         f"task {task.name!r} has none, use boxes='grid'")
    thresholds, counts = table
    if counts.shape[0] != task.n_inputs:
        raise ValueError(f"boxes: task {task.name!r} gives thresholds for {counts.shape[0]} inputs, "
                         f"it has {task.n_inputs}")
    return thresholds, counts
