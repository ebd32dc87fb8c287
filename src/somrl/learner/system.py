"""One learning system: its arrays and the three compiled operations on them.

``init_system`` (start of a run), ``act`` (one time step: classify, log, fire, respond) and
``end_trial`` (partition learning, eq 4.3, eq 4.10) are the only implementation of the
thesis's rules; the step-by-step :class:`somrl.Agent` and the batch runner both call them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from somrl.learner.config import DIRECT, FIXED, KernelParams
from somrl.lattice import radius_of_width
from somrl.partition.kernels import classify, init_input_weights, learn_partition
from somrl.response.kernels import beta, cooperate, fired_trace, learn_responses

__all__ = ["SystemArrays", "allocate", "init_system", "act", "act_arrays", "end_trial"]

# counters[...]
N_FIRED, STEP, N_LOG, PREV_UNIT, TRIALS_DONE = 0, 1, 2, 3, 4


class SystemArrays(NamedTuple):
    """The state of one learning system (numba-compatible)."""

    out_w: np.ndarray  # (eta**d,) output weights; action = right if w > 0 (§4.1.3)
    elig: np.ndarray  # (eta**d,) eligibility at the unit's last firing
    last_t: np.ndarray  # (eta**d,) int64 step of the last firing this trial, -1 if none
    in_w: np.ndarray  # (d, eta) fixed/indexed, (eta**d, d) direct: input weights
    log: np.ndarray  # (log_length, d) this trial's inputs, for partition learning
    fired: np.ndarray  # (eta**d,) int64 units that fired this trial, in order of first firing
    counters: np.ndarray  # int64 [n_fired, step, n_log, previous unit, trials done]
    ibuf: np.ndarray  # int64 scratch for lattice neighbourhoods (4d)
    units_buf: np.ndarray  # int64 scratch (eta**d,)
    tmp: np.ndarray  # float64 scratch (eta**d,)


def allocate(p: KernelParams) -> SystemArrays:
    """Zeroed arrays for a system with kernel parameters ``p``."""
    n, d, eta = p.n_units, p.d, p.eta
    in_shape = (n, d) if p.partition == DIRECT else (d, eta)
    log_rows = p.log_length if p.partition != FIXED else 1
    return SystemArrays(
        out_w=np.zeros(n),
        elig=np.zeros(n),
        last_t=np.full(n, -1, dtype=np.int64),
        in_w=np.zeros(in_shape),
        log=np.zeros((log_rows, d)),
        fired=np.zeros(n, dtype=np.int64),
        counters=np.array([0, 0, 0, -1, 0], dtype=np.int64),
        ibuf=np.zeros(4 * d, dtype=np.int64),
        units_buf=np.zeros(n, dtype=np.int64),
        tmp=np.zeros(n),
    )


@njit(cache=True)
def init_system(rng, p: KernelParams, lo: np.ndarray, hi: np.ndarray, s: SystemArrays) -> None:
    """Random initial weights for a new run (§5: "all of the weights ... random values").

    Draw order (part of the reproducibility contract): the eta**d output weights
    U(-w0, w0) in label order, then the input weights (see ``init_input_weights``).
    """
    w0 = p.output_init
    for u in range(p.n_units):
        s.out_w[u] = w0 * (2.0 * rng.random() - 1.0)
    init_input_weights(rng, p.partition, p.eta, lo, hi, s.in_w, p.som_grid_init)
    s.elig[:] = 0.0
    s.last_t[:] = -1
    s.counters[N_FIRED] = 0
    s.counters[STEP] = 0
    s.counters[N_LOG] = 0
    s.counters[PREV_UNIT] = -1
    s.counters[TRIALS_DONE] = 0


@njit(cache=True, inline="always")
def act_arrays(p: KernelParams, in_w: np.ndarray, out_w: np.ndarray, elig: np.ndarray, last_t: np.ndarray,
               log: np.ndarray, fired: np.ndarray, c: np.ndarray, x: np.ndarray, learn: bool) -> int:
    """One time step: the winning unit for ``x`` selects the responding output unit, whose
    weight's sign is the action (1 = right if w > 0, else 0 = left; §4.1.3).

    With ``learn``: log ``x`` for partition learning (direct/indexed) and fire the unit.
    (The arrays are passed one by one so that compiled loops can hoist them; see ``act``.)
    """
    unit = classify(p.partition, in_w, x, c[PREV_UNIT] if learn else -1)
    if learn:
        t = c[STEP] + 1
        c[STEP] = t
        if p.partition != FIXED and c[N_LOG] < p.log_length:
            row = c[N_LOG]
            for i in range(x.shape[0]):
                log[row, i] = x[i]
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
    return 1 if out_w[unit] > 0.0 else 0


@njit(cache=True)
def act(p: KernelParams, s: SystemArrays, x: np.ndarray, learn: bool) -> int:
    """:func:`act_arrays` on a system's arrays (the step-by-step agent's entry point)."""
    return act_arrays(p, s.in_w, s.out_w, s.elig, s.last_t, s.log, s.fired, s.counters, x, learn)


@njit(cache=True)
def end_trial(p: KernelParams, s: SystemArrays, success: bool) -> None:
    """Learning at the end of trial T: partition learning (eq 4.6, direct/indexed), response
    learning (eq 4.3), then cooperation (eq 4.10, cooperative versions, T <= coop_trials)."""
    c = s.counters
    T = c[TRIALS_DONE] + 1
    t_final = c[STEP]
    learn_partition(p.partition, p.eta, s.in_w, s.log, c[N_LOG], T, t_final, not success,
                    p.som_width_start, p.som_width_trials, p.som_width_exponential, s.ibuf, s.units_buf)
    learn_responses(s.out_w, s.elig, s.last_t, s.fired, c[N_FIRED], t_final, T, success,
                    p.half_life, p.exact_decay, p.staircase)
    if p.cooperative and T <= p.coop_trials:
        radius = radius_of_width(float(p.coop_width))
        if radius > 0:
            cooperate(s.out_w, radius, beta(T, p.staircase), p.eta, p.d, s.tmp, s.ibuf, s.units_buf)
    c[N_FIRED] = 0
    c[STEP] = 0
    c[N_LOG] = 0
    c[PREV_UNIT] = -1
    c[TRIALS_DONE] = T
