"""The shared tuning budget, run for every tuned method on every task (somrl.calibrate.tuning).

    python benchmarks/tune_all.py                       # every method on every task: budget 20, 10 runs
    python benchmarks/tune_all.py --methods v6,boxes --tasks small-angles
    python benchmarks/tune_all.py --table                # the shipped results as a markdown table

Each (method, task) is one resumable study in results/tune/ (re-running adds only what is missing);
its result goes to src/somrl/data/tuned/<method>-<task>.json, shipped with the package: the
comparison's "tuned" entries read it (somrl.calibrate.tuning.shipped_tuning).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from somrl.calibrate.methods import TUNED_METHODS
from somrl.calibrate.tuning import tune
from somrl.fields import show_number
from somrl.files import write_atomic

TASKS = ("small-angles", "large-angles", "two-trailers", "cart-pole", "cartpole-v1")


def table(tasks, methods) -> str:
    """The shipped results (somrl.calibrate.tuning.shipped_tuning): as published and tuned scores,
    the runs of 10 that reached the headline, and the tuned setting's fields."""
    from somrl.calibrate.tuning import shipped_tuning

    rows = ["| task | method | as published | tuned | runs there (tuned) | the tuned setting |", "|---|---|---|---|---|---|"]
    for task in tasks:
        for method in methods:
            r = shipped_tuning(method, task)
            if r is None:
                continue
            fields = ", ".join(f"{k} {show_number(v)}" for k, v in r.best_fields.items())
            rows.append(f"| {task} | {method} | {r.published_score:g} | {r.best_score:g} | {r.best.reached} of {r.runs} "
                        f"| {fields} |")
    return "\n".join(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--methods", default=",".join(TUNED_METHODS))
    ap.add_argument("--tasks", default=",".join(TASKS))
    ap.add_argument("--budget", type=int, default=20)
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--table", action="store_true", help="print the shipped results as a markdown table and exit")
    args = ap.parse_args()
    if args.table:
        print(table(args.tasks.split(","), args.methods.split(",")))
        return
    root = Path(__file__).resolve().parents[1]
    studies, out = root / "results" / "tune", root / "src" / "somrl" / "data" / "tuned"
    studies.mkdir(parents=True, exist_ok=True)
    out.mkdir(parents=True, exist_ok=True)
    for task in args.tasks.split(","):
        for method in args.methods.split(","):
            start = time.perf_counter()
            result = tune(method, task, args.budget, args.runs, seed=args.seed,
                          study=studies / f"{method}-{task}.journal", threads=args.threads)
            write_atomic(out / f"{method}-{task}.json", (result.to_json() + "\n").encode())
            print(f"{method} on {task}: as published {result.published_score:g}, tuned {result.best_score:g} "
                  f"({time.perf_counter() - start:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
