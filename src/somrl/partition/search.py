"""The certified winner search of a direct map (§4.2.1): the Manhattan winner over all units
(eq 4.1), ties to the lowest label (eq 4.2), found without scanning every unit.

direct (§4.2.1): ``in_w`` is (eta**d, d): one d-dimensional SOM; the winner is the unit of
least Manhattan distance over all units, ties to the lowest label. It is found without
scanning every unit: the units are kept sorted by the sum of their weights (the *key*), and
since ``|sum_i (w_i - x_i)| <= sum_i |w_i - x_i|``, a unit whose key differs from the input's
by more than the best distance so far can neither win nor tie; the search walks outward
from the input's key and stops there (:func:`index_units`, :func:`nearest_unit`). The
result is that of the full scan, ties included (tested against one).

While the weights stay fixed (one trial), a certificate of the last search answers most steps
without a search (:func:`nearest_unit_certified`); the SOM's learning
(:func:`somrl.partition.som.learn_partition`) keeps the index and the certificate up to date as
it moves the units.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from somrl.arithmetic import key_slack, widen

__all__ = ["index_units", "nearest_unit", "nearest_unit_certified", "cert_length", "uncertify", "CERT_K"]


@njit(cache=True, forceinline=True)
def _manhattan(in_w: np.ndarray, u: int, x: np.ndarray):
    dist = abs(in_w[u, 0] - x[0])
    for i in range(1, x.shape[0]):
        dist += abs(in_w[u, i] - x[i])
    return dist


@njit(cache=True, forceinline=True)
def _key(w_row: np.ndarray):
    """The search key of a weight vector (or an input): the sum of its components, in the wide
    type of the arithmetic (``widen``), always summed in the same order."""
    k = widen(w_row[0])
    for i in range(1, w_row.shape[0]):
        k += widen(w_row[i])
    return k


@njit(cache=True, forceinline=False)
def index_units(in_w: np.ndarray, order: np.ndarray, keys: np.ndarray, rank: np.ndarray) -> None:
    """Sort a direct map's units by key: ``order[r]`` is the unit of rank r, ``keys[r]`` its key,
    ``rank[u]`` the rank of unit u (the index :func:`nearest_unit` searches). Derived from
    ``in_w`` alone; rebuilt whenever ``in_w`` is set other than by
    :func:`~somrl.partition.som.learn_partition`, which keeps it up to date."""
    n = in_w.shape[0]
    for u in range(n):  # insertion sort by key (at most a few thousand units, once per run)
        k = _key(in_w[u])
        r = u
        while r > 0 and keys[r - 1] > k:
            keys[r] = keys[r - 1]
            order[r] = order[r - 1]
            r -= 1
        keys[r] = k
        order[r] = u
    for r in range(n):
        rank[order[r]] = r


@njit(cache=True, forceinline=True)
def _reposition(in_w: np.ndarray, u: int, order: np.ndarray, keys: np.ndarray, rank: np.ndarray) -> None:
    """Unit ``u`` has moved: give it its new key and move it to its place in the sorted index
    (insertion: units move a little per step, so a few swaps)."""
    k = _key(in_w[u])
    r = rank[u]
    n = order.shape[0]
    while r > 0 and keys[r - 1] > k:
        order[r] = order[r - 1]
        keys[r] = keys[r - 1]
        rank[order[r]] = r
        r -= 1
    while r < n - 1 and keys[r + 1] < k:
        order[r] = order[r + 1]
        keys[r] = keys[r + 1]
        rank[order[r]] = r
        r += 1
    order[r] = u
    keys[r] = k
    rank[u] = r


CERT_K = 3
"""Units a direct map's certificate holds (:func:`nearest_unit_certified`): a controller that
slides along the boundary between two or three units' regions alternates between them, so a
certificate for the nearest 3 answers most steps (measured: 87 % of the steps of a trained v3 on
two trailers; 18 % for the winner alone)."""


@njit(cache=True, forceinline=False)
def cert_length(d: int) -> int:
    """The length of a direct map's certificate array for ``d`` inputs."""
    return d + 4 + 2 * CERT_K


@njit(cache=True, forceinline=True)
def _first_at_least(keys: np.ndarray, k) -> int:
    """The first rank whose key is >= ``k`` (binary search; ``keys.shape[0]`` if none)."""
    lo, hi = 0, keys.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if keys[mid] < k:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True, forceinline=True)
def _walk_start(order: np.ndarray, keys: np.ndarray, x: np.ndarray, guess: int):
    """Where the search's walk starts: ``(key(x), its rounding slack, lo, hi, first unit)``, the
    ranks ``lo``/``hi`` on either side of the input's key, the first unit the guess (or the unit
    of nearest key above)."""
    kx = _key(x)
    hi = _first_at_least(keys, kx)
    first = guess if guess >= 0 else order[min(hi, order.shape[0] - 1)]
    return kx, key_slack(kx), hi - 1, hi, first


@njit(cache=True, forceinline=True)
def _step_outward(order: np.ndarray, keys: np.ndarray, kx, lo: int, hi: int):
    """One step of the search's walk outward from the input's key ``kx``: ranks ``lo`` down and
    ``hi`` up are the next unvisited on each side; the nearer in key is taken. Returns
    ``(unit, |kx - key|, lo, hi)``, the bound being a lower bound of the unit's distance."""
    if hi >= order.shape[0] or (lo >= 0 and kx - keys[lo] <= keys[hi] - kx):
        return order[lo], kx - keys[lo], lo - 1, hi
    return order[hi], keys[hi] - kx, lo, hi + 1


