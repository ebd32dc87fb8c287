"""The rule behind a user's environment's defaults (somrl.learner.env_defaults.RULE), and each of its choices
against its alternatives, on Gymnasium's classic control tasks.

    python benchmarks/env_rule.py check              # the compiled plants below step as Gymnasium's, bit for bit
    python benchmarks/env_rule.py ablate             # the rule, and one choice changed at a time (10 runs, seeds 200, 300)
    python benchmarks/env_rule.py ablate --seeds 100 --runs 12 --envs Acrobot-v1
    python benchmarks/env_rule.py unseen             # environments the search did not use, through Gymnasium itself

The search that found the rule ran thousands of settings; through Gymnasium a run of Acrobot-v1 takes about a
minute, so it stepped Gymnasium's own equations compiled (CartPole-v1, Acrobot-v1 and MountainCar-v0, written
below from gymnasium/envs/classic_control and checked against Gymnasium step for step by ``check``) with the
learner's compiled kernels (somrl.learner.system.act / end_trial, the ones the Agent calls). Everything else is
the library's: the probe, the success reading and the rule come from ``setup_env`` on the real environment;
only the learning runs are compiled. Seeds: the search used seed 100; the coop share was compared on 200 and
300; docs/environments.md's tables and benchmarks/classic_control.py use others.

A run here is one of ``somrl train --env`` (``trials`` episodes); its scores: CartPole-v1, the episodes until
the last 100 training episodes average 475 (Gymnasium's "solved"), within 500; Acrobot-v1 and MountainCar-v0,
the mean return of the last 100 of 2,000 episodes against -100 and -110.
"""

from __future__ import annotations

import argparse
import math
import time
from multiprocessing import Pool

import numpy as np
from numba import njit

from somrl.learner.system import act, allocate, end_trial, init_system, system_bounds
from somrl.seeds import run_seeds

CP, AC, MC = 0, 1, 2
CODES = {"CartPole-v1": CP, "Acrobot-v1": AC, "MountainCar-v0": MC}
ARGS = {"CartPole-v1": {"bounds": "_,-3:3,_,-3.5:3.5", "action_map": None, "trials": 500, "target": 475.0},
        "Acrobot-v1": {"bounds": None, "action_map": "0,2", "trials": 2000, "target": -100.0},
        "MountainCar-v0": {"bounds": None, "action_map": "0,2", "trials": 2000, "target": -110.0}}


# ---------------------------------------------------------------- Gymnasium's equations, compiled
@njit(cache=True)
def _reset(env, st):
    if env == CP:
        for i in range(4):
            st[i] = np.float32(np.random.uniform(-0.05, 0.05))
    elif env == AC:
        for i in range(4):
            st[i] = np.float32(np.random.uniform(-0.1, 0.1))
    else:
        st[0] = np.float32(np.random.uniform(-0.6, -0.4))
        st[1] = 0.0


@njit(cache=True)
def _obs(env, st, x):
    """The observation as Gymnasium returns it (float32)."""
    if env == CP:
        for i in range(4):
            x[i] = np.float32(st[i])
    elif env == AC:
        x[0] = np.float32(math.cos(st[0]))
        x[1] = np.float32(math.sin(st[0]))
        x[2] = np.float32(math.cos(st[1]))
        x[3] = np.float32(math.sin(st[1]))
        x[4] = np.float32(st[2])
        x[5] = np.float32(st[3])
    else:
        x[0] = np.float32(st[0])
        x[1] = np.float32(st[1])


@njit(cache=True)
def _dsdt(y, a, out):
    """Acrobot-v1's derivatives (the "book" dynamics, Gymnasium's default)."""
    m1, m2, l1, lc1, lc2, i1, i2, g = 1.0, 1.0, 1.0, 0.5, 0.5, 1.0, 1.0, 9.8
    theta1, theta2, dtheta1, dtheta2 = y[0], y[1], y[2], y[3]
    d1 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * math.cos(theta2)) + i1 + i2
    d2 = m2 * (lc2**2 + l1 * lc2 * math.cos(theta2)) + i2
    phi2 = m2 * lc2 * g * math.cos(theta1 + theta2 - math.pi / 2.0)
    phi1 = (-m2 * l1 * lc2 * dtheta2**2 * math.sin(theta2) - 2 * m2 * l1 * lc2 * dtheta2 * dtheta1 * math.sin(theta2)
            + (m1 * lc1 + m2 * l1) * g * math.cos(theta1 - math.pi / 2) + phi2)
    ddtheta2 = ((a + d2 / d1 * phi1 - m2 * l1 * lc2 * dtheta1**2 * math.sin(theta2) - phi2)
                / (m2 * lc2**2 + i2 - d2**2 / d1))
    out[0] = dtheta1
    out[1] = dtheta2
    out[2] = -(d2 * ddtheta2 + phi1) / d1
    out[3] = ddtheta2


