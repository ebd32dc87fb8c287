"""The comparison's statistics: learning speed from a bare success/failure signal.

For each method, over its runs (each run a fresh learner, trial by trial):
* **ultimate success after N trials**: each run's success over the ultimate rate's window (§5.1:
  the last :data:`somrl.thesis.ULTIMATE_TRIALS` trials) ending at trial N (N = 500, the thesis's
  budget), in percent; n/a (NaN) for a run shorter than N trials;
* **trials to 80 %**: the first trial T at which the success over the same window ending at T
  reaches 80 % (``inf``: not within the run's budget);
* **first success** (the cart-pole's headline, the 1983 paper's measure): each run's first trial
  that succeeds, on the cart-pole the first that balances the pole for the whole trial cap
  (``inf``: none within the run's budget);
* **episodes to solve** (CartPole-v1's headline, Gymnasium's criterion): each run's first episode N
  whose last 100 episodes (N-99..N) last 475 steps on average, and the environment steps up to its
  end (``inf``: not within the run's budget);
* **success over the last trials** (the same window) of each run's budget, percent: the same as the
  ultimate rate when the budget is 500, and what a longer budget ended at when it is not;
* **wall time**: the compute time of a run, in seconds (its share of the batch's).

Each is summarised across runs by the interquartile mean (IQM: the mean of the middle 50 %,
``scipy.stats.trim_mean(x, 0.25)``), with a 95 % stratified percentile bootstrap interval (the runs
resampled within each stratum: one task here, or every task for the aggregate over tasks). Both are
:mod:`somrl.stats`'s (:func:`~somrl.stats.iqm`, :func:`~somrl.stats.stratified_bootstrap`). This is
rliable's summary (Agarwal et al., "Deep RL at the edge of the statistical precipice", 2021),
computed with numpy and scipy. rliable 1.2 does not import beside the arch and pandas releases
that pip installs today, and its summary is a few lines.

A task's *headline* (``task.headline``, :data:`HEADLINES`) is the measure the table leads with and
the tuning ranks by: the trials to 80 % on the truck, the first success on the cart-pole, where 80 %
of balanced trials is out of reach within the paper's 100 trials.

A trials-to-threshold IQM is ``inf`` when more than a quarter of the runs never reach 80 %: it is
then reported as "not within budget", with the share of runs that did reach it.

A comparison's outcomes (:class:`somrl.runner.compare.Comparison`) are summarised by
:func:`summarise_comparison`, tabled by :func:`comparison_table` and written (markdown and JSON) by
:func:`write_comparison`; its curves are the plots' (:func:`somrl.plots.curves.comparison_result_figure`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from somrl.files import write_atomic
from somrl.stats import THRESHOLD, iqm, stratified_bootstrap
from somrl.tasks.cart_pole_v1 import REWARD_THRESHOLD, SOLVE_EPISODES
from somrl.thesis import ULTIMATE_TRIALS, ultimate_rates

__all__ = ["THRESHOLD", "HEADLINES", "ultimate_after", "trials_to_threshold", "first_success", "episodes_to_solve",
           "steps_to_solve", "headline_trials", "iqm", "stratified_bootstrap",
           "MethodSummary", "summarise_method", "summarise_comparison", "comparison_table", "comparison_json",
           "write_comparison"]

def ultimate_after(success: np.ndarray, trials: int = 500, window: int = ULTIMATE_TRIALS) -> np.ndarray:
    """Each run's success over trials ``trials - window + 1 .. trials`` (1-based), percent; the last
    ``window`` trials when a run has fewer than ``trials``."""
    return ultimate_rates(np.asarray(success)[:, :int(trials)], window)


def trials_to_threshold(success: np.ndarray, window: int = ULTIMATE_TRIALS, threshold: float = THRESHOLD
                        ) -> np.ndarray:
    """Each run's first trial T (1-based) with success over trials T-window+1..T at least
    ``threshold`` (a fraction); ``inf`` if none within the run's trials."""
    at = _solved_at(np.asarray(success, dtype=np.float64), window, threshold)  # the same window search
    return np.where(at > 0, at.astype(np.float64), np.inf)