@njit(cache=True, forceinline=True)
def uncertify(cert: np.ndarray) -> None:
    """Invalidate a direct map's certificate (its weights have changed)."""
    if cert.shape[0] > 0:
        cert[cert.shape[0] - 2 * CERT_K - 3] = -1  # s_1, at index d + 1


@njit(cache=True, forceinline=True)
def _add_motion(cert: np.ndarray, u: int, moved) -> None:
    """Unit ``u`` has moved by ``moved`` (L1) since the certificate was made. The certificate
    measures its own units afresh; any other unit may now be up to ``moved`` nearer than it
    was, so the certificate's motion allowance (its last entry) grows by that much."""
    n = cert.shape[0]
    d = n - 2 * CERT_K - 4
    for j in range(CERT_K):
        if cert[d + 1 + j] == u:
            return
    cert[n - 1] += moved


@njit(cache=True, forceinline=False)
def nearest_unit(in_w: np.ndarray, x: np.ndarray, guess: int, order: np.ndarray, keys: np.ndarray) -> int:
    """Direct SOM: the Manhattan winner over all units, ties to the lowest label (eq 4.1-4.2).

    ``order``, ``keys``: the index of :func:`index_units`. ``guess`` (a unit, or -1), e.g. the
    previous step's winner, only speeds the search up. One search of
    :func:`nearest_unit_certified`, with a certificate of its own that is then dropped: the
    units are visited in order of ``|key(x) - key(u)|`` (a lower bound of their distance) until
    that bound exceeds the distances found, each unit's distance summed only as far as needed.
    The result is the same for any guess.
    """
    cert = np.full(cert_length(x.shape[0]), -1, dtype=keys.dtype)
    return nearest_unit_certified(in_w, x, guess, order, keys, cert)


@njit(cache=True, forceinline=True)
def _insert_top(labels: np.ndarray, dists: np.ndarray, count: int, u: int, dist) -> int:
    """Insert unit ``u`` at distance ``dist`` into the list of the nearest units so far,
    ``labels[:count]``, ``dists[:count]``, kept in (distance, label) order and at most
    ``labels.shape[0]`` long. Returns the new count."""
    m = labels.shape[0]
    j = count if count < m else m - 1
    if count == m and (dist > dists[j] or (dist == dists[j] and u > labels[j])):
        return count
    while j > 0 and (dists[j - 1] > dist or (dists[j - 1] == dist and labels[j - 1] > u)):
        labels[j] = labels[j - 1]
        dists[j] = dists[j - 1]
        j -= 1
    labels[j] = u
    dists[j] = dist
    return count + 1 if count < m else m


@njit(cache=True, forceinline=True)
def nearest_unit_certified(in_w: np.ndarray, x: np.ndarray, guess: int, order: np.ndarray, keys: np.ndarray,
                           cert: np.ndarray) -> int:
    """:func:`nearest_unit` for a stream of inputs while the weights stay fixed (one trial).

    ``cert`` (:func:`cert_length` wide numbers: ``x_ref``, ``b``, the labels ``s_1..s_K``,
    scratch, and a motion allowance ``m``; ``s_1 = -1``: none) certifies the last search: at the
    input ``x_ref`` the ``K = CERT_K`` nearest units were ``s_1..s_K`` and every other unit was
    at least ``b`` away. For a new input x at distance ``delta = |x - x_ref|``, every other unit u
    has ``|x - u| >= |x_ref - u| - delta - m >= b - delta - m`` (triangle inequality; ``m`` bounds
    how far the other units have moved since, see ``_add_motion``); so if the nearest of
    ``s_1..s_K`` (their distances measured now; ties to the lowest label) is nearer than
    ``b - delta - m``, it is the winner and no search is needed. Otherwise a search finds the
    K + 1 nearest units and renews the certificate. Reset it (``s_1 = -1``) when the weights
    change other than through :func:`~somrl.partition.som.learn_partition`, which accounts for its
    own moves.
    """
    d = x.shape[0]
    K = CERT_K
    top = cert[d + 1:d + 2 + K]  # labels of the K + 1 nearest (scratch beyond K)
    tdist = cert[d + 2 + K:d + 3 + 2 * K]
    if cert[d + 1] >= 0:
        delta = abs(x[0] - cert[0])
        for i in range(1, d):
            delta += abs(x[i] - cert[i])
        s = int(top[0])
        best = _manhattan(in_w, s, x)
        for j in range(1, K):
            u = int(top[j])
            dist = _manhattan(in_w, u, x)
            if dist < best or (dist == best and u < s):
                best = dist
                s = u
        if best + delta + cert[-1] + key_slack(cert[d]) < cert[d]:
            return s
    # search: the K + 1 nearest units in (distance, label) order
    n = order.shape[0]
    kx, slack, lo, hi, g = _walk_start(order, keys, x, guess)
    count = _insert_top(top, tdist, 0, g, _manhattan(in_w, g, x))
    while lo >= 0 or hi < n:
        u, bound, lo, hi = _step_outward(order, keys, kx, lo, hi)
        full = count == K + 1
        if full and bound > tdist[K] + slack:  # no unvisited unit can be among the K + 1 nearest
            break
        if u == g:
            continue
        dist = abs(in_w[u, 0] - x[0])
        for i in range(1, d):
            if full and dist > tdist[K]:
                break
            dist += abs(in_w[u, i] - x[i])
        count = _insert_top(top, tdist, count, u, dist)
    winner = int(top[0])
    if count == K + 1:
        for i in range(d):
            cert[i] = x[i]
        cert[d] = tdist[K]
        cert[-1] = 0
    else:  # fewer than K + 1 units: no bound for the others to certify with
        top[0] = -1
    return winner
