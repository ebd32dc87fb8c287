"""What ``import somrl`` does and knows, importing nothing heavy: the package's version, and the
Gymnasium registration of its environments without importing Gymnasium early.

``import somrl`` calls :func:`register_on_import`: if Gymnasium is already imported, the
environments are registered at once; otherwise a finder on ``sys.meta_path`` waits for the first
``import gymnasium`` and registers them as soon as that module has run. Either way, after
``import somrl`` the usual ``gymnasium.make("somrl/TruckBacking-v0")`` works, in whichever order
the two were imported, and a process that never imports Gymnasium (``somrl --help``) does not pay
for it (Gymnasium and the NumPy it imports take about 0.2 s).
"""

from __future__ import annotations

import sys

__all__ = ["ENV_ID", "CART_POLE_ENV_ID", "TASK_ENV_ID", "version", "register_envs", "register_on_import"]

ENV_ID = "somrl/TruckBacking-v0"
CART_POLE_ENV_ID = "somrl/CartPole1983-v0"
TASK_ENV_ID = "somrl/Task-v0"
"""The environment of a plant without one of its own (:class:`somrl.env.episode_env.TaskEnv`)."""

_ENTRY_POINTS = {
    ENV_ID: "somrl.env.truck_backing:TruckBackingEnv",
    CART_POLE_ENV_ID: "somrl.env.cart_pole:CartPoleEnv",
    TASK_ENV_ID: "somrl.env.episode_env:TaskEnv",
}


def version() -> str:
    """The installed package's version (``somrl.__version__``; "0.0.0" from a source tree)."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as installed

    try:
        return installed("somrl")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "0.0.0"


def register_envs() -> None:
    """Register the environments with Gymnasium (imports it); a no-op for those already there."""
    import gymnasium

    for env_id, entry_point in _ENTRY_POINTS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point)


class _Loader:
    """Gymnasium's own loader, then :func:`register_envs` once its module has run."""

    def __init__(self, loader) -> None:
        self._loader = loader

    def create_module(self, spec):
        return self._loader.create_module(spec)

    def exec_module(self, module) -> None:
        self._loader.exec_module(module)
        register_envs()

    def __getattr__(self, name: str):  # anything else (resource readers, get_code, ...): the real loader's
        return getattr(self._loader, name)


class _GymnasiumFinder:
    """Finds ``gymnasium`` through the other finders and wraps its loader (one time)."""

    def find_spec(self, fullname, path=None, target=None):
        if fullname != "gymnasium":
            return None
        _remove_finder()
        spec = None
        for finder in sys.meta_path:
            find = getattr(finder, "find_spec", None)
            spec = find(fullname, path, target) if find is not None else None
            if spec is not None:
                break
        if spec is None or spec.loader is None:
            return spec
        spec.loader = _Loader(spec.loader)
        return spec


def _remove_finder() -> None:
    sys.meta_path[:] = [f for f in sys.meta_path if not isinstance(f, _GymnasiumFinder)]


def register_on_import() -> None:
    """Register the environments now if Gymnasium is imported, else when it is (see the module docstring)."""
    if "gymnasium" in sys.modules:
        register_envs()
    elif not any(isinstance(f, _GymnasiumFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, _GymnasiumFinder())
