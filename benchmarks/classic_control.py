"""Gymnasium's classic control tasks at somrl's defaults and with tuned sets, against SB3's PPO and DQN.

    python benchmarks/classic_control.py run                       # every environment and method, 5 runs
    python benchmarks/classic_control.py run --envs CartPole-v1 --methods somrl,ppo --runs 10
    python benchmarks/classic_control.py report                    # the tables and the figure, from --out

Each environment is what a user brings (``gymnasium.make``), on the same seeds and the same budget of
environment steps for every method, in the same run:

* ``CartPole-v1`` (``--bounds=_,-3:3,_,-3.5:3.5``: its velocities are unbounded), 100,000 steps;
* ``Acrobot-v1`` (actions 0 and 2: full torque either way), 500,000 steps;
* ``MountainCar-v0`` (actions 0 and 2: a push either way), 300,000 steps.

Methods:

* ``somrl``: the defaults the environment gives (``somrl.learner.env_defaults.setup_env``, the rule; a run
  of the CLI's default 500 episodes, so the trial-valued fields are those of ``somrl train --env``), its
  probe's steps counted in its budget; nothing set by hand but ``--bounds`` and ``--action-map``;
* ``somrl:tuned``: the tuned set ``somrl tune --env`` wrote (``--tuned FOLDER``, one ``ENV.json`` each);
* ``ppo``, ``dqn``: stable-baselines3's defaults;
* ``ppo:zoo``, ``dqn:zoo``: rl-baselines3-zoo's published hyperparameters for each environment
  (:data:`ZOO`: ``hyperparams/ppo.yml`` and ``hyperparams/dqn.yml`` of DLR-RM/rl-baselines3-zoo at commit
  22e3ff2), their ``normalize: true`` as ``VecNormalize``; every run lasts the budget, so a zoo schedule
  given as a share of its run (``exploration_fraction``, ``lin_`` rates) is stretched over the budget.

Run ``i`` is an independent user: seed ``seed + i`` (its probe, its learner's weights and its environment
for somrl, :func:`somrl.seeds.run_seeds`; the model's and the environments' seeds for SB3). Torch runs on
one thread; ``--jobs`` runs go at once.

Two criteria:

* **steps to the threshold**: every ``eval_every`` steps a frozen copy of the policy plays 100 fresh
  episodes (the same 100 start seeds for every method and every evaluation; SB3's deterministic actions;
  somrl's policy as its last finished episode left it, evaluated at the first episode end after the
  checkpoint, whose step count is the one reported); the first evaluation whose mean return reaches the
  environment's ``spec.reward_threshold`` (475, -100, -110) gives the steps;
* **the final 100-episode mean**: the frozen policy's mean over 100 fresh episodes at the end of the
  budget, and the mean return of the last 100 training episodes.

The results of each (environment, method, run) go to ``--out`` as JSON, so an interrupted benchmark resumes
with what it has not finished; ``report`` prints the tables (docs/environments.md holds them, as measured) and draws
the learning curves (``--figure``, docs/classic-control/learning-curves.png).
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ENVS = {
    "CartPole-v1": {"bounds": "_,-3:3,_,-3.5:3.5", "action_map": None, "budget": 100_000, "eval_every": 5_000},
    "Acrobot-v1": {"bounds": None, "action_map": "0,2", "budget": 500_000, "eval_every": 10_000},
    "MountainCar-v0": {"bounds": None, "action_map": "0,2", "budget": 300_000, "eval_every": 10_000},
}
METHODS = ("somrl", "somrl:tuned", "ppo", "ppo:zoo", "dqn", "dqn:zoo")
EVAL_EPISODES = 100
EVAL_SEED = 424_242
"""The first of the 100 evaluation episodes' reset seeds (the same for every method and evaluation)."""
SOMRL_TRIALS = 500
"""The run length the somrl defaults are made for: ``somrl train --env``'s default episodes."""

