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

__all__ = ["METHODS", "HOUGEN", "BOX_PEERS", "PUBLISHED", "method_class", "method_config", "config_from_dict",
           "published_config", "entry_method", "entry_version", "version_entry"]

_CLASSES = {
    "hougen": ("somrl.learner.config", "LearnerConfig"),
    "boxes": ("somrl.peers.boxes", "BoxesConfig"),
    "ase-ace": ("somrl.peers.ase", "AseAceConfig"),
    "sarsa": ("somrl.peers.sarsa", "SarsaConfig"),
    "dqn": ("somrl.peers.deep", "DQNConfig"),
    "ppo": ("somrl.peers.deep", "PPOConfig"),
}

METHODS: tuple[str, ...] = tuple(_CLASSES)
"""Every method's name, as the result store records it."""

HOUGEN = "hougen"
"""The registry's (and a stored cell's) name of Hougen's learning system, :class:`somrl.learner.LearnerConfig`.
Its entries in the comparison and the tuning are its versions, ``"v1"``-``"v6"`` (Table 5.1): an entry's
name is the method's name for a peer, ``v`` and the version for Hougen's (:func:`version_entry`,
:func:`entry_method`, :func:`entry_version`, the one place the two names meet)."""


def entry_version(entry: str) -> int | None:
    """The Table 5.1 version of an entry name of Hougen's system (``"v6"`` -> 6); None for a peer's."""
    name = str(entry)
    if name[:1] == "v" and name[1:].isdigit():
        return int(name[1:])
    return None


def entry_method(entry: str) -> str:
    """The registry's method of an entry name: :data:`HOUGEN` for ``"v1"``-``"v6"``, a peer's own name."""
    return HOUGEN if entry_version(entry) is not None else str(entry)


def version_entry(version: int) -> str:
    """The entry name of Hougen's system at a Table 5.1 version (6 -> ``"v6"``), the inverse of :func:`entry_version`."""
    return f"v{version}"


def method_class(method: str):
    """The configuration class of ``method``."""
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


BOX_PEERS = ("boxes", "ase-ace")
"""The peers on boxes (:class:`somrl.peers.base.BoxPeer`): the grid, or a task's own thresholds."""


PUBLISHED: dict[str, dict] = {"boxes": {"trust": 20.0, "decay": 0.99}}
"""The published values of a peer where they are not its defaults: BOXES's K 20 and DK 0.99, the
values Barto, Sutton and Anderson (1983) ran it with on the cart-pole (its defaults, K 5, are
ours). ASE/ACE's defaults are the 1983 paper's; SARSA(lambda)'s are ours, as the method has no
published setting for these tasks."""


def published_config(method: str, task):
    """``method`` as published, on ``task``: its defaults with :data:`PUBLISHED` on top, and for
    BOXES and ASE/ACE on a task with boxes of its own (the cart-pole's 162, ``task.box_table``)
    those boxes (``boxes="task"``), as they were published."""
    fields = dict(PUBLISHED.get(method, {}))
    if method in BOX_PEERS and task.box_table is not None:
        fields["boxes"] = "task"
    return method_config(method, **fields)
