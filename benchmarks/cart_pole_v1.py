"""Gymnasium's CartPole-v1: Hougen's versions, the compiled peers and SB3's PPO and DQN, to Gymnasium's "solved".

    python benchmarks/cart_pole_v1.py                    # every method, 10 runs (seeds), 500 episodes
    python benchmarks/cart_pole_v1.py --methods v2,v2:relative-critic,boxes:tuned --runs 20
    python benchmarks/cart_pole_v1.py --methods ppo,dqn  # stable-baselines3 (the [baselines] extra)

Solved is Gymnasium's criterion for CartPole-v1 (somrl.report.comparison.episodes_to_solve): the first
episode N whose last 100 episodes last 475 steps on average; a run reports N and the environment
steps up to the end of episode N. Summaries are the IQM over runs with a 95 % stratified bootstrap
interval (somrl.stats), and the median; a run that never solves counts as not within budget.

* Hougen's versions and the compiled peers run the compiled task ``cartpole-v1`` (Gymnasium's plant to
  the bit, somrl.tasks.cart_pole_v1) through somrl.runner.compare's entries (as published, tuned by the
  shared budget, with the other critic), 500 episodes per run, told only each episode's end;
* PPO and DQN train on ``gymnasium.make("CartPole-v1")`` itself, with its +1-a-step reward, and with
  rl-baselines3-zoo's hyperparameters for CartPole-v1 (PPO: 8 environments, n_steps 32, batch 256,
  gae_lambda 0.8, gamma 0.98, 20 epochs, learning rate and clip range linear from 1e-3 and 0.2, 1e5
  steps; DQN: learning rate 2.5e-4, batch 512, buffer 1e5, learning_starts 0, gamma 0.99, target update
  every 5000 steps, train_freq 16, 4 gradient steps, exploration 0.06 of the run to 0.11, 2e5 steps):
  their training episodes, in the order they end, are their episodes here, and their environment steps
  are SB3's ``num_timesteps`` when an episode ends (all environments' steps). Run i seeds the model and
  the environments with somrl.seeds.run_seeds(seed, i), as the deep peers do; torch on one thread.

Every method's runs go to ``--out`` (one JSON per method: the episodes' lengths and steps, the wall
seconds), so an interrupted benchmark resumes with the methods it has not finished.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

ZOO = {
    "ppo": {"n_envs": 8, "n_timesteps": 100_000,
            "hyperparameters": {"n_steps": 32, "batch_size": 256, "gae_lambda": 0.8, "gamma": 0.98, "n_epochs": 20,
                                "ent_coef": 0.0, "learning_rate": ("lin", 1e-3), "clip_range": ("lin", 0.2)}},
    "dqn": {"n_envs": 1, "n_timesteps": 200_000,
            "hyperparameters": {"learning_rate": 2.5e-4, "batch_size": 512, "buffer_size": 100_000,
                                "learning_starts": 0, "gamma": 0.99, "target_update_interval": 5000,
                                "train_freq": 16, "gradient_steps": 4, "exploration_fraction": 0.06,
                                "exploration_final_eps": 0.11}},
}
"""rl-baselines3-zoo's hyperparameters for CartPole-v1 (hyperparams/ppo.yml, dqn.yml); ("lin", x) is the
zoo's ``lin_x``, a rate falling linearly from x to 0 over the run."""

DEFAULT_METHODS = ("v1", "v2", "v3", "v4", "v5", "v6", "v2:relative-critic", "v6:relative-critic", "v2:tuned", "v6:tuned",
                   "boxes", "boxes:tuned", "ase-ace", "ase-ace:tuned", "sarsa", "sarsa:tuned", "ppo", "dqn")


