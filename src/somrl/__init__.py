"""somrl: Hougen's connectionist reinforcement-learning system (SOM partitions + saturating
eligibility traces) and the truck-backing tasks it was demonstrated on.

Importing somrl registers the Gymnasium environments ``somrl/TruckBacking-v0`` and
``somrl/CartPole1983-v0`` (the cart-pole of Barto, Sutton & Anderson, 1983, a second plant)
with Gymnasium, whether Gymnasium is imported before somrl or after it
(:mod:`somrl.package`); ``import somrl`` itself does not import Gymnasium, NumPy or numba,
so that ``somrl --help`` starts at once.
"""

from somrl.package import CART_POLE_ENV_ID, ENV_ID, register_on_import, version

register_on_import()


def __getattr__(name: str):
    # each of these pulls in more than `import somrl` needs: import it on first use
    if name == "__version__":  # importlib.metadata takes 0.07 s to import
        return version()
    if name in ("Agent", "LearnerConfig", "run_agent"):
        from somrl import learner

        return getattr(learner, name)
    if name == "configure":
        from somrl.learner.presets import configure

        return configure
    if name in ("run_batch", "run_env"):
        from somrl import runner

        return getattr(runner, name)
    raise AttributeError(f"module 'somrl' has no attribute {name!r}")


__all__ = ["ENV_ID", "CART_POLE_ENV_ID", "__version__", "Agent", "LearnerConfig", "configure", "run_agent", "run_batch",
           "run_env"]
