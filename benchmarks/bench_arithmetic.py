"""Per-step cost of the learning system in float and in integer arithmetic, on the same work.

    python benchmarks/bench_arithmetic.py [--units 8] [--trials 200] [--repeat 5]

Whole runs (benchmarks/bench_learner.py) are not a fair comparison of the two arithmetics: the
two systems learn different policies, so their trials differ in length and outcome. Here each
task's input streams are recorded once (a trained float system of version 6 backing the rig for
``--trials`` trials), and every version of both builds replays exactly those inputs and outcomes:
``act`` with learning on every step (classify, log, fire) and ``end_trial`` after every trial
(partition learning, eq 4.3, eq 4.10). One thread; nanoseconds per step, the end of each trial
included; best of ``--repeat``.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
from numba import njit

import somrl
from somrl.learner import Agent, LearnerConfig
from somrl.learner.system import act_arrays, allocate, end_trial, init_system, system_bounds
from somrl.runner import run_batch


@njit(cache=True)
def replay(p, s, inputs, starts, success):
    """Feed recorded trials through one system: act on every input, end each trial with its outcome."""
    in_w, out_w, elig, last_t, log, fired, c, xq = s.in_w, s.out_w, s.elig, s.last_t, s.log, s.fired, s.counters, s.xq
    acc = 0
    for k in range(starts.shape[0] - 1):
        for t in range(starts[k], starts[k + 1]):
            acc += act_arrays(p, in_w, out_w, elig, last_t, log, fired, c, xq, s.order, s.keys, s.cert, inputs[t], True)
        end_trial(p, s, success[k])
    return acc


def record(task: str, units: int, trials: int, seed: int = 0):
    """Input streams of ``trials`` trials of a trained float v6 system (not learning)."""
    cfg = LearnerConfig(version=6, units=units)
    trained = run_batch(task, cfg, runs=1, seed=seed, keep_first=True).first_system
    env = gym.make(somrl.ENV_ID, task=task)
    agent = Agent.from_system(cfg, env.unwrapped.task.input_bounds, trained)
    agent.learning = False
    inputs, starts, success = [], [0], []
    obs, _ = env.reset(seed=seed + 1)
    for _ in range(trials):
        while True:
            inputs.append(np.asarray(obs, dtype=np.float64))
            obs, _, terminated, _, info = env.step(agent.act(obs))
            if terminated:
                break
        starts.append(len(inputs))
        success.append(bool(info["is_success"]))
        obs, _ = env.reset()
    return (np.array(inputs), np.array(starts, dtype=np.int64), np.array(success, dtype=np.bool_),
            env.unwrapped.task.input_bounds)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--units", type=int, default=8)
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--tasks", nargs="+", default=["small-angles", "large-angles", "two-trailers"])
    args = ap.parse_args()
    print(f"ns per agent-step (act with learning, end of trial included), {args.units} units, one thread")
    print(f"{'task':14s} {'steps':>7s} {'arithmetic':>10s} " + " ".join(f"{'v' + str(v):>7s}" for v in range(1, 7)))
    for task in args.tasks:
        inputs, starts, success, bounds = record(task, args.units, args.trials)
        rows = {}
        for arithmetic in ("float", "integer"):
            row = []
            for v in range(1, 7):
                cfg = LearnerConfig(version=v, units=args.units, arithmetic=arithmetic)
                p = cfg.kernel_params(inputs.shape[1])
                lo, hi = system_bounds(p, bounds[:, 0], bounds[:, 1])
                best = np.inf
                for r in range(args.repeat + 1):  # the first call compiles or loads the cache
                    s = allocate(p)
                    init_system(np.random.default_rng(r), p, lo, hi, s)
                    t0 = time.perf_counter()
                    replay(p, s, inputs, starts, success)
                    if r:
                        best = min(best, time.perf_counter() - t0)
                row.append(1e9 * best / inputs.shape[0])
            rows[arithmetic] = row
            print(f"{task:14s} {inputs.shape[0]:7d} {arithmetic:>10s} " + " ".join(f"{x:7.1f}" for x in row))
        ratio = [i / f for f, i in zip(rows["float"], rows["integer"])]
        print(f"{'':14s} {'':7s} {'int/float':>10s} " + " ".join(f"{x:7.2f}" for x in ratio))


if __name__ == "__main__":
    main()
