"""Response learning: saturating eligibility traces, eq 4.3-4.4, and cooperation, eq 4.10-4.11."""

from __future__ import annotations

import numpy as np
from numba import njit

from somrl.lattice import neighbourhood

__all__ = ["decay", "fired_trace", "sigma", "beta", "learn_responses", "cooperate"]


@njit(cache=True, inline="always")
def decay(e: float, n: int, half_life: int, exact: bool) -> float:
    """Eligibility ``e`` after ``n`` steps of decay with half-life L (§6.3.3).

    exact: e 2^(-n/L). Otherwise the thesis's approximation:
        e' = e / 2^(n div L)                     (eq 6.2)
        e  = e' - e' (n mod L) / (2L)            (eq 6.3)
    """
    if n <= 0:
        return e
    if exact:
        return e * 2.0 ** (-n / half_life)
    if n < half_life:  # no whole half-life has passed: eq 6.2 divides by 2^0
        return e - e * n / (2.0 * half_life)
    halvings = n // half_life
    e1 = e / 2.0**halvings
    return e1 - e1 * (n % half_life) / (2.0 * half_life)


@njit(cache=True, inline="always")
def fired_trace(e: float, n: int, first: bool, base: float, saturation: float, half_life: int,
                exact: bool) -> float:
    """A unit's eligibility just after it fires: its trace decayed over the ``n`` steps since
    its last firing (0 if ``first``), plus the base eligibility, capped at the saturation
    value (the saturating trace, §4.1.3)."""
    if first:
        e = 0.0
    else:
        e = decay(e, n, half_life, exact)
    e += base
    if e > saturation:
        e = saturation
    return e


@njit(cache=True, inline="always")
def sigma(T: int, staircase: bool) -> float:
    """sigma(T) = 1 / (1 + (T-1)/10)  (eq 4.4); staircase: (T-1) div 10 (§4.1.3 integer form)."""
    if staircase:
        return 1.0 / (1.0 + (T - 1) // 10)
    return 1.0 / (1.0 + (T - 1) / 10.0)


@njit(cache=True, inline="always")
def beta(T: int, staircase: bool) -> float:
    """beta(T) = 1 / (2 + (T-1)/10)  (eq 4.11); staircase: (T-1) div 10."""
    if staircase:
        return 1.0 / (2.0 + (T - 1) // 10)
    return 1.0 / (2.0 + (T - 1) / 10.0)


@njit(cache=True)
def learn_responses(out_w: np.ndarray, elig: np.ndarray, last_t: np.ndarray, fired: np.ndarray,
                    n_fired: int, t_final: int, T: int, success: bool, half_life: int, exact: bool,
                    staircase: bool) -> None:
    """Eq 4.3 at trial end: w_new = sign(w)(|w| + e sigma(T) f), f = +1 success / -1 failure.

    Only units that fired have e > 0; their traces are first decayed to the end of the trial.
    sign(0) is taken as -1 (a zero weight acts "left", §4.1.3), so no weight gets stuck at 0.
    Resets the traces for the next trial.
    """
    f = 1.0 if success else -1.0
    s = sigma(T, staircase)
    for k in range(n_fired):
        u = fired[k]
        e = decay(elig[u], t_final - last_t[u], half_life, exact)
        w = out_w[u]
        if w > 0.0:
            out_w[u] = w + e * s * f
        else:
            out_w[u] = -((-w) + e * s * f)
        elig[u] = 0.0
        last_t[u] = -1


@njit(cache=True)
def cooperate(out_w: np.ndarray, radius: int, b: float, eta: int, d: int, tmp: np.ndarray,
              ibuf: np.ndarray, units_buf: np.ndarray) -> None:
    """Eq 4.10 for every unit at once: w_i = (1 - beta) w_i + beta sum_{n in N_i} w_n / m.

    N_i is the edge-clipped neighbourhood of half-side ``radius`` (it includes i), m its size;
    all units are updated from the weights before this call (synchronous update).
    """
    n_units = out_w.shape[0]
    for i in range(n_units):
        tmp[i] = out_w[i]
    for i in range(n_units):
        m = neighbourhood(i, radius, eta, d, ibuf, units_buf)
        acc = 0.0
        for j in range(m):
            acc += tmp[units_buf[j]]
        out_w[i] = (1.0 - b) * tmp[i] + b * acc / m
