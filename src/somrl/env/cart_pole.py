"""Gymnasium environment for the cart-pole of Barto, Sutton and Anderson (1983)."""

from __future__ import annotations

from typing import ClassVar

import gymnasium as gym
import numpy as np

from somrl.env.episode_env import EpisodeEnv
from somrl.package import CART_POLE_ENV_ID
from somrl.tasks.episode import LEFT, RIGHT

__all__ = ["CartPoleEnv", "LEFT", "RIGHT"]


class CartPoleEnv(EpisodeEnv):
    """Balance a pole on a cart (A. G. Barto, R. S. Sutton and C. W. Anderson, "Neuronlike adaptive
    elements that can solve difficult learning control problems", IEEE Trans. SMC-13(5), 1983).

    ## Description
    A pole is hinged on a cart that runs on a track. On each step of 0.02 s the controller pushes
    the cart left or right with 10 N. A trial fails when the pole leans more than 12 deg from the
    vertical or the cart leaves the track (|x| > 2.4 m); it succeeds when it reaches the task's trial
    cap (100,000 steps: the pole balanced; the paper has no success signal, see
    :mod:`somrl.tasks.cart_pole`).

    ## Equations (the paper's appendix, g = +9.8 m/s^2)
    With M = m_c + m, m_c = 1.0 kg, m = 0.1 kg, l = 0.5 m, mu_c = 0.0005, mu_p = 0.000002::

        theta'' = [g sin theta + cos theta (-F - m l theta'^2 sin theta + mu_c sgn(x')) / M
                   - mu_p theta' / (m l)] / [l (4/3 - m cos^2 theta / M)]
        x''     = [F + m l (theta'^2 sin theta - theta'' cos theta) - mu_c sgn(x')] / M

    integrated by Euler steps of tau = 0.02 s from the old state (:func:`somrl.tasks.cart_pole_episode.cart_pole_step`).

    ## Action space
    ``Discrete(2)``: ``0`` = push left (F = -10 N), ``1`` = push right (F = +10 N).

    ## Observation space
    ``Box(float64)`` of ``[x, x_dot, theta, theta_dot]`` (m, m/s, rad, rad/s), exact: x within
    ±2.4 m and theta within ±12 deg (the failure bounds), the velocities unbounded (their bounds
    are the largest finite float, as in Gymnasium's CartPole). theta is the
    pole's angle from the vertical, positive leaning right. On a failing step the observation is
    clipped to the bounds and ``info["inputs"]`` holds the unclipped values. A learner that needs
    bounded inputs takes the task's ``input_bounds`` (``Agent(task="cart-pole")``).

    ## Rewards
    +1 on success, -1 on failure, 0 on every other step (the learner is told nothing until the
    trial ends, as on the truck).

    ## Starting state
    The zero state, as in the paper (the task's start ranges, one uniform draw per state variable).
    ``reset(options={"x": m, "x_dot": m/s, "theta": deg, "theta_dot": deg/s})`` sets any of them.

    ## Episode end
    ``terminated`` on success or failure; the environment never truncates. ``info["is_success"]``
    tells the outcome, ``info["state"]`` is the state, ``info["force"]`` the push of the last step (N;
    ``None`` after a reset), ``info["measure"]`` the task's measure of the trial so far (its length in
    steps, what the relative critic compares at the trial's end). Each step is one step of the compiled episode (:mod:`somrl.tasks.episode`)
    that the batch runner uses, so a seeded env and agent reproduce a batch run exactly. The task's
    run cap (``run_cap``) does not apply here: a run is the caller's loop over episodes.

    ## Arguments
    ``gymnasium.make("somrl/CartPole1983-v0", task="cart-pole", render_mode=None)``; ``task`` is
    ``"cart-pole"`` or a :class:`somrl.tasks.CartPoleTask`. ``render_mode="rgb_array"`` gives a small
    ``(120, 240, 3)`` uint8 sketch of the cart and pole.

    ## Version history
    * v0: first version.

    >>> import gymnasium as gym, somrl
    >>> env = gym.make("somrl/CartPole1983-v0")
    >>> obs, info = env.reset(seed=0)
    >>> obs.tolist()
    [0.0, 0.0, 0.0, 0.0]
    """

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 50}
    env_id: ClassVar[str] = CART_POLE_ENV_ID

    def __init__(self, task="cart-pole", render_mode: str | None = None) -> None:
        super().__init__(task, render_mode)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' to gymnasium.make")
            return None
        h, w = 120, 240
        frame = np.full((h, w, 3), 255, dtype=np.uint8)
        scale = w / (2.0 * self.task.x_limit + 0.4)  # pixels per metre: the track and a margin
        ground = h - 20
        frame[ground, :] = (0, 0, 0)
        cx = round(w / 2 + self.state[0] * scale)
        cx0, cx1 = max(cx - 12, 0), min(cx + 12, w)
        frame[ground - 10:ground, cx0:cx1] = (40, 40, 40)  # the cart
        pole = 2.0 * self.task.half_length * scale
        for s in np.linspace(0.0, 1.0, 80):  # the pole, from the hinge
            px = round(cx + s * pole * np.sin(self.state[2]))
            py = round(ground - 10 - s * pole * np.cos(self.state[2]))
            if 0 <= px < w and 0 <= py < h:
                frame[max(py - 1, 0):py + 1, max(px - 1, 0):px + 1] = (200, 120, 40)
        return frame
