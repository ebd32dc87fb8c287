"""One learning system: its arrays and the three compiled operations on them.

``init_system`` (start of a run), ``act`` (one time step: classify, log, fire, respond) and
``end_trial`` (partition learning, eq 4.3, eq 4.10) are the only implementation of the
thesis's rules; the step-by-step :class:`somrl.Agent` and the batch runner both call them.
The arrays are float64 for ``arithmetic="float"`` and integer words (``word_size`` bits) for
``arithmetic="integer"``; numba compiles the same functions for each (:mod:`somrl.arithmetic`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from somrl.arithmetic import quantize_inputs, uniform_value
from somrl.codes import CRITIC_TASK
from somrl.lattice import radius_of_width
from somrl.learner.packing import KernelParams
from somrl.partition.search import cert_length
from somrl.partition.som import (
    classify,
    init_input_weights,
    lattice_of,
    learn_partition,
    learns_partition,
    reindex_partition,
)
from somrl.response.critic import feedback
from somrl.response.kernels import cooperate, fired_trace, learn_responses
from somrl.thesis import DIRECT, INDEXED
from somrl.views import borrowed_record

__all__ = ["SystemArrays", "allocate", "word_dtype", "system_bounds", "init_system", "act", "act_arrays",
           "end_trial", "reindex", "TRIALS_DONE", "N_MEASURED"]

# counters[...]
N_FIRED, STEP, N_LOG, PREV_UNIT, TRIALS_DONE, N_MEASURED = 0, 1, 2, 3, 4, 5


class SystemArrays(NamedTuple):
    """The state of one learning system (numba-compatible)."""

    out_w: np.ndarray  # (eta**d,) output weights; action = right if w > 0 (§4.1.3)
    elig: np.ndarray  # (eta**d,) eligibility at the unit's last firing
    last_t: np.ndarray  # (eta**d,) int64 step of the last firing this trial, -1 if none
    in_w: np.ndarray  # (d, eta) fixed/indexed, (eta**d, d) direct, (d, kmax) thresholds: input weights (system units)
    log: np.ndarray  # (log_length, d) this trial's inputs (system units), for partition learning
    fired: np.ndarray  # (eta**d,) int64 units that fired this trial, in order of first firing
    counters: np.ndarray  # int64 [n_fired, step, n_log, previous unit, trials done, trials measured by the critic]
    ibuf: np.ndarray  # int64 scratch for lattice neighbourhoods (5d)
    units_buf: np.ndarray  # int64 scratch (eta**d,)
    tmp: np.ndarray  # scratch (eta**d,) for eq 4.10, in the weights' arithmetic (int64 for integers)
    xq: np.ndarray  # (d,) the current input in system units
    order: np.ndarray  # direct maps: (eta**d,) int64 units sorted by search key; (0,) otherwise
    keys: np.ndarray  # direct maps: their keys (float64, or int64 for integers), ascending
    rank: np.ndarray  # direct maps: (eta**d,) int64 position of each unit in ``order``
    cert: np.ndarray  # direct maps: the last search's certificate (nearest_unit_certified; cert_length(d))
    baseline: np.ndarray  # the relative critic's memory (somrl.response.critic): the mean baseline's last
    # critic_trials measures (a ring), else one value; in the stored words
    # order/keys/rank/cert are the direct map's search index (somrl.partition.kernels), derived
    # from in_w; after setting in_w by hand, call ``reindex``.


def word_dtype(p: KernelParams) -> np.dtype:
    """The dtype of a system's stored quantities: float64, or a signed word of ``word_size`` bits."""
    if not p.integer:
        return np.dtype(np.float64)
    return np.dtype(np.int16) if p.word_hi < (1 << 15) else np.dtype(np.int32)


