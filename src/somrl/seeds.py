"""Per-run random streams: the seeding contract every method shares.

Run ``i`` of a batch with seed ``seed`` uses three generators, made from
``SeedSequence(seed).spawn(...)[i]``: one for the learner's initial weights, one for the
task's start draws, and the episode's sensing stream, a child of the start stream
(:func:`somrl.tasks.episode.sensing_generator`). They depend only on ``(seed, i)``, never on
the number of runs, threads or processes. :func:`run_seeds` gives the first two as integers so
the same run can be replayed step by step: ``Agent(..., seed=agent_seed)`` with
``env.reset(seed=env_seed)`` (the environment derives the sensing stream from its seed the same way).

The batch runner (:mod:`somrl.runner`, which re-exports both functions) and the peers
(:mod:`somrl.peers`) draw their runs' streams here, so neither imports the other for them.
"""

from __future__ import annotations

import numpy as np

from somrl.fields import check_integer

__all__ = ["run_seeds", "generators"]


def run_seeds(seed: int, run: int) -> tuple[int, int]:
    """``(agent_seed, env_seed)`` of run ``run`` of a batch seeded with ``seed``."""
    check_integer("seed", seed, "an integer >= 0", lo=0)
    child = np.random.SeedSequence(int(seed), spawn_key=(int(run),))
    a, e = child.generate_state(2, dtype=np.uint32)
    return int(a), int(e)


def generators(seed: int, run: int) -> tuple[np.random.Generator, np.random.Generator, np.random.Generator]:
    """The learner's, the start and the sensing generators of a run (the start stream as
    Gymnasium seeds an env with ``reset(seed=env_seed)``)."""
    from somrl.tasks.episode import sensing_generator

    a, e = run_seeds(seed, run)
    rng_start = np.random.default_rng(e)
    return np.random.default_rng(a), rng_start, sensing_generator(rng_start)
