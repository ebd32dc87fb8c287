"""A fair comparison of learning speed: Hougen's versions and the peers on the same task.

Every method (:mod:`somrl.peers`) learns the same task from the same start states (run ``i`` of each
uses the start stream of :func:`somrl.runner.seeds.generators`), is told only each trial's outcome,
and is measured the same way (:mod:`somrl.report.comparison`). The thesis's versions enter at the
size where the thesis's own table has their best ultimate success rate on the task's case
(:func:`best_units`), with somrl's calibrated configuration. The peers enter with their defaults,
or with the settings a documented sweep chose for the task (:data:`somrl.peers.presets.PRESETS`).

Each method's batch is a cell of a result store when one is given, so a comparison resumes.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from somrl.learner.config import LearnerConfig, configure
from somrl.runner.batch import BatchResult
from somrl.runner.grid import compute_batches
from somrl.tasks import Task, get_task

__all__ = ["COMPARE_METHODS", "DEFAULT_METHODS", "check_methods", "runnable_defaults", "best_units", "method_entry", "Comparison", "compare", "curves"]

PEERS = ("boxes", "ase-ace", "sarsa", "dqn", "ppo")
COMPARE_METHODS = ("v1", "v2", "v3", "v4", "v5", "v6") + PEERS
"""The names ``somrl compare --methods`` takes: a version of Hougen's system, or a peer."""
DEFAULT_METHODS = ("v2", "v6", "boxes", "ase-ace", "sarsa", "dqn", "ppo")


def best_units(task: Task, version: int) -> int:
    """The units per input where Tables 5.2-5.4 give ``version`` its best ultimate success rate on
    the task's case (the smallest such size; 6 for a task outside the tables)."""
    from somrl.thesis import thesis_values

    table = thesis_values()
    rates = {u: r for (c, u, v), r in table.items() if c == task.case and v == version}
    return 6 if not rates else max(sorted(rates), key=lambda u: rates[u])


DEEP = ("dqn", "ppo")
"""The methods that need stable-baselines3 (the ``[baselines]`` extra)."""


def check_methods(names: Sequence[str]) -> list[str]:
    """``names`` checked: at least one, each a comparison method, and the deep ones installed."""
    names = list(names)
    if not names:
        raise ValueError(f"methods: give at least one of {', '.join(COMPARE_METHODS)}")
    for m in names:
        if m not in COMPARE_METHODS:
            raise ValueError(f"methods: must be among {', '.join(COMPARE_METHODS)}, got {m!r}")
    if any(m in DEEP for m in names):
        from somrl.peers.deep import baselines_available

        if not baselines_available():
            raise ValueError("methods: dqn and ppo need stable-baselines3; install the baselines extra "
                             "(pip install 'somrl[baselines]') or leave them out")
    return names


def runnable_defaults() -> tuple[list[str], list[str]]:
    """``DEFAULT_METHODS`` split into those this install can run and those it cannot (the deep
    methods without stable-baselines3)."""
    from somrl.peers.deep import baselines_available

    deep_ok = baselines_available()
    kept = [m for m in DEFAULT_METHODS if deep_ok or m not in DEEP]
    return kept, [m for m in DEFAULT_METHODS if m not in kept]


def method_entry(name: str, task: Task):
    """The configuration ``name`` enters the comparison on ``task`` with."""
    from somrl.peers import method_config
    from somrl.peers.presets import PRESETS

    if name not in COMPARE_METHODS:
        raise ValueError(f"methods: must be among {', '.join(COMPARE_METHODS)}, got {name!r}")
    if name.startswith("v"):
        v = int(name[1:])
        return configure(task, v, best_units(task, v))
    return method_config(name, **PRESETS.get(task.name, {}).get(name, {}))