def sb3_run(method: str, agent_seed: int, env_seed: int) -> dict:
    """One zoo run on Gymnasium's CartPole-v1: each training episode's length and the steps at its end."""
    import torch
    from stable_baselines3 import DQN, PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env

    spec = ZOO[method]
    hp = {k: ((lambda f, x=v[1]: f * x) if isinstance(v, tuple) else v) for k, v in spec["hyperparameters"].items()}
    torch.set_num_threads(1)
    env = make_vec_env("CartPole-v1", n_envs=spec["n_envs"], seed=env_seed)
    cls = PPO if method == "ppo" else DQN
    model = cls("MlpPolicy", env, seed=agent_seed, device="cpu", verbose=0, **hp)
    lengths, steps = [], []

    class Episodes(BaseCallback):
        def _on_step(self) -> bool:
            for done, info in zip(self.locals["dones"], self.locals["infos"]):
                if done and "episode" in info:  # the Monitor wrapper's record of a finished episode
                    lengths.append(int(info["episode"]["l"]))
                    steps.append(int(self.model.num_timesteps))
            return True

    start = time.perf_counter()
    model.learn(total_timesteps=spec["n_timesteps"], callback=Episodes())
    return {"lengths": lengths, "steps": steps, "seconds": time.perf_counter() - start}


def somrl_runs(entry: str, runs: int, seed: int) -> list[dict]:
    """The runs of a comparison entry (somrl.runner.compare) on the compiled task, one batch."""
    from somrl.runner.compare import method_entry
    from somrl.runner.grid import compute_batches
    from somrl.tasks import get_task

    task = get_task("cartpole-v1")
    config = method_entry(entry, task)
    start = time.perf_counter()
    (result,) = compute_batches([(task, config, runs, task.trials, seed)], None, None, None, None)
    wall = time.perf_counter() - start
    per_run = (result.compute_seconds or wall) / runs
    out = []
    for row in result.lengths:
        out.append({"lengths": row.tolist(), "steps": np.cumsum(row).tolist(), "seconds": per_run})
    return [dict(r, config=config.to_dict(), description=config.describe()) for r in out]


def solve_point(lengths, steps) -> tuple[float, float]:
    """(episodes, steps) to solve: the first N with a mean length >= 475 over episodes N-99..N."""
    from somrl.report.comparison import episodes_to_solve

    n = episodes_to_solve(np.asarray(lengths, dtype=np.float64))[0] if len(lengths) else np.inf
    return (float(n), float(steps[int(n) - 1])) if np.isfinite(n) else (np.inf, np.inf)


def table(results: dict[str, list[dict]]) -> str:
    from somrl.stats import iqm, stratified_bootstrap

    def fmt(x, ci):
        if not np.isfinite(x):
            return "not within budget"
        hi = "∞" if not np.isfinite(ci[1]) else f"{ci[1]:,.0f}"
        return f"{x:,.0f} [{ci[0]:,.0f}, {hi}]"

    rows = [("| method | runs solved | episodes to solve, IQM [95 % CI] | median | env steps to solve, IQM [95 % CI] "
             "| median | s per run |"), "|---|---|---|---|---|---|---|"]
    for name, runs in results.items():
        pts = [solve_point(r["lengths"], r["steps"]) for r in runs]
        ep = np.array([p[0] for p in pts])
        st = np.array([p[1] for p in pts])
        solved = int(np.isfinite(ep).sum())
        secs = float(np.mean([r["seconds"] for r in runs]))
        rows.append(f"| {name} | {solved} of {len(runs)} | {fmt(iqm(ep), stratified_bootstrap([ep], seed=0))} | "
                    f"{np.median(ep):,.0f} | {fmt(iqm(st), stratified_bootstrap([st], seed=0))} | "
                    f"{np.median(st):,.0f} | {secs:.1f} |".replace("| inf |", "| - |"))
    return "\n".join(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--methods", default=",".join(DEFAULT_METHODS))
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="results/cartpole-v1")
    args = ap.parse_args()
    from somrl.files import write_atomic
    from somrl.seeds import run_seeds

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results: dict[str, list[dict]] = {}
    for name in [m.strip() for m in args.methods.split(",") if m.strip()]:
        path = out / f"{name.replace(':', '_')}-r{args.runs}-s{args.seed}.json"
        if path.exists():
            results[name] = json.loads(path.read_text())["runs"]
            continue
        start = time.perf_counter()
        if name in ZOO:
            runs = [sb3_run(name, *run_seeds(args.seed, i)) for i in range(args.runs)]
        else:
            runs = somrl_runs(name, args.runs, args.seed)
        write_atomic(path, json.dumps({"method": name, "runs": runs}).encode())
        results[name] = runs
        print(f"{name}: {time.perf_counter() - start:.0f} s", flush=True)
    print(table(results))


if __name__ == "__main__":
    main()
