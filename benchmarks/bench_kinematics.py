"""Speed of the compiled Appendix A step, called from a compiled loop and from Python.

    python benchmarks/bench_kinematics.py [--steps 20000000]

Reports steps per second on one core for each rig: the compiled step in an njit loop (as
the batch runner calls it, and the whole episode step of the task contract), and
``TruckBackingEnv.step`` from Python (as an RL library calls it).
"""

from __future__ import annotations

import argparse
import math
import time

import gymnasium as gym
import numpy as np
from numba import njit

import somrl
from somrl.rig import ONE_TRAILER, TWO_TRAILERS
from somrl.rig.kinematics import step_inplace, step_inplace_sc
from somrl.runner import generators
from somrl.tasks import RUNNING, TASKS
from somrl.tasks.episode import advance, begin_random, episode_arrays


@njit(cache=True)
def _kinematics_loop(state, lengths, r, steer, n):
    """Plain integration with alternating steering (bounded angles)."""
    acc = 0.0
    sin_s, cos_s = math.sin(steer), math.cos(steer)
    for i in range(n):
        sin_u = sin_s if (i // 7) % 2 == 0 else -sin_s
        step_inplace_sc(state, lengths, r, sin_u, cos_s, False)
        acc += state[0]
    return acc


@njit(cache=True)
def _kinematics_loop_u(state, lengths, r, steer, n):
    """The same through step_inplace(u): sin u and cos u computed on every step."""
    acc = 0.0
    for i in range(n):
        u = steer if (i // 7) % 2 == 0 else -steer
        step_inplace(state, lengths, r, u)
        acc += state[0]
    return acc


@njit(cache=True)
def _task_loop(plant, rng_start, rng_sense, n):
    """Trials of a task under a bang-bang hitch controller: episodes of the compiled contract
    (steering + plant + sensing + outcome, :func:`somrl.tasks.episode.advance`), as the runner calls it."""
    tp, lengths, start_lo, start_hi = plant
    d = start_lo.shape[0] - 1
    state, true_inputs, inputs, values, mem = episode_arrays(tp, lengths, d)
    done = 0
    t = 0
    for _ in range(n):
        if t == 0:
            begin_random(tp, lengths, start_lo, start_hi, rng_start, values, state, true_inputs, inputs, mem, rng_sense)
        t += 1
        if advance(tp, lengths, state, true_inputs, inputs, mem, 0 if inputs[0] > -inputs[d - 1] else 1, t, rng_sense) != RUNNING:
            done += 1
            t = 0
    return done


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=20_000_000)
    args = p.parse_args()
    n = args.steps
    print(f"somrl {somrl.__version__}; {n:,} steps per measurement, one core")
    for rig in (ONE_TRAILER, TWO_TRAILERS):
        s = np.array([0.0, 0.0] + [0.0] * (rig.n_trailers + 1))
        _kinematics_loop(s.copy(), rig.lengths_array, rig.r, rig.steer, 10)  # compile
        t0 = time.perf_counter()
        _kinematics_loop(s, rig.lengths_array, rig.r, rig.steer, n)
        dt = time.perf_counter() - t0
        print(f"  kinematics {rig.name:13s}: {n / dt / 1e6:6.2f} M steps/s (compiled loop, step_inplace_sc)")
        _kinematics_loop_u(s.copy(), rig.lengths_array, rig.r, rig.steer, 10)
        t0 = time.perf_counter()
        _kinematics_loop_u(s, rig.lengths_array, rig.r, rig.steer, n)
        dt = time.perf_counter() - t0
        print(f"  kinematics {rig.name:13s}: {n / dt / 1e6:6.2f} M steps/s (compiled loop, step_inplace)")
    for task in TASKS.values():
        tp = task.kernel_params()
        _, rng_start, rng_sense = generators(0, 0)
        _task_loop(tp, rng_start, rng_sense, 10)
        t0 = time.perf_counter()
        trials = _task_loop(tp, rng_start, rng_sense, n)
        dt = time.perf_counter() - t0
        print(f"  task {task.name:13s}: {n / dt / 1e6:6.2f} M steps/s (one episode step: steering, plant, "
              f"sensing, outcome; {trials:,} trials)")
    for name in TASKS:
        env = gym.make(somrl.ENV_ID, task=name, disable_env_checker=True)
        env.reset(seed=0)
        m = 100_000
        t0 = time.perf_counter()
        for i in range(m):
            _, _, term, trunc, _ = env.step(i % 2)
            if term or trunc:
                env.reset()
        dt = time.perf_counter() - t0
        print(f"  env.step {name:13s}: {m / dt / 1e3:6.1f} k steps/s (Python, through gymnasium.make)")


if __name__ == "__main__":
    main()
