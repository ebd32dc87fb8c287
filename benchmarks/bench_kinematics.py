"""Speed of the compiled Appendix A step, called from a compiled loop and from Python.

    python benchmarks/bench_kinematics.py [--steps 20000000]

Reports steps per second on one core for each rig: the compiled step in an njit loop (as
the batch runner calls it, with the task's observe/outcome kernels too), and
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
from somrl.tasks import RUNNING, TASKS, observe, outcome, start_state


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
def _task_loop(lengths, r, steer, hitch_lim, goal_lim, max_steps, radius, half_w, n_inputs, n):
    """Trials of a task under a bang-bang hitch controller: step + observe + outcome."""
    state = np.zeros(lengths.shape[0] + 2)
    inputs = np.zeros(n_inputs)
    hitches = np.zeros(n_inputs - 1)
    done = 0
    t = 0
    trials = 0
    sin_s, cos_s = math.sin(steer), math.cos(steer)
    for i in range(n):
        if t == 0:
            start_state(72.0, 0.3 * math.sin(trials), hitches, state)
            observe(state, inputs)
            trials += 1
        sin_u = sin_s if inputs[0] > -inputs[n_inputs - 1] else -sin_s
        step_inplace_sc(state, lengths, r, sin_u, cos_s, False)
        t += 1
        observe(state, inputs)
        if outcome(state, inputs, t, hitch_lim, goal_lim, max_steps, radius, half_w, inputs.shape[0] - 1) != RUNNING:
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
        args_ = (task.rig.lengths_array, task.rig.r, task.rig.steer, task.hitch_limit_rad, task.goal_limit_rad,
                 task.max_steps_int, task.target_radius, task.half_width, task.n_inputs)
        _task_loop(*args_, 10)
        t0 = time.perf_counter()
        trials = _task_loop(*args_, n)
        dt = time.perf_counter() - t0
        print(f"  task {task.name:13s}: {n / dt / 1e6:6.2f} M steps/s (step+observe+outcome, {trials:,} trials)")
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
