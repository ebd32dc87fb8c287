"""Gymnasium environments ``somrl/TruckBacking-v0`` and ``somrl/CartPole1983-v0``."""

from somrl.env.cart_pole import CartPoleEnv
from somrl.env.truck_backing import LEFT, RIGHT, TruckBackingEnv
from somrl.package import CART_POLE_ENV_ID, ENV_ID
from somrl.tasks import get_task

__all__ = ["TruckBackingEnv", "CartPoleEnv", "ENV_ID", "CART_POLE_ENV_ID", "LEFT", "RIGHT", "env_id", "make_env"]


def env_id(task) -> str:
    """The registered environment of a task's plant (its ``env_id``: the truck's ``somrl/TruckBacking-v0``,
    the cart-poles' ``somrl/CartPole1983-v0``)."""

    return get_task(task).env_id


def make_env(task, **kwargs):
    """``gymnasium.make`` of the environment of ``task``'s plant (:func:`env_id`), on that task."""
    import gymnasium as gym

    return gym.make(env_id(task), task=task, **kwargs)
