"""Response learning: saturating eligibility traces, eq 4.3-4.4, and cooperation, eq 4.10-4.11.

Each rule is written once; numba compiles it for float64 and for integer arrays, and the
primitives of :mod:`somrl.arithmetic` (``tdiv``, ``halve``, ``schedule_divisor``, ``narrow_word``)
give each arithmetic its semantics (integer: C division, truncating toward zero).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from somrl.arithmetic import halve, narrow_word, scale_frac, schedule_divisor, tdiv
from somrl.codes import SIGN_NEGATIVE, SIGN_POSITIVE
from somrl.lattice import neighbourhood

__all__ = ["decay", "fired_trace", "learn_responses", "cooperate"]


@njit(cache=True, forceinline=True)
def decay(e, n: int, half_life: int, exact: bool):
    """Eligibility ``e`` after ``n`` steps of decay with half-life L (§6.3.3).

    The thesis's approximation (the default)::

        e' = e / 2^(n div L)                     (eq 6.2; a right shift for integers)
        e  = e' - e' (n mod L) / (2L)            (eq 6.3; integer division for integers)

    ``exact``: e 2^(-n/L), the decay eq 6.2-6.3 approximate (truncated to an integer for
    integer eligibilities).
    """
    if n <= 0:
        return e
    if exact:
        return scale_frac(e, 2.0 ** (-n / half_life))
    if n < half_life:  # no whole half-life has passed: eq 6.2 divides by 2^0
        return e - tdiv(e * n, 2 * half_life)
    k = tdiv(n, half_life)  # n div L (n > 0)
    e1 = halve(e, k)
    return e1 - tdiv(e1 * (n - k * half_life), 2 * half_life)


@njit(cache=True, forceinline=True)
def fired_trace(e, n: int, first: bool, base, saturation, half_life: int, exact: bool):
    """A unit's eligibility just after it fires: its trace decayed over the ``n`` steps since
    its last firing (0 if ``first``), plus the base eligibility, capped at the saturation
    value (the saturating trace, §4.1.3)."""
    if first:
        e = 0
    else:
        e = decay(e, n, half_life, exact)
    e = e + base
    if e > saturation:
        e = saturation
    return e


@njit(cache=True, forceinline=False)
def learn_responses(out_w: np.ndarray, elig: np.ndarray, last_t: np.ndarray, fired: np.ndarray,
                    n_fired: int, t_final: int, T: int, f, f_scale, graded: bool, half_life: int, exact: bool,
                    staircase: bool, sign_zero: int, word_lo: int, word_hi: int, wrap: bool) -> None:
    """Eq 4.3 at trial end for every unit that fired: w_new = sign(w)(|w| + e sigma(T) f).

    f is the critic's (:func:`somrl.response.critic.feedback`): +1 on success, -1 on failure with
    the task's critic. A ``graded`` f is ``f / f_scale`` in [-1, 1], applied as ``(e sigma(T) f)
    div f_scale``; otherwise f is +1 or -1 and the step is ``e sigma(T)`` times it. e sigma(T) is
    computed as e divided by
    ``schedule_divisor(T, 1)`` ("dividing e by 1 for the first 10 trials, by 2 for the second
    10...", §4.1.3; integer division for integer systems). Each unit's trace is first decayed to
    the end of the trial (eq 6.2-6.3). Units that did not fire have e = 0 and are unchanged.

    sign(0) (``LearnerConfig.sign_zero``, codes in :mod:`somrl.codes`): ``SIGN_NEGATIVE``: sign(0) = -1
    (a zero weight acts "left", §4.1.3, and learns as a negative one); ``SIGN_ZERO``: the literal
    sign(0) = 0, so a weight that is exactly 0 stays 0 (only eq 4.10 can move it); ``SIGN_POSITIVE``:
    sign(0) = +1. The new weight is stored with ``narrow_word`` (integer words:
    clamped to [word_lo, word_hi], or wrapped with ``wrap``). Resets the traces for the next trial.
    """
    for k in range(n_fired):
        u = fired[k]
        e = decay(elig[u], t_final - last_t[u], half_life, exact)
        step = tdiv(e, schedule_divisor(T, 1, staircase, e))
        step = tdiv(step * f, f_scale) if graded else step * f
        w = out_w[u]
        if w > 0 or (w == 0 and sign_zero == SIGN_POSITIVE):
            out_w[u] = narrow_word(w + step, word_lo, word_hi, wrap)
        elif w < 0 or sign_zero == SIGN_NEGATIVE:
            out_w[u] = narrow_word(w - step, word_lo, word_hi, wrap)  # -(|w| + step), without negating a word
        elig[u] = 0
        last_t[u] = -1


@njit(cache=True, forceinline=False)
def cooperate(out_w: np.ndarray, radius: int, T: int, staircase: bool, sizes: np.ndarray, d: int, tmp: np.ndarray,
              ibuf: np.ndarray, units_buf: np.ndarray) -> None:
    """Eq 4.10 for every unit at once: w_i = (1 - beta) w_i + beta sum_{n in N_i} w_n / m.

    With beta = 1 / D and D = ``schedule_divisor(T, 2)`` (eq 4.11) this is computed as

        w_i = ((D - 1) w_i + (sum_n w_n) / m) / D

    (integer divisions for integer systems, each truncating toward zero; the result lies between
    w_i and the neighbourhood mean, so it never leaves the word). N_i is the edge-clipped
    neighbourhood of half-side ``radius`` (it includes i), m its size, on the lattice ``sizes``: ``sizes[i]``
    units along input i, or an integer eta along every input (the grid; :func:`somrl.lattice.lattice_size`);
    all units are updated from the weights before this call (synchronous update). ``ibuf``: int64 scratch of
    length >= 4d.
    """
    n_units = out_w.shape[0]
    for i in range(n_units):
        tmp[i] = out_w[i]
    for i in range(n_units):
        m = neighbourhood(i, radius, sizes, d, ibuf, units_buf)
        acc = tmp[units_buf[0]]
        for j in range(1, m):
            acc += tmp[units_buf[j]]
        den = schedule_divisor(T, 2, staircase, acc)
        out_w[i] = tdiv((den - 1) * tmp[i] + tdiv(acc, m), den)
