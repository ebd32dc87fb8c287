"""The early-learning signature of §6.2.3 under candidate readings (docs/calibration.md).

The thesis: on case 1, v1 at 7 and 8 units had "roughly 25 % and 40 %" success after 50 trials,
while v2 (cooperative learning, §4.3) had over 95 %; v1 at 5 units ends at 6.78 %, v2 at 99.42 %.
For each reading this prints, per cell, the success rate over trials 41-50 and the ultimate rate
(last 50 of 500 trials), averaged over runs, as one Markdown table::

    python benchmarks/mechanisms.py --runs 20 --seed 777

Each reading is a set of ``LearnerConfig`` fields on top of the defaults, so every row is also a
``somrl train --task small-angles -v V -u U --set FIELD=VALUE ...`` command.
"""

from __future__ import annotations

import argparse
import time

from somrl.learner.presets import configure
from somrl.report.tables import thesis_values
from somrl.runner import run_many
from somrl.tasks import TASKS

#: (name, fields on top of the defaults). Base eligibility is 1000 in the defaults.
READINGS: list[tuple[str, dict]] = [
    ("defaults (float)", {}),
    ("initial output weights 20 x base", {"output_init": 20000}),
    ("integer, int16 wrapping weights", {"arithmetic": "integer", "word_size": 16, "overflow": "wrap"}),
    ("integer, sign(0) = 0, initial weights +-1", {"arithmetic": "integer", "sign_zero": "zero",
                                                   "output_init": 1}),
    ("eligibility on entering a region only", {"fire_on": "entry"}),
    ("best integer set (integer study)", {
        "arithmetic": "integer", "input_resolution": 2.247195369902086, "word_size": 32,
        "overflow": "saturate", "base_eligibility": 65, "saturation": 585, "output_init": 21,
        "half_life": 167, "som_width_start": 4.0, "som_width_trials": 188, "som_update": "joint"}),
]

#: (version, units, the thesis's rate after 50 trials (§6.2.3) or None).
CELLS = [(1, 5, None), (2, 5, None), (1, 7, 25.0), (2, 7, 95.0), (1, 8, 40.0), (2, 8, 95.0)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--seed", type=int, default=777)
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args()
    task = TASKS["small-angles"]
    ultimate = thesis_values()
    head = " | ".join(f"v{v}@{u}" for v, u, _ in CELLS)
    print(f"| reading | {head} |")
    print("|---|" + "---|" * len(CELLS))
    thesis = " | ".join(("" if e is None else f"~{e:.0f} / ") + f"{ultimate[(1, u, v)]:.1f}" for v, u, e in CELLS)
    print(f"| thesis (trials 41-50 / ultimate) | {thesis} |")
    t0 = time.perf_counter()
    for name, fields in READINGS:
        batches = [(task, configure(task, v, u, **fields), args.runs, None, args.seed)
                   for v, u, _ in CELLS]
        results = run_many(batches, threads=args.threads)
        row = " | ".join(f"{r.success[:, 40:50].mean() * 100:.0f} / {r.ultimate_success_rate():.1f}"
                         for r in results)
        print(f"| {name} | {row} |", flush=True)
    print(f"\n{args.runs} runs per cell, seed {args.seed}, {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
