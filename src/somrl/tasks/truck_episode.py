"""The truck's compiled episode: its record (:class:`TruckParams`) and its begin, advance and measure
(the plant of :mod:`somrl.tasks.episode` that :class:`somrl.tasks.truck.Task` runs).

A step is four stages:

1. **action -> steering:** action 1 is hard right, u = -30 deg; action 0 hard left, u = +30 deg
   (the thesis turns right when the responding output weight is positive, §4.1.3);
2. **plant:** the Appendix A equations of motion (:func:`somrl.rig.kinematics.step_inplace_sc`);
3. **sensing:** the true inputs ``[hitch_1, ..., hitch_n, goal]`` (:func:`somrl.tasks.kernels.observe`),
   and what the learner is shown: the same values, or the robot's noisy readings of them when the task
   has sensing noise (the thesis's simulations sense exactly; the robot did not, §6.3.2);
4. **outcome:** success / failure / running from the *true* state (:func:`somrl.tasks.kernels.outcome`),
   with the step cap for tasks without a step limit.

A task's :class:`somrl.tasks.noise.Noise` acts at the start (self-positioning), in stages 1-2
(steering slop and delay, wheel slip) and in stage 3 (jitter, potentiometer non-linearity, A/D
quantisation, failed hitch readings); :mod:`somrl.tasks.noise` says how. All of it draws from the
run's noise stream, the third of a run (after the learner's and the start stream):
:func:`somrl.tasks.episode.sensing_generator` derives it from the start stream's seed, so noise never
shifts the start draws, and without noise nothing is drawn at all. The noisy paths are separate, not
inlined, functions behind one branch each, so an exact task's step costs what it did before; and a task
without any noise does not compile them: the record's ``noisy`` marks it by its type (:func:`read_inputs`,
:func:`move`, :func:`position`).

An episode keeps a small work array ``mem`` for the noise models' memory: ``mem[0]`` is the steering
mechanism's angle (radians; NaN before a trial's first step) and ``mem[1 + k]`` the last reading of
hitch ``k + 1`` (NaN before the first).

A task may start with the cab's front, not the rear of the last trailer, at the start distance
(``Task.start_from = "cab-front"``, the robot of §5.2); :func:`begin` then places the rear so that the
cab's front is at that distance from the goal. The truck has no run cap.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from numba.extending import overload

from somrl.rig.kinematics import step_inplace_sc
from somrl.tasks.episode import FAILURE, RIGHT, RUNNING, STEP_CAP, PlantKernels, _compiled_only, plant_kernels
from somrl.tasks.kernels import bumper_distance, observe, outcome, start_state

__all__ = ["TruckParams", "steering_sign", "sense", "begin", "advance", "trial_measure",
           "episode_arrays"]


class TruckParams(NamedTuple):
    """The truck task's scalars as the compiled episode takes them (:meth:`somrl.tasks.truck.Task.kernel_params`;
    inches, radians). Plain numbers only: the per-step functions are inlined, and a tuple holding arrays
    would be reference-counted on every step."""

    r: float  # distance the front wheels move per step under the hard lock, inches (Rig.front_travel)
    steer: float  # the hard steering angle (30 deg), radians
    sin_steer: float  # its sin and cos
    cos_steer: float
    sequential: bool  # the A.2 update order
    rear_drive: bool  # the rear axle moves a fixed r cos(steer) per step (Rig.drive == "rear")
    hitch_limit: float  # radians
    goal_limit: float  # radians; inf when the goal angle wraps
    max_steps: int  # the task's step limit, 0 = none
    step_cap: int  # a trial still running after this many steps ends (STEP_CAP)
    target_radius: float  # inches
    half_width: float  # half the bumper, inches; 0 for the point test
    n_hitches: int  # hitch angles the failure test checks
    front_start: bool  # the start distance is the cab front's (Task.start_from == "cab-front")
    noisy_sensing: bool  # any sensing noise (Noise.sensing)
    noisy_motor: bool  # any steering or travel noise (Noise.motor)
    jitter: float  # radians (standard deviation)
    nonlinearity: float  # radians (peak deviation)
    quantisation: float  # radians (A/D step), 0 = none
    steering_slop: float  # radians
    steering_rate: float  # largest change of the steering angle per step, radians; 0 = immediate
    wheel_slip: float  # fraction
    positioning: float  # radians
    hitch_dropout: float  # probability per reading
    goal_offset: float  # the goal angle's point, inches from the rear towards the hitch (Task.goal_reference)
    along_path: bool  # success anywhere along a step, not only at its end (Task.success_along)
    noisy: tuple  # () for a task without any noise, whose noisy paths are then not compiled; (True,) otherwise


@njit(cache=True, forceinline=True)
def steering_sign(action: int) -> float:
    """Stage 1: the sign of the steering angle u of an action (+ left, - right; §4.1.3)."""
    return -1.0 if action == RIGHT else 1.0


@njit(cache=True, forceinline=True)
def steering(tp: TruckParams, action: int) -> float:
    """sin u of an action (stage 1)."""
    return steering_sign(action) * tp.sin_steer


@njit(cache=True, forceinline=False)
def _read_noisy(tp: TruckParams, true_inputs: np.ndarray, inputs: np.ndarray, mem: np.ndarray, rng_sense) -> None:
    # The robot's readings (Noise: jitter, non-linearity, quantisation, failed hitch readings).
    # Not inlined: the generator's code inside the per-step loop slows every step, noise or not.
    # Draws per reading, in order: a uniform for the hitch dropout (hitch angles, when on), then
    # a normal for the jitter (when on).
    n = inputs.shape[0] - 1
    for k in range(inputs.shape[0]):
        dropped = False
        if k < n and tp.hitch_dropout > 0.0:
            dropped = rng_sense.random() < tp.hitch_dropout and not math.isnan(mem[1 + k])
        v = true_inputs[k]
        if tp.jitter > 0.0:
            v += tp.jitter * rng_sense.standard_normal()
        if tp.nonlinearity > 0.0:
            v += tp.nonlinearity * math.sin(2.0 * v)
        if tp.quantisation > 0.0:
            v = tp.quantisation * math.floor(v / tp.quantisation + 0.5)
        # A reading lies in its sensor's range, the task's observation bounds (Task.observation_bounds):
        # the hitch pots and a bounded goal tracker read no further than the failure bounds (the
        # reading is clipped), and a goal angle that wraps (goal_limit inf) wraps into (-pi, pi].
        lim = tp.hitch_limit if k < n else tp.goal_limit
        if math.isinf(lim):
            if v > math.pi:
                v -= 2.0 * math.pi
            elif v <= -math.pi:
                v += 2.0 * math.pi
        elif v > lim:
            v = lim
        elif v < -lim:
            v = -lim
        if k < n:
            if dropped:
                v = mem[1 + k]
            mem[1 + k] = v
        inputs[k] = v


@njit(cache=True, forceinline=True)
def sense(tp: TruckParams, state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray, mem: np.ndarray,
          rng_sense) -> None:
    """Stage 3: the true inputs of ``state`` into ``true_inputs``, what the learner sees into
    ``inputs``. Draws from ``rng_sense`` only when the task has sensing noise."""
    observe(state, true_inputs, tp.goal_offset)
    read_inputs(tp.noisy, tp, true_inputs, inputs, mem, rng_sense)


def read_inputs(noisy, tp, true_inputs, inputs, mem, rng_sense):
    """What the learner is shown of ``true_inputs``: the same values, or with sensing noise its readings;
    compiled only."""
    return _compiled_only()


def move(noisy, tp, lengths, state, action, mem, rng_sense):
    """Stages 1-2: the steering of ``action`` and the Appendix A step, with the motor noise if any; compiled
    only."""
    return _compiled_only()


def position(noisy, tp, values, rng_sense):
    """The start angles reached with self-positioning noise (``values`` overwritten); compiled only."""
    return _compiled_only()


# The three overloads: for a task without noise (``noisy == ()``) only the exact path is compiled; with noise,
# the noisy one, behind the task's runtime flags, which falls back on the exact path (the overload at ``()``).
_INLINE = {"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True}


def _without_noise(noisy) -> bool:
    return len(getattr(noisy, "types", ())) == 0


@overload(read_inputs, jit_options=_INLINE)
def _read_inputs(noisy, tp, true_inputs, inputs, mem, rng_sense):
    if _without_noise(noisy):
        def exact(noisy, tp, true_inputs, inputs, mem, rng_sense):
            for k in range(inputs.shape[0]):
                inputs[k] = true_inputs[k]
        return exact

    def impl(noisy, tp, true_inputs, inputs, mem, rng_sense):
        if tp.noisy_sensing:
            _read_noisy(tp, true_inputs, inputs, mem, rng_sense)
        else:
            read_inputs((), tp, true_inputs, inputs, mem, rng_sense)
    return impl


@njit(cache=True, forceinline=False)
def _front_start(distance: float, lengths: np.ndarray, state: np.ndarray) -> None:
    # Move the rig along x so that the cab's front (its front axle) is ``distance`` from the goal:
    # with the rear at (D, 0) the front is (D + vx, vy), v the sum of the bodies' spines, and
    # |front| = distance gives D = -vx + sqrt(distance^2 - vy^2) (the root with the cab beyond the rear).
    n = lengths.shape[0] - 1
    vx = lengths[0] * math.cos(state[2])
    vy = lengths[0] * math.sin(state[2])
    for k in range(1, n + 1):
        vx += lengths[k] * math.cos(state[2 + k])
        vy += lengths[k] * math.sin(state[2 + k])
    state[0] = -vx + math.sqrt(distance * distance - vy * vy)


@njit(cache=True, forceinline=False)
def begin(tp: TruckParams, lengths: np.ndarray, values: np.ndarray, state: np.ndarray, true_inputs: np.ndarray,
          inputs: np.ndarray, mem: np.ndarray, rng_sense) -> None:
    """Start a trial at ``values = [distance, goal, hitch_1..n]`` (inches, radians) and sense it.

    With self-positioning noise the angles reached differ from the requested ones: one uniform
    draw per angle (goal first), and ``values`` is overwritten with the start reached.
    """
    position(tp.noisy, tp, values, rng_sense)
    start_state(values[0], values[1], values[2:], state)
    if tp.front_start:
        _front_start(values[0], lengths, state)
    for j in range(mem.shape[0]):
        mem[j] = math.nan
    sense(tp, state, true_inputs, inputs, mem, rng_sense)


@njit(cache=True, forceinline=False)
def _step_noisy(tp: TruckParams, lengths: np.ndarray, state: np.ndarray, action: int, mem: np.ndarray,
                rng_sense) -> None:
    # Stages 1-2 with the robot's motor noise (Noise: steering delay, steering slop, wheel slip).
    # Draws, in order: a uniform for the slop, then one for the slip (each when on).
    u = steering_sign(action) * tp.steer
    if tp.steering_rate > 0.0 and not math.isnan(mem[0]):
        du = u - mem[0]
        if du > tp.steering_rate:
            du = tp.steering_rate
        elif du < -tp.steering_rate:
            du = -tp.steering_rate
        u = mem[0] + du
    mem[0] = u
    if tp.steering_slop > 0.0:
        u += tp.steering_slop * (2.0 * rng_sense.random() - 1.0)
    r = tp.r * tp.cos_steer / math.cos(u) if tp.rear_drive else tp.r  # a rear drive keeps its travel
    if tp.wheel_slip > 0.0:
        r *= 1.0 - tp.wheel_slip * rng_sense.random()
    step_inplace_sc(state, lengths, r, math.sin(u), math.cos(u), tp.sequential)


@overload(move, jit_options=_INLINE)
def _move(noisy, tp, lengths, state, action, mem, rng_sense):
    if _without_noise(noisy):
        def exact(noisy, tp, lengths, state, action, mem, rng_sense):
            step_inplace_sc(state, lengths, tp.r, steering(tp, action), tp.cos_steer, tp.sequential)
        return exact

    def impl(noisy, tp, lengths, state, action, mem, rng_sense):
        if tp.noisy_motor:
            _step_noisy(tp, lengths, state, action, mem, rng_sense)
        else:
            move((), tp, lengths, state, action, mem, rng_sense)
    return impl


@overload(position, jit_options=_INLINE)
def _position(noisy, tp, values, rng_sense):
    if _without_noise(noisy):
        return lambda noisy, tp, values, rng_sense: None

    def impl(noisy, tp, values, rng_sense):
        if tp.positioning > 0.0:
            for j in range(1, values.shape[0]):
                values[j] += tp.positioning * (2.0 * rng_sense.random() - 1.0)
    return impl


@njit(cache=True, forceinline=True)
def advance(tp: TruckParams, lengths: np.ndarray, state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray,
            mem: np.ndarray, action: int, t: int, rng_sense) -> int:
    """One step of the episode (stages 1-4); ``t`` counts the steps taken, this one included.
    Returns ``SUCCESS``, ``FAILURE`` or ``RUNNING``; ``lengths`` is the rig's."""
    prev_x = state[0]
    prev_y = state[1]
    move(tp.noisy, tp, lengths, state, action, mem, rng_sense)
    sense(tp, state, true_inputs, inputs, mem, rng_sense)
    status = outcome(state, true_inputs, t, tp.hitch_limit, tp.goal_limit, tp.max_steps, tp.target_radius,
                     tp.half_width, tp.n_hitches, tp.along_path, prev_x, prev_y)
    if status == RUNNING and t >= tp.step_cap:
        status = FAILURE
    return status


