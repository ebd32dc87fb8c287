"""Either critic on a user's environment: Gymnasium's own CartPole-v1 through the Agent (somrl.runner.run_env).

    python benchmarks/env_critic.py                  # 10 runs of 500 episodes, seed 0
    python benchmarks/env_critic.py --runs 4 --trials 300

A user's environment gets LearnerConfig's defaults (the truck's calibration, version 6 at 6 units)
with the relative critic on each episode's return (somrl.learner.presets.ENV_SET), as ``somrl train
--env CartPole-v1`` does; the same with the thesis's critic (``--set critic=task``) beside it. The
table: runs that solve it (Gymnasium's criterion, somrl.report.comparison.episodes_to_solve), the mean
return over the first and the last 50 episodes (all runs), and wall seconds per run.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from somrl.report.comparison import episodes_to_solve
from somrl.runner.envs import env_config, run_env

BOUNDS = "-2.4:2.4,-1.5:1.5,-0.21:0.21,-2.6:2.6"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--trials", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rows = ["| critic | runs solved | mean return, episodes 1-50 | last 50 | s per run |", "|---|---|---|---|---|"]
    for critic in ("relative", "task"):
        start = time.perf_counter()
        config = env_config(critic=critic)
        r = run_env("CartPole-v1", config, runs=args.runs, trials=args.trials, seed=args.seed, bounds=BOUNDS)
        secs = (time.perf_counter() - start) / args.runs
        solved = int(np.isfinite(episodes_to_solve(r.returns)).sum())
        rows.append(f"| {critic}{' (the default)' if critic == 'relative' else ''} | {solved} of {args.runs} | "
                    f"{r.returns[:, :50].mean():.0f} | {r.returns[:, -50:].mean():.0f} | {secs:.1f} |")
    print(f"somrl train --env CartPole-v1 --bounds={BOUNDS}: {args.runs} runs x {args.trials} episodes, "
          f"seed {args.seed}\n")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