@njit(cache=True)
def _wrap(x, lo, hi):
    diff = hi - lo
    while x > hi:
        x = x - diff
    while x < lo:
        x = x + diff
    return x


@njit(cache=True)
def _step(env, st, a, k1, k2, k3, k4, y):
    """One step of the learner's action ``a`` (0 or 1: CartPole's push left or right, the others' actions 0
    and 2); ``(reward, terminated)``."""
    if env == CP:
        x, x_dot, theta, theta_dot = st[0], st[1], st[2], st[3]
        force = 10.0 if a == 1 else -10.0
        c, s = math.cos(theta), math.sin(theta)
        temp = (force + 0.05 * theta_dot**2 * s) / 1.1
        thetaacc = (9.8 * s - c * temp) / (0.5 * (4.0 / 3.0 - 0.1 * c**2 / 1.1))
        xacc = temp - 0.05 * thetaacc * c / 1.1
        st[0] = x + 0.02 * x_dot
        st[1] = x_dot + 0.02 * xacc
        st[2] = theta + 0.02 * theta_dot
        st[3] = theta_dot + 0.02 * thetaacc
        limit = 12 * 2 * math.pi / 360
        return 1.0, st[0] < -2.4 or st[0] > 2.4 or st[2] < -limit or st[2] > limit
    if env == AC:
        torque = 1.0 if a == 1 else -1.0
        dt = 0.2
        _dsdt(st, torque, k1)
        for i in range(4):
            y[i] = st[i] + dt / 2.0 * k1[i]
        _dsdt(y, torque, k2)
        for i in range(4):
            y[i] = st[i] + dt / 2.0 * k2[i]
        _dsdt(y, torque, k3)
        for i in range(4):
            y[i] = st[i] + dt * k3[i]
        _dsdt(y, torque, k4)
        for i in range(4):
            st[i] = st[i] + dt / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i])
        st[0] = _wrap(st[0], -math.pi, math.pi)
        st[1] = _wrap(st[1], -math.pi, math.pi)
        st[2] = min(max(st[2], -4 * math.pi), 4 * math.pi)
        st[3] = min(max(st[3], -9 * math.pi), 9 * math.pi)
        term = -math.cos(st[0]) - math.cos(st[1] + st[0]) > 1.0
        return (0.0 if term else -1.0), term
    pos, vel = st[0], st[1]
    vel = min(max(vel + (2 * a - 1) * 0.001 + math.cos(3 * pos) * (-0.0025), -0.07), 0.07)
    pos = min(max(pos + vel, -1.2), 0.6)
    if pos == -1.2 and vel < 0:
        vel = 0.0
    st[0] = pos
    st[1] = vel
    return -1.0, pos >= 0.5 and vel >= 0


@njit(cache=True)
def _run(p, s, env, d, limit, trials, seed, on, threshold, returns, lengths):
    """``trials`` episodes of the learner on the compiled plant; ``on``: 0 truncation, 1 termination,
    2 threshold (the success reading)."""
    np.random.seed(seed)
    st = np.zeros(4)
    x = np.zeros(d)
    k1, k2, k3, k4, y = np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4)
    for k in range(trials):
        _reset(env, st)
        _obs(env, st, x)
        t, ret, term = 0, 0.0, False
        while True:
            r, term = _step(env, st, act(p, s, x, True), k1, k2, k3, k4, y)
            _obs(env, st, x)
            t += 1
            ret += r
            if term or t >= limit:
                break
        ok = (not term) if on == 0 else (term if on == 1 else ret >= threshold)
        end_trial(p, s, ok, ret)
        returns[k] = ret
        lengths[k] = t


