"""Agent-steps per second per core of the compiled batch runner, per version and task.

    python benchmarks/bench_learner.py [--units 8] [--runs 4] [--trials N] [--arithmetic float integer]

One thread (one core); every step includes classification, eligibility, the plant step,
inputs and the outcome test; end-of-trial learning is included in the time. Both arithmetics
(float64 and the integer build) run the same configuration otherwise. Also times
`somrl train --task large-angles --learner-version 6 --units 8 --runs 100` on all cores.
"""

from __future__ import annotations

import argparse
import itertools
import os
import subprocess
import sys
import time

from somrl.learner import LearnerConfig
from somrl.runner import run_batch


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--units", type=int, nargs="+", default=[8])
    p.add_argument("--runs", type=int, default=4)
    p.add_argument("--trials", type=int, default=None)
    p.add_argument("--tasks", nargs="+", default=["small-angles", "large-angles", "two-trailers"])
    p.add_argument("--arithmetic", nargs="+", default=["float", "integer"], choices=["float", "integer"])
    p.add_argument("--skip-cli", action="store_true")
    args = p.parse_args()
    print(f"{os.cpu_count()} cores; runs={args.runs} per cell, one thread")
    print(f"{'task':14s} {'units':>5s} {'arithmetic':>10s} " + " ".join(f"{'v' + str(v):>8s}" for v in range(1, 7))
          + "   (M agent-steps/s)")
    for task, units, arithmetic in itertools.product(args.tasks, args.units, args.arithmetic):
            row = []
            for v in range(1, 7):
                cfg = LearnerConfig(version=v, units=units, arithmetic=arithmetic)
                run_batch(task, cfg, runs=1, trials=2, seed=0, threads=1)  # compile / load cache
                t0 = time.perf_counter()
                r = run_batch(task, cfg, runs=args.runs, trials=args.trials, seed=0, threads=1)
                dt = time.perf_counter() - t0
                row.append(r.lengths.sum() / dt / 1e6)
            print(f"{task:14s} {units:5d} {arithmetic:>10s} " + " ".join(f"{x:8.2f}" for x in row))
    if not args.skip_cli:
        cmd = [sys.executable, "-m", "somrl", "train", "--task", "large-angles", "--learner-version", "6", "--units", "8", "--runs", "100",
               "--no-progress"]
        t0 = time.perf_counter()
        out = subprocess.run(cmd, capture_output=True, text=True, check=True)
        dt = time.perf_counter() - t0
        last = [ln for ln in out.stdout.splitlines() if "ultimate" in ln]
        print(f"`{' '.join(cmd)}`: {dt:.1f} s wall; {last[0].strip() if last else ''}")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
