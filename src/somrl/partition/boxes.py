"""The fixed boxes: the regions of the fixed uniform partition (eq 4.1-4.2 on the grid of §4.1.1),
and the boxes the peers decode with, the grid's or given by thresholds.

fixed (§4.1.1): ``in_w`` is (d, eta): unit j of dimension i sits at the centre of the j-th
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
kernels classify with, the grid's or the thresholds'; :func:`box_count` the number of its boxes.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from somrl.arithmetic import tdiv
from somrl.thresholds import threshold_table

__all__ = ["fixed_centres", "fixed_region", "threshold_table", "NO_THRESHOLDS", "threshold_region",
           "box_region", "box_count"]


@njit(cache=True, forceinline=True)
def _centre(lo, hi, j: int, eta: int):
    """The centre of the j-th of ``eta`` equal intervals of [lo, hi]: ``lo + (2j + 1)(hi - lo) / (2 eta)``,
    the division truncated toward zero for integers (``tdiv``)."""
    return lo + tdiv((2 * j + 1) * (hi - lo), 2 * eta)


@njit(cache=True, forceinline=False)
def fixed_centres(lo: np.ndarray, hi: np.ndarray, eta: int, out: np.ndarray) -> None:
    """The fixed partition's weights (§4.1.1) into ``out`` (d, eta): ``out[i, j]`` is the centre of
    the j-th of ``eta`` equal intervals of input i's bounds ``[lo[i], hi[i]]`` (in the system's
    units; integer systems truncate the division). Non-decreasing along each row, as
    :func:`fixed_region` needs."""
    for i in range(lo.shape[0]):
        for j in range(eta):
            out[i, j] = _centre(lo[i], hi[i], j, eta)


@njit(cache=True, forceinline=True)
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


@njit(cache=True, forceinline=True)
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


@njit(cache=True, forceinline=True)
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


@njit(cache=True, forceinline=True)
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


@njit(cache=True, forceinline=True)
def box_region(centres: np.ndarray, thresholds: np.ndarray, counts: np.ndarray, x: np.ndarray) -> int:
    """The box of ``x`` for a peer on boxes (BOXES, ASE/ACE; :mod:`somrl.peers`), whichever its
    decoder: the fixed grid's (:func:`fixed_region` of ``centres``) when ``counts`` is empty
    (:data:`NO_THRESHOLDS`), else the thresholds' (:func:`threshold_region`). The one function a
    peer's kernel classifies with; :func:`box_count` gives the number of boxes."""
    if counts.shape[0] == 0:
        return fixed_region(centres, x)
    return threshold_region(thresholds, counts, x)


@njit(cache=True, forceinline=False)
def box_count(centres: np.ndarray, counts: np.ndarray) -> int:
    """The number of boxes :func:`box_region` labels: ``eta ** d`` on the grid of ``centres``
    (d, eta), else ``prod_i (counts[i] + 1)``."""
    if counts.shape[0] == 0:
        return centres.shape[1] ** centres.shape[0]
    n = 1
    for i in range(counts.shape[0]):
        n *= counts[i] + 1
    return n
