"""Sign policies over a fixed partition, scored in compiled code on given start states.

With a fixed partition (versions 1 and 2, §4.1.1) the action in a region is the sign of one
output weight (§4.1.3: right when it is positive), and the weights change only at the end of a
trial. So during a trial a system follows a *sign policy*: one action per region. This module
scores policies exactly as a version-1 system with those signs would act: the same compiled
``act_arrays`` (the inputs read in the system's units, classification by eq 4.1-4.2) and the
same episode (:mod:`somrl.tasks.episode`), with learning off.

A policy is a row of ``uint8``, one entry per region in label order (1: right, 0: left); region
labels count in base ``units`` with the first input most significant
(``[hitch_1, ..., hitch_n, goal]``). Start states are rows ``[distance, goal, hitch_1..n]``
(inches, radians) drawn in advance, so that every policy is scored on the same starts (common
random numbers) and a score does not depend on how policies are split among threads or workers.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from somrl.arithmetic import quantize_inputs
from somrl.learner.config import LearnerConfig
from somrl.learner.packing import KernelParams
from somrl.learner.system import (
    SystemArrays,
    act_arrays,
    allocate,
    init_system,
    system_bounds,
)
from somrl.partition.som import classify
from somrl.tasks import Task
from somrl.tasks.episode import RUNNING, SUCCESS, Plant, advance, begin, episode_arrays, plant_loop
from somrl.views import borrowed, borrowed_record

__all__ = ["PolicySystem", "score_policies", "policy_outcomes", "improve_policy", "draw_starts"]


@plant_loop(nogil=True)
def _trial(p: KernelParams, s: SystemArrays, plant: Plant, start: np.ndarray, values: np.ndarray, state, true_inputs,
           inputs, mem, rng_sense, visited: np.ndarray) -> bool:
    # one trial of the system's current signs from ``start``; marks the regions it acts in
    tp = plant.params
    for j in range(start.shape[0]):
        values[j] = start[j]
    begin(tp, plant.lengths, values, state, true_inputs, inputs, mem, rng_sense)
    t = 0
    status = RUNNING
    c = s.counters
    while status == RUNNING:
        a = act_arrays(p, s.in_w, s.out_w, s.elig, s.last_t, s.log, s.fired, c, s.xq, s.order, s.keys, s.cert,
                       inputs, False)
        if visited.shape[0] > 0:
            # the region just classified: act_arrays keeps no trace with learning off, so classify
            # once more only when the caller asks for visits (reporting and greedy search)
            visited[_region(p, s, inputs)] = True
        t += 1
        status = advance(tp, plant.lengths, state, true_inputs, inputs, mem, a, t, rng_sense)
    return status == SUCCESS


@njit(cache=True, forceinline=True)
def _region(p: KernelParams, s: SystemArrays, inputs: np.ndarray) -> int:
    quantize_inputs(inputs, p.input_scale, s.xq)
    return classify(p.partition, s.in_w, s.xq, -1, s.order, s.keys, s.cert, p.box_counts)


@njit(cache=True, nogil=True, forceinline=False)
def _set_signs(s: SystemArrays, policy: np.ndarray) -> None:
    for u in range(policy.shape[0]):
        s.out_w[u] = 1 if policy[u] else -1


@plant_loop(nogil=True)
def _score_policies(p: KernelParams, s: SystemArrays, plant: Plant, policies: np.ndarray, starts: np.ndarray,
                    rng_sense, out: np.ndarray) -> None:
    p, s, plant = borrowed_record(p), borrowed_record(s), borrowed_record(plant)
    policies, starts, out = borrowed(policies), borrowed(starts), borrowed(out)
    state, true_inputs, inputs, values, mem = episode_arrays(plant.params, plant.lengths, p.d)
    no_visits = np.zeros(0, dtype=np.bool_)
    for k in range(policies.shape[0]):
        _set_signs(s, policies[k])
        n = 0
        for i in range(starts.shape[0]):
            n += _trial(p, s, plant, starts[i], values, state, true_inputs, inputs, mem, rng_sense, no_visits)
        out[k] = n


@plant_loop(nogil=True)
def _policy_outcomes(p: KernelParams, s: SystemArrays, plant: Plant, policy: np.ndarray, starts: np.ndarray,
                     rng_sense, success: np.ndarray, visited: np.ndarray) -> None:
    p, s, plant = borrowed_record(p), borrowed_record(s), borrowed_record(plant)
    state, true_inputs, inputs, values, mem = episode_arrays(plant.params, plant.lengths, p.d)
    _set_signs(s, policy)
    for i in range(starts.shape[0]):
        success[i] = _trial(p, s, plant, starts[i], values, state, true_inputs, inputs, mem, rng_sense, visited[i])


class PolicySystem:
    """A version-1 system of ``config``'s arithmetic at ``units`` per input, on ``task``: the
    kernel parameters, a system whose signs are set per policy, and the plant. Not shared
    between threads (each thread makes its own: :func:`policy_system`)."""

    def __init__(self, task: Task, config: LearnerConfig) -> None:
        if task.noise.active:
            raise ValueError("task: sign policies are scored on the exact task; this one has noise "
                             f"({', '.join(task.noise.active)})")
        if config.partition != "fixed":
            raise ValueError(f"config: sign policies are the policies of a fixed partition (versions 1-2), "
                             f"not of version {config.version}")
        self.task, self.config = task, config
        self.p = config.task_params(task)
        self.s = allocate(self.p)
        b = task.input_bounds
        lo, hi = system_bounds(self.p, b[:, 0], b[:, 1])
        init_system(np.random.default_rng(0), self.p, lo, hi, self.s)  # fixed: the centres; the signs are set
        self.plant = task.kernel_params()
        self.rng_sense = np.random.default_rng(0)  # never drawn from: the task is exact

    @property
    def n_units(self) -> int:
        return self.p.n_units

    def score(self, policies: np.ndarray, starts: np.ndarray) -> np.ndarray:
        """Successes of each policy (rows of ``policies``) over the starts (rows of ``starts``)."""
        policies = np.ascontiguousarray(policies, dtype=np.uint8)
        if policies.ndim != 2 or policies.shape[1] != self.n_units:
            raise ValueError(f"policies: need rows of {self.n_units} signs, got shape {policies.shape}")
        out = np.zeros(policies.shape[0], dtype=np.int64)
        _score_policies(self.p, self.s, self.plant, policies, np.ascontiguousarray(starts, dtype=np.float64),
                        self.rng_sense, out)
        return out

    def outcomes(self, policy: np.ndarray, starts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(success[start], visited[start, region])`` of one policy."""
        policy = np.ascontiguousarray(policy, dtype=np.uint8)
        starts = np.ascontiguousarray(starts, dtype=np.float64)
        success = np.zeros(starts.shape[0], dtype=np.bool_)
        visited = np.zeros((starts.shape[0], self.n_units), dtype=np.bool_)
        _policy_outcomes(self.p, self.s, self.plant, policy, starts, self.rng_sense, success, visited)
        return success, visited