def allocate(p: KernelParams) -> SystemArrays:
    """Zeroed arrays for a system with kernel parameters ``p``."""
    n, d = p.n_units, p.d
    dt = word_dtype(p)
    direct = p.partition.code == DIRECT
    in_shape = (n, d) if direct else (d, p.eta)
    log_rows = p.log_length if p.partition.code in (DIRECT, INDEXED) else 1
    n_index = n if direct else 0
    wide = np.int64 if p.integer else np.float64  # intermediate sums (somrl.arithmetic.widen)
    return SystemArrays(
        out_w=np.zeros(n, dtype=dt),
        elig=np.zeros(n, dtype=dt),
        last_t=np.full(n, -1, dtype=np.int64),
        in_w=np.zeros(in_shape, dtype=dt),
        log=np.zeros((log_rows, d), dtype=dt),
        fired=np.zeros(n, dtype=np.int64),
        counters=np.array([0, 0, 0, -1, 0, 0], dtype=np.int64),
        ibuf=np.zeros(5 * d, dtype=np.int64),
        units_buf=np.zeros(n, dtype=np.int64),
        tmp=np.zeros(n, dtype=wide),
        xq=np.zeros(d, dtype=dt),
        order=np.zeros(n_index, dtype=np.int64),
        keys=np.zeros(n_index, dtype=wide),
        rank=np.zeros(n_index, dtype=np.int64),
        cert=np.full(cert_length(d) if direct else 0, -1, dtype=wide),
        baseline=np.zeros(baseline_length(p), dtype=dt),
    )


def baseline_length(p: KernelParams) -> int:
    """The words of the relative critic's memory: K measures for the mean baseline, one value for
    the exponential one; one (unused) word with the task's critic."""
    return p.critic_trials if p.critic != CRITIC_TASK and not p.critic_exponential else 1