def first_success(success: np.ndarray) -> np.ndarray:
    """Each run's first trial (1-based) that succeeded; ``inf`` if none within the run's trials."""
    s = np.asarray(success, dtype=bool)
    if s.ndim == 1:
        s = s[None, :]
    hit = s.any(axis=1)
    return np.where(hit, s.argmax(axis=1) + 1.0, np.inf)


def _solved_at(lengths: np.ndarray, episodes: int, mean: float) -> np.ndarray:
    """Each run's first episode N (1-based) whose ``episodes`` episodes ending at N last ``mean``
    steps on average; -1 if none."""
    x = np.asarray(lengths, dtype=np.float64)
    if x.ndim == 1:
        x = x[None, :]
    out = np.full(x.shape[0], -1, dtype=np.int64)
    if x.shape[1] < episodes:
        return out
    c = np.cumsum(x, axis=1)
    sums = c[:, episodes - 1:] - np.concatenate([np.zeros((x.shape[0], 1)), c[:, :-episodes]], axis=1)
    for r in range(x.shape[0]):
        hit = np.flatnonzero(sums[r] >= mean * episodes - 1e-9)
        if hit.size:
            out[r] = hit[0] + episodes
    return out


def episodes_to_solve(lengths: np.ndarray, episodes: int | None = None, mean: float | None = None) -> np.ndarray:
    """Each run's first episode N (1-based) at which the mean length of episodes N-``episodes``+1..N is
    at least ``mean`` steps (Gymnasium's CartPole-v1: 100 episodes, 475 steps, its return being its
    length; :mod:`somrl.tasks.cart_pole_v1`); ``inf`` if none within the run's episodes."""

    at = _solved_at(lengths, SOLVE_EPISODES if episodes is None else int(episodes),
                    REWARD_THRESHOLD if mean is None else float(mean))
    return np.where(at > 0, at.astype(np.float64), np.inf)


def steps_to_solve(lengths: np.ndarray, episodes: int | None = None, mean: float | None = None) -> np.ndarray:
    """Each run's environment steps up to the end of the episode :func:`episodes_to_solve` finds
    (``inf`` if none)."""
    x = np.asarray(lengths, dtype=np.float64)
    x = x[None, :] if x.ndim == 1 else x
    at = episodes_to_solve(x, episodes, mean)
    c = np.cumsum(x, axis=1)
    return np.array([c[r, int(n) - 1] if np.isfinite(n) else np.inf for r, n in enumerate(at)])


HEADLINES = {"to-80": ("trials to 80 %", lambda success, lengths: trials_to_threshold(success)),
             "first-success": ("first success", lambda success, lengths: first_success(success)),
             "solved": ("episodes to solve", lambda success, lengths: episodes_to_solve(lengths))}
"""``headline -> (label, measure)``: a task's headline measure (``task.headline``), each run's trial
count (``inf``: not within the budget), from ``success[run, trial]`` and ``lengths[run, trial]``."""


def headline_trials(success: np.ndarray, headline: str = "to-80", lengths: np.ndarray | None = None) -> np.ndarray:
    """Each run's trials by the ``headline`` measure of :data:`HEADLINES` (``"solved"`` needs the
    trials' ``lengths``)."""
    if headline not in HEADLINES:
        raise ValueError(f"headline: must be one of {', '.join(HEADLINES)}, got {headline!r}")
    if headline == "solved" and lengths is None:
        raise ValueError("lengths: the 'solved' headline is a mean of the episodes' lengths; give them")
    return HEADLINES[headline][1](success, lengths)