ZOO = {
    ("ppo", "CartPole-v1"): {"n_envs": 8, "n_steps": 32, "batch_size": 256, "gae_lambda": 0.8, "gamma": 0.98,
                             "n_epochs": 20, "ent_coef": 0.0, "learning_rate": ("lin", 1e-3), "clip_range": ("lin", 0.2)},
    ("ppo", "Acrobot-v1"): {"normalize": True, "n_envs": 16, "n_steps": 256, "gae_lambda": 0.94, "gamma": 0.99,
                            "n_epochs": 4, "ent_coef": 0.0},
    ("ppo", "MountainCar-v0"): {"normalize": True, "n_envs": 16, "n_steps": 16, "gae_lambda": 0.98, "gamma": 0.99,
                                "n_epochs": 4, "ent_coef": 0.0},
    ("dqn", "CartPole-v1"): {"learning_rate": 2.3e-3, "batch_size": 64, "buffer_size": 100_000, "learning_starts": 1000,
                             "gamma": 0.99, "target_update_interval": 10, "train_freq": 256, "gradient_steps": 128,
                             "exploration_fraction": 0.16, "exploration_final_eps": 0.04, "net_arch": [256, 256]},
    ("dqn", "Acrobot-v1"): {"learning_rate": 6.3e-4, "batch_size": 128, "buffer_size": 50_000, "learning_starts": 0,
                            "gamma": 0.99, "target_update_interval": 250, "train_freq": 4, "gradient_steps": -1,
                            "exploration_fraction": 0.12, "exploration_final_eps": 0.1, "net_arch": [256, 256]},
    ("dqn", "MountainCar-v0"): {"learning_rate": 4e-3, "batch_size": 128, "buffer_size": 10_000, "learning_starts": 1000,
                                "gamma": 0.98, "target_update_interval": 600, "train_freq": 16, "gradient_steps": 8,
                                "exploration_fraction": 0.2, "exploration_final_eps": 0.07, "net_arch": [256, 256]},
}
"""rl-baselines3-zoo's hyperparameters (hyperparams/ppo.yml, hyperparams/dqn.yml at 22e3ff2); ("lin", x) is
the zoo's ``lin_x``, a rate falling linearly from x to 0 over the run; ``net_arch`` its ``policy_kwargs``."""


# ---------------------------------------------------------------- evaluation of a frozen policy
def evaluate(env_id: str, act_batch, episodes: int = EVAL_EPISODES) -> float:
    """The mean return of ``episodes`` fresh episodes (reset seeds ``EVAL_SEED + k``) played in lockstep,
    ``act_batch(obs[n, d]) -> actions`` choosing every running episode's action at once."""
    import gymnasium as gym

    envs = [gym.make(env_id) for _ in range(episodes)]
    obs = np.stack([e.reset(seed=EVAL_SEED + k)[0] for k, e in enumerate(envs)])
    returns = np.zeros(episodes)
    running = np.ones(episodes, dtype=bool)
    while running.any():
        idx = np.flatnonzero(running)
        actions = act_batch(obs[idx])
        for j, k in enumerate(idx):
            o, r, term, trunc, _ = envs[k].step(actions[j])
            obs[k] = o
            returns[k] += float(r)
            if term or trunc:
                running[k] = False
    for e in envs:
        e.close()
    return float(returns.mean())


# ---------------------------------------------------------------- somrl
def somrl_run(env_id: str, method: str, seed: int, tuned: str | None) -> dict:
    import gymnasium as gym

    from somrl.learner import Agent, run_agent
    from somrl.runner.envs import env_spec, setup_env
    from somrl.seeds import run_seeds

    cfg = ENVS[env_id]
    spec = env_spec(env_id, cfg["bounds"], cfg["action_map"])
    config = None
    if method == "somrl:tuned":
        config = str(Path(tuned) / f"{env_id}.json")
    start = time.perf_counter()
    setup = setup_env(spec, SOMRL_TRIALS, seed, config)
    probe_steps = setup.probe.steps if setup.probe is not None else 0
    agent_seed, env_seed = run_seeds(seed, 0)
    agent = Agent(config=setup.config, bounds=setup.bounds, seed=agent_seed)
    actions = np.array(spec.actions)
    budget, every = cfg["budget"], cfg["eval_every"]
    state = {"steps": probe_steps, "next": every, "evals": [], "lengths": [], "returns": []}

    def act_batch(obs):
        return actions[agent.actions(obs)]

    def on_trial(k, ok, ret, t):
        state["steps"] += t
        state["lengths"].append(t)
        state["returns"].append(ret)
        while state["steps"] >= state["next"]:  # the policy as this episode left it
            state["evals"].append((state["steps"], evaluate(env_id, act_batch)))
            state["next"] += every
        return state["steps"] >= budget

    env = gym.make(env_id)
    run_agent(agent, env, 10**9, seed=env_seed, action_map=spec.actions, success_on=setup.success_on,
              threshold=setup.success.threshold, on_trial=on_trial)
    env.close()
    seconds = time.perf_counter() - start
    return {"evals": state["evals"], "final_eval": evaluate(env_id, act_batch), "lengths": state["lengths"],
            "returns": state["returns"], "probe_steps": probe_steps, "seconds": seconds,
            "config": setup.config.to_dict(), "description": setup.config.describe()}


