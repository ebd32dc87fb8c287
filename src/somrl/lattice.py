"""Lattice topology of the networks (§4.1.2, §4.2, eq 4.5).

Units of a d-dimensional network of eta units per dimension carry labels (c_1, ..., c_d),
0 <= c_i < eta here (the thesis counts from 1). The flat index of a unit is its label read
as a base-eta number with c_1 most significant, so flat order is the thesis's label order
(ties in eq 4.2 go to the lowest). The lattice distance is the largest coordinate
difference, D(n, u) = max_i |n_i - u_i| (§4.2), and the neighbourhood of width W is

    N_n(W) = {u : D(n, u) <= W/2}                                          (eq 4.5)

an edge-clipped hypercube of half-side floor(W/2) around n. Neighbourhoods are found from
the coordinates directly, never by scanning every unit.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.extending import overload

__all__ = ["neighbourhood", "lattice_size", "radius_of_width"]


@njit(cache=True, forceinline=True)
def radius_of_width(width: float) -> int:
    """Largest integer lattice distance D with D <= W/2."""
    if width <= 0.0:
        return 0
    return int(np.floor(width / 2.0 + 1e-12))


def lattice_size(sizes, i):
    """The units along input ``i`` of a lattice given as ``sizes``: an integer eta (the grid: eta along every
    input, held in a register) or an array of one size per input (read from memory); compiled only."""
    raise NotImplementedError("lattice_size is compiled only (numba)")


@overload(lattice_size, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _lattice_size(sizes, i):
    if isinstance(sizes, types.Integer):
        return lambda sizes, i: sizes
    return lambda sizes, i: sizes[i]


@njit(cache=True, forceinline=True)
def neighbourhood(u: int, radius: int, sizes, d: int, ibuf: np.ndarray, out: np.ndarray) -> int:
    """Flat indices of N_u (eq 4.5) with half-side ``radius``, edge-clipped, in label order, on the lattice
    ``sizes`` of ``d`` inputs: an integer eta (the grid, eta units along each input) or an array of the units
    along each input (a task's own boxes, :data:`somrl.codes.THRESHOLDS`; :func:`lattice_size`). Flat labels
    are row-major, input 0 most significant. Writes them to ``out`` and returns their number m. ``ibuf``:
    int64 scratch of length >= 4d.

    The one implementation of the rule: eq 4.6's replay and eq 4.10's cooperation inline it, and Python calls
    it as it is. The grid's form is compiled apart and reads no size from memory (two trailers, version 6 at 8
    units: 5.3 % fewer instructions a batch than with a sizes array, ``benchmarks/ab.py --count``)."""
    coords = ibuf[0:d]
    lo = ibuf[d : 2 * d]
    hi = ibuf[2 * d : 3 * d]
    cur = ibuf[3 * d : 4 * d]
    rest = u
    for i in range(d - 1, -1, -1):
        coords[i] = rest % lattice_size(sizes, i)
        rest //= lattice_size(sizes, i)
    for i in range(d):
        lo[i] = max(coords[i] - radius, 0)
        hi[i] = min(coords[i] + radius, lattice_size(sizes, i) - 1)
        cur[i] = lo[i]
    m = 0
    while True:
        flat = 0
        for i in range(d):
            flat = flat * lattice_size(sizes, i) + cur[i]
        out[m] = flat
        m += 1
        # odometer: advance the last coordinate first
        i = d - 1
        while i >= 0:
            if cur[i] < hi[i]:
                cur[i] += 1
                break
            cur[i] = lo[i]
            i -= 1
        if i < 0:
            return m