@dataclass
class MethodSummary:
    """One method's row of a comparison table."""

    name: str
    description: str
    runs: int
    budget: int
    ultimate: float  # IQM, percent
    ultimate_ci: tuple[float, float]
    to_threshold: float  # IQM, trials (inf: not within budget)
    to_threshold_ci: tuple[float, float]
    reached: float  # share of runs that reached the threshold
    seconds_per_run: float | None
    final: float = math.nan  # IQM of the success over each run's last ULTIMATE_TRIALS trials, percent
    final_ci: tuple[float, float] = (math.nan, math.nan)
    first: float = math.inf  # IQM of each run's first successful trial (inf: not within budget)
    first_ci: tuple[float, float] = (math.inf, math.inf)
    reached_first: float = 0.0  # share of runs with a success
    solved: float = math.inf  # IQM of each run's episodes to solve (episodes_to_solve; inf: not within budget)
    solved_ci: tuple[float, float] = (math.inf, math.inf)
    solved_steps: float = math.inf  # IQM of each run's environment steps to solve
    solved_steps_ci: tuple[float, float] = (math.inf, math.inf)
    reached_solved: float = 0.0  # share of runs that solved it

    def to_dict(self) -> dict:
        def num(x):
            return None if x is None or not math.isfinite(x) else x

        return {"method": self.name, "description": self.description, "runs": self.runs, "budget": self.budget,
                "ultimate_iqm": num(self.ultimate), "ultimate_ci": [num(x) for x in self.ultimate_ci],
                "trials_to_80_iqm": num(self.to_threshold),
                "trials_to_80_ci": [num(self.to_threshold_ci[0]), num(self.to_threshold_ci[1])],
                "reached_80": self.reached, "final_iqm": num(self.final),
                "final_ci": [num(self.final_ci[0]), num(self.final_ci[1])],
                "first_success_iqm": num(self.first), "first_success_ci": [num(x) for x in self.first_ci],
                "reached_success": self.reached_first,
                "episodes_to_solve_iqm": num(self.solved), "episodes_to_solve_ci": [num(x) for x in self.solved_ci],
                "steps_to_solve_iqm": num(self.solved_steps),
                "steps_to_solve_ci": [num(x) for x in self.solved_steps_ci], "reached_solved": self.reached_solved,
                "seconds_per_run": self.seconds_per_run}


def summarise_method(name: str, description: str, success: np.ndarray, compute_seconds: float | None,
                     after: int = 500, seed: int = 0, lengths: np.ndarray | None = None) -> MethodSummary:
    """The row of one method from its ``success[run, trial]`` (and ``lengths[run, trial]``, for the
    episodes to solve)."""
    s = np.asarray(success)
    ttt = trials_to_threshold(s)
    if s.shape[1] >= after:
        ult = ultimate_after(s, after)
        ult_iqm, ult_ci = iqm(ult), stratified_bootstrap([ult], seed=seed)
    else:  # a budget shorter than ``after`` has no ultimate rate after ``after`` trials: n/a, not its last trials
        ult_iqm, ult_ci = math.nan, (math.nan, math.nan)
    if s.shape[1] == after:  # the last trials are the ultimate rate's
        final, final_ci = ult_iqm, ult_ci
    else:
        last = ultimate_after(s, s.shape[1])
        final, final_ci = iqm(last), stratified_bootstrap([last], seed=seed)
    first = first_success(s)
    solved = {}
    if lengths is not None:
        ep, st = episodes_to_solve(lengths), steps_to_solve(lengths)
        solved = {"solved": iqm(ep), "solved_ci": stratified_bootstrap([ep], seed=seed), "solved_steps": iqm(st),
                  "solved_steps_ci": stratified_bootstrap([st], seed=seed), "reached_solved": float(np.isfinite(ep).mean())}
    return MethodSummary(name, description, s.shape[0], s.shape[1], ult_iqm, ult_ci,
                         iqm(ttt), stratified_bootstrap([ttt], seed=seed), float(np.isfinite(ttt).mean()),
                         None if compute_seconds is None else float(compute_seconds) / s.shape[0], final, final_ci,
                         iqm(first), stratified_bootstrap([first], seed=seed), float(np.isfinite(first).mean()),
                         **solved)


def summarise_comparison(comparison) -> dict[str, MethodSummary]:
    """The row of every method of a :class:`~somrl.runner.compare.Comparison`, by name, in its order."""
    c = comparison
    return {n: summarise_method(n, c.configs[n].describe(), c.results[n].success, c.results[n].compute_seconds,
                                c.after, c.seed, c.results[n].lengths)
            for n in c.names}


NOT_WITHIN_BUDGET = ("*not within budget*: more than a quarter of the runs never got there within their trials, so "
                     "the interquartile mean, whose middle half of the runs then holds one that never did, is "
                     "unbounded; the next column says how many runs did.")