def score_policies(task: dict, config: dict, policies: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Successes of each policy over the starts, from plain arguments (a task's and a config's
    dicts), so that a cluster's workers can run it (:meth:`somrl.runner.engines.DaskEngine.map`)."""
    return PolicySystem(Task.from_dict(task), LearnerConfig.from_dict(config)).score(policies, starts)


def policy_outcomes(task: dict, config: dict, policy: np.ndarray, starts: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`PolicySystem.outcomes` from plain arguments (see :func:`score_policies`)."""
    return PolicySystem(Task.from_dict(task), LearnerConfig.from_dict(config)).outcomes(policy, starts)


def draw_starts(task: Task, n: int, seed: int, stream: int) -> np.ndarray:
    """``n`` start states of ``task`` from the start stream ``stream`` of ``seed``
    (``SeedSequence(seed, spawn_key=(stream,))``): disjoint streams give disjoint start sets."""
    rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(int(stream),)))
    return np.array([task.sample_start(rng) for _ in range(int(n))]).reshape(int(n), -1)


def improve_policy(task: dict, config: dict, policy: np.ndarray, starts: np.ndarray, sweeps: int
                   ) -> tuple[np.ndarray, int]:
    """Greedy single flips: sweep the regions in label order, flip a region's sign whenever that
    gains successes over ``starts``, and sweep again until a sweep gains nothing (at most
    ``sweeps``). Only the starts whose trial acts in a region can change when it flips, so only
    they are run again. Returns the policy and its successes. Plain arguments (see
    :func:`score_policies`)."""
    ps = PolicySystem(Task.from_dict(task), LearnerConfig.from_dict(config))
    policy = np.ascontiguousarray(policy, dtype=np.uint8).copy()
    success, visited = ps.outcomes(policy, starts)
    for _ in range(sweeps):
        gained = False
        for u in range(policy.shape[0]):
            idx = np.flatnonzero(visited[:, u])
            if idx.size == 0:
                continue
            policy[u] ^= 1
            s_sub, v_sub = ps.outcomes(policy, starts[idx])
            if int(s_sub.sum()) > int(success[idx].sum()):
                success[idx], visited[idx] = s_sub, v_sub
                gained = True
            else:
                policy[u] ^= 1
        if not gained:
            break
    return policy, int(success.sum())
