"""Speed of the compiled Appendix A step, called from a compiled loop and from Python.

    python benchmarks/bench_kinematics.py [--steps 20000000]

Reports steps per second on one core for each rig: the compiled Appendix A step in an njit loop, and
``TruckBackingEnv.step`` from Python (as an RL library calls it). The whole episode step (steering, plant,
sensing, outcome) on the learner's own trajectories, against the learner's step, is
``benchmarks/bare_episode.py``'s: a loop here of its own, under a controller of its own, measured another
episode (3.6-4.8 M steps/s against bare_episode.py's 10.6 on the same machine) and was removed, so that one
benchmark gives that number.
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
from somrl.tasks import TASKS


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
