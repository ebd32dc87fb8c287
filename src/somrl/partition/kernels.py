"""Input partitioning: classification (eq 4.1-4.2) and partition learning (eq 4.5-4.8).

Three partitionings share one weight array ``in_w`` (2-D; float64, or integer words in the
system's input units for ``arithmetic="integer"``, see :mod:`somrl.arithmetic`):

* fixed (§4.1.1): ``in_w`` is (d, eta): unit j of dimension i sits at the centre of the j-th
  of eta equal intervals of the input's bounds (:func:`fixed_centres`). On a uniform grid the
  Manhattan winner (eq 4.1) of the eta**d product units is the per-dimension nearest centre,
  and the lowest label among ties is the lowest index in each dimension:
  :func:`fixed_region`, the one implementation of these regions (BOXES's and ASE/ACE's grid
  boxes are the same function, :mod:`somrl.peers`). It computes each input's interval arithmetically
  and confirms it by its neighbours' distances, so it costs O(d), not the O(d eta) of the
  per-dimension scan (which Table 6.1 counts for versions 1-2), and returns bit for bit what
  that scan returns.
  The peers can also take the boxes of Barto, Sutton and Anderson (1983), given by increasing
  thresholds per input (:func:`threshold_region`); :func:`box_region` is the one function their
  kernels classify with, the grid's or the thresholds'.
* direct (§4.2.1): ``in_w`` is (eta**d, d): one d-dimensional SOM; the winner is the unit of
  least Manhattan distance over all units, ties to the lowest label. It is found without
  scanning every unit: the units are kept sorted by the sum of their weights (the *key*), and
  since ``|sum_i (w_i - x_i)| <= sum_i |w_i - x_i|``, a unit whose key differs from the input's
  by more than the best distance so far can neither win nor tie; the search walks outward
  from the input's key and stops there (:func:`index_units`, :func:`nearest_unit`). The
  result is that of the full scan, ties included (tested against one).
* indexed (§4.2.3): ``in_w`` is (d, eta): d one-dimensional SOMs; their winners' coordinates
  index the eta**d output network.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from somrl.arithmetic import key_slack, quantize_inputs, tdiv, uniform_value, widen
from somrl.codes import SOM_ALPHA_FIRST, SOM_GAMMA_FIRST, SOM_JOINT, THRESHOLDS
from somrl.lattice import neighbourhood, radius_of_width
from somrl.thesis import DIRECT, FIXED, INDEXED
from somrl.thresholds import threshold_table

__all__ = ["init_input_weights", "fixed_centres", "fixed_region", "threshold_table", "THRESHOLDS", "NO_THRESHOLDS", "threshold_region", "box_region", "box_count", "index_units", "nearest_unit", "nearest_unit_certified", "cert_length", "uncertify", "CERT_K", "classify", "classify_many", "som_width", "som_step", "learn_partition",
           "SOM_JOINT", "SOM_ALPHA_FIRST", "SOM_GAMMA_FIRST"]


# SOM_JOINT, SOM_ALPHA_FIRST, SOM_GAMMA_FIRST (defined in somrl.codes) are eq 4.6's integer forms:
# 2(x - v) div (T t_final), 2((x - v) div T) div t_final and 2((x - v) div t_final) div T. Nested
# truncating divisions compose, (a div b) div c == a div (b c), so (2(x - v) div t_final) div T is the
# joint form; the forms differ only where the factor 2 comes after a truncation, and agree for floats.


@njit(cache=True)
def init_input_weights(rng, partition: int, eta: int, lo: np.ndarray, hi: np.ndarray, in_w: np.ndarray,
                       grid: bool = False) -> None:
    """Fixed (or ``grid``): the centres of eta equal regions per input,
    ``lo + (2j + 1)(hi - lo) / (2 eta)`` (integer division for integer systems). Direct/indexed:
    uniformly random within the bounds (Figure 4.9), one ``rng.random()`` per component, unit by
    unit, component by component, in label order. ``lo``, ``hi`` are in the system's units."""
    d = lo.shape[0]
    if partition == THRESHOLDS:  # the task's thresholds: set with the system's arrays (init_system)
        return
    if partition == FIXED or (grid and partition == INDEXED):
        fixed_centres(lo, hi, eta, in_w)
    elif grid:  # direct map on the grid of region centres
        for u in range(in_w.shape[0]):
            rest = u
            for i in range(d - 1, -1, -1):
                c = rest % eta
                rest //= eta
                in_w[u, i] = _centre(lo[i], hi[i], c, eta)
    elif partition == DIRECT:
        for u in range(in_w.shape[0]):
            for i in range(d):
                in_w[u, i] = uniform_value(rng.random(), lo[i], hi[i])
    else:
        for i in range(d):
            for j in range(eta):
                in_w[i, j] = uniform_value(rng.random(), lo[i], hi[i])