def run(env_id: str, config, bounds: np.ndarray, success, trials: int, seed: int, i: int, limit: int):
    """Run ``i`` of a batch seeded with ``seed``: the learner seeded as run_env seeds it, the plant's starts from
    a seed of the same run (statistically Gymnasium's, not its stream)."""
    agent_seed, env_seed = run_seeds(seed, i)
    p = config.kernel_params(bounds.shape[0])
    s = allocate(p)
    lo, hi = system_bounds(p, bounds[:, 0], bounds[:, 1])
    init_system(np.random.default_rng(agent_seed), p, lo, hi, s)
    returns, lengths = np.zeros(trials), np.zeros(trials, dtype=np.int64)
    on = {"truncation": 0, "termination": 1, "threshold": 2}[success.success_on]
    threshold = success.threshold if success.threshold is not None else 0.0
    start = int(np.random.SeedSequence(env_seed).generate_state(1)[0] % (2**31))
    _run(p, s, CODES[env_id], bounds.shape[0], limit, trials, start, on, threshold, returns, lengths)
    return returns, lengths


# ---------------------------------------------------------------- check
def check(steps: int = 300) -> None:
    """The compiled plants against Gymnasium's under the same random actions: observations, rewards and ends."""
    import gymnasium as gym

    for env_id, actions in (("CartPole-v1", (0, 1)), ("Acrobot-v1", (0, 2)), ("MountainCar-v0", (0, 2))):
        env = gym.make(env_id)
        rng = np.random.default_rng(0)
        worst, n = 0.0, 0
        for episode in range(5):
            obs, _ = env.reset(seed=episode)
            st = np.zeros(4)
            st[:len(env.unwrapped.state)] = np.asarray(env.unwrapped.state, dtype=np.float64)
            x, bufs = np.zeros(len(obs)), [np.zeros(4) for _ in range(5)]
            for _ in range(steps):
                a = int(rng.integers(2))
                obs, r, term, _, _ = env.step(actions[a])
                rr, tt = _step(CODES[env_id], st, a, *bufs)
                _obs(CODES[env_id], st, x)
                worst = max(worst, float(np.abs(x - obs).max()))
                n += 1
                if rr != r or tt != term:
                    raise SystemExit(f"{env_id}: another reward or end at step {n}")
                if term:
                    break
        print(f"{env_id}: {n} steps, largest difference of an observation {worst:g}")
        if worst != 0.0:
            raise SystemExit(f"{env_id}: the compiled plant differs from Gymnasium's")


# ---------------------------------------------------------------- ablate
VARIANTS = {
    "the rule": {},
    "L: 0.03 of an episode": {"rule": {"half_life_share": 0.03}},
    "L: 0.3 of an episode": {"rule": {"half_life_share": 0.3}},
    "cooperation: the first trial only": {"rule": {"coop_share": 0.0}},
    "cooperation: 20 % of the run": {"rule": {"coop_share": 0.2}},
    "units: output network within 729": {"rule": {"units_cap": 729}},
    "bounds: the observation space's": {"bounds": "space"},
    "bounds: the probe's 5-95 % range, not centred": {"bounds": "probe"},
    "success: the ends, not the threshold": {"success": "ends"},
    "critic: relative (K = 1)": {"fields": {"critic": "relative", "critic_trials": 1}},
}


def _job(job):
    env_id, config, bounds, success, trials, seed, i, limit = job
    return run(env_id, config, bounds, success, trials, seed, i, limit)


def setup_variant(env_id: str, seed: int, trials: int, variant: dict):
    """The library's setup of ``env_id`` for a batch seeded with ``seed``, with one of the rule's choices changed."""
    import somrl.learner.env_defaults as ed
    from somrl.env.reading import read_success
    from somrl.runner.envs import env_spec, setup_env

    a = ARGS[env_id]
    spec = env_spec(env_id, a["bounds"], a["action_map"])
    saved = dict(ed.RULE)
    try:
        ed.RULE.update(variant.get("rule", {}))
        setup = setup_env(spec, trials, seed, overrides=variant.get("fields"))
    finally:
        ed.RULE.clear()
        ed.RULE.update(saved)
    bounds, success = setup.bounds, setup.success
    if variant.get("bounds") == "space":
        bounds = spec.bounds.copy()
    elif variant.get("bounds") == "probe":
        lo, hi = setup.probe.central(ed.RULE["quantile"])
        bounds = np.stack([np.maximum(lo, spec.bounds[:, 0]), np.minimum(hi, spec.bounds[:, 1])], axis=1)
    if variant.get("success") == "ends":
        success = read_success(setup.probe)
    return spec, setup.config, bounds, success