@njit(cache=True, forceinline=True)
def run_over(tp: TruckParams, mem: np.ndarray, trial: int, success_out: np.ndarray, length_out: np.ndarray) -> bool:
    """The truck has no run cap."""
    return False


@njit(cache=True, forceinline=False)
def trial_measure(tp: TruckParams, state: np.ndarray, t: int) -> float:
    """The truck's measure of a trial, what a critic with a baseline compares (larger is better): minus the
    distance (inches) from the success test's rear -- the bumper, or the rear point -- to the goal."""
    return -bumper_distance(state, tp.half_width)


@njit(cache=True, forceinline=False)
def episode_arrays(tp: TruckParams, lengths: np.ndarray, d: int):
    """The work arrays of an episode of a rig with ``lengths`` and ``d`` inputs: the state ``[x, y,
    theta_c, theta_1..n]``, the true inputs, the inputs, the ``d + 1`` start values and ``mem``."""
    return np.zeros(lengths.shape[0] + 2), np.zeros(d), np.zeros(d), np.zeros(d + 1), np.zeros(d)


plant_kernels(TruckParams, PlantKernels(episode_arrays, begin, None, advance, run_over, trial_measure))


def truck_params(task) -> TruckParams:
    """The record of a truck :class:`somrl.tasks.truck.Task` (its rig, tests and noise, in the kernels' units)."""
    rig, nz = task.rig, task.noise
    rad = math.radians
    return TruckParams(
        r=float(rig.front_travel), steer=float(rig.steer), sin_steer=math.sin(rig.steer),
        cos_steer=math.cos(rig.steer), sequential=bool(rig.sequential), rear_drive=rig.drive == "rear",
        hitch_limit=task.hitch_limit_rad, goal_limit=task.goal_limit_rad, max_steps=task.max_steps_int,
        step_cap=STEP_CAP, target_radius=float(task.target_radius), half_width=float(task.half_width),
        n_hitches=task.hitches_checked, front_start=task.start_from == "cab-front", noisy_sensing=bool(nz.sensing),
        noisy_motor=bool(nz.motor), jitter=rad(nz.jitter), nonlinearity=rad(nz.nonlinearity),
        quantisation=rad(nz.quantisation), steering_slop=rad(nz.steering_slop),
        steering_rate=2.0 * rig.steer / nz.steering_delay if nz.steering_delay else 0.0,
        wheel_slip=float(nz.wheel_slip), positioning=rad(nz.positioning), hitch_dropout=float(nz.hitch_dropout),
        goal_offset=float(task.goal_offset), along_path=task.success_along == "path",
        noisy=(True,) if nz.sensing or nz.motor or nz.positioning else (),
    )
