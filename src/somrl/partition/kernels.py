"""Input partitioning: classification (eq 4.1-4.2) and partition learning (eq 4.5-4.8).

Three partitionings share one weight array ``in_w`` (2-D; float64, or integer words in the
system's input units for ``arithmetic="integer"``, see :mod:`somrl.arithmetic`):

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

import numpy as np
from numba import njit

from somrl.arithmetic import quantize_inputs, tdiv, uniform_value
from somrl.lattice import neighbourhood, radius_of_width
from somrl.thesis import DIRECT, FIXED, INDEXED  # noqa: F401  (the partition ids, written once)

__all__ = ["init_input_weights", "classify", "classify_many", "som_width", "som_step", "learn_partition",
           "SOM_JOINT", "SOM_ALPHA_FIRST", "SOM_GAMMA_FIRST"]


SOM_JOINT, SOM_ALPHA_FIRST, SOM_GAMMA_FIRST = 0, 1, 2
"""The integer forms of eq 4.6's step alpha(T) gamma(t_final) (x - v) (``LearnerConfig.som_update``):
``2(x - v) div (T t_final)``, ``2((x - v) div T) div t_final`` and ``2((x - v) div t_final) div T``.
(Nested truncating divisions compose, ``(a div b) div c == a div (b c)``, so e.g.
``(2(x - v) div t_final) div T`` is the joint form; the forms differ only where the factor 2 comes
after a truncation.) They agree for floats (up to rounding)."""


@njit(cache=True)
def init_input_weights(rng, partition: int, eta: int, lo: np.ndarray, hi: np.ndarray, in_w: np.ndarray,
                       grid: bool = False) -> None:
    """Fixed (or ``grid``): the centres of eta equal regions per input,
    ``lo + (2j + 1)(hi - lo) / (2 eta)`` (integer division for integer systems). Direct/indexed:
    uniformly random within the bounds (Figure 4.9), one ``rng.random()`` per component, unit by
    unit, component by component, in label order. ``lo``, ``hi`` are in the system's units."""
    d = lo.shape[0]
    if partition == FIXED or (grid and partition == INDEXED):
        for i in range(d):
            for j in range(eta):
                in_w[i, j] = lo[i] + tdiv((2 * j + 1) * (hi[i] - lo[i]), 2 * eta)
    elif grid:  # direct map on the grid of region centres
        for u in range(in_w.shape[0]):
            rest = u
            for i in range(d - 1, -1, -1):
                c = rest % eta
                rest //= eta
                in_w[u, i] = lo[i] + tdiv((2 * c + 1) * (hi[i] - lo[i]), 2 * eta)
    elif partition == DIRECT:
        for u in range(in_w.shape[0]):
            for i in range(d):
                in_w[u, i] = uniform_value(rng.random(), lo[i], hi[i])
    else:
        for i in range(d):
            for j in range(eta):
                in_w[i, j] = uniform_value(rng.random(), lo[i], hi[i])


@njit(cache=True, inline="always")
def _nearest_1d(w_row: np.ndarray, x) -> int:
    best = abs(w_row[0] - x)
    c = 0
    for j in range(1, w_row.shape[0]):
        dist = abs(w_row[j] - x)
        if dist < best:  # strict: ties keep the lowest index (eq 4.2)
            best = dist
            c = j
    return c


@njit(cache=True, inline="always")
def _manhattan(in_w: np.ndarray, u: int, x: np.ndarray):
    dist = abs(in_w[u, 0] - x[0])
    for i in range(1, x.shape[0]):
        dist += abs(in_w[u, i] - x[i])
    return dist


