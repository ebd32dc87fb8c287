"""The kernel packing: a :class:`somrl.learner.config.LearnerConfig` on a task as the compiled kernels
take it (:class:`somrl.learner.config.KernelParams`, plain numbers and arrays), the task's own boxes in the system's units
included. The configuration's ``task_params``/``kernel_params``/``box_table`` are these functions."""

from __future__ import annotations

import itertools
import math
from typing import NamedTuple

import numpy as np

from somrl.codes import (
    BASELINE_CODES,
    BASELINE_EXPONENTIAL,
    CRITIC_CODES,
    SIGN_ZERO_CODES,
    SOM_UPDATE_CODES,
    THRESHOLDS,
    kind_of,
    word_range,
)
from somrl.fields import check_integer
from somrl.thesis import PARTITIONS
from somrl.thresholds import task_box_table

__all__ = ["KernelParams", "kernel_params", "task_params", "box_table"]


class KernelParams(NamedTuple):
    """The configuration as the compiled kernels take it (plain numbers only)."""

    d: int
    eta: int
    n_units: int
    partition: tuple  # its kind (somrl.partition.som.KINDS: Fixed, Direct, Indexed, Thresholds), whose .code is
    # the partition's index in PARTITIONS (THRESHOLDS for a task's own boxes): the compiled kernels resolve by its class
    cooperative: bool
    integer: bool
    input_scale: float  # integer systems: input units per radian (input_resolution * 180 / pi)
    base: float | int
    saturation: float | int
    half_life: int
    exact_decay: bool
    fire_on_entry: bool
    output_init: float | int
    sign_zero: int  # somrl.codes.SIGN_ZERO_CODES
    som_update: int
    word_lo: int
    word_hi: int
    wrap: bool
    som_grid_init: bool
    som_width_exponential: bool
    som_width_start: float
    som_width_trials: int
    coop_width: int
    coop_trials: int
    staircase: bool
    log_length: int
    log_every: int
    sizes: np.ndarray  # (d,) int64: units along each input of the lattice (eta each on the grid)
    box_table: np.ndarray  # (d, kmax) the task's thresholds in the system's units (partition THRESHOLDS); (0, 0)
    box_counts: np.ndarray  # (d,) int64 thresholds per input (THRESHOLDS); (0,) on the grid
    critic: int  # somrl.codes.CRITIC_CODES
    critic_exponential: bool  # the exponential baseline (else the mean of the last critic_trials)
    critic_trials: int  # K, measures the mean baseline keeps (the length of SystemArrays.baseline)
    critic_divisor: float | int  # the exponential baseline's D: b += (m - b) / D
    critic_graded: bool
    critic_scale: float | int  # the graded f's scale, in the measure's units



def box_table(config, task) -> tuple[np.ndarray, np.ndarray] | None:
    """The task's thresholds ``(thresholds, counts)`` (:attr:`somrl.tasks.CartPoleTask.box_table`,
    in the inputs' units) when ``boxes="task"``, else ``None`` (the grid). A task without
    thresholds of its own is a ``ValueError``."""
    return None if config.boxes == "grid" else task_box_table(task)

def task_params(config, task) -> KernelParams:
    """:meth:`kernel_params` for ``task``: its input dimension and, with ``boxes="task"``, its
    thresholds."""
    return kernel_params(config, task.n_inputs, box_table(config, task))