@njit(cache=True, inline="always")
def _centre(lo, hi, j: int, eta: int):
    """The centre of the j-th of ``eta`` equal intervals of [lo, hi]: ``lo + (2j + 1)(hi - lo) / (2 eta)``,
    the division truncated toward zero for integers (``tdiv``)."""
    return lo + tdiv((2 * j + 1) * (hi - lo), 2 * eta)


@njit(cache=True)
def fixed_centres(lo: np.ndarray, hi: np.ndarray, eta: int, out: np.ndarray) -> None:
    """The fixed partition's weights (§4.1.1) into ``out`` (d, eta): ``out[i, j]`` is the centre of
    the j-th of ``eta`` equal intervals of input i's bounds ``[lo[i], hi[i]]`` (in the system's
    units; integer systems truncate the division). Non-decreasing along each row, as
    :func:`fixed_region` needs."""
    for i in range(lo.shape[0]):
        for j in range(eta):
            out[i, j] = _centre(lo[i], hi[i], j, eta)


@njit(cache=True, inline="always")
def _nearest_from(c: np.ndarray, i: int, x, g: int) -> int:
    """The lowest j of least ``|c[i, j] - x|`` along row i of ``c`` (non-decreasing), found by a
    walk from ``g``; the result is the same from any ``g``.

    The distances are computed as the scan of the definition computes them. Along a
    non-decreasing row they fall and then rise (rounding is monotone), so the answer is the first
    index of the least: step down while the lower neighbour is not farther (this ends at or below
    the answer), then up while the upper one is not farther, keeping the first of the least. Only
    equal distances (centres nearer each other than the rounding of ``x``, or repeated integer
    centres) make the walk long. A NaN distance compares as equal to all: the scan's 0."""
    last = c.shape[1] - 1
    j = g
    dj = abs(c[i, j] - x)
    while j > 0:
        dl = abs(c[i, j - 1] - x)
        if dl > dj:
            break
        j -= 1
        dj = dl
    best = j
    while j < last:
        dn = abs(c[i, j + 1] - x)
        if dn > dj:
            break
        j += 1
        if dn < dj:
            best = j
        dj = dn
    return best


@njit(cache=True, inline="always")
def _fixed_interval(c: np.ndarray, i: int, x) -> int:
    """Input i's interval for :func:`fixed_region`: the nearest of the centres ``c[i]``, ties to
    the lower, by arithmetic, confirmed.

    Equal intervals put the centres at equal steps from ``c[i, 0]`` (up to the truncation of
    integer centres), so the nearest is the step count ``g = round((x - c[i, 0]) / step)``,
    clipped to the row (a NaN gives 0). ``g`` is the answer when it is strictly nearer than both
    its neighbours: the distances along the row fall and then rise (see :func:`_nearest_from`), so
    every other centre is then farther. Otherwise (a point on a boundary, within rounding of one,
    or a run of equal distances) the walk from ``g`` decides, ties included."""
    last = c.shape[1] - 1
    c0 = c[i, 0]
    g = 0
    span = float(c[i, last]) - float(c0)
    if span > 0.0:
        t = (float(x) - float(c0)) / span * last + 0.5
        if not t >= 0.0:  # below the first centre's half step, or NaN
            t = 0.0
        g = int(min(t, float(last)))
    dg = abs(c[i, g] - x)
    nearer_than_lower = (g == 0) | (abs(c[i, max(g - 1, 0)] - x) > dg)
    nearer_than_upper = (g == last) | (abs(c[i, min(g + 1, last)] - x) > dg)
    if nearer_than_lower & nearer_than_upper:
        return g
    return _nearest_from(c, i, x, g)


