"""One compiled episode of a task: the contract between the plant and every learner.

A step of an episode is always the same four stages, written once here and called by the
Gymnasium environment (:class:`somrl.env.TruckBackingEnv`, step by step), by the batch
runner's compiled loop (:func:`somrl.runner.batch.run_task`) and, through the environment,
by the figures:

1. **action -> steering:** action 1 is hard right, u = -30 deg; action 0 hard left, u = +30 deg
   (the thesis turns right when the responding output weight is positive, §4.1.3);
2. **plant:** the Appendix A equations of motion (:func:`somrl.rig.kinematics.step_inplace_sc`);
3. **sensing:** the true inputs ``[hitch_1, ..., hitch_n, goal]`` (:func:`observe`), and what the
   learner is shown: the same values, or the robot's noisy readings of them when the task has
   sensing noise (the thesis's simulations sense exactly; the robot did not, §6.3.2);
4. **outcome:** success / failure / running from the *true* state (:func:`outcome`), with the
   step cap for tasks without a step limit.

A task's :class:`somrl.tasks.noise.Noise` acts at the start (self-positioning), in stages 1-2
(steering slop and delay, wheel slip) and in stage 3 (jitter, potentiometer non-linearity, A/D
quantisation, failed hitch readings); :mod:`somrl.tasks.noise` says how. All of it draws from
the run's noise stream, the third of a run (after the learner's and the start stream):
:func:`sensing_generator` derives it from the start stream's seed, so noise never shifts the
start draws, and without noise nothing is drawn at all. The noisy paths are separate, not
inlined, functions behind one branch each, so an exact task's step costs what it did before.

An episode keeps a small work array ``mem`` (:func:`episode_memory`) for the noise models'
memory: ``mem[0]`` is the steering mechanism's angle (radians; NaN before a trial's first
step) and ``mem[1 + k]`` the last reading of hitch ``k + 1`` (NaN before the first).

A task may start with the cab's front, not the rear of the last trailer, at the start distance
(``Task.start_from = "cab-front"``, the robot of §5.2); :func:`begin` then places the rear so
that the cab's front is at that distance from the goal.

Plants
------
The plant is a parameter of the compiled episode, not of the kernels that call it:
``PlantParams.plant`` is a code of :mod:`somrl.codes` (``PLANT_TRUCK``, ``PLANT_CART_POLE``), and
:func:`begin`, :func:`begin_random`, :func:`advance` and :func:`episode_arrays` -- the only
functions a learner's trial loop calls -- dispatch on it, one branch each. Every compiled learner
(Hougen's system, BOXES, ASE/ACE, SARSA, the policy scorer) therefore runs on every plant, and a
truck step costs what it did (the cart-pole step is a separate, not inlined, function).

The second plant is the cart-pole of A. G. Barto, R. S. Sutton and C. W. Anderson, "Neuronlike
adaptive elements that can solve difficult learning control problems", IEEE Trans. SMC-13(5), 1983
(:class:`somrl.tasks.cart_pole.CartPoleTask`): its state and inputs are ``[x, x_dot, theta,
theta_dot]`` (m, m/s, rad, rad/s), sensed exactly; action 1 pushes the cart right (+10 N), action
0 left (-10 N), as action 1 is the truck's right lock; the start draws are the four state values
(one ``rng.random()`` each, even where a range is one value, as for the truck); a step is
:func:`somrl.tasks.kernels.cart_pole_step`; a trial fails past the failure bounds and succeeds when
it reaches the trial cap (``PlantParams.trial_cap``: the pole balanced).

The run cap
-----------
``PlantParams.run_cap`` (0: none; the cart-pole's ``CartPoleTask.run_cap``) bounds the steps of a
whole run, as the 1983 runs ended at 500,000 steps. The cart-pole keeps the count in ``mem``:
``mem[0]`` the steps of the run's earlier trials and ``mem[1]`` those of the trial in progress
(:func:`advance` writes it; :func:`begin_random`, the next trial of a run, adds it to ``mem[0]``;
:func:`begin` alone, a trial from given values, leaves ``mem[0]`` be, so that a trial begun from
given values outside a run -- the policy scorer's -- counts from zero). When the run's steps reach
the cap during a trial, :func:`advance` ends the trial there with ``CUT``: it is recorded with the
steps it took and no success (it neither failed nor balanced to the trial cap), and the learner is
told of it as of any trial that ended without success (Hougen's ``end_trial(False)``, the peers'
terminal -1) -- the learners know no third outcome; no trial follows, so this changes no recorded
outcome, only the trained system a caller keeps. Before each trial a loop calls
:func:`run_over`, which records the trials the run has no steps left for as length 0 and no success
and tells the loop to stop. The truck has no run cap (``run_cap`` 0; its ``mem`` is the noise
models').
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from somrl.codes import MEASURE_LENGTH, MEASURE_NEARNESS, PLANT_CART_POLE, PLANT_TRUCK
from somrl.rig.kinematics import step_inplace_sc
from somrl.tasks.kernels import (
    CUT,
    FAILURE,
    RUNNING,
    SUCCESS,
    bumper_distance,
    cart_pole_outcome,
    cart_pole_step,
    cart_pole_step_gymnasium,
    observe,
    outcome,
    sample_start,
    start_state,
)

__all__ = ["Plant", "PlantParams", "STEP_CAP", "LEFT", "RIGHT", "steering", "sense", "begin", "begin_random",
           "advance", "run_over", "sensing_generator", "steer_angle", "push_force", "episode_memory",
           "episode_arrays", "status_reward", "trial_measure"]

LEFT = 0
"""Action 0: hard left, steering angle u = +30 deg (counterclockwise); on the cart-pole, push left."""
RIGHT = 1
"""Action 1: hard right, steering angle u = -30 deg (clockwise); on the cart-pole, push right."""

STEP_CAP = 100_000
"""Safety cap for tasks without a step limit: a trial still running after this many steps
is a failure. The thesis's tasks end long before (the rear approaches the goal whenever the
goal angle is within 90 deg); the cap only guards compiled loops against endless trials."""


class PlantParams(NamedTuple):
    """The scalars of a task as the compiled episode takes it (plain numbers only: the
    per-step functions are inlined, and a tuple holding arrays would be reference-counted on
    every step).

    One record serves every plant, so that every compiled learner runs on every plant with one
    compiled kernel. A plant's :meth:`~somrl.tasks.plant.PlantTask.kernel_params` builds it by keyword,
    naming only its own fields; every field has a default that the other plants' code never reads (a
    truck with no noise, or no cart-pole), with the Python type of the field, which the compiled
    kernel's type depends on."""

    # The truck's (Task.kernel_params; inches, radians)
    r: float = 0.0  # distance the front wheels move per step under the hard lock, inches (Rig.front_travel)
    steer: float = 0.0  # the hard steering angle (30 deg), radians
    sin_steer: float = 0.0  # its sin and cos
    cos_steer: float = 1.0
    sequential: bool = False  # the A.2 update order
    rear_drive: bool = False  # the rear axle moves a fixed r cos(steer) per step (Rig.drive == "rear")
    hitch_limit: float = math.inf  # radians
    goal_limit: float = math.inf  # radians; inf when the goal angle wraps
    max_steps: int = 0  # the task's step limit, 0 = none
    step_cap: int = STEP_CAP  # a trial still running after this many steps ends (the truck's STEP_CAP; a cart-pole's trial cap)
    target_radius: float = 0.0  # inches
    half_width: float = 0.0  # half the bumper, inches; 0 for the point test
    n_hitches: int = 0  # hitch angles the failure test checks
    front_start: bool = False  # the start distance is the cab front's (Task.start_from == "cab-front")
    noisy_sensing: bool = False  # any sensing noise (Noise.sensing)
    noisy_motor: bool = False  # any steering or travel noise (Noise.motor)
    jitter: float = 0.0  # radians (standard deviation)
    nonlinearity: float = 0.0  # radians (peak deviation)
    quantisation: float = 0.0  # radians (A/D step), 0 = none
    steering_slop: float = 0.0  # radians
    steering_rate: float = 0.0  # largest change of the steering angle per step, radians; 0 = immediate
    wheel_slip: float = 0.0  # fraction
    positioning: float = 0.0  # radians
    hitch_dropout: float = 0.0  # probability per reading
    goal_offset: float = 0.0  # the goal angle's point, inches from the rear towards the hitch (Task.goal_reference)
    along_path: bool = False  # success anywhere along a step, not only at its end (Task.success_along)
    # Every plant's: its kind (the one branch of begin/advance) ...
    plant: int = PLANT_TRUCK  # somrl.codes.PLANT_TRUCK or PLANT_CART_POLE
    # ... and the cart-pole's (CartPoleTask.kernel_params; SI units, radians)
    mass_cart: float = 0.0  # kg
    mass_pole: float = 0.0  # kg
    half_length: float = 0.0  # the pole's half-length, m
    friction_cart: float = 0.0  # mu_c, of the cart on the track
    friction_pole: float = 0.0  # mu_p, of the pole on the cart
    force: float = 0.0  # N, the magnitude of a push
    gravity: float = 0.0  # m/s^2 (+9.8)
    tau: float = 0.0  # s, the Euler step
    x_limit: float = 0.0  # m: failure when |x| exceeds it
    theta_limit: float = 0.0  # rad: failure when |theta| exceeds it
    trial_cap: int = 0  # steps: a cart-pole trial that reaches it succeeds
    run_cap: int = 0  # steps per run, 0 = none (see "The run cap" in the module docstring)
    measure: int = MEASURE_NEARNESS  # the task's measure of a trial (somrl.codes.MEASURE_CODES; trial_measure)
    gymnasium_form: bool = False  # the cart-pole stepped as Gymnasium's CartPole-v1 (cart_pole_step_gymnasium)


