"""One compiled episode of a task: the contract between the plant and every learner.

A step of an episode is always the same four stages, written once here and called by the
Gymnasium environment (:class:`somrl.env.TruckBackingEnv`, step by step), by the batch
runner's compiled loop (:func:`somrl.runner.batch.run_task`) and, through the environment,
by the figures:

1. **action -> steering:** action 1 is hard right, u = -30 deg; action 0 hard left, u = +30 deg
   (the thesis turns right when the responding output weight is positive, §4.1.3);
2. **plant:** the Appendix A equations of motion (:func:`somrl.rig.kinematics.step_inplace_sc`);
3. **sensing:** the true inputs ``[hitch_1, ..., hitch_n, goal]`` (:func:`observe`), and what the
   learner is shown: the same values, plus Gaussian jitter of ``Task.sensor_noise`` degrees when
   it is not 0 (the thesis's simulations sense exactly; the robot did not, §6.3.2);
4. **outcome:** success / failure / running from the *true* state (:func:`outcome`), with the
   step cap for tasks without a step limit.

The sensing stage draws from its own stream, the third of a run (after the learner's and the
start stream): :func:`sensing_generator` derives it from the start stream's seed, so a noise
model never shifts the start states, and with no noise nothing is drawn at all.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from somrl.rig.kinematics import step_inplace_sc
from somrl.tasks.kernels import FAILURE, RUNNING, observe, outcome, sample_start, start_state

__all__ = ["Plant", "PlantParams", "STEP_CAP", "LEFT", "RIGHT", "steering", "sense", "begin", "begin_random",
           "advance", "sensing_generator", "steer_angle"]

LEFT = 0
"""Action 0: hard left, steering angle u = +30 deg (counterclockwise)."""
RIGHT = 1
"""Action 1: hard right, steering angle u = -30 deg (clockwise)."""

STEP_CAP = 100_000
"""Safety cap for tasks without a step limit: a trial still running after this many steps
is a failure. The thesis's tasks end long before (the rear approaches the goal whenever the
goal angle is within 90 deg); the cap only guards compiled loops against endless trials."""


class PlantParams(NamedTuple):
    """The scalars of a task as the compiled episode takes them (plain numbers only: the
    per-step functions are inlined, and a tuple holding arrays would be reference-counted on
    every step)."""

    r: float  # distance the front wheels move per step, inches
    sin_steer: float  # sin and cos of the hard steering angle (30 deg)
    cos_steer: float
    sequential: bool  # the A.2 update order
    hitch_limit: float  # radians
    goal_limit: float  # radians; inf when the goal angle wraps
    max_steps: int  # the task's step limit, 0 = none
    step_cap: int  # STEP_CAP
    target_radius: float  # inches
    half_width: float  # half the bumper, inches; 0 for the point test
    n_hitches: int  # hitch angles the failure test checks
    sensor_noise: float  # standard deviation of the sensing jitter, radians; 0 = exact


class Plant(NamedTuple):
    """A task as the compiled episode takes it (:meth:`somrl.tasks.Task.kernel_params`)."""

    params: PlantParams
    lengths: np.ndarray  # l_c, l_1, ..., inches
    start_lo: np.ndarray  # start draws [distance, goal, hitch_1..n] (inches, radians)
    start_hi: np.ndarray


@njit(cache=True, inline="always")
def steering_sign(action: int) -> float:
    """Stage 1: the sign of the steering angle u of an action (+ left, - right; §4.1.3)."""
    return -1.0 if action == RIGHT else 1.0


@njit(cache=True, inline="always")
def steering(tp: PlantParams, action: int) -> float:
    """sin u of an action (stage 1)."""
    return steering_sign(action) * tp.sin_steer


@njit(cache=True)
def _jitter(noise: float, true_inputs: np.ndarray, inputs: np.ndarray, rng_sense) -> None:
    # not inlined: the generator's code inside the per-step loop slows every step, noise or not
    for k in range(inputs.shape[0]):
        inputs[k] = true_inputs[k] + noise * rng_sense.standard_normal()


@njit(cache=True, inline="always")
def sense(tp: PlantParams, state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray, rng_sense) -> None:
    """Stage 3: the true inputs of ``state`` into ``true_inputs``, what the learner sees into
    ``inputs``. Draws ``d`` normal variates from ``rng_sense`` per call only when there is noise."""
    observe(state, true_inputs)
    if tp.sensor_noise > 0.0:
        _jitter(tp.sensor_noise, true_inputs, inputs, rng_sense)
    else:
        for k in range(inputs.shape[0]):
            inputs[k] = true_inputs[k]


@njit(cache=True)
def begin(tp: PlantParams, values: np.ndarray, state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray,
          rng_sense) -> None:
    """Start a trial at ``values = [distance, goal, hitch_1..n]`` (inches, radians) and sense it."""
    start_state(values[0], values[1], values[2:], state)
    sense(tp, state, true_inputs, inputs, rng_sense)


@njit(cache=True)
def begin_random(tp: PlantParams, start_lo: np.ndarray, start_hi: np.ndarray, rng_start, values: np.ndarray,
                 state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray, rng_sense) -> None:
    """Start a trial at a uniform draw from the task's start ranges (one draw per entry, §5.1)."""
    sample_start(rng_start, start_lo, start_hi, values)
    begin(tp, values, state, true_inputs, inputs, rng_sense)


@njit(cache=True, inline="always")
def advance(tp: PlantParams, lengths: np.ndarray, state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray,
            action: int, t: int, rng_sense) -> int:
    """One step of the episode (stages 1-4); ``t`` counts the steps taken, this one included.
    Returns ``SUCCESS``, ``FAILURE`` or ``RUNNING``.

    ``lengths`` is the rig's ``Plant.lengths``.
    """
    step_inplace_sc(state, lengths, tp.r, steering(tp, action), tp.cos_steer, tp.sequential)
    sense(tp, state, true_inputs, inputs, rng_sense)
    status = outcome(state, true_inputs, t, tp.hitch_limit, tp.goal_limit, tp.max_steps, tp.target_radius,
                     tp.half_width, tp.n_hitches)
    if status == RUNNING and t >= tp.step_cap:
        status = FAILURE
    return status


def sensing_generator(rng_start: np.random.Generator) -> np.random.Generator:
    """The sensing stream of a run: a child of the start stream's seed sequence, so that the
    environment (seeded through ``reset(seed=...)``) and the batch runner draw the same
    values, and the start draws never depend on whether anything is sensed with noise."""
    ss = rng_start.bit_generator.seed_seq
    return np.random.default_rng(np.random.SeedSequence(ss.entropy, spawn_key=(*ss.spawn_key, 0)))


def steer_angle(task, action: int) -> float:
    """The steering angle u (radians) of an action on ``task``'s rig (stage 1, for figures)."""
    return steering_sign(int(action)) * task.rig.steer