@njit(cache=True, inline="always")
def fixed_region(centres: np.ndarray, x: np.ndarray) -> int:
    """The region of input ``x`` in the fixed uniform partition (§4.1.1): version 1's and 2's
    winning unit, and BOXES's and ASE/ACE's box.

    The winner is the unit of least Manhattan distance to ``x`` (eq 4.1), ties to the lowest
    label (eq 4.2). On the product grid of equal intervals the Manhattan distance is a sum of one
    term per input, so the winner is, in each input, the nearest centre, ties to the lower index:
    the interval that holds the input, a point exactly on a boundary (equally far from two centres)
    going to the lower interval, and an input beyond a bound to the end interval.

    Parameters
    ----------
    centres : ndarray, shape (d, eta)
        The centres of each input's intervals, non-decreasing along each row: a fixed system's
        ``in_w``, or :func:`fixed_centres` of the bounds. Float64, or integer words in input
        units for integer systems.
    x : ndarray, shape (d,)
        The input, in the same units as ``centres`` (integer systems: quantised, see
        ``quantize_inputs``).

    Returns
    -------
    int
        The flat label ``sum_i j_i eta**(d-1-i)``: row-major, the first input most significant.

    Notes
    -----
    The result is bit for bit the scan of the definition, ``argmin_j |c_ij - x_i|`` with the first
    least kept, in either arithmetic: each input's interval is computed from the row's ends in
    O(1) and confirmed by its neighbours' distances, computed exactly as the scan computes them
    (a walk along the row settles the rare points the check leaves open), so the cost is O(d),
    not O(d eta). (A closed form such as ``ceil((x - lo) eta / (hi - lo)) - 1``
    alone is not equal to the scan: it differs within a few ulps of boundaries that binary floats
    cannot hold, e.g. 1/3 of [-1, 1], and for integer systems, whose truncated centres move
    the boundaries off the equal division.) Where the distances round to a tie, the scan's lowest
    label is kept: e.g. for ``|x|`` of the order of 2**53 intervals' widths every centre is equally
    far, and the region is 0 in that input, not the end interval.
    """
    eta = centres.shape[1]
    s = 0
    for i in range(x.shape[0]):
        s = s * eta + _fixed_interval(centres, i, x[i])
    return s


NO_THRESHOLDS = (np.zeros((0, 0)), np.zeros(0, dtype=np.int64))
"""The ``(thresholds, counts)`` of :func:`box_region` that mean the grid: no thresholds."""


@njit(cache=True, inline="always")
def threshold_region(thresholds: np.ndarray, counts: np.ndarray, x: np.ndarray) -> int:
    """The box of input ``x`` among boxes given by thresholds per input, as the boxes of Barto,
    Sutton and Anderson (1983; "Neuronlike adaptive elements that can solve difficult learning
    control problems", IEEE Trans. SMC-13(5):834-846): the cart-pole's 3 x 3 x 6 x 3 = 162 boxes
    (x: ±0.8 m; x': ±0.5 m/s; theta: 0, ±1, ±6 deg; theta': ±50 deg/s).

    Input i's box is the number of its thresholds below ``x[i]``, strictly: an input exactly on a
    threshold is in the lower box, as a boundary point is in the lower interval of
    :func:`fixed_region` (the authors' program puts it in the upper one: its tests are ``x < t``).
    An input beyond the outermost threshold is in the end box; a NaN is in box 0.

    Parameters
    ----------
    thresholds : ndarray, shape (d, kmax), float64
        Row i holds input i's thresholds, strictly increasing, in its first ``counts[i]`` entries
        (the rest is padding): :func:`threshold_table`'s array.
    counts : ndarray, shape (d,), int64
        How many thresholds each input has (``counts[i] + 1`` boxes).
    x : ndarray, shape (d,)
        The input, in the thresholds' units.

    Returns
    -------
    int
        The flat label ``sum_i j_i prod_{k > i} (counts[k] + 1)``: row-major, the first input most
        significant, as :func:`fixed_region`'s.
    """
    s = 0
    for i in range(x.shape[0]):
        n = counts[i]
        v = x[i]
        j = 0
        while j < n and thresholds[i, j] < v:
            j += 1
        s = s * (n + 1) + j
    return s


