"""Input partitioning: classification (eq 4.1-4.2) and partition learning (eq 4.5-4.8).

Three partitionings share one weight array ``in_w`` (float64, 2-D):

* fixed (§4.1.1): ``in_w`` is (d, eta): unit j of dimension i sits at the centre of the j-th
  of eta equal intervals of the input's bounds. On a uniform grid the Manhattan winner
  (eq 4.1) of the eta**d product units is the per-dimension nearest centre, and the lowest
  label among ties is the lowest index in each dimension, so classification costs O(d eta)
  (Table 6.1 treats versions 1-2 this way too).
* direct (§4.2.1): ``in_w`` is (eta**d, d): one d-dimensional SOM; the winner is found over
  all units by the Manhattan distance, ties to the lowest label.
* indexed (§4.2.3): ``in_w`` is (d, eta): d one-dimensional SOMs; their winners' coordinates
  index the eta**d output network.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from somrl.lattice import neighbourhood, radius_of_width

FIXED, DIRECT, INDEXED = 0, 1, 2

__all__ = ["init_input_weights", "classify", "classify_many", "som_width", "learn_partition"]


@njit(cache=True)
def init_input_weights(rng, partition: int, eta: int, lo: np.ndarray, hi: np.ndarray, in_w: np.ndarray,
                       grid: bool = False) -> None:
    """Fixed (or ``grid``): the centres of eta equal regions per input. Direct/indexed:
    uniformly random within the bounds (Figure 4.9), drawn unit by unit, component by
    component, in label order."""
    d = lo.shape[0]
    if partition == FIXED or (grid and partition == INDEXED):
        for i in range(d):
            width = (hi[i] - lo[i]) / eta
            for j in range(eta):
                in_w[i, j] = lo[i] + (j + 0.5) * width
    elif grid:  # direct map on the grid of region centres
        for u in range(in_w.shape[0]):
            rest = u
            for i in range(d - 1, -1, -1):
                c = rest % eta
                rest //= eta
                in_w[u, i] = lo[i] + (c + 0.5) * (hi[i] - lo[i]) / eta
    elif partition == DIRECT:
        for u in range(in_w.shape[0]):
            for i in range(d):
                in_w[u, i] = lo[i] + (hi[i] - lo[i]) * rng.random()
    else:
        for i in range(d):
            for j in range(eta):
                in_w[i, j] = lo[i] + (hi[i] - lo[i]) * rng.random()


@njit(cache=True, inline="always")
def _nearest_1d(w_row: np.ndarray, x: float) -> int:
    best = math.inf
    c = 0
    for j in range(w_row.shape[0]):
        dist = abs(w_row[j] - x)
        if dist < best:  # strict: ties keep the lowest index (eq 4.2)
            best = dist
            c = j
    return c


@njit(cache=True, inline="always")
def _nearest_unit(in_w: np.ndarray, x: np.ndarray, guess: int) -> int:
    """Direct SOM: the Manhattan winner over all units, ties to the lowest label (eq 4.1-4.2).

    ``guess`` (a unit, or -1) only speeds the search up: starting from its distance, most
    units are rejected after their first components. The result is the same for any guess.
    """
    d = x.shape[0]
    best = math.inf
    s = 0
    if guess >= 0:
        s = guess
        best = 0.0
        for i in range(d):
            best += abs(in_w[guess, i] - x[i])
    for u in range(in_w.shape[0]):
        if u == guess:
            continue
        later = u > s  # a later label must be strictly nearer; an earlier one may tie
        dist = 0.0
        for i in range(d):
            dist += abs(in_w[u, i] - x[i])
            if dist > best or (later and dist == best):
                break
        if dist < best or (dist == best and u < s):
            best = dist
            s = u
    return s


@njit(cache=True, inline="always")
def classify(partition: int, in_w: np.ndarray, x: np.ndarray, guess: int = -1) -> int:
    """The winning unit's flat label for input ``x`` (eq 4.1-4.2; indexed: §4.2.3).

    ``guess`` is a likely winner (e.g. the previous step's) for the direct search; it never
    changes the result.
    """
    if partition == DIRECT:
        return _nearest_unit(in_w, x, guess)
    d = x.shape[0]
    s = 0
    eta = in_w.shape[1]
    for i in range(d):
        s = s * eta + _nearest_1d(in_w[i], x[i])
    return s


@njit(cache=True)
def classify_many(partition: int, in_w: np.ndarray, points: np.ndarray, out: np.ndarray) -> None:
    """``classify`` for each row of ``points`` (n, d), into ``out`` (n,) (for figures and analysis)."""
    guess = -1
    for k in range(points.shape[0]):
        guess = classify(partition, in_w, points[k], guess)
        out[k] = guess


@njit(cache=True, inline="always")
def som_width(T: int, w_start: float, w_trials: int, exponential: bool = False) -> float:
    """W(T) from ``w_start`` at T = 1 to 0 at T = ``w_trials`` (ours; see LearnerConfig):
    linear, or exponential (halving every (w_trials - 1)/5 trials) and 0 from ``w_trials`` on."""
    if w_trials <= 1 or T >= w_trials:
        return 0.0
    frac = (T - 1) / (w_trials - 1)
    if exponential:
        return w_start * 2.0 ** (-5.0 * frac)
    return w_start * (1.0 - frac)


@njit(cache=True)
def learn_partition(
    partition: int,
    eta: int,
    in_w: np.ndarray,
    log: np.ndarray,
    n_log: int,
    T: int,
    t_final: int,
    failure: bool,
    w_start: float,
    w_trials: int,
    w_exponential: bool,
    ibuf: np.ndarray,
    units_buf: np.ndarray,
) -> None:
    """Replay the trial's logged inputs through eq 4.6 (direct and indexed SOMs).

    v_new = v_old + alpha(T) gamma(t_final) (x - v_old) f'   for every unit in N_s(T) (eq 4.5)

    with alpha(T) = 1/T (eq 4.7), gamma = min(1, 2/t_final) (eq 4.8), f' = 1 on failure and 0
    on success: a successful trial changes nothing, so it is not replayed.
    """
    if partition == FIXED or not failure or t_final <= 0:
        return
    rate = (1.0 / T) * min(1.0, 2.0 / t_final)
    radius = radius_of_width(som_width(T, w_start, w_trials, w_exponential))
    d = log.shape[1]
    s = -1
    for k in range(n_log):
        x = log[k]
        if partition == DIRECT:
            s = _nearest_unit(in_w, x, s)
            m = neighbourhood(s, radius, eta, d, ibuf, units_buf)
            for j in range(m):
                u = units_buf[j]
                for i in range(d):
                    in_w[u, i] += rate * (x[i] - in_w[u, i])
        else:
            for i in range(d):
                c = _nearest_1d(in_w[i], x[i])
                for j in range(max(c - radius, 0), min(c + radius, eta - 1) + 1):
                    in_w[i, j] += rate * (x[i] - in_w[i, j])