"""The note under a comparison table that has an unbounded IQM, saying the rule."""


def comparison_table(comparison, summaries: dict[str, MethodSummary] | None = None) -> str:
    """The comparison table, markdown (IQM over runs, 95 % stratified bootstrap intervals). A column of the
    success over each run's last :data:`~somrl.thesis.ULTIMATE_TRIALS` trials joins it when some method's
    budget is not ``after``.
    ``summaries``: :func:`summarise_comparison`'s (computed when not given)."""
    c = comparison
    summaries = summarise_comparison(c) if summaries is None else summaries

    def interval(x, ci):
        return "n/a" if math.isnan(x) else f"{x:.1f} [{ci[0]:.1f}, {ci[1]:.1f}]"

    beyond: list[bool] = []  # a method that did not get there within its budget: the rule goes under the table

    def trials(x, ci):
        if math.isinf(x):
            beyond.append(True)
            return "not within budget"
        return f"{x:.0f} [{ci[0]:.0f}, {'∞' if math.isinf(ci[1]) else f'{ci[1]:.0f}'}]"

    headline = c.task.headline
    head_measure = {"first-success": "first success (IQM) | runs with a success |",
                    "solved": "episodes to solve (IQM) | env steps to solve (IQM) | runs solved |"}.get(
        headline, "trials to 80 % (IQM) | reached 80 % |")
    longer = any(summaries[n].budget != c.after for n in c.names)
    head = f"| method | runs x trials | ultimate after {c.after} (IQM, %) | {head_measure}"
    rows = [head + (f" last {ULTIMATE_TRIALS} trials (IQM, %) |" if longer else "") + " s per run |",
            "|---|---|---|---|---|" + ("---|" if headline == "solved" else "") + ("---|" if longer else "") + "---|"]
    for n in c.names:
        m = summaries[n]
        if headline == "first-success":
            measure = f"{trials(m.first, m.first_ci)} | {100 * m.reached_first:.0f} %"
        elif headline == "solved":
            measure = (f"{trials(m.solved, m.solved_ci)} | {trials(m.solved_steps, m.solved_steps_ci)} | "
                       f"{100 * m.reached_solved:.0f} %")
        else:
            measure = f"{trials(m.to_threshold, m.to_threshold_ci)} | {100 * m.reached:.0f} %"
        secs = "" if m.seconds_per_run is None else f"{m.seconds_per_run:.2f}"
        final = f" {interval(m.final, m.final_ci)} |" if longer else ""
        rows.append(f"| {n}: {m.description} | {m.runs} x {m.budget} | {interval(m.ultimate, m.ultimate_ci)} | "
                    f"{measure} |{final} {secs} |")
    if beyond:
        rows += ["", NOT_WITHIN_BUDGET]
    return "\n".join(rows)


def comparison_json(comparison, summaries: dict[str, MethodSummary] | None = None) -> dict:
    """The comparison as plain data (``<Comparison.name>.json``, named by the request): the task, the seed,
    and each method's configuration and summary."""
    c = comparison
    summaries = summarise_comparison(c) if summaries is None else summaries
    return {"format": "somrl-comparison", "task": c.task.to_dict(), "seed": c.seed, "after": c.after,
            "methods": {n: {"config": c.configs[n].to_dict(), "method": c.configs[n].method,
                            **summaries[n].to_dict()} for n in c.names}}


def write_comparison(comparison, out_dir, summaries: dict[str, MethodSummary] | None = None) -> list:
    """The table (``<Comparison.name>.md``) and the comparison's JSON (``<Comparison.name>.json``), named by
    the request (:attr:`somrl.runner.compare.Comparison.name`), written atomically into ``out_dir``
    (created); return their paths."""

    c = comparison
    summaries = summarise_comparison(c) if summaries is None else summaries
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    md = out / f"{c.name}.md"
    write_atomic(md, (f"## {c.task.name}\n\n" + comparison_table(c, summaries) + "\n").encode())
    js = out / f"{c.name}.json"
    write_atomic(js, (json.dumps(comparison_json(c, summaries), indent=1) + "\n").encode())
    return [md, js]