# ---------------------------------------------------------------- stable-baselines3
def sb3_run(env_id: str, method: str, seed: int) -> dict:
    import torch
    from stable_baselines3 import DQN, PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    from somrl.seeds import run_seeds

    torch.set_num_threads(1)
    algo, _, setting = method.partition(":")
    hp = dict(ZOO[(algo, env_id)]) if setting == "zoo" else {}
    n_envs = hp.pop("n_envs", 1)
    normalize = hp.pop("normalize", False)
    if "net_arch" in hp:
        hp["policy_kwargs"] = {"net_arch": hp.pop("net_arch")}
    hp = {k: ((lambda f, x=v[1]: f * x) if isinstance(v, tuple) else v) for k, v in hp.items()}
    cfg = ENVS[env_id]
    agent_seed, env_seed = run_seeds(seed, 0)
    env = make_vec_env(env_id, n_envs=n_envs, seed=env_seed)
    if normalize:
        env = VecNormalize(env)
    cls = PPO if algo == "ppo" else DQN
    model = cls("MlpPolicy", env, seed=agent_seed, device="cpu", verbose=0, **hp)
    lengths, returns, evals = [], [], []
    every = cfg["eval_every"]

    def act_batch(obs):
        x = env.normalize_obs(obs) if normalize else obs
        return model.predict(x, deterministic=True)[0]

    class Hooks(BaseCallback):
        def __init__(self):
            super().__init__()
            self.next = every

        def _on_step(self) -> bool:
            for done, info in zip(self.locals["dones"], self.locals["infos"]):
                if done and "episode" in info:  # the Monitor wrapper's record of a finished episode
                    lengths.append(int(info["episode"]["l"]))
                    returns.append(float(info["episode"]["r"]))
            while self.model.num_timesteps >= self.next:
                evals.append((int(self.model.num_timesteps), evaluate(env_id, act_batch)))
                self.next += every
            return True

    start = time.perf_counter()
    model.learn(total_timesteps=cfg["budget"], callback=Hooks())
    seconds = time.perf_counter() - start
    return {"evals": evals, "final_eval": evaluate(env_id, act_batch), "lengths": lengths, "returns": returns,
            "seconds": seconds, "hyperparameters": {k: v for k, v in ZOO.get((algo, env_id), {}).items()}
            if setting == "zoo" else "stable-baselines3's defaults"}


def one(job) -> tuple[str, dict]:
    env_id, method, seed, tuned, path = job
    data = somrl_run(env_id, method, seed, tuned) if method.startswith("somrl") else sb3_run(env_id, method, seed)
    data |= {"env": env_id, "method": method, "seed": seed, "budget": ENVS[env_id]["budget"]}
    from somrl.files import write_atomic

    write_atomic(path, json.dumps(data).encode())
    return path, data


# ---------------------------------------------------------------- the report
def steps_to_threshold(evals, threshold: float) -> float:
    for steps, value in evals:
        if value >= threshold:
            return float(steps)
    return float("inf")


def load(out: Path) -> dict:
    runs: dict = {}
    for p in sorted(out.glob("*.json")):
        d = json.loads(p.read_text())
        runs.setdefault(d["env"], {}).setdefault(d["method"], []).append(d)
    return runs


def table(env_id: str, by_method: dict, seeds: set | None = None) -> str:
    import gymnasium as gym

    from somrl.stats import bootstrap_ci

    threshold = gym.spec(env_id).reward_threshold
    budget = ENVS[env_id]["budget"]
    rows = [(f"| method | runs | frozen policy reached {threshold:g} | env steps to it, median [runs' range] | final "
             f"frozen mean [95 % CI] | last 100 training episodes: mean; runs at {threshold:g} | s per run |"),
            "|---|---|---|---|---|---|---|"]
    for method in METHODS:
        runs = [r for r in by_method.get(method, []) if seeds is None or r["seed"] in seeds]
        if not runs:
            continue
        steps = np.array([steps_to_threshold(r["evals"], threshold) for r in runs])
        reached = np.isfinite(steps)
        final = np.array([r["final_eval"] for r in runs])
        last = np.array([np.mean(r["returns"][-100:]) for r in runs])
        lo, hi = bootstrap_ci(final)
        if reached.any():
            med = np.median(np.where(reached, steps, np.inf))
            med_text = "not within budget" if not np.isfinite(med) else f"{med:,.0f}"
            span = f" [{steps[reached].min():,.0f}, {steps[reached].max():,.0f}]"
        else:
            med_text, span = "not within budget", ""
        rows.append(f"| {method} | {len(runs)} | {int(reached.sum())} of {len(runs)} | {med_text}{span} | "
                    f"{final.mean():.1f} [{lo:.1f}, {hi:.1f}] | {last.mean():.1f}; {int((last >= threshold).sum())} of "
                    f"{len(runs)} | "
                    f"{np.mean([r['seconds'] for r in runs]):.0f} |")
    return (f"**{env_id}** (budget {budget:,} steps; threshold {threshold:g}; a run that never reaches it counts as "
            f"not within budget in the median)\n\n" + "\n".join(rows))