class Plant(NamedTuple):
    """A task as the compiled episode takes it (:meth:`somrl.tasks.Task.kernel_params`)."""

    params: PlantParams
    lengths: np.ndarray  # l_c, l_1, ..., inches (the truck's rig; empty for the cart-pole)
    start_lo: np.ndarray  # start draws: the truck's [distance, goal, hitch_1..n] (inches, radians),
    start_hi: np.ndarray  # the cart-pole's [x, x_dot, theta, theta_dot] (m, m/s, rad, rad/s)


@njit(cache=True, inline="always")
def steering_sign(action: int) -> float:
    """Stage 1: the sign of the steering angle u of an action (+ left, - right; §4.1.3)."""
    return -1.0 if action == RIGHT else 1.0


@njit(cache=True, inline="always")
def steering(tp: PlantParams, action: int) -> float:
    """sin u of an action (stage 1)."""
    return steering_sign(action) * tp.sin_steer


@njit(cache=True)
def _read_noisy(tp: PlantParams, true_inputs: np.ndarray, inputs: np.ndarray, mem: np.ndarray, rng_sense) -> None:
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


@njit(cache=True, inline="always")
def sense(tp: PlantParams, state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray, mem: np.ndarray,
          rng_sense) -> None:
    """Stage 3: the true inputs of ``state`` into ``true_inputs``, what the learner sees into
    ``inputs``. Draws from ``rng_sense`` only when the task has sensing noise."""
    observe(state, true_inputs, tp.goal_offset)
    if tp.noisy_sensing:
        _read_noisy(tp, true_inputs, inputs, mem, rng_sense)
    else:
        for k in range(inputs.shape[0]):
            inputs[k] = true_inputs[k]


