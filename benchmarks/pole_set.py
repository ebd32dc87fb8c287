"""The cart-poles' learner sets (somrl.tasks.cart_pole.POLE_SET, CART_POLE_SET, CART_POLE_V1_SET), checked.

    python benchmarks/pole_set.py             # the tuning seed (1): 100 runs of the 1983 task, 20 of CartPole-v1
    python benchmarks/pole_set.py --seed 2    # another seed

For each cart-pole, version 2 at 3 units per input with the pole set and each critic, beside the truck's
calibration (LearnerConfig's defaults, L = 212) with each critic: runs that balance the 1983 pole within
100 trials (its first balanced trial, median) and runs that solve CartPole-v1 within 500 episodes
(Gymnasium's criterion: episodes and environment steps, median).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from somrl.learner.presets import configure
from somrl.report.comparison import episodes_to_solve, first_success, steps_to_solve
from somrl.runner import run_batch
from somrl.tasks import get_task


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--runs-1983", type=int, default=100)
    ap.add_argument("--runs-v1", type=int, default=20)
    args = ap.parse_args()
    truck = {f: getattr(configure(None), f) for f in ("half_life", "saturation", "output_init", "coop_trials")}
    rows = ["| task | learner | critic | runs | balanced / solved | of those, median first balance / episodes, steps | s |",
            "|---|---|---|---|---|---|---|"]
    for name, runs in (("cart-pole", args.runs_1983), ("cartpole-v1", args.runs_v1)):
        task = get_task(name)
        for label, fields in (("pole set", {}), ("the truck's calibration", truck)):
            for critic in ("relative", "task"):
                extra = {"critic": critic} | ({"critic_trials": 1} if critic == "relative" else {})
                config = configure(task, 2, 3, **(fields | extra))
                start = time.perf_counter()
                r = run_batch(task, config, runs=runs, seed=args.seed)
                secs = time.perf_counter() - start
                if task.headline == "solved":
                    ep, st = episodes_to_solve(r.lengths), steps_to_solve(r.lengths)
                    ok = np.isfinite(ep)
                    med = f"{np.median(ep[ok]):.0f}, {np.median(st[ok]):,.0f}" if ok.any() else "-"
                else:
                    first = first_success(r.success)
                    ok = np.isfinite(first)
                    med = f"{np.median(first[ok]):.0f}" if ok.any() else "-"
                got = int(ok.sum())
                rows.append(f"| {name} | v2, 3 units, {label} | {critic} | {runs} | {got} | {med} | {secs:.0f} |"
                            .replace("inf", "-"))
    print("\n".join(rows))


if __name__ == "__main__":
    main()
