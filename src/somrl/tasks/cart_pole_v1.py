"""Gymnasium's ``CartPole-v1`` as a compiled task: the 1983 cart-pole without friction, as Gymnasium has it.

Gymnasium's classic-control ``CartPole-v1`` (``gymnasium.envs.classic_control.cartpole``) is the
cart-pole of Barto, Sutton and Anderson (1983, :mod:`somrl.tasks.cart_pole`) with these changes, all
kept here:

* **no friction** (mu_c = mu_p = 0), and the equations grouped as Gymnasium groups them
  (:func:`somrl.tasks.cart_pole_episode.cart_pole_step_gymnasium`), so that a state and a push give Gymnasium's
  next state to the last bit; the same masses, pole, force, g = 9.8 and Euler steps of 0.02 s;
* **starts** uniform in ±0.05 for each of x (m), x' (m/s), theta (rad) and theta' (rad/s) (the
  start ranges are fields in degrees for the angles: ±degrees(0.05), which read back within a
  rounding of 0.05 rad);
* **failure** past ±2.4 m or ±12 deg, the 12 deg converted as Gymnasium converts it (12 · 2π/360,
  one rounding below ``math.radians(12)``);
* **a cap of 500 steps**, where Gymnasium truncates the episode: here reaching it is a success (the
  pole balanced), as the 1983 task's trial cap is;
* **solved** (:attr:`CartPoleV1Task.headline`, ``"solved"``): a mean length of at least 475 steps over
  100 consecutive episodes, Gymnasium's ``reward_threshold`` for ``CartPole-v1`` (its return is the
  episode's length: +1 per step).

Runs are 500 episodes (``trials``). The step-by-step environment is ``somrl/CartPole1983-v0`` on this
task (``somrl.env.make_env("cartpole-v1")``), with somrl's rewards (+1/-1 at the trial's end);
``gymnasium.make("CartPole-v1")`` is Gymnasium's own, which :func:`somrl.runner.run_env` trains on
through the Agent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

from somrl.tasks.cart_pole import CartPoleTask
from somrl.tasks.plant import register_plant

__all__ = ["CartPoleV1Task", "cart_pole_v1", "GYMNASIUM_SOURCE", "REWARD_THRESHOLD", "SOLVE_EPISODES"]

GYMNASIUM_SOURCE = ("Gymnasium's CartPole-v1 (Farama Foundation, gymnasium.envs.classic_control.cartpole), "
                    "after Barto, Sutton & Anderson (1983)")

REWARD_THRESHOLD = 475.0
"""Gymnasium's ``reward_threshold`` of ``CartPole-v1``: the mean return (steps) that counts as solved."""
SOLVE_EPISODES = 100
"""The consecutive episodes that mean is taken over (Gymnasium's and OpenAI Gym's convention)."""

_START = math.degrees(0.05)  # ±0.05 rad, in the fields' degrees


@register_plant
@dataclass(frozen=True)
class CartPoleV1Task(CartPoleTask):
    """Gymnasium's ``CartPole-v1`` (see the module docstring): a :class:`CartPoleTask` with its defaults
    changed, stepped in Gymnasium's form, and solved at a mean length of 475 over 100 episodes."""

    plant: ClassVar[str] = "cartpole-v1"
    headline: ClassVar[str] = "solved"
    """Episodes until the mean length over the last :data:`SOLVE_EPISODES` reaches
    :data:`REWARD_THRESHOLD` (:data:`somrl.report.comparison.HEADLINES`)."""
    gymnasium_form: ClassVar[bool] = True

    name: str = "cartpole-v1"
    section: str = "Gymnasium CartPole-v1"
    friction_cart: float = 0.0
    friction_pole: float = 0.0
    x_range: tuple[float, float] = (-0.05, 0.05)
    x_dot_range: tuple[float, float] = (-0.05, 0.05)
    theta_range: tuple[float, float] = (-_START, _START)
    theta_dot_range: tuple[float, float] = (-_START, _START)
    trial_cap: int = 500
    trials: int = 500
    description: str = field(default="Gymnasium's CartPole-v1: the cart-pole without friction, starts within "
                                     "±0.05, 500 steps to balance.", compare=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.friction_cart != 0 or self.friction_pole != 0:
            raise ValueError(f"friction_cart, friction_pole: Gymnasium's CartPole-v1 has no friction (0), got "
                             f"{self.friction_cart!r} and {self.friction_pole!r}; the 1983 task (cart-pole) has it")

    @classmethod
    def named_tasks(cls) -> tuple:
        """The catalogue's tasks of this plant: Gymnasium's CartPole-v1."""
        return (cls(),)

    @property
    def theta_limit_rad(self) -> float:
        """The failure angle as Gymnasium computes it: ``theta_limit * 2 * pi / 360``."""
        return self.theta_limit * 2 * math.pi / 360

    def summary(self) -> dict:
        out = super().summary()
        out["source"] = GYMNASIUM_SOURCE
        out["solved"] = {"mean_length_steps": REWARD_THRESHOLD, "over_episodes": SOLVE_EPISODES}
        return out


def cart_pole_v1(**fields) -> CartPoleV1Task:
    """Gymnasium's CartPole-v1 as a compiled task, with ``fields`` changed."""
    return CartPoleV1Task(**fields)