@njit(cache=True)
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


@njit(cache=True)
def _begin_cart_pole(values: np.ndarray, state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray,
                     mem: np.ndarray) -> None:
    # the state is the start values, sensed exactly; the trial has taken no step (mem[1])
    for k in range(4):
        state[k] = values[k]
        true_inputs[k] = values[k]
        inputs[k] = values[k]
    mem[1] = 0.0


@njit(cache=True)
def begin(tp: PlantParams, lengths: np.ndarray, values: np.ndarray, state: np.ndarray, true_inputs: np.ndarray,
          inputs: np.ndarray, mem: np.ndarray, rng_sense) -> None:
    """Start a trial at ``values = [distance, goal, hitch_1..n]`` (inches, radians) and sense it;
    on the cart-pole at ``values = [x, x_dot, theta, theta_dot]`` (m, m/s, rad, rad/s).

    With self-positioning noise the angles reached differ from the requested ones: one uniform
    draw per angle (goal first), and ``values`` is overwritten with the start reached.
    """
    if tp.plant == PLANT_CART_POLE:
        _begin_cart_pole(values, state, true_inputs, inputs, mem)
        return
    if tp.positioning > 0.0:
        for j in range(1, values.shape[0]):
            values[j] += tp.positioning * (2.0 * rng_sense.random() - 1.0)
    start_state(values[0], values[1], values[2:], state)
    if tp.front_start:
        _front_start(values[0], lengths, state)
    for j in range(mem.shape[0]):
        mem[j] = math.nan
    sense(tp, state, true_inputs, inputs, mem, rng_sense)