def kernel_params(config, d: int, box_table: tuple[np.ndarray, np.ndarray] | None = None) -> KernelParams:
    """The configuration for input dimension ``d`` as the compiled kernels take it;
    ``box_table``: the thresholds of ``boxes="task"`` (:meth:`box_table`), in the inputs' units.

    With thresholds the kernels' partition is ``THRESHOLDS``
    (:data:`somrl.codes.THRESHOLDS`): the lattice has ``counts[i] + 1`` units along
    input i (``sizes``), the input weights are the thresholds in the system's units (integer
    systems floor them to whole input units, as they read inputs, which must keep them strictly increasing), and
    ``eta`` is the longest row of thresholds (the input weights' columns)."""
    check_integer("d", d, "an integer >= 1 (input dimension)", lo=1, plain=True)
    if config.boxes == "task" and box_table is None:
        raise ValueError("boxes: 'task' needs the task's thresholds (LearnerConfig.task_params(task))")
    eta = config.units
    w0 = 2.0 * (eta - 1) if config.som_width_start is None else float(config.som_width_start)
    num = int if config.integer else float
    word_lo, word_hi = word_range(config.word_size)
    partition = PARTITIONS.index(config.partition)  # the code; the record holds its kind (somrl.partition.som)
    sizes = np.full(d, eta, dtype=np.int64)
    table, counts = np.zeros((0, 0)), np.zeros(0, dtype=np.int64)
    if config.boxes == "task":
        table, counts = _system_thresholds(config, d, *box_table, word_lo, word_hi)
        partition, eta, sizes = THRESHOLDS, max(1, table.shape[1]), counts + 1
    return KernelParams(
        d=d,
        eta=eta,
        n_units=int(np.prod(sizes)),
        partition=kind_of(partition),
        cooperative=config.cooperative,
        integer=config.integer,
        input_scale=float(config.input_resolution * 180.0 / math.pi) if config.integer else 1.0,
        base=num(config.base_eligibility),
        saturation=num(config.saturation),
        half_life=int(config.half_life),
        exact_decay=config.decay == "exact",
        fire_on_entry=config.fire_on == "entry",
        output_init=num(config.output_init),
        sign_zero=SIGN_ZERO_CODES[config.sign_zero],
        som_update=SOM_UPDATE_CODES[config.som_update],
        word_lo=word_lo,
        word_hi=word_hi,
        wrap=config.overflow == "wrap",
        som_grid_init=config.som_init == "grid",
        som_width_exponential=config.som_width_shape == "exponential",
        som_width_start=w0,
        som_width_trials=int(config.som_width_trials),
        coop_width=int(config.coop_width),
        coop_trials=int(config.coop_trials),
        staircase=config.schedule == "staircase",
        log_length=int(config.log_length),
        log_every=int(config.log_every),
        sizes=sizes,
        box_table=table,
        box_counts=counts,
        critic=CRITIC_CODES[config.critic],
        critic_exponential=BASELINE_CODES[config.critic_baseline] == BASELINE_EXPONENTIAL,
        critic_trials=int(config.critic_trials),
        critic_divisor=config.critic_divisor,
        critic_graded=config.critic_signal == "graded",
        critic_scale=num(config.critic_scale),
    )

def _system_thresholds(config, d: int, thresholds: np.ndarray, counts: np.ndarray, word_lo: int, word_hi: int):
    """The thresholds in the system's units (float64; integers floored as inputs are read,
    ``input_resolution`` units per degree of a radian input), padded beyond each row's count
    with a value no input exceeds."""
    counts = np.asarray(counts, dtype=np.int64)
    if counts.shape != (d,):
        raise ValueError(f"boxes: thresholds for {counts.shape[0]} inputs, the task has {d}")
    kmax = int(counts.max()) if d else 0
    out = np.full((d, max(1, kmax)), float(word_hi) if config.integer else float(np.finfo(np.float64).max))
    scale = config.input_resolution * 180.0 / math.pi if config.integer else 1.0
    for i in range(d):
        row = [float(v) * scale for v in thresholds[i, :counts[i]]]
        if config.integer:
            row = [float(math.floor(v)) for v in row]  # as inputs are read (quantize_inputs)
            if any(not word_lo < v < word_hi for v in row):
                raise ValueError(f"boxes: input {i}'s thresholds do not fit the {config.word_size}-bit word at "
                                 f"input_resolution {config.input_resolution:g}")
        if any(b <= a for a, b in itertools.pairwise(row)):
            raise ValueError(f"boxes: input {i}'s thresholds are not strictly increasing in the system's units "
                             f"(input_resolution {config.input_resolution:g} merges some); raise input_resolution")
        out[i, :len(row)] = row
    return out, counts
