"""Equations of motion of the truck-and-trailer rig (thesis Appendix A).

The thesis gives two sets of equations, A.1 (cab + one trailer) and A.2 (cab + two
trailers). Both are the same recursion: the cab is steered, and each trailer is
dragged by the hitch at the rear of the body in front of it. That recursion is
written once here, for a rig with any number of trailers, as a numba-compiled
kernel that Python code (the Gymnasium environment) and compiled loops (the
learning system's batch runner) both call.

State layout
------------
A rig with ``n`` trailers has the state vector (all float64)::

    state = [x, y, theta_c, theta_1, ..., theta_n]

* ``x, y`` -- coordinates of the rear of the *last* trailer, inches (A.1, A.2);
* ``theta_c`` -- angle of the truck cab, from the positive x axis, counterclockwise
  positive, radians, in (-pi, pi];
* ``theta_k`` -- angle of trailer ``k`` (``theta_tau`` for k = 1, ``theta_pi`` for
  k = 2 in the thesis's notation), same convention.

``lengths = [l_c, l_1, ..., l_n]`` holds the cab length and the trailer lengths in the
same order. The control ``u`` is the steering angle of the front wheels relative to
the cab, counterclockwise positive (A.1 "Control"); the thesis uses u = +-30 deg.

Equations (A.1 and A.2, with the thesis's letters)::

    A = r cos u                                       speed of the cab's rear (the hitch)
    B = A cos(theta_c - theta_1),  C = A sin(theta_c - theta_1)
    D = B cos(theta_1 - theta_2),  E = B sin(theta_1 - theta_2)     (A.2 only)
    x(t+1) = x(t) - v_n cos theta_n(t),  y(t+1) = y(t) - v_n sin theta_n(t)
        with v_n = B (one trailer) or D (two trailers)
    theta_c(t+1) = atan2(l_c sin theta_c - r cos theta_c sin u,
                         l_c cos theta_c + r sin theta_c sin u)
    theta_k(t+1) = atan2(l_k sin theta_k - p_k cos theta_k,
                         l_k cos theta_k + p_k sin theta_k)
        with p_1 = C, p_2 = E

Every right-hand side uses the angles at time t, as A.1 and A.2 are written
(``sequential=False``). ``sequential=True`` is the other order a program may have used
(the thesis does not show its code): each body is updated in turn from the cab back, and
each trailer's C (or E) and B (or D) use the body in front's angle *after* its update; the
rear moves along the last trailer's new spine. ``tan^-1`` of the thesis is taken as ``atan2``
so that angles keep their quadrant; results are mapped to (-pi, pi].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["wrap_angle", "step", "step_inplace", "step_inplace_sc"]


@njit(cache=True, forceinline=True)
def wrap_angle(a: float) -> float:
    """Map an angle in radians to (-pi, pi]."""
    if a > math.pi or a <= -math.pi:
        two_pi = 2.0 * math.pi
        a = a - two_pi * math.floor((a + math.pi) / two_pi)  # now in [-pi, pi)
        if a <= -math.pi:
            a += two_pi
        elif a > math.pi:  # rounding
            a -= two_pi
    return a


@njit(cache=True, forceinline=True)
def _atan2_half_open(y: float, x: float) -> float:
    """atan2 mapped to (-pi, pi] (atan2 itself can return -pi)."""
    a = math.atan2(y, x)
    if a <= -math.pi:
        a += 2.0 * math.pi
    return a


@njit(cache=True, forceinline=False)
def step_inplace(state: np.ndarray, lengths: np.ndarray, r: float, u: float, sequential: bool = False) -> None:
    """Advance ``state`` by one time step in place (Appendix A, A.1/A.2).

    ``state`` is ``[x, y, theta_c, theta_1, ..., theta_n]``, ``lengths`` is
    ``[l_c, l_1, ..., l_n]``, ``r`` the distance moved by the front wheels per step
    and ``u`` the steering angle (radians, counterclockwise positive). ``sequential``:
    the update order (see the module docstring).
    """
    step_inplace_sc(state, lengths, r, math.sin(u), math.cos(u), sequential)


@njit(cache=True, forceinline=True)
def step_inplace_sc(state: np.ndarray, lengths: np.ndarray, r: float, sin_u: float, cos_u: float,
                    sequential: bool) -> None:
    """:func:`step_inplace` with ``sin u`` and ``cos u`` given (compiled loops whose controls
    take only the two values ±30 deg compute them once)."""
    n_bodies = lengths.shape[0]
    # A = r cos u: the along-spine speed handed from each body to the one behind it.
    along = r * cos_u
    # Cab (theta_c update of A.1/A.2), from the angle at time t.
    l_c = lengths[0]
    s_f = math.sin(state[2])
    c_f = math.cos(state[2])
    state[2] = _atan2_half_open(l_c * s_f - r * c_f * sin_u, l_c * c_f + r * s_f * sin_u)
    if sequential:  # the body in front as updated
        s_f = math.sin(state[2])
        c_f = math.cos(state[2])
    # Trailers k = 1..n: (B, C) for the first, (D, E) for the second, ...
    for k in range(1, n_bodies):
        s_k = math.sin(state[2 + k])
        c_k = math.cos(state[2 + k])
        perp = along * (s_f * c_k - c_f * s_k)  # C = A sin(theta_c - theta_1), E = B sin(theta_1 - theta_2)
        along = along * (c_f * c_k + s_f * s_k)  # B = A cos(theta_c - theta_1), D = B cos(theta_1 - theta_2)
        l_k = lengths[k]
        state[2 + k] = _atan2_half_open(l_k * s_k - perp * c_k, l_k * c_k + perp * s_k)
        if sequential:
            s_k = math.sin(state[2 + k])
            c_k = math.cos(state[2 + k])
        s_f = s_k
        c_f = c_k
    # The rear of the last trailer moves back along its spine (at time t) by B or D.
    state[0] -= along * c_f
    state[1] -= along * s_f


def step(state: np.ndarray, lengths: np.ndarray, r: float, u: float, sequential: bool = False) -> np.ndarray:
    """Return the state one time step after ``state`` (a copy; see :func:`step_inplace`)."""
    s = np.array(state, dtype=np.float64, copy=True)
    lengths = np.ascontiguousarray(lengths, dtype=np.float64)
    if s.ndim != 1 or s.shape[0] != lengths.shape[0] + 2:
        raise ValueError(
            f"state: expected a vector of length {lengths.shape[0] + 2} "
            f"([x, y, theta_c, theta_1..theta_n]), got shape {s.shape}"
        )
    step_inplace(s, lengths, float(r), float(u), bool(sequential))
    return s