@njit(cache=True, inline="always")
def box_region(centres: np.ndarray, thresholds: np.ndarray, counts: np.ndarray, x: np.ndarray) -> int:
    """The box of ``x`` for a peer on boxes (BOXES, ASE/ACE; :mod:`somrl.peers`), whichever its
    decoder: the fixed grid's (:func:`fixed_region` of ``centres``) when ``counts`` is empty
    (:data:`NO_THRESHOLDS`), else the thresholds' (:func:`threshold_region`). The one function a
    peer's kernel classifies with; :func:`box_count` gives the number of boxes."""
    if counts.shape[0] == 0:
        return fixed_region(centres, x)
    return threshold_region(thresholds, counts, x)


@njit(cache=True)
def box_count(centres: np.ndarray, counts: np.ndarray) -> int:
    """The number of boxes :func:`box_region` labels: ``eta ** d`` on the grid of ``centres``
    (d, eta), else ``prod_i (counts[i] + 1)``."""
    if counts.shape[0] == 0:
        return centres.shape[1] ** centres.shape[0]
    n = 1
    for i in range(counts.shape[0]):
        n *= counts[i] + 1
    return n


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
def _key(w_row: np.ndarray):
    """The search key of a weight vector (or an input): the sum of its components, in the wide
    type of the arithmetic (``widen``), always summed in the same order."""
    k = widen(w_row[0])
    for i in range(1, w_row.shape[0]):
        k += widen(w_row[i])
    return k


@njit(cache=True)
def index_units(in_w: np.ndarray, order: np.ndarray, keys: np.ndarray, rank: np.ndarray) -> None:
    """Sort a direct map's units by key: ``order[r]`` is the unit of rank r, ``keys[r]`` its key,
    ``rank[u]`` the rank of unit u (the index :func:`nearest_unit` searches). Derived from
    ``in_w`` alone; rebuilt whenever ``in_w`` is set other than by :func:`learn_partition`,
    which keeps it up to date."""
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


@njit(cache=True, inline="always")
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


@njit(cache=True)
def cert_length(d: int) -> int:
    """The length of a direct map's certificate array for ``d`` inputs."""
    return d + 4 + 2 * CERT_K


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def _walk_start(order: np.ndarray, keys: np.ndarray, x: np.ndarray, guess: int):
    """Where the search's walk starts: ``(key(x), its rounding slack, lo, hi, first unit)``, the
    ranks ``lo``/``hi`` on either side of the input's key, the first unit the guess (or the unit
    of nearest key above)."""
    kx = _key(x)
    hi = _first_at_least(keys, kx)
    first = guess if guess >= 0 else order[min(hi, order.shape[0] - 1)]
    return kx, key_slack(kx), hi - 1, hi, first


@njit(cache=True, inline="always")
def _step_outward(order: np.ndarray, keys: np.ndarray, kx, lo: int, hi: int):
    """One step of the search's walk outward from the input's key ``kx``: ranks ``lo`` down and
    ``hi`` up are the next unvisited on each side; the nearer in key is taken. Returns
    ``(unit, |kx - key|, lo, hi)``, the bound being a lower bound of the unit's distance."""
    if hi >= order.shape[0] or (lo >= 0 and kx - keys[lo] <= keys[hi] - kx):
        return order[lo], kx - keys[lo], lo - 1, hi
    return order[hi], keys[hi] - kx, lo, hi + 1


@njit(cache=True, inline="always")
def uncertify(cert: np.ndarray) -> None:
    """Invalidate a direct map's certificate (its weights have changed)."""
    if cert.shape[0] > 0:
        cert[cert.shape[0] - 2 * CERT_K - 3] = -1  # s_1, at index d + 1


@njit(cache=True, inline="always")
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


@njit(cache=True)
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


@njit(cache=True, inline="always")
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


@njit(cache=True)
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
    change other than through :func:`learn_partition`, which accounts for its own moves.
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