def system_bounds(p: KernelParams, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The input bounds (radians) in the system's units: unchanged for floats; for integers the
    nearest whole number of input units (+-90 deg at 1.4 units per degree is +-126)."""
    lo = np.ascontiguousarray(lo, dtype=np.float64)
    hi = np.ascontiguousarray(hi, dtype=np.float64)
    if not p.integer:
        return lo, hi
    dt = word_dtype(p)
    to_units = [round(float(v) * p.input_scale) for v in lo], [round(float(v) * p.input_scale) for v in hi]
    qlo, qhi = np.array(to_units[0], dtype=dt), np.array(to_units[1], dtype=dt)
    if np.any(qlo >= qhi):
        raise ValueError(f"input_resolution: {p.input_scale * math.pi / 180:g} units per degree leaves an "
                         f"input range of less than one unit")
    return qlo, qhi


@njit(cache=True, nogil=True, forceinline=False)
def reindex(p: KernelParams, s: SystemArrays) -> None:
    """Rebuild a direct map's search index from its input weights (after ``in_w`` was set by
    hand; the compiled rules keep it up to date themselves). Nothing to do for other maps."""
    reindex_partition(p.partition, s.in_w, s.order, s.keys, s.rank, s.cert)


@njit(cache=True, nogil=True, forceinline=False)
def init_system(rng, p: KernelParams, lo: np.ndarray, hi: np.ndarray, s: SystemArrays) -> None:
    """Random initial weights for a new run (§5: "all of the weights ... random values").

    ``lo``, ``hi``: the input bounds in the system's units (:func:`system_bounds`). Draw order
    (part of the reproducibility contract): the eta**d output weights, uniform on
    [-output_init, output_init], in label order, then the input weights (see
    ``init_input_weights``); one ``rng.random()`` per weight in either arithmetic.
    """
    w0 = p.output_init
    for u in range(p.n_units):
        s.out_w[u] = uniform_value(rng.random(), -w0, w0)
    init_input_weights(rng, p.partition, p.eta, lo, hi, s.in_w, p.som_grid_init)
    for i in range(p.box_table.shape[0]):  # the task's thresholds (Thresholds; (0, 0) for the other kinds), fixed
        for j in range(p.box_table.shape[1]):
            s.in_w[i, j] = p.box_table[i, j]
    reindex(p, s)
    s.elig[:] = 0
    s.last_t[:] = -1
    s.counters[N_FIRED] = 0
    s.counters[STEP] = 0
    s.counters[N_LOG] = 0
    s.counters[PREV_UNIT] = -1
    s.counters[TRIALS_DONE] = 0
    s.counters[N_MEASURED] = 0
    s.baseline[:] = 0


@njit(cache=True, forceinline=True)
def act_arrays(p: KernelParams, in_w: np.ndarray, out_w: np.ndarray, elig: np.ndarray, last_t: np.ndarray,
               log: np.ndarray, fired: np.ndarray, c: np.ndarray, xq: np.ndarray, order: np.ndarray,
               keys: np.ndarray, cert: np.ndarray, x: np.ndarray, learn: bool) -> int:
    """One time step: the input ``x`` (radians) is read in the system's units (``quantize_inputs``),
    the winning unit selects the responding output unit, whose weight's sign is the action
    (1 = right if w > 0, else 0 = left; §4.1.3).

    With ``learn``: log the input for partition learning (direct/indexed; every ``log_every``-th
    step) and fire the unit.
    (The arrays are passed one by one so that compiled loops can hoist them; see ``act``.)
    """
    quantize_inputs(x, p.input_scale, xq)
    unit = classify(p.partition, in_w, xq, c[PREV_UNIT] if learn else -1, order, keys, cert, p.box_counts)
    if learn:
        t = c[STEP] + 1
        c[STEP] = t
        if learns_partition(p.partition) and c[N_LOG] < p.log_length and (p.log_every == 1 or (t - 1) % p.log_every == 0):
            row = c[N_LOG]
            for i in range(xq.shape[0]):
                log[row, i] = xq[i]
            c[N_LOG] = row + 1
        if not (p.fire_on_entry and unit == c[PREV_UNIT]):
            last = last_t[unit]
            if last < 0:  # first firing this trial
                fired[c[N_FIRED]] = unit
                c[N_FIRED] += 1
            elig[unit] = fired_trace(elig[unit], t - last, last < 0, p.base, p.saturation, p.half_life,
                                     p.exact_decay)
            last_t[unit] = t
        c[PREV_UNIT] = unit
    return 1 if out_w[unit] > 0 else 0


@njit(cache=True, forceinline=False)
def act(p: KernelParams, s: SystemArrays, x: np.ndarray, learn: bool) -> int:
    """:func:`act_arrays` on a system's arrays (the step-by-step agent's entry point)."""
    return act_arrays(p, s.in_w, s.out_w, s.elig, s.last_t, s.log, s.fired, s.counters, s.xq, s.order, s.keys,
                      s.cert, x, learn)


@njit(cache=True, forceinline=False)
def end_trial(p: KernelParams, s: SystemArrays, success: bool, measure: float) -> None:
    """Learning at the end of trial T: the critic's feedback f (the task's success or failure, or
    with ``critic="relative"`` the trial's ``measure`` against the recent trials';
    :func:`somrl.response.critic.feedback`), partition learning (eq 4.6, direct/indexed; f' = 1
    when f < 0), response learning (eq 4.3), then cooperation (eq 4.10, cooperative versions,
    T <= coop_trials). ``measure`` is ignored with the task's critic."""
    p, s = borrowed_record(p), borrowed_record(s)
    c = s.counters
    T = c[TRIALS_DONE] + 1
    t_final = c[STEP]
    f, f_scale = feedback(p.critic, p.critic_exponential, p.critic_divisor, p.critic_graded, p.critic_scale,
                          p.word_lo, p.word_hi, s.baseline, c[N_MEASURED], success, measure)
    if p.critic != CRITIC_TASK:
        c[N_MEASURED] += 1
    learn_partition(p.partition, p.eta, s.in_w, s.log, c[N_LOG], T, t_final, f < 0,
                    p.som_width_start, p.som_width_trials, p.som_width_exponential, p.som_update,
                    s.ibuf, s.units_buf, s.order, s.keys, s.rank, s.cert)
    learn_responses(s.out_w, s.elig, s.last_t, s.fired, c[N_FIRED], t_final, T, f, f_scale, p.critic_graded,
                    p.half_life, p.exact_decay, p.staircase, p.sign_zero, p.word_lo, p.word_hi, p.wrap)
    if p.cooperative and T <= p.coop_trials:
        radius = radius_of_width(float(p.coop_width))
        if radius > 0:
            cooperate(s.out_w, radius, T, p.staircase, lattice_of(p.partition, p.eta, p.sizes), p.d, s.tmp, s.ibuf,
                      s.units_buf)
    c[N_FIRED] = 0
    c[STEP] = 0
    c[N_LOG] = 0
    c[PREV_UNIT] = -1
    c[TRIALS_DONE] = T
