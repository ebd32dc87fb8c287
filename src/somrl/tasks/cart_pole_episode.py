"""The cart-pole's compiled episode: its record (:class:`CartPoleParams`) and its begin, advance and measure
(the plant of :mod:`somrl.tasks.episode` that :class:`somrl.tasks.cart_pole.CartPoleTask` and
:class:`somrl.tasks.cart_pole_v1.CartPoleV1Task` run).

The cart-pole of A. G. Barto, R. S. Sutton and C. W. Anderson, "Neuronlike adaptive elements that can
solve difficult learning control problems", IEEE Trans. SMC-13(5), 1983: its state and inputs are ``[x,
x_dot, theta, theta_dot]`` (m, m/s, rad, rad/s), sensed exactly; action 1 pushes the cart right, action 0
left, as action 1 is the truck's right lock; the start draws are the four state values (one
``rng.random()`` each, even where a range is one value, as for the truck); a step is
:func:`cart_pole_step` (or, for Gymnasium's CartPole-v1, :func:`cart_pole_step_gymnasium`); a trial fails
past the failure bounds and succeeds when it reaches the trial cap (the pole balanced).

The run cap
-----------
``CartPoleParams.run_cap`` (0: none; the task's ``run_cap``) bounds the steps of a whole run, as the 1983
runs ended at 500,000 steps. The episode keeps the count in ``mem``: ``mem[0]`` the steps of the run's
earlier trials and ``mem[1]`` those of the trial in progress (:func:`advance` writes it;
:func:`begin_random`, the next trial of a run, adds it to ``mem[0]``; :func:`begin` alone, a trial from
given values, leaves ``mem[0]`` be, so that a trial begun from given values outside a run -- the policy
scorer's -- counts from zero). When the run's steps reach the cap during a trial, :func:`advance` ends the
trial there with ``CUT``: it is recorded with the steps it took and no success (it neither failed nor
balanced to the trial cap), and the learner is told of it as of any trial that ended without success
(Hougen's ``end_trial(False)``, the peers' terminal -1) -- the learners know no third outcome; no trial
follows, so this changes no recorded outcome, only the trained system a caller keeps. Before each trial
a loop calls :func:`run_over`, which records the trials the run has no steps left for as length 0 and no
success and tells the loop to stop.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from somrl.tasks.episode import (
    CUT,
    FAILURE,
    RIGHT,
    RUNNING,
    SUCCESS,
    PlantKernels,
    plant_kernels,
    sample_start,
)

__all__ = ["CartPoleParams", "cart_pole_step", "cart_pole_step_gymnasium", "cart_pole_outcome", "begin",
           "begin_random", "advance", "run_over", "trial_measure", "episode_arrays"]


class CartPoleParams(NamedTuple):
    """A cart-pole task's scalars as the compiled episode takes them (:meth:`somrl.tasks.cart_pole.CartPoleTask.kernel_params`;
    SI units, radians)."""

    mass_cart: float  # kg
    mass_pole: float  # kg
    half_length: float  # the pole's half-length, m
    friction_cart: float  # mu_c, of the cart on the track
    friction_pole: float  # mu_p, of the pole on the cart
    force: float  # N, the magnitude of a push
    gravity: float  # m/s^2 (+9.8)
    tau: float  # s, the Euler step
    x_limit: float  # m: failure when |x| exceeds it
    theta_limit: float  # rad: failure when |theta| exceeds it
    trial_cap: int  # steps: a trial that reaches it succeeds
    run_cap: int  # steps per run, 0 = none (see "The run cap" in the module docstring)
    gymnasium_form: bool  # stepped as Gymnasium's CartPole-v1 computes it (cart_pole_step_gymnasium)


@njit(cache=True, forceinline=True)
def _sgn(v: float) -> float:
    # sgn of the paper's friction terms, with sgn(0) = 0: a cart at rest feels no friction force
    if v > 0.0:
        return 1.0
    if v < 0.0:
        return -1.0
    return 0.0


@njit(cache=True, forceinline=False)
def cart_pole_step(state: np.ndarray, force: float, mass_cart: float, mass_pole: float, half_length: float,
                   friction_cart: float, friction_pole: float, gravity: float, tau: float) -> None:
    """One Euler step of the cart-pole of A. G. Barto, R. S. Sutton and C. W. Anderson, "Neuronlike
    adaptive elements that can solve difficult learning control problems", IEEE Trans. SMC-13(5),
    1983, appendix, in place on ``state = [x, x_dot, theta, theta_dot]`` (m, m/s, rad, rad/s) under
    the horizontal ``force`` on the cart (N, + to the right). With M = m_c + m::

        theta'' = [g sin theta + cos theta (-F - m l theta'^2 sin theta + mu_c sgn(x')) / M
                   - mu_p theta' / (m l)] / [l (4/3 - m cos^2 theta / M)]
        x''     = [F + m l (theta'^2 sin theta - theta'' cos theta) - mu_c sgn(x')] / M

    ``gravity`` is +9.8 m/s^2: the paper prints g = -9.8, a sign slip every program of it corrects
    (with -9.8 the upright pole would be stable). sgn(0) = 0. The Euler step takes every new value
    from the old state, as the authors' program does (x += tau x', then x' += tau x'', theta +=
    tau theta', then theta' += tau theta'': each position moves by the *old* velocity).
    """
    x = state[0]
    x_dot = state[1]
    theta = state[2]
    theta_dot = state[3]
    total = mass_cart + mass_pole
    sin_t = math.sin(theta)
    cos_t = math.cos(theta)
    sgn_v = _sgn(x_dot)
    theta_acc = ((gravity * sin_t
                  + cos_t * (-force - mass_pole * half_length * theta_dot * theta_dot * sin_t
                             + friction_cart * sgn_v) / total
                  - friction_pole * theta_dot / (mass_pole * half_length))
                 / (half_length * (4.0 / 3.0 - mass_pole * cos_t * cos_t / total)))
    x_acc = (force + mass_pole * half_length * (theta_dot * theta_dot * sin_t - theta_acc * cos_t)
             - friction_cart * sgn_v) / total
    state[0] = x + tau * x_dot
    state[1] = x_dot + tau * x_acc
    state[2] = theta + tau * theta_dot
    state[3] = theta_dot + tau * theta_acc


@njit(cache=True, forceinline=False)
def cart_pole_step_gymnasium(state: np.ndarray, force: float, mass_cart: float, mass_pole: float, half_length: float,
                             gravity: float, tau: float) -> None:
    """One Euler step of the frictionless cart-pole as Gymnasium's ``CartPole-v1`` computes it
    (``gymnasium.envs.classic_control.cartpole``, its default ``"euler"`` integrator), operation for
    operation, so that the same state and push give the same new state to the last bit. With M = m_c + m::

        temp    = (F + m l theta'^2 sin theta) / M
        theta'' = (g sin theta - cos theta temp) / (l (4/3 - m cos^2 theta / M))
        x''     = temp - m l theta'' cos theta / M

    These are the 1983 equations (:func:`cart_pole_step`) with mu_c = mu_p = 0, grouped otherwise,
    so their last bits differ; then the same Euler step from the old state.
    """
    x = state[0]
    x_dot = state[1]
    theta = state[2]
    theta_dot = state[3]
    total_mass = mass_pole + mass_cart
    polemass_length = mass_pole * half_length
    costheta = math.cos(theta)
    sintheta = math.sin(theta)
    temp = (force + polemass_length * (theta_dot * theta_dot) * sintheta) / total_mass
    thetaacc = (gravity * sintheta - costheta * temp) / (
        half_length * (4.0 / 3.0 - mass_pole * (costheta * costheta) / total_mass))
    xacc = temp - polemass_length * thetaacc * costheta / total_mass
    state[0] = x + tau * x_dot
    state[1] = x_dot + tau * xacc
    state[2] = theta + tau * theta_dot
    state[3] = theta_dot + tau * thetaacc


@njit(cache=True, forceinline=True)
def cart_pole_outcome(state: np.ndarray, x_limit: float, theta_limit: float, t: int, trial_cap: int) -> int:
    """Classify the cart-pole's state after ``t`` steps: ``FAILURE`` when ``|x| > x_limit`` (m) or
    ``|theta| > theta_limit`` (rad) -- exceeding, so a state exactly at a bound has not yet failed --
    else ``SUCCESS`` once ``t`` reaches ``trial_cap`` (the pole balanced for the whole trial; the
    paper has no success signal, see :class:`somrl.tasks.cart_pole.CartPoleTask`), else ``RUNNING``."""
    if abs(state[0]) > x_limit or abs(state[2]) > theta_limit:
        return FAILURE
    if t >= trial_cap:
        return SUCCESS
    return RUNNING


@njit(cache=True, forceinline=False)
def begin(tp: CartPoleParams, lengths: np.ndarray, values: np.ndarray, state: np.ndarray, true_inputs: np.ndarray,
          inputs: np.ndarray, mem: np.ndarray, rng_sense) -> None:
    """Start a trial at ``values = [x, x_dot, theta, theta_dot]`` (m, m/s, rad, rad/s), sensed exactly; the
    trial has taken no step (``mem[1]``)."""
    for k in range(4):
        state[k] = values[k]
        true_inputs[k] = values[k]
        inputs[k] = values[k]
    mem[1] = 0.0


@njit(cache=True, forceinline=False)
def begin_random(tp: CartPoleParams, lengths: np.ndarray, start_lo: np.ndarray, start_hi: np.ndarray, rng_start,
                 values: np.ndarray, state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray, mem: np.ndarray,
                 rng_sense) -> None:
    """The next trial of a run at a uniform draw from the start ranges; the last trial's steps join the
    run's count (see "The run cap" in the module docstring)."""
    sample_start(rng_start, start_lo, start_hi, values)
    mem[0] += mem[1]
    begin(tp, lengths, values, state, true_inputs, inputs, mem, rng_sense)


@njit(cache=True, forceinline=True)
def advance(tp: CartPoleParams, lengths: np.ndarray, state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray,
            mem: np.ndarray, action: int, t: int, rng_sense) -> int:
    """One step, stages 1-4 (the push, the Euler step, exact sensing, the outcome), then the run cap:
    ``SUCCESS``, ``FAILURE``, ``RUNNING`` or ``CUT``."""
    # Inlined into the trial loops, as every plant's step is: as a call it cost 26 % more instructions per
    # cart-pole batch (the call, and the reference counts of its four arrays; benchmarks/ab.py --count).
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


@njit(cache=True, forceinline=True)
def run_over(tp: CartPoleParams, mem: np.ndarray, trial: int, success_out: np.ndarray, length_out: np.ndarray) -> bool:
    """Whether the run has reached its step cap before trial ``trial`` (:func:`somrl.tasks.episode.run_over`)."""
    if tp.run_cap == 0 or mem[0] + mem[1] < tp.run_cap:
        return False
    for k in range(trial, success_out.shape[0]):
        success_out[k] = False
        length_out[k] = 0
    return True


@njit(cache=True, forceinline=False)
def trial_measure(tp: CartPoleParams, state: np.ndarray, t: int) -> float:
    """A cart-pole's measure of a trial: its length in steps (a survival task: longer is better)."""
    return float(t)


@njit(cache=True, forceinline=False)
def episode_arrays(tp: CartPoleParams, lengths: np.ndarray, d: int):
    """The work arrays: the state and the start values are the four state variables (``d`` = 4); ``mem``
    holds the run's step counts."""
    return np.zeros(4), np.zeros(d), np.zeros(d), np.zeros(4), np.zeros(d)


plant_kernels(CartPoleParams, PlantKernels(episode_arrays, begin, begin_random, advance, run_over, trial_measure))