@njit(cache=True, inline="always")
def classify(partition: int, in_w: np.ndarray, x: np.ndarray, guess: int, order: np.ndarray,
             keys: np.ndarray, cert: np.ndarray, counts: np.ndarray) -> int:
    """The winning unit's flat label for input ``x`` (eq 4.1-4.2; indexed: §4.2.3).

    ``x`` is in the system's units (see ``quantize_inputs``). Direct maps: ``guess`` is a likely
    winner (e.g. the previous step's), ``order``, ``keys`` the map's index
    (:func:`index_units`) and ``cert`` the certificate of :func:`nearest_unit_certified` (or an
    empty array: search every time); none of them changes the result. The other partitions
    ignore them. ``counts``: the thresholds per input of :data:`THRESHOLDS` (whose ``in_w`` are
    the thresholds); ignored by the others.
    """
    if partition == DIRECT:
        if cert.shape[0] == 0:
            return nearest_unit(in_w, x, guess, order, keys)
        return nearest_unit_certified(in_w, x, guess, order, keys, cert)
    if partition == FIXED:
        return fixed_region(in_w, x)
    if partition == THRESHOLDS:
        return threshold_region(in_w, counts, x)
    d = x.shape[0]  # indexed: the 1-D SOMs' weights are in no order, so each is scanned
    s = 0
    eta = in_w.shape[1]
    for i in range(d):
        s = s * eta + _nearest_1d(in_w[i], x[i])
    return s


@njit(cache=True)
def classify_many(partition: int, in_w: np.ndarray, points: np.ndarray, scale: float, xq: np.ndarray,
                  order: np.ndarray, keys: np.ndarray, cert: np.ndarray, counts: np.ndarray, out: np.ndarray) -> None:
    """``classify`` for each row of ``points`` (n, d; radians, quantized into the system's
    units through the scratch row ``xq``), into ``out`` (n,) (for figures and analysis).
    ``order``, ``keys``, ``cert``: the system's search index (direct maps; see ``classify``);
    ``counts``: the thresholds per input (:data:`THRESHOLDS`)."""
    guess = -1
    for k in range(points.shape[0]):
        quantize_inputs(points[k], scale, xq)
        guess = classify(partition, in_w, xq, guess, order, keys, cert, counts)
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
    order: np.ndarray,
    keys: np.ndarray,
    rank: np.ndarray,
    cert: np.ndarray,
) -> None:
    """Replay the trial's logged inputs through eq 4.6 (direct and indexed SOMs).

    v_new = v_old + alpha(T) gamma(t_final) (x - v_old) f'   for every unit in N_s(T) (eq 4.5)

    (the step: ``som_step``). f' = 1 on failure and 0 on success: a successful trial changes
    nothing, so it is not replayed. Each step moves v toward x and never past it, so the
    weights stay within the range of the inputs. A direct map's index (``order``, ``keys``,
    ``rank``; :func:`index_units`) is kept up to date unit by unit, and its certificate
    (``cert``, :func:`nearest_unit_certified`) is charged with every move, so each replayed input
    finds the winner of the weights as they stand; the certificate is left invalid.
    """
    if partition == FIXED or partition == THRESHOLDS or not failure or t_final <= 0:
        return
    radius = radius_of_width(som_width(T, w_start, w_trials, w_exponential))
    d = log.shape[1]
    s = -1
    uncertify(cert)
    for k in range(n_log):
        x = log[k]
        if partition == DIRECT:
            s = nearest_unit_certified(in_w, x, s, order, keys, cert)
            m = neighbourhood(s, radius, eta, d, ibuf, units_buf)
            for j in range(m):
                u = units_buf[j]
                old = in_w[u, 0]
                in_w[u, 0] += som_step(x[0] - in_w[u, 0], T, t_final, form)
                moved = abs(widen(in_w[u, 0]) - widen(old))
                for i in range(1, d):
                    old = in_w[u, i]
                    in_w[u, i] += som_step(x[i] - in_w[u, i], T, t_final, form)
                    moved += abs(widen(in_w[u, i]) - widen(old))
                _reposition(in_w, u, order, keys, rank)
                _add_motion(cert, u, moved)
        else:
            for i in range(d):
                c = _nearest_1d(in_w[i], x[i])
                for j in range(max(c - radius, 0), min(c + radius, eta - 1) + 1):
                    in_w[i, j] += som_step(x[i] - in_w[i, j], T, t_final, form)
    uncertify(cert)
