"""The truck's compiled geometry: the learner's inputs, the success/failure test and the start state.

These are the only implementations of these rules; the truck's episode
(:mod:`somrl.tasks.truck_episode`) calls them, for the environment step by step and for every
compiled trial loop. Conventions (documented for users in :mod:`somrl.tasks`):

* the goal is the origin ``(0, 0)``;
* hitch angle ``k`` (k = 1..n) is ``wrap(theta_{k-1} - theta_k)`` with ``theta_0 = theta_c``:
  the angle of the body in front measured from the body behind, counterclockwise
  positive (so the cab turned counterclockwise of trailer 1 gives a positive hitch 1);
* the goal angle is ``wrap(atan2(-y_p, -x_p) - (theta_n + pi))``: the direction of the ray
  from a point ``p`` of the last trailer's spine to the goal, measured from the last trailer's
  spine pointing backwards, counterclockwise positive; 0 means the trailer backs straight at
  the goal. ``p`` is the rear ``(x, y)`` unless the task reads the goal angle from another
  point of the spine (``goal_offset`` inches towards the hitch, ``Task.goal_reference``);
* all angles are in radians in (-pi, pi].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from somrl.rig.kinematics import wrap_angle
from somrl.tasks.episode import FAILURE, RUNNING, SUCCESS

__all__ = [
    "observe",
    "bumper_distance",
    "swept_distance",
    "outcome",
    "start_state",
]


@njit(cache=True, forceinline=True)
def observe(state: np.ndarray, out: np.ndarray, goal_offset: float = 0.0) -> None:
    """Write the learner's inputs ``[hitch_1, ..., hitch_n, goal]`` (radians) into ``out``.

    ``state`` is ``[x, y, theta_c, theta_1, ..., theta_n]`` (see :mod:`somrl.rig.kinematics`);
    ``out`` has length ``n + 1``. The goal angle is seen from the point ``goal_offset`` inches
    from the rear along the last trailer's spine, towards its hitch (0: the rear itself).
    """
    n = state.shape[0] - 3
    for k in range(1, n + 1):
        out[k - 1] = wrap_angle(state[1 + k] - state[2 + k])
    theta_n = state[2 + n]
    px = state[0]
    py = state[1]
    if goal_offset != 0.0:  # a product with 0 is not free under IEEE rules: skip it on every step
        px += goal_offset * math.cos(theta_n)
        py += goal_offset * math.sin(theta_n)
    out[n] = wrap_angle(math.atan2(-py, -px) - (theta_n + math.pi))


@njit(cache=True, forceinline=True)
def bumper_distance(state: np.ndarray, half_width: float) -> float:
    """Distance from the goal (origin) to the rear bumper of the last trailer.

    The bumper is the segment of length ``2 * half_width`` centred on ``(x, y)`` and
    perpendicular to the last trailer's spine. ``half_width = 0`` gives the distance from
    the rear point itself.
    """
    n = state.shape[0] - 3
    theta_n = state[2 + n]
    # unit vector along the bumper (perpendicular to the spine)
    bx = -math.sin(theta_n)
    by = math.cos(theta_n)
    gx = -state[0]
    gy = -state[1]  # goal minus rear centre
    s = gx * bx + gy * by
    if s > half_width:
        s = half_width
    elif s < -half_width:
        s = -half_width
    dx = gx - s * bx
    dy = gy - s * by
    return math.sqrt(dx * dx + dy * dy)


@njit(cache=True, forceinline=True)
def _segment_distance(ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from the origin (the goal) to the segment from ``(ax, ay)`` to ``(bx, by)``."""
    dx = bx - ax
    dy = by - ay
    dd = dx * dx + dy * dy
    s = 0.0
    if dd > 0.0:
        s = -(ax * dx + ay * dy) / dd
        if s < 0.0:
            s = 0.0
        elif s > 1.0:
            s = 1.0
    px = ax + s * dx
    py = ay + s * dy
    return math.sqrt(px * px + py * py)


