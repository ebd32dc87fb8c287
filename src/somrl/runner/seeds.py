"""Per-run random streams.

Run ``i`` of a batch with seed ``seed`` uses two generators, made from
``SeedSequence(seed).spawn(...)[i]``: one for the learner's initial weights and one for the
task's start draws. They depend only on ``(seed, i)``, never on the number of runs, threads
or processes. :func:`run_seeds` gives them as two integers so the same run can be replayed
step by step: ``Agent(..., seed=agent_seed)`` with ``env.reset(seed=env_seed)``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["run_seeds", "generators"]


def run_seeds(seed: int, run: int) -> tuple[int, int]:
    """``(agent_seed, env_seed)`` of run ``run`` of a batch seeded with ``seed``."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: must be an integer >= 0, got {seed!r}")
    child = np.random.SeedSequence(int(seed), spawn_key=(int(run),))
    a, e = child.generate_state(2, dtype=np.uint32)
    return int(a), int(e)


def generators(seed: int, run: int) -> tuple[np.random.Generator, np.random.Generator]:
    """The agent's and the environment's generators of a run (as Gymnasium seeds an env)."""
    a, e = run_seeds(seed, run)
    return np.random.default_rng(a), np.random.default_rng(e)
