"""Every method on the 1983 cart-pole: Hougen's six versions, BOXES, ASE/ACE and SARSA(lambda), on
the paper's 162 boxes and on uniform grids, as published and tuned.

    python benchmarks/cart_pole_table.py                    # 100 runs of 100 trials, seed 0
    python benchmarks/cart_pole_table.py --runs 20 --out results/cart-pole

The measure is the paper's (the task's headline, somrl.report.comparison.first_success): the
first trial that balances the pole for 100,000 steps, and the share of runs that do so within 100
trials. Entries:

* Hougen's versions 1-6 with the cart-pole's defaults (``somrl.configure("cart-pole", v)``: 3 units per
  input, the pole set and the thesis's critic, somrl.tasks.cart_pole.POLE_SET), the same with the
  relative critic against the trial before (``:relative-critic``, ``critic_trials=1``), versions 1-2 on
  the paper's 162 boxes (``boxes="task"``), and version 2 with the truck's calibration
  (LearnerConfig's defaults: L = 212) with either critic;
* BOXES and ASE/ACE as published on the cart-pole (the paper's 162 boxes and parameters), and with
  the same parameters on a 6-unit grid;
* SARSA(lambda) with its defaults;
* every method the shared tuning budget tuned on the cart-pole (``<method>:tuned``,
  somrl/data/tuned).

The runs are cells of a result store (``--out``/store), so the script resumes; the table
(markdown, the comparison's own, :func:`somrl.report.comparison.comparison_table`) and its JSON are
written to ``--out``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from somrl.calibrate.methods import TUNED_METHODS
from somrl.calibrate.tuning import shipped_config
from somrl.learner.config import LearnerConfig
from somrl.learner.presets import configure
from somrl.peers import published_config
from somrl.report.comparison import comparison_table, write_comparison
from somrl.runner.compare import Comparison
from somrl.runner.grid import compute_batches
from somrl.store import ResultStore
from somrl.tasks import get_task


def entries(task) -> dict:
    out = {f"v{v}": configure(task, v) for v in range(1, 7)}
    out |= {f"v{v}:relative-critic": configure(task, v, critic="relative", critic_trials=1) for v in range(1, 7)}
    out |= {f"v{v} (162 boxes)": configure(task, v, boxes="task") for v in (1, 2)}
    truck = {f: getattr(LearnerConfig(), f) for f in ("half_life", "saturation", "output_init", "coop_trials")}
    out["v2 (the truck's calibration)"] = configure(task, 2, 6, **truck)
    out["v2 (the truck's calibration):relative-critic"] = configure(task, 2, 6, **truck, critic="relative",
                                                                    critic_trials=1)
    for m in ("boxes", "ase-ace"):
        out[f"{m} (162 boxes)"] = published_config(m, task)
        out[f"{m} (6-unit grid)"] = published_config(m, task).replace(boxes="grid", units=6)
    out["sarsa"] = published_config("sarsa", task)
    for m in TUNED_METHODS:
        tuned = shipped_config(m, task)
        if tuned is not None:
            out[f"{m}:tuned"] = tuned
    return out


def paper_table(comparison) -> str:
    """The paper's measure per entry: the runs that balance within the budget, the first balanced
    trial of those runs (median [quartiles]), and the mean trial length over the first and the last
    10 trials (steps, all runs)."""
    import numpy as np

    from somrl.report.comparison import first_success

    head = ("| method | runs balancing within 100 trials | first balanced trial, median [quartiles] of those runs "
            "| mean steps per trial, trials 1-10 | trials 91-100 |")
    rows = [head, "|---|---|---|---|---|"]
    for n in comparison.names:
        r = comparison.results[n]
        first = first_success(r.success)
        hit = first[np.isfinite(first)]
        where = "-" if hit.size == 0 else (f"{np.median(hit):g} [{np.percentile(hit, 25):g}, "
                                            f"{np.percentile(hit, 75):g}]")
        rows.append(f"| {n} | {hit.size} of {r.success.shape[0]} | {where} | {r.lengths[:, :10].mean():.0f} | "
                    f"{r.lengths[:, -10:].mean():.0f} |")
    return "\n".join(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--out", default="results/cart-pole")
    args = ap.parse_args()
    task = get_task("cart-pole")
    configs = entries(task)
    names = list(configs)
    out = Path(args.out)
    start = time.perf_counter()
    store = ResultStore(out / "store")
    results = compute_batches([(task, configs[n], args.runs, task.trials, args.seed) for n in names], store,
                              args.threads)
    comparison = Comparison(task, names, configs, dict(zip(names, results)), args.seed, after=task.trials)
    write_comparison(comparison, out)
    print(comparison_table(comparison))
    print()
    print(paper_table(comparison))
    print(f"\n{args.runs} runs x {task.trials} trials per entry, seed {args.seed}: "
          f"{time.perf_counter() - start:.0f} s; {out / comparison.name}.md")


if __name__ == "__main__":
    main()