@njit(cache=True)
def begin_random(tp: PlantParams, lengths: np.ndarray, start_lo: np.ndarray, start_hi: np.ndarray, rng_start,
                 values: np.ndarray, state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray, mem: np.ndarray,
                 rng_sense) -> None:
    """Start the next trial of a run at a uniform draw from the task's start ranges (one draw per
    entry, §5.1; for every plant). On the cart-pole the last trial's steps join the run's count
    (``mem``, see "The run cap" in the module docstring)."""
    sample_start(rng_start, start_lo, start_hi, values)
    if tp.plant == PLANT_CART_POLE:
        mem[0] += mem[1]
    begin(tp, lengths, values, state, true_inputs, inputs, mem, rng_sense)


@njit(cache=True)
def _step_noisy(tp: PlantParams, lengths: np.ndarray, state: np.ndarray, action: int, mem: np.ndarray,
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


@njit(cache=True)
def _advance_cart_pole(tp: PlantParams, state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray,
                       mem: np.ndarray, action: int, t: int) -> int:
    # Stages 1-4 on the cart-pole: push, the Euler step, exact sensing, the outcome; then the run cap.
    push = tp.force if action == RIGHT else -tp.force
    if tp.gymnasium_form:
        cart_pole_step_gymnasium(state, push, tp.mass_cart, tp.mass_pole, tp.half_length, tp.gravity, tp.tau)
    else:
        cart_pole_step(state, push, tp.mass_cart, tp.mass_pole, tp.half_length, tp.friction_cart, tp.friction_pole,
                       tp.gravity, tp.tau)
    for k in range(4):
        true_inputs[k] = state[k]
        inputs[k] = state[k]
    status = cart_pole_outcome(state, tp.x_limit, tp.theta_limit, t, tp.trial_cap)
    mem[1] = t
    if status == RUNNING and tp.run_cap > 0 and mem[0] + t >= tp.run_cap:
        status = CUT
    return status


@njit(cache=True, inline="always")
def advance(tp: PlantParams, lengths: np.ndarray, state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray,
            mem: np.ndarray, action: int, t: int, rng_sense) -> int:
    """One step of the episode (stages 1-4); ``t`` counts the steps taken, this one included.
    Returns ``SUCCESS``, ``FAILURE`` or ``RUNNING`` (or, on a plant with a run cap, ``CUT``).

    ``lengths`` is the rig's ``Plant.lengths``.
    """
    if tp.plant == PLANT_CART_POLE:
        return _advance_cart_pole(tp, state, true_inputs, inputs, mem, action, t)
    prev_x = state[0]
    prev_y = state[1]
    if tp.noisy_motor:
        _step_noisy(tp, lengths, state, action, mem, rng_sense)
    else:
        step_inplace_sc(state, lengths, tp.r, steering(tp, action), tp.cos_steer, tp.sequential)
    sense(tp, state, true_inputs, inputs, mem, rng_sense)
    status = outcome(state, true_inputs, t, tp.hitch_limit, tp.goal_limit, tp.max_steps, tp.target_radius,
                     tp.half_width, tp.n_hitches, tp.along_path, prev_x, prev_y)
    if status == RUNNING and t >= tp.step_cap:
        status = FAILURE
    return status


@njit(cache=True, inline="always")
def run_over(tp: PlantParams, mem: np.ndarray, trial: int, success_out: np.ndarray, length_out: np.ndarray) -> bool:
    """Whether the run has reached its step cap (``tp.run_cap``; never without one) before trial
    ``trial`` (0-based): then the trials from ``trial`` on are recorded as not run (length 0, no
    success) and the trial loop stops. Call it first thing in each trial of a run:
    ``if run_over(tp, mem, trial, success_out, length_out): break``."""
    if tp.run_cap == 0 or mem[0] + mem[1] < tp.run_cap:
        return False
    for k in range(trial, success_out.shape[0]):
        success_out[k] = False
        length_out[k] = 0
    return True


@njit(cache=True)
def trial_measure(tp: PlantParams, state: np.ndarray, t: int) -> float:
    """The task's measure of a trial that ended after ``t`` steps in ``state``, what the relative
    critic compares with the recent trials' (``LearnerConfig.critic``; larger is better):
    ``MEASURE_LENGTH``, ``t`` (a survival task); ``MEASURE_NEARNESS``, minus the distance (inches)
    from the success test's rear -- the bumper, or the rear point -- to the goal (a goal task).
    The environments report the same number as ``info["measure"]``."""
    if tp.measure == MEASURE_LENGTH:
        return float(t)
    return -bumper_distance(state, tp.half_width)


@njit(cache=True)
def episode_arrays(lengths: np.ndarray, d: int, plant: int = PLANT_TRUCK):
    """The work arrays of an episode of ``plant`` (a code of :mod:`somrl.codes`) with ``d`` inputs:
    state, true inputs, inputs, start values and the work array ``mem``. The truck's state is
    ``[x, y, theta_c, theta_1..n]`` for a rig with ``lengths`` and its start values ``d + 1`` draws;
    the cart-pole's state and start values are its four state variables (``d`` = 4)."""
    if plant == PLANT_CART_POLE:
        return np.zeros(4), np.zeros(d), np.zeros(d), np.zeros(4), np.zeros(d)
    return np.zeros(lengths.shape[0] + 2), np.zeros(d), np.zeros(d), np.zeros(d + 1), np.zeros(d)


def sensing_generator(rng_start: np.random.Generator) -> np.random.Generator:
    """The sensing stream of a run: a child of the start stream's seed sequence, so that the
    environment (seeded through ``reset(seed=...)``) and the batch runner draw the same
    values, and the start draws never depend on whether anything is sensed with noise."""
    ss = rng_start.bit_generator.seed_seq
    return np.random.default_rng(np.random.SeedSequence(ss.entropy, spawn_key=(*ss.spawn_key, 0)))


def episode_memory(task) -> np.ndarray:
    """The work array ``mem`` an episode of ``task`` needs (see the module docstring): the truck's
    noise memory (NaN: nothing read yet), the cart-pole's step counts (zero)."""
    if task.plant != "truck":  # the cart-poles: the run's step counts
        return np.zeros(task.n_inputs)
    return np.full(task.rig.n_trailers + 1, np.nan)


def push_force(task, action: int) -> float:
    """The force (N) an action applies to the cart-pole's cart: +``task.force`` (right) for action
    1, -``task.force`` (left) for action 0 (stage 1, for the environment's ``info``)."""
    return task.force if int(action) == RIGHT else -task.force


def steer_angle(task, action: int) -> float:
    """The steering angle u (radians) of an action on ``task``'s rig (stage 1, for figures)."""
    return steering_sign(int(action)) * task.rig.steer


def status_reward(status: int) -> float:
    """The environments' reward for a step that ended in ``status``: +1 on success, -1 on failure,
    0 otherwise (the learner is told nothing until the trial ends)."""
    return 1.0 if status == SUCCESS else (-1.0 if status == FAILURE else 0.0)
