"""The robot build's learning next to float and 32-bit integers: docs/robot.md's two tables.

    python benchmarks/robot_tables.py [--runs 100] [--seed 0]

Ultimate success rates (mean success over the last 50 trials, averaged over runs, §5.1) of the same
configuration in three arithmetics:
- float: the calibrated defaults (for two trailers, the two-trailer set with float arithmetic);
- int32 and int16: the same parameters with ``arithmetic="integer"`` in 32- or 16-bit words, with the
  robot's state log (every fifth state, 200 states).
Table 1: versions 1, 2, 5, 6 at 8 units on small-angles. Table 2: all versions at 6 units, every task.
"""

from __future__ import annotations

import argparse
import time

from somrl.learner.presets import ROBOT_SET, configure
from somrl.runner import run_many
from somrl.tasks import get_task

BUILDS = {
    "float": {"arithmetic": "float"},
    "int32": ROBOT_SET | {"word_size": 32},
    "int16": ROBOT_SET,
}


def _rates(cells, runs, seed):
    batches = []
    for task, version, units, build in cells:
        t = get_task(task)
        batches.append((t, configure(t, version, units, **BUILDS[build]), runs, None, seed))
    return {cell: r.ultimate_success_rate() for cell, r in zip(cells, run_many(batches))}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    t0 = time.perf_counter()
    one = [("small-angles", v, 8, b) for v in (1, 2, 5, 6) for b in BUILDS]
    rates = _rates(one, args.runs, args.seed)
    print(f"small-angles, 8 units per input, {args.runs} runs, seed {args.seed}: ultimate success rate, %\n")
    print("| build | v1 | v2 | v5 | v6 |\n|---|---|---|---|---|")
    for b in BUILDS:
        print(f"| {b} | " + " | ".join(f"{rates['small-angles', v, 8, b]:.1f}" for v in (1, 2, 5, 6)) + " |")
    tasks = ("small-angles", "large-angles", "two-trailers")
    two = [(t, v, 6, b) for t in tasks for v in range(1, 7) for b in BUILDS]
    rates = _rates(two, args.runs, args.seed)
    print(f"\n6 units per input, {args.runs} runs, seed {args.seed}: ultimate success rate, %\n")
    print("| task | build | v1 | v2 | v3 | v4 | v5 | v6 |\n|---|---|---|---|---|---|---|---|")
    for t in tasks:
        for b in BUILDS:
            print(f"| {t} | {b} | " + " | ".join(f"{rates[t, v, 6, b]:.1f}" for v in range(1, 7)) + " |")
    print(f"\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
