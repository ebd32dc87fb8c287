"""The small sweep behind the classic peers' settings in `somrl compare` (somrl/peers/presets.py).

For each task and each of BOXES, ASE/ACE and SARSA(lambda), every setting below runs `--runs`
runs of the task's trials (seed 1, so that the comparison's seed-0 runs are not the ones that chose
the settings); the best setting by the IQM of the ultimate success after 500 trials, then by the
IQM of the trials to 80 %, becomes the preset. Each table lists a method's settings best first.

    python benchmarks/compare_sweep.py --runs 20
    python benchmarks/compare_sweep.py --deep --runs 3 --tasks small-angles   # SB3's DQN and PPO

With ``--deep`` it tries a few settings of stable-baselines3's DQN and PPO besides their defaults
(DEEP_GRID), and only reports: the comparison keeps SB3's defaults.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math

from somrl.peers import method_config
from somrl.report.comparison import iqm, trials_to_threshold, ultimate_after
from somrl.runner import run_many
from somrl.tasks import get_task

GRID = {
    "boxes": {"units": [4, 6, 8, 10, 12, 14], "trust": [1.0, 5.0, 20.0, 50.0, 100.0], "merit": ["life", "outcome"]},
    "ase-ace": {"units": [4, 6, 8, 10, 12, 14], "alpha": [100.0, 1000.0], "sigma": [0.01, 0.1]},
    "sarsa": {"tiles": [4, 8, 16, 32], "alpha": [0.02, 0.05, 0.1, 0.5], "lam": [0.8, 0.95, 0.99, 1.0]},
}


DEEP_GRID = {
    "ppo": [{"n_steps": 256, "batch_size": 64}, {"n_steps": 256, "batch_size": 64, "learning_rate": 1e-3}],
    "dqn": [{"learning_starts": 1000, "target_update_interval": 1000},
            {"learning_starts": 1000, "target_update_interval": 1000, "learning_rate": 1e-3,
             "exploration_fraction": 0.2}],
}


def settings(method: str):
    keys = list(GRID[method])
    for values in itertools.product(*(GRID[method][k] for k in keys)):
        yield dict(zip(keys, values))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=20)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--tasks", nargs="+", default=["small-angles", "large-angles", "two-trailers"])
    p.add_argument("--methods", nargs="+", default=list(GRID), choices=list(GRID),
                   help="sweep only these (each setting's runs do not depend on the others')")
    p.add_argument("--deep", action="store_true", help="sweep SB3's DQN and PPO instead")
    p.add_argument("--threads", type=int, default=None)
    args = p.parse_args()
    if args.deep:
        deep(args)
        return
    presets: dict = {}
    for name in args.tasks:
        task = get_task(name)
        batches = [(task, method_config(m, **s), args.runs, None, args.seed) for m in args.methods for s in settings(m)]
        results = run_many(batches, threads=args.threads)
        rows: dict = {m: [] for m in args.methods}
        for (_, cfg, *_), r in zip(batches, results):
            ult = iqm(ultimate_after(r.success, 500))
            ttt = trials_to_threshold(r.success)
            rows[cfg.method].append(((ult, -iqm(ttt)), {k: getattr(cfg, k) for k in GRID[cfg.method]}, ttt))
        print(f"\n### {name} ({args.runs} runs of {task.trials} trials, seed {args.seed}; best first)\n")
        print("| method | setting | ultimate after 500, IQM (%) | trials to 80 %, IQM | reached 80 % |")
        print("|---|---|---|---|---|")
        for m, found in rows.items():
            found.sort(key=lambda row: row[0], reverse=True)  # stable: ties keep the grid's order
            for (ult, neg_t), setting, ttt in found:
                print(f"| {m} | {setting} | {ult:.1f} | {'not within budget' if math.isinf(neg_t) else f'{-neg_t:.0f}'} "
                      f"| {100 * (ttt < math.inf).mean():.0f} % |")
        presets[name] = {m: found[0][1] for m, found in rows.items()}
    print("\nPRESETS =", json.dumps(presets, indent=1))


def deep(args) -> None:
    for name in args.tasks:
        task = get_task(name)
        batches = [(task, method_config(m, hyperparameters=h), args.runs, None, args.seed)
                   for m, hs in DEEP_GRID.items() for h in hs]
        results = run_many(batches, threads=args.threads)
        print(f"\n### {name}: SB3 settings besides the defaults ({args.runs} runs of {task.trials} episodes, "
              f"seed {args.seed})\n")
        print("| method | hyperparameters | ultimate after 500, IQM (%) | trials to 80 %, IQM | reached 80 % | s per run |")
        print("|---|---|---|---|---|---|")
        for (_, cfg, *_), r in zip(batches, results):
            ttt = trials_to_threshold(r.success)
            t = iqm(ttt)
            print(f"| {cfg.method} | {cfg.hyperparameters} | {iqm(ultimate_after(r.success, 500)):.1f} | "
                  f"{'not within budget' if math.isinf(t) else f'{t:.0f}'} | {100 * (ttt < math.inf).mean():.0f} % "
                  f"| {r.compute_seconds / r.runs:.0f} |")


if __name__ == "__main__":
    main()
