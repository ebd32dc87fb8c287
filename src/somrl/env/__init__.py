"""Gymnasium environments ``somrl/TruckBacking-v0`` and ``somrl/CartPole1983-v0``, and the reading of a
user's own environment (:mod:`somrl.env.reading`).

The environment classes load Gymnasium and the compiled episode; they are imported on first use, so that
:mod:`somrl.env.reading` (which the learner's Agent uses) loads neither.
"""

from somrl.package import CART_POLE_ENV_ID, ENV_ID

__all__ = ["TruckBackingEnv", "CartPoleEnv", "ENV_ID", "CART_POLE_ENV_ID", "LEFT", "RIGHT", "env_id", "make_env"]


def __getattr__(name: str):
    if name in ("TruckBackingEnv", "LEFT", "RIGHT"):
        from somrl.env import truck_backing

        return getattr(truck_backing, name)
    if name == "CartPoleEnv":
        from somrl.env.cart_pole import CartPoleEnv

        return CartPoleEnv
    raise AttributeError(f"module 'somrl.env' has no attribute {name!r}")


def env_id(task) -> str:
    """The registered environment of a task's plant (its ``env_id``: the truck's ``somrl/TruckBacking-v0``,
    the cart-poles' ``somrl/CartPole1983-v0``)."""
    from somrl.tasks import get_task

    return get_task(task).env_id


def make_env(task, **kwargs):
    """``gymnasium.make`` of the environment of ``task``'s plant (:func:`env_id`), on that task."""
    import gymnasium as gym

    return gym.make(env_id(task), task=task, **kwargs)
