"""Ultimate success rates of all six versions next to the thesis's Tables 5.2-5.4.

    python benchmarks/compare_thesis.py --tasks small-angles large-angles --units 8 --runs 20 --seed 0

Uses the library's default parameters (or --set FIELD=VALUE overrides) and the thesis CSV
shipped in ../shared/thesis (or --thesis PATH).
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path

from somrl.learner import LearnerConfig
from somrl.runner import run_batch
from somrl.tasks import get_task

DEFAULT_CSV = Path(__file__).resolve().parents[2] / "shared" / "thesis" / "ultimate-success-rates.csv"


def thesis_table(path: Path) -> dict[tuple[int, int, int], float]:
    out = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            for v in range(1, 7):
                out[(int(row["case"]), int(row["units_per_dim"]), v)] = float(row[f"v{v}"])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", nargs="+", default=["small-angles", "large-angles"])
    ap.add_argument("--units", type=int, nargs="+", default=[8])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    ap.add_argument("--thesis", type=Path, default=DEFAULT_CSV)
    args = ap.parse_args()
    extra = {}
    for item in args.overrides:
        k, _, v = item.partition("=")
        try:
            extra[k] = json.loads(v)
        except json.JSONDecodeError:
            extra[k] = v
    ref = thesis_table(args.thesis)
    print(f"{args.runs} runs per cell, seed {args.seed}, config overrides {extra or 'none'}")
    print(f"{'task':14s} {'units':>5s} {'ver':>3s} {'ours':>7s} {'thesis':>7s} {'diff':>7s}")
    devs = []
    for name in args.tasks:
        task = get_task(name)
        for units in args.units:
            for v in range(1, 7):
                cfg = LearnerConfig(version=v, units=units, **extra)
                t0 = time.perf_counter()
                r = run_batch(task, cfg, runs=args.runs, seed=args.seed)
                ours = r.ultimate_success_rate()
                theirs = ref[(task.case, units, v)]
                devs.append(abs(ours - theirs))
                print(f"{name:14s} {units:5d} {v:3d} {ours:7.2f} {theirs:7.2f} {ours - theirs:+7.2f}"
                      f"   ({time.perf_counter() - t0:.1f} s)")
    print(f"mean absolute deviation over {len(devs)} cells: {sum(devs) / len(devs):.2f} pp")


if __name__ == "__main__":
    main()
