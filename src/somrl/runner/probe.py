"""Probing a task's readings with the coarsest fixed partition.

With 2 units per input the fixed partition's regions are the sign patterns of the inputs (the
octants, for two trailers), and a bang-bang policy over them is one of ``2 ** (2 ** d)``. The
thesis's v1 and v2 at 2 units on case 3 give exactly the same 10.32 % (and both 0.00 % at 3
units): both settle on one such policy, so these cells measure the plant and task readings
rather than the learning parameters. :func:`sign_policy_rates` scores every such policy on a
task; :func:`settled_policies` shows which ones the learners end with.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from somrl.learner.config import LearnerConfig
from somrl.learner.presets import configure
from somrl.learner.system import allocate, init_system, system_bounds
from somrl.runner.batch import check_run_arguments, evaluate_system, run_batch
from somrl.runner.ceiling import settled_signs
from somrl.tasks import Task, get_task
from somrl.thesis import thesis_values

__all__ = ["probe_task", "sign_policy_rates", "settled_policies", "policy_label", "policy_key"]


def policy_key(task) -> str:
    """What the letters of :func:`policy_label` mean on ``task``: one letter per region, regions
    in label order, each region named by the side (- or +) of each input, first input first."""
    names = task.input_names
    regions = []
    for u in range(2 ** len(names)):
        sides = [(u >> (len(names) - 1 - i)) & 1 for i in range(len(names))]
        regions.append(" ".join(f"{n}{'+' if s else '-'}" for n, s in zip(names, sides)))
    return "letter k is the action (L left, R right) in region k: " + "; ".join(
        f"{k + 1}: {r}" for k, r in enumerate(regions))


def policy_label(policy: int, d: int) -> str:
    """The actions of a sign policy, region by region in label order (L = left, R = right).

    Region labels count in base 2 with the first input most significant; 0 is the negative side.
    """
    return "".join("R" if (policy >> u) & 1 else "L" for u in range(2**d))


def sign_policy_rates(task: str | Task, trials: int = 1000, seed: int = 1) -> np.ndarray:
    """Percent success of every sign policy (index = bit u set: region u steers right) over the
    same ``trials`` start positions (the env stream of run 0 of ``seed``)."""
    task = get_task(task)
    d = task.n_inputs
    if d > 3:
        raise ValueError(f"task: {2 ** (2 ** d)} sign policies are too many to score (d = {d})")
    cfg = LearnerConfig(version=1, units=2)
    p = cfg.kernel_params(d)
    b = task.input_bounds
    lo, hi = system_bounds(p, b[:, 0], b[:, 1])
    rates = np.zeros(2 ** (2**d))
    for policy in range(rates.shape[0]):
        s = allocate(p)
        init_system(np.random.default_rng(0), p, lo, hi, s)
        s.out_w[:] = [1.0 if (policy >> u) & 1 else -1.0 for u in range(2**d)]
        rates[policy] = 100.0 * evaluate_system(task, cfg, s, trials, seed).success.mean()
    return rates


def settled_policies(task: str | Task, config: LearnerConfig, runs: int = 30, seed: int = 0) -> Counter:
    """How often each sign policy is the one a 2-unit fixed learner holds after a whole run."""
    task = get_task(task)
    if config.partition != "fixed" or config.units != 2:
        raise ValueError("config: sign policies are the policies of the 2-unit fixed partition (versions 1-2, units 2)")
    return Counter(sum(1 << u for u, right in enumerate(signs) if right)
                   for signs in settled_signs(task, config, runs, seed))


def probe_task(task: str | Task, trials: int = 1000, runs: int = 30, seed: int = 1, fields: dict | None = None) -> dict:
    """The probe of ``task`` (``somrl probe``), as plain data: every sign policy's rate over the
    same ``trials`` starts, the ultimate rates of versions 1 and 2 at 2 and 3 units over ``runs``
    runs beside the thesis's cells, and which sign policies the 2-unit learners settle on.

    ``fields`` are learner config fields on top of :func:`somrl.learner.presets.configure`'s
    defaults for the task. The keys: ``task`` (its summary), ``policy_key``, ``policies``, ``best``
    (the five best), ``policies_above_5_percent``, ``learners_ultimate``, ``thesis``, ``settled``.
    """

    check_run_arguments(runs, trials, seed=seed)
    task = get_task(task)
    fields = dict(fields or {})
    d = task.n_inputs
    rates = sign_policy_rates(task, trials, seed)
    order = np.argsort(-rates, kind="stable")
    learners = {}
    for units in (2, 3):
        for version in (1, 2):
            cfg = configure(task, version, units, **fields)
            learners[f"v{version}@{units}"] = run_batch(task, cfg, runs=runs, seed=seed).ultimate_success_rate()
    settled = {f"v{v}": settled_policies(task, configure(task, v, 2, **fields), runs=min(runs, 20), seed=seed)
               for v in (1, 2)}
    thesis = thesis_values()
    return {
        "task": task.summary(), "policy_key": policy_key(task), "policies": len(rates),
        "best": [{"policy": policy_label(int(k), d), "percent": float(rates[k])} for k in order[:5]],
        "policies_above_5_percent": int((rates > 5).sum()),
        "learners_ultimate": learners,
        "thesis": {f"v{v}@{u}": thesis.get((task.case, u, v)) for u in (2, 3) for v in (1, 2)},
        "settled": {v: [{"policy": policy_label(k, d), "runs": n, "percent": float(rates[k])}
                        for k, n in c.most_common(5)] for v, c in settled.items()},
    }