@njit(cache=True, inline="always")
def _nearest_unit(in_w: np.ndarray, x: np.ndarray, guess: int) -> int:
    """Direct SOM: the Manhattan winner over all units, ties to the lowest label (eq 4.1-4.2).

    ``guess`` (a unit, or -1) only speeds the search up: starting from its distance, most
    units are rejected after their first components. The result is the same for any guess.
    """
    d = x.shape[0]
    s = guess if guess >= 0 else 0
    best = _manhattan(in_w, s, x)
    for u in range(in_w.shape[0]):
        if u == s:
            continue
        later = u > s  # a later label must be strictly nearer; an earlier one may tie
        dist = abs(in_w[u, 0] - x[0])
        for i in range(1, d):
            if dist > best or (later and dist == best):
                break
            dist += abs(in_w[u, i] - x[i])
        if dist < best or (dist == best and u < s):
            best = dist
            s = u
    return s


@njit(cache=True, inline="always")
def classify(partition: int, in_w: np.ndarray, x: np.ndarray, guess: int = -1) -> int:
    """The winning unit's flat label for input ``x`` (eq 4.1-4.2; indexed: §4.2.3).

    ``x`` is in the system's units (see ``quantize_inputs``). ``guess`` is a likely winner
    (e.g. the previous step's) for the direct search; it never changes the result.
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
def classify_many(partition: int, in_w: np.ndarray, points: np.ndarray, scale: float, xq: np.ndarray,
                  out: np.ndarray) -> None:
    """``classify`` for each row of ``points`` (n, d; radians, quantized into the system's
    units through the scratch row ``xq``), into ``out`` (n,) (for figures and analysis)."""
    guess = -1
    for k in range(points.shape[0]):
        quantize_inputs(points[k], scale, xq)
        guess = classify(partition, in_w, xq, guess)
        out[k] = guess


@njit(cache=True, inline="always")
def som_width(T: int, w_start: float, w_trials: int, exponential: bool = False) -> float:
    """W(T) from ``w_start`` at T = 1 to 0 at T = ``w_trials`` (ours; see LearnerConfig):
    linear, or exponential (halving every (w_trials - 1)/5 trials) and 0 from ``w_trials`` on.
    A function of the trial number only; its radius floor(W/2) (eq 4.5) is an integer."""
    if w_trials <= 1 or T >= w_trials:
        return 0.0
    frac = (T - 1) / (w_trials - 1)
    if exponential:
        return w_start * 2.0 ** (-5.0 * frac)
    return w_start * (1.0 - frac)


@njit(cache=True, inline="always")
def som_step(diff, T: int, t_final: int, form: int):
    """Eq 4.6's step alpha(T) gamma(t_final) (x - v) for f' = 1, with alpha = 1/T (eq 4.7) and
    gamma = min(1, 2/t_final) (eq 4.8; the text bounds gamma by 1, so trials of 1-2 steps give
    (x - v)/T). Integer systems: the divisions truncate toward zero in the order ``form`` names."""
    if t_final <= 2:
        return tdiv(diff, T)
    if form == SOM_JOINT:
        return tdiv(2 * diff, T * t_final)
    if form == SOM_ALPHA_FIRST:
        return tdiv(2 * tdiv(diff, T), t_final)
    return tdiv(2 * tdiv(diff, t_final), T)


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
    form: int,
    ibuf: np.ndarray,
    units_buf: np.ndarray,
) -> None:
    """Replay the trial's logged inputs through eq 4.6 (direct and indexed SOMs).

    v_new = v_old + alpha(T) gamma(t_final) (x - v_old) f'   for every unit in N_s(T) (eq 4.5)

    (the step: ``som_step``). f' = 1 on failure and 0 on success: a successful trial changes
    nothing, so it is not replayed. Each step moves v toward x and never past it, so the
    weights stay within the range of the inputs.
    """
    if partition == FIXED or not failure or t_final <= 0:
        return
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
                    in_w[u, i] += som_step(x[i] - in_w[u, i], T, t_final, form)
        else:
            for i in range(d):
                c = _nearest_1d(in_w[i], x[i])
                for j in range(max(c - radius, 0), min(c + radius, eta - 1) + 1):
                    in_w[i, j] += som_step(x[i] - in_w[i, j], T, t_final, form)
