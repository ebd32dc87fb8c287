"""The methods somrl compares with Hougen's learning system, on the same tasks and episodes.

* ``boxes``: BOXES (Michie & Chambers, 1968) on the fixed partition (:mod:`somrl.peers.boxes`);
* ``ase-ace``: the ASE with its adaptive critic (Barto, Sutton & Anderson, 1983) on the same boxes
  (:mod:`somrl.peers.ase`);
* ``sarsa``: SARSA(lambda) with tile coding (Sutton & Barto, 2nd ed.; :mod:`somrl.peers.sarsa`);
* ``dqn``, ``ppo``: stable-baselines3's DQN and PPO on the Gymnasium environment, unchanged (the
  ``[baselines]`` extra, imported when a run starts; :mod:`somrl.peers.deep`).

The registry names every method with the module and class of its configuration, so the result
store can check a method's name without importing any method.
"""

from __future__ import annotations

import importlib

__all__ = ["METHODS", "HOUGEN", "method_class", "method_config", "config_from_dict", "entries", "entry_class",
           "entry_method", "published_config", "method_agent"]

_CLASSES = {
    "hougen": ("somrl.learner.config", "LearnerConfig"),
    "boxes": ("somrl.peers.boxes", "BoxesConfig"),
    "ase-ace": ("somrl.peers.ase", "AseAceConfig"),
    "sarsa": ("somrl.peers.sarsa", "SarsaConfig"),
    "dqn": ("somrl.peers.deep", "DQNConfig"),
    "ppo": ("somrl.peers.deep", "PPOConfig"),
}

_AGENTS = {"hougen": ("somrl.learner.agent", "Agent")}
"""The step-by-step agent of each method that has one (:attr:`somrl.method.Method.can_act`)."""

METHODS: tuple[str, ...] = tuple(_CLASSES)
"""Every method's name, as the result store records it."""

HOUGEN = "hougen"
"""The registry's (and a stored cell's) name of Hougen's learning system, :class:`somrl.learner.LearnerConfig`.
A cell stored before cells named their method has none: it is Hougen's (:class:`somrl.store.CellRequest`)."""


def method_class(method: str):
    """The configuration class of ``method`` (a :class:`somrl.method.Method`)."""
    if method not in _CLASSES:
        raise ValueError(f"method: must be one of {', '.join(METHODS)}, got {method!r}")
    module, name = _CLASSES[method]
    return getattr(importlib.import_module(module), name)


def config_from_dict(method: str, data: dict):
    """The configuration of ``method`` stored as ``data`` (validated)."""
    return method_class(method).from_dict(data)


def method_config(method: str, **fields):
    """A configuration of ``method`` with ``fields`` (validated; the defaults for the rest)."""
    return config_from_dict(method, fields)


def entries() -> dict[str, str]:
    """``{entry: method}``: the names every method enters a comparison and a tuning under, its class's
    :meth:`~somrl.method.Method.entries` (a peer's own name; Hougen's versions ``"v1"``-``"v6"``)."""
    return {e: m for m in METHODS for e in method_class(m).entries()}


def entry_method(entry: str) -> str:
    """The method of an entry name (``"v6"`` -> ``"hougen"``, ``"boxes"`` -> ``"boxes"``)."""
    table = entries()
    if entry not in table:
        raise ValueError(f"methods: must be among {', '.join(table)}, got {entry!r}")
    return table[entry]


def entry_class(entry: str):
    """The configuration class of an entry name (:func:`entry_method`)."""
    return method_class(entry_method(entry))


def published_config(entry: str, task, setting: str = "published"):
    """The configuration the entry ``entry`` enters a comparison on ``task`` with, as published
    (:meth:`somrl.method.Method.published`)."""
    return entry_class(entry).published(entry, task, setting)


def method_agent(config, **kwargs):
    """A step-by-step agent of ``config`` (``kwargs``: the agent's own, ``task``, ``bounds``, ``seed``), for a
    method that has one (``type(config).can_act``); another is a ``ValueError`` naming those that do."""
    if config.method not in _AGENTS:
        names = ", ".join(method_class(m).label for m in _AGENTS)
        raise ValueError(f"method: {type(config).label} runs whole runs only; step by step: {names}")
    module, name = _AGENTS[config.method]
    return getattr(importlib.import_module(module), name)(config=config, **kwargs)