@dataclass
class Comparison:
    """The outcomes of every method on one task."""

    task: Task
    names: list[str]
    configs: dict[str, object]
    results: dict[str, BatchResult]
    seed: int
    after: int = 500
    summaries: dict = field(default_factory=dict)

    def summarise(self):
        from somrl.report.comparison import summarise_method

        self.summaries = {n: summarise_method(n, self.configs[n].describe(), self.results[n].success,
                                              self.results[n].compute_seconds, self.after, self.seed)
                          for n in self.names}
        return self.summaries

    def table_markdown(self) -> str:
        """The comparison table (IQM over runs, 95 % stratified bootstrap intervals). A column of the
        success over each run's last 50 trials joins it when some method's budget is not ``after``."""
        import math

        def interval(x, ci):
            return "n/a" if math.isnan(x) else f"{x:.1f} [{ci[0]:.1f}, {ci[1]:.1f}]"

        longer = any(self.summaries[n].budget != self.after for n in self.names)
        head = f"| method | runs x trials | ultimate after {self.after} (IQM, %) | trials to 80 % (IQM) | reached 80 % |"
        rows = [head + (" last 50 trials (IQM, %) |" if longer else "") + " s per run |",
                "|---|---|---|---|---|" + ("---|" if longer else "") + "---|"]
        for n in self.names:
            m = self.summaries[n]
            if math.isinf(m.to_threshold):
                ttt = "not within budget"
            else:
                tlo, thi = m.to_threshold_ci
                ttt = f"{m.to_threshold:.0f} [{tlo:.0f}, {'∞' if math.isinf(thi) else f'{thi:.0f}'}]"
            secs = "" if m.seconds_per_run is None else f"{m.seconds_per_run:.2f}"
            final = f" {interval(m.final, m.final_ci)} |" if longer else ""
            rows.append(f"| {n}: {m.description} | {m.runs} x {m.budget} | {interval(m.ultimate, m.ultimate_ci)} | "
                        f"{ttt} | {100 * m.reached:.0f} % |{final} {secs} |")
        return "\n".join(rows)

    def write(self, out_dir, fmt: str = "png") -> list:
        """The table (markdown and JSON) and the curves, written atomically into ``out_dir``."""
        import json
        from pathlib import Path

        from somrl.files import write_atomic
        from somrl.plots.curves import comparison_figure

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        stem = f"compare-{self.task.name}"
        title = (f"{self.task.name}: success rate over the last 50 trials, mean of the runs; "
                 f"seed {self.seed}")
        longest = max(r.trials for r in self.results.values())
        labels = {n: f"{n} ({self.results[n].runs} run{'s' if self.results[n].runs > 1 else ''})" for n in self.names}
        fig = comparison_figure({labels[n]: curves(self.results[n].success) for n in self.names},
                                out / f"{stem}.{fmt}", title, log_x=longest > 2000)
        md = out / f"{stem}.md"
        write_atomic(md, (f"## {self.task.name}\n\n" + self.table_markdown() + "\n").encode())
        js = out / f"{stem}.json"
        data = {"format": "somrl-comparison", "task": self.task.to_dict(), "seed": self.seed, "after": self.after,
                "methods": {n: {"config": self.configs[n].to_dict(), "method": self.configs[n].method,
                                **self.summaries[n].to_dict()} for n in self.names}}
        write_atomic(js, (json.dumps(data, indent=1) + "\n").encode())
        return [fig, md, js]


def compare(task: str | Task, methods: Sequence[str] = DEFAULT_METHODS, runs: int | dict[str, int] = 30,
            budgets: dict[str, int] | None = None, seed: int = 0, store=None, threads: int | None = None,
            progress: Callable[[int], None] | None = None, engine=None, after: int = 500) -> Comparison:
    """Every method's runs on ``task``: ``runs`` (or ``runs[name]``) runs of ``budgets[name]``
    trials (default: the task's trials). The ultimate rate is measured after ``after`` trials."""
    task = get_task(task)
    names = check_methods(list(dict.fromkeys(methods)))
    budgets = budgets or {}
    unknown = sorted(set(budgets) - set(names))
    if unknown:
        raise ValueError(f"budget: {', '.join(unknown)} not among the methods compared")
    configs = {n: method_entry(n, task) for n in names}
    counts = runs if isinstance(runs, dict) else {n: runs for n in names}
    batches = [(task, configs[n], int(counts.get(n, 30)), int(budgets.get(n, task.trials)), seed) for n in names]
    results = compute_batches(batches, store, threads, progress, engine)
    out = Comparison(task, names, configs, dict(zip(names, results)), int(seed), int(after))
    out.summarise()
    return out


def curves(success: np.ndarray, window: int = 50) -> np.ndarray:
    """The success rate (percent) over the last ``window`` trials at each trial, mean over runs."""
    s = np.asarray(success, dtype=np.float64).mean(axis=0)
    c = np.concatenate([[0.0], np.cumsum(s)])
    k = np.arange(1, s.size + 1)
    lo = np.maximum(0, k - window)
    return 100.0 * (c[k] - c[lo]) / (k - lo)