@njit(cache=True, forceinline=False)
def swept_distance(state: np.ndarray, prev_x: float, prev_y: float, half_width: float) -> float:
    """Distance from the goal to the region the rear bumper swept during the last step.

    The bumper (``2 * half_width`` wide, across the spine at its end-of-step heading) moved from
    the rear's previous position ``(prev_x, prev_y)`` to ``(x, y)``; the heading turns by well
    under a degree in a step, so the region is read as the parallelogram the end-of-step bumper
    sweeps along that straight move. ``half_width = 0``: the distance from the rear point's path.
    """
    n = state.shape[0] - 3
    theta_n = state[2 + n]
    bx = -math.sin(theta_n) * half_width
    by = math.cos(theta_n) * half_width
    mx = state[0] - prev_x
    my = state[1] - prev_y
    # inside: the goal (origin) is prev + a * m + c * b with 0 <= a <= 1, |c| <= 1
    det = mx * by - my * bx
    if det != 0.0:
        a = (-prev_x * by + prev_y * bx) / det
        c = (-mx * prev_y + my * prev_x) / det
        if 0.0 <= a <= 1.0 and -1.0 <= c <= 1.0:
            return 0.0
    best = _segment_distance(prev_x - bx, prev_y - by, prev_x + bx, prev_y + by)
    best = min(best, _segment_distance(state[0] - bx, state[1] - by, state[0] + bx, state[1] + by))
    best = min(best, _segment_distance(prev_x - bx, prev_y - by, state[0] - bx, state[1] - by))
    best = min(best, _segment_distance(prev_x + bx, prev_y + by, state[0] + bx, state[1] + by))
    return best


@njit(cache=True, forceinline=True)
def outcome(
    state: np.ndarray,
    inputs: np.ndarray,
    t: int,
    hitch_limit: float,
    goal_limit: float,
    max_steps: int,
    target_radius: float,
    half_width: float,
    n_hitches: int,
    along_path: bool = False,
    prev_x: float = 0.0,
    prev_y: float = 0.0,
) -> int:
    """Classify the state reached after ``t`` steps: ``SUCCESS``, ``FAILURE`` or ``RUNNING``.

    Success is tested first: the rear bumper is within ``target_radius`` of the goal -- at the
    step's end, or with ``along_path`` anywhere along the step from the rear's previous position
    ``(prev_x, prev_y)`` (:func:`swept_distance`).
    Failure (§5.1.1-5.1.3): ``|hitch_k| > hitch_limit`` for any of the first ``n_hitches``
    hitch angles (normally all), or ``|goal| > goal_limit``
    (``goal_limit = inf`` when the goal angle wraps), or ``max_steps > 0`` steps taken
    without success (§5.1.2: "a trial length in excess of 1000 time steps").
    """
    reach = target_radius + half_width  # no bumper point is farther than this from (x, y)
    if along_path:
        px = state[0] - prev_x
        py = state[1] - prev_y
        far = reach + math.sqrt(px * px + py * py)
        if (state[0] * state[0] + state[1] * state[1] <= far * far  # the cheap test first
                and swept_distance(state, prev_x, prev_y, half_width) <= target_radius):
            return SUCCESS
    elif (state[0] * state[0] + state[1] * state[1] <= reach * reach
          and bumper_distance(state, half_width) <= target_radius):
        return SUCCESS
    n = inputs.shape[0] - 1
    for k in range(n_hitches):
        if abs(inputs[k]) > hitch_limit:
            return FAILURE
    if abs(inputs[n]) > goal_limit:
        return FAILURE
    if max_steps > 0 and t >= max_steps:
        return FAILURE
    return RUNNING


@njit(cache=True, forceinline=False)
def start_state(distance: float, goal_angle: float, hitch_angles: np.ndarray, out: np.ndarray) -> None:
    """Write the start state for a distance and start angles (radians) into ``out``.

    The rear of the last trailer is put at ``(distance, 0)``, the goal being the origin, so
    the ray to the goal points along -x; the last trailer's angle is then ``-goal_angle``
    and each body in front is turned by its hitch angle: ``theta_{k-1} = theta_k + hitch_k``.
    """
    n = hitch_angles.shape[0]
    out[0] = distance
    out[1] = 0.0
    theta = wrap_angle(-goal_angle)
    out[2 + n] = theta
    for k in range(n, 0, -1):
        theta = wrap_angle(theta + hitch_angles[k - 1])
        out[1 + k] = theta
