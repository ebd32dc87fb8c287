"""What the robot's noise costs: the 16-bit build of versions 1, 2, 5 and 6 at 8 units, on the robot
task with its noise, on the same task sensed and moved exactly, and on small-angles, over the robot's
150 trials (success over trials 101-150, mean of the runs).

    python benchmarks/robot_noise.py --runs 100 --seed 0
"""

from __future__ import annotations

import argparse

from somrl.runner import run_many
from somrl.runner.robot import ROBOT_VERSIONS, robot_configs
from somrl.tasks import NO_NOISE, ROBOT_NOISE, get_task, robot


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=100)
    p.add_argument("--trials", type=int, default=150)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    tasks = (robot(ROBOT_NOISE), robot(NO_NOISE), get_task("small-angles"))
    batches = [(t, c, args.runs, args.trials, args.seed) for c in robot_configs().values() for t in tasks]
    results = run_many(batches)
    print(f"| version | robot, its noise | robot, no noise | small-angles |  ({args.runs} runs, seed {args.seed}, "
          f"success over trials {args.trials - 49}-{args.trials}, %)")
    print("|---|---|---|---|")
    for i, v in enumerate(ROBOT_VERSIONS):
        row = results[3 * i: 3 * i + 3]
        print(f"| {v} | " + " | ".join(f"{r.ultimate_success_rate():.1f}" for r in row) + " |")


if __name__ == "__main__":
    main()