def ablate(envs, seeds, runs: int, pool) -> None:
    for env_id in envs:
        a = ARGS[env_id]
        rows = [f"**{env_id}** ({runs} runs of {a['trials']} episodes on each of seeds {', '.join(map(str, seeds))})", "",
                "| setting | runs that reach it | median | s |", "|---|---|---|---|"]
        for name, variant in VARIANTS.items():
            start = time.perf_counter()
            scores = []
            for seed in seeds:
                spec, config, bounds, success = setup_variant(env_id, seed, a["trials"], variant)
                out = pool.map(_job, [(env_id, config, bounds, success, a["trials"], seed, i, spec.max_episode_steps)
                                      for i in range(runs)])
                for returns, _ in out:
                    scores.append(_solved_within(returns, a["target"]) if env_id == "CartPole-v1"
                                  else float(returns[-100:].mean()))
            scores = np.array(scores)
            if env_id == "CartPole-v1":
                ok = np.isfinite(scores)
                med = np.median(np.where(ok, scores, np.inf))
                text = f"{med:.0f} episodes" if np.isfinite(med) else "not within 500"
            else:
                ok = scores >= a["target"]
                text = f"{np.median(scores):.1f}"
            rows.append(f"| {name} | {int(ok.sum())} of {len(scores)} | {text} | {time.perf_counter() - start:.0f} |")
            print(rows[-1], flush=True)
        print("\n".join(rows) + "\n", flush=True)


def _solved_within(returns: np.ndarray, target: float, window: int = 100) -> float:
    means = np.convolve(returns, np.ones(window) / window, mode="valid")
    hit = np.flatnonzero(means >= target)
    return float(hit[0] + window) if hit.size else float("inf")


UNSEEN = {"CartPole-v0": {"bounds": "_,-3:3,_,-3.5:3.5"}, "MountainCarContinuous-v0": {}, "Pendulum-v1": {},
          "Acrobot-v1 (a time limit of 1,000)": {"id": "Acrobot-v1", "action_map": "0,2", "max_episode_steps": 1000}}
"""Environments the search did not use, each as a user would bring it (only what its spaces need given)."""


def unseen(runs: int, seed: int, trials: int) -> None:
    """The rule through the library's own path (somrl.runner.run_env, Gymnasium's environments) on :data:`UNSEEN`."""
    import gymnasium as gym

    from somrl.runner.envs import run_env

    rows = [f"{runs} runs of {trials} episodes, seed {seed}, somrl's defaults", "",
            ("| environment | reading | learner | last 100 episodes, mean return (runs' range) | success % | "
             "runs whose 100-episode mean reached the threshold | s per run |"), "|---|---|---|---|---|---|---|"]
    for name, a in UNSEEN.items():
        a = dict(a)
        env_id = a.pop("id", name)
        start = time.perf_counter()
        r = run_env(env_id, runs=runs, trials=trials, seed=seed, **a)
        secs = (time.perf_counter() - start) / runs
        last = r.returns[:, -100:].mean(axis=1)
        limit = a.get("max_episode_steps")
        threshold = gym.spec(env_id).reward_threshold if limit is None else None
        reached = "no threshold" if threshold is None else \
            f"{sum(np.isfinite(_solved_within(x, threshold)) for x in r.returns)} of {runs} ({threshold:g})"
        reading = r.setup.success
        rows.append(f"| {name} | {reading.kind}, {reading.success_on} | {r.config.describe()} | {last.mean():.1f} "
                    f"({last.min():.1f} to {last.max():.1f}) | {100 * r.success[:, -100:].mean():.0f} | {reached} | "
                    f"{secs:.0f} |")
        print(rows[-1], flush=True)
    print("\n".join(rows))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["check", "ablate", "unseen"])
    ap.add_argument("--envs", default=",".join(ARGS))
    ap.add_argument("--seeds", default="200,300")
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=7, help="unseen: the batch's seed")
    ap.add_argument("--trials", type=int, default=500, help="unseen: episodes per run")
    args = ap.parse_args()
    if args.what == "check":
        check()
        return
    if args.what == "unseen":
        unseen(args.runs, args.seed, args.trials)
        return
    envs = [e.strip() for e in args.envs.split(",") if e.strip()]
    seeds = [int(s) for s in args.seeds.split(",")]
    with Pool(args.jobs) as pool:
        ablate(envs, seeds, args.runs, pool)


if __name__ == "__main__":
    main()
