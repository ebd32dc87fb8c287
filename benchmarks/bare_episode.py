"""Where a step's time goes: the learner's batch runner against the bare episode on the same work.

    python benchmarks/bare_episode.py                       # v1, v2, v3, v4, v5, v6 at 6 units, small-angles
    python benchmarks/bare_episode.py --task two-trailers --units 8 --versions 4 6 --runs 2

For each version, runs ``0..R-1`` of a batch (seed 0) are first driven step by step through
:class:`somrl.Agent` on the task's environment, recording every action (the outcomes are checked
against the batch runner's: the same trials, bitwise). Then, in one process and on one thread, three
compiled loops do that same work, alternating for ``--repeats`` rounds (medians):

* **learner**: the batch runner itself (``somrl.runner.batch.run_one``): the plant, the inputs, the
  outcome, the learner's step (classify, log, fire) and its trial-end learning;
* **bare**: the episode alone (``begin_random`` and ``advance`` of :mod:`somrl.tasks.episode`), the
  recorded actions replayed: the same trajectories, with no learner;
* **act**: the bare episode plus the learner's step (``act_arrays``) on every step, its action
  discarded for the recorded one and no trial-end learning: the per-step cost of the learner with
  its weights as initialised.

It prints each loop's steps per second, the learner's rate as a fraction of the bare episode's (the
project's target for the fixed versions, 1 and 2: at least 0.8), and the split of the learner's time
per step: the episode, the learner's step (act - bare) and the trial-end learning (learner - act).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np
from numba import njit

from somrl.learner import Agent, run_agent
from somrl.learner.episodes import episode_work, run_one, task_arguments
from somrl.learner.presets import configure
from somrl.learner.system import N_FIRED, N_LOG, PREV_UNIT, STEP, act_arrays, allocate, init_system
from somrl.seeds import generators, run_seeds
from somrl.tasks import get_task
from somrl.tasks.episode import RUNNING, SUCCESS, advance, begin_random
from somrl.views import borrowed, borrowed_record


@njit(cache=True, nogil=True)
def _replay(p, s, rng_start, rng_sense, plant, actions, with_act, success_out, length_out, work):
    # run_task's trial loop with the recorded actions, borrowed as it borrows; with_act: also the learner's step
    p, s, plant = borrowed_record(p), borrowed_record(s), borrowed_record(plant)
    rng_start, rng_sense = borrowed(rng_start), borrowed(rng_sense)
    actions, success_out, length_out = borrowed(actions), borrowed(success_out), borrowed(length_out)
    state, true_inputs, inputs, values, mem = borrowed_record(work)
    tp = plant.params
    lengths, start_lo, start_hi = plant.lengths, plant.start_lo, plant.start_hi
    in_w, out_w, elig, last_t, log, fired, counters, xq = s.in_w, s.out_w, s.elig, s.last_t, s.log, s.fired, \
        s.counters, s.xq
    order, keys, cert = s.order, s.keys, s.cert
    k = 0
    check = 0
    for trial in range(length_out.shape[0]):
        begin_random(tp, lengths, start_lo, start_hi, rng_start, values, state, true_inputs, inputs, mem, rng_sense)
        t = 0
        status = RUNNING
        while status == RUNNING:
            if with_act:
                check += act_arrays(p, in_w, out_w, elig, last_t, log, fired, counters, xq, order, keys, cert,
                                    inputs, True)
            t += 1
            status = advance(tp, lengths, state, true_inputs, inputs, mem, actions[k], t, rng_sense)
            k += 1
        success_out[trial] = status == SUCCESS
        length_out[trial] = t
        if with_act:  # what end_trial resets, so that the next trial's steps fire as in a run
            for j in range(counters[N_FIRED]):
                last_t[fired[j]] = -1
            counters[N_FIRED] = 0
            counters[STEP] = 0
            counters[N_LOG] = 0
            counters[PREV_UNIT] = -1
    return check


def _record(task, cfg, seed: int, run: int, trials: int, success: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    import gymnasium as gym

    from somrl.env import env_id

    agent_seed, env_seed = run_seeds(seed, run)
    env = gym.make(env_id(task), task=task)
    agent = Agent(config=cfg, observation_space=env.observation_space, seed=agent_seed)
    actions: list[int] = []
    act = agent.act

    def recording(obs):
        a = act(obs)
        actions.append(a)
        return a

    agent.act = recording
    out = run_agent(agent, env, trials, seed=env_seed)
    if not (np.array_equal(out.success, success) and np.array_equal(out.lengths, lengths)):
        sys.exit(f"bare_episode: run {run}: the agent on the environment is not the batch runner's run")
    return np.array(actions, dtype=np.int64)


def _row(task, v: int, units: int, runs: int, trials: int, repeats: int, seed: int) -> str:
    """One version's row of the table: record, check, then time the three loops."""
    cfg = configure(task, v, units)
    p = cfg.task_params(task)
    targs = task_arguments(task, p)
    success = np.zeros((runs, trials), dtype=np.bool_)
    lengths = np.zeros((runs, trials), dtype=np.int64)
    for r in range(runs):
        run_one(p, targs, seed, r, trials, success[r], lengths[r])
    actions = [_record(task, cfg, seed, r, trials, success[r], lengths[r]) for r in range(runs)]
    steps = int(lengths.sum())

    def learner():
        for r in range(runs):
            run_one(p, targs, seed, r, trials, np.zeros(trials, np.bool_), np.zeros(trials, np.int64))

    def replay(with_act: bool):
        def go():
            for r in range(runs):
                s = allocate(p)
                rng_agent, rng_start, rng_sense = generators(seed, r)
                init_system(rng_agent, p, targs[0], targs[1], s)
                ok, n = np.zeros(trials, np.bool_), np.zeros(trials, np.int64)
                _replay(p, s, rng_start, rng_sense, targs[2], actions[r], with_act, ok, n, episode_work(targs))
                if not (np.array_equal(n, lengths[r]) and np.array_equal(ok, success[r])):
                    sys.exit(f"bare_episode: version {v} run {r}: the replay is not the run")
        return go

    loops = {"learner": learner, "bare": replay(False), "act": replay(True)}
    for f in loops.values():
        f()  # compile / load, and check the replays
    times = {k: [] for k in loops}
    for _ in range(repeats):
        for k, f in loops.items():
            t0 = time.perf_counter()
            f()
            times[k].append(time.perf_counter() - t0)
    med = {k: statistics.median(x) for k, x in times.items()}
    ns = {k: 1e9 * x / steps for k, x in med.items()}
    return (f"| v{v} | {steps:,} | {steps / med['learner'] / 1e6:.2f} | {steps / med['bare'] / 1e6:.2f} | "
          f"{med['bare'] / med['learner']:.2f} | {ns['bare']:.0f} | {ns['act'] - ns['bare']:.0f} | "
          f"{ns['learner'] - ns['act']:.0f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="small-angles")
    ap.add_argument("--units", type=int, default=6)
    ap.add_argument("--versions", type=int, nargs="+", default=[1, 2, 3, 4, 5, 6])
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--trials", type=int, default=None, help="default: the task's")
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    task = get_task(args.task)
    trials = task.trials if args.trials is None else args.trials
    seed = 0
    print(f"{task.name}, {args.units} units, {args.runs} runs x {trials} trials, seed {seed}; one thread, "
          f"median of {args.repeats} alternating rounds")
    print("| version | steps | learner M steps/s | bare M steps/s | learner / bare | ns per step: episode | "
          "learner's step | trial-end learning |")
    print("|---|---|---|---|---|---|---|---|")
    for v in args.versions:
        print(_row(task, v, args.units, args.runs, trials, args.repeats, seed), flush=True)


if __name__ == "__main__":
    main()