def figure(runs: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import gymnasium as gym
    import matplotlib.pyplot as plt

    runs = {e: runs[e] for e in ENVS if e in runs}  # the environments in the benchmark's order
    if not runs:
        raise SystemExit("no runs to draw")
    colours = dict(zip(METHODS, plt.get_cmap("tab10").colors))  # one colour per method in every panel
    fig, axes = plt.subplots(1, len(runs), figsize=(5.2 * len(runs), 4.4), squeeze=False)
    for ax, (env_id, by_method) in zip(axes[0], runs.items()):
        every, budget = ENVS[env_id]["eval_every"], ENVS[env_id]["budget"]
        grid = np.arange(every, budget + 1, every)
        for method in METHODS:
            rs = by_method.get(method)
            if not rs:
                continue
            curves = []
            for r in rs:  # each run's last evaluation at or before each checkpoint
                e = np.array(r["evals"], dtype=float).reshape(-1, 2)
                idx = np.searchsorted(e[:, 0], grid, side="right") - 1
                curves.append(np.where(idx >= 0, e[np.clip(idx, 0, None), 1], np.nan))
            c = np.array(curves)
            seen = ~np.all(np.isnan(c), axis=0)  # checkpoints before a run's first evaluation are not drawn
            c, x = c[:, seen], grid[seen]
            med = np.nanmedian(c, axis=0)
            ax.plot(x, med, label=method, color=colours[method])
            ax.fill_between(x, np.nanpercentile(c, 25, axis=0), np.nanpercentile(c, 75, axis=0), alpha=0.12,
                            color=colours[method])
        ax.axhline(gym.spec(env_id).reward_threshold, color="k", lw=0.8, ls="--")
        ax.set_title(env_id)
        ax.set_xlabel("environment steps")
        ax.set_ylabel("frozen policy: mean return of 100 episodes")
        ax.set_ylim(bottom=max(ax.get_ylim()[0], -510))
    handles = {m: plt.Line2D([], [], color=colours[m]) for m in METHODS
               if any(m in by_method for by_method in runs.values())}
    fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=len(handles), fontsize=9,
               frameon=False)
    fig.suptitle("median over runs (band: quartiles); dashed: the environment's reward_threshold", fontsize=9)
    fig.tight_layout(rect=(0, 0.07, 1, 0.96))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["run", "report"])
    ap.add_argument("--envs", default=",".join(ENVS))
    ap.add_argument("--methods", default=",".join(METHODS))
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--tuned", default="docs/classic-control/tuned")
    ap.add_argument("--out", default="results/classic-control")
    ap.add_argument("--figure", default="docs/classic-control/learning-curves.png")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    envs = [e.strip() for e in args.envs.split(",") if e.strip()]
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    if args.what == "run":
        jobs = []
        for env_id in envs:
            for method in methods:
                for i in range(args.runs):
                    path = out / f"{env_id}-{method.replace(':', '_')}-s{args.seed + i}.json"
                    if not path.exists():
                        jobs.append((env_id, method, args.seed + i, args.tuned, str(path)))
        print(f"{len(jobs)} runs to do", flush=True)
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            for path, data in pool.map(one, jobs):
                print(f"{Path(path).name}: {data['seconds']:.0f} s, final {data['final_eval']:.1f}", flush=True)
    runs = {e: m for e, m in load(out).items() if e in envs}
    for env_id, by_method in runs.items():
        print(table(env_id, by_method) + "\n")
    if args.what == "report":
        figure(runs, Path(args.figure))
        print(f"figure: {args.figure}")


if __name__ == "__main__":
    main()
