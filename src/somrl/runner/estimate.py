"""How long a command's runs will take, said before they start: the work's size (its jobs' runs, each at its
method's relative ``cost``) times this machine's measured rate, over the engine's workers.

The rate is seconds of one core per unit of a method's cost (:meth:`somrl.method.Method.cost`: a trial, a
direct map's trial weighted by its size, a network's trial weighted by a thousand), kept per method and task in
a small JSON file of this machine's (:func:`rates_path`: ``$SOMRL_CACHE_DIR``, else ``$XDG_CACHE_HOME/somrl``,
else ``~/.cache/somrl``). Each finished job updates it. Where this machine has not timed a method on a task yet,
the estimate takes the rate measured on this project's 2-core machine (:data:`PROJECT_RATES`) and says so;
and once the first run of such a job is done, a second line gives the estimate at this machine's own rate.

The library computes nothing here unless a command asks (:func:`announcing`): ``run_batch`` and the engines
called from Python neither print nor write the file."""

from __future__ import annotations

import contextlib
import json
import math
import threading
from collections.abc import Callable, Iterator
from pathlib import Path

from somrl.files import cache_dir, write_atomic

__all__ = ["announcing", "rates_path", "plan", "run_done", "plan_steps", "steps_done", "describe_seconds",
           "PROJECT_RATES", "ANNOUNCE_SECONDS"]

ANNOUNCE_SECONDS = 20.0
"""Work expected to take less than this (wall seconds) is not announced."""

PROJECT_RATES = {
    # seconds of one core per unit of cost, measured on this project's 2-core machine: Hougen's learner from the
    # Chapter 5 grid's stored compute seconds (the grid's own mix of sizes and versions), the deep peers from
    # docs/comparison.md's run times (PPO: about 10 min per 500-trial run; DQN: 15-28 min per 2000 episodes)
    "hougen": 5.0e-5,
    "hougen:small-angles": 6.3e-5,
    "hougen:large-angles": 9.8e-5,
    "hougen:two-trailers": 4.3e-5,
    "ppo": 1.2e-3,
    "dqn": 7.0e-4,
    # the step-by-step Agent on a Gymnasium environment (train --env): seconds per environment step, measured
    # on MountainCar-v0 and CartPole-v1 (about 4e-5: 2 runs of 500 MountainCar episodes, 160,000 steps, in 6.9 s)
    "agent": 4.0e-5,
}
"""The rates an estimate takes where this machine has timed nothing of the kind yet; a compiled peer without
one takes Hougen's (they run the same compiled episode)."""


def rates_path() -> Path:
    """The file of this machine's measured rates, in somrl's cache folder (:func:`somrl.files.cache_dir`)."""
    return cache_dir() / "rates.json"


def _key(job) -> str:
    return f"{job.config.method}:{job.task.name}"


def _load() -> dict:
    try:
        data = json.loads(rates_path().read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def describe_seconds(seconds: float) -> str:
    """``45 s``, ``6 min``, ``1.3 h``: a duration to a reader's precision."""
    if seconds < 90:
        return f"{max(1, round(seconds))} s"
    if seconds < 5400:
        return f"{round(seconds / 60)} min"
    return f"{seconds / 3600:.1f} h"


class _Announcer:
    """What one command has said and learned: the lines it printed, the rates its runs measured."""

    def __init__(self, say: Callable[[str], None], repeats: int, what: str) -> None:
        self.say, self.repeats, self.what = say, max(1, int(repeats)), what
        self.rates = _load()
        self.planned = False
        self.pending: dict[str, float] | None = None  # the planned work at a first guess, by key
        self.measured: dict[str, list[float]] = {}  # key -> [seconds, cost] of this command's finished runs
        self.workers = 1
        self.lock = threading.Lock()

    def rate(self, job) -> tuple[float, bool]:
        """Seconds per unit of cost, and whether it is this machine's own."""
        key = _key(job)
        if key in self.rates:
            return float(self.rates[key]), True
        method = job.config.method
        guess = PROJECT_RATES.get(key, PROJECT_RATES.get(method))
        if guess is None:
            guess = PROJECT_RATES.get(f"hougen:{job.task.name}", PROJECT_RATES["hougen"])
        return guess, False

    def plan(self, jobs, workers: int) -> None:
        """Say what ``jobs`` will take: every batch of a command, or with ``repeats`` (a tuning's settings,
        a study's trials: batches alike) the first only."""
        if not jobs or (self.planned and self.repeats > 1):
            return
        self.planned = True
        self.workers = max(1, int(workers))
        cpu, own, guessed = 0.0, True, {}
        for job in jobs:
            r, mine = self.rate(job)
            cost = job.runs * job.config.cost(job.task, job.trials)
            cpu += cost * r
            if not mine:
                own = False
                guessed[_key(job)] = guessed.get(_key(job), 0.0) + cost
        runs = sum(job.runs for job in jobs)
        cpu *= self.repeats
        wall = cpu / min(self.workers, max(1, runs))
        if not own:
            self.pending = guessed
        if wall < ANNOUNCE_SECONDS:
            return
        size = f"{runs:,} runs" + (f" per setting, {self.repeats} settings" if self.repeats > 1 else "")
        source = ("at this machine's measured rate" if own else
                  "at the rate of this project's 2-core machine; this machine's own follows its first run")
        self.say(f"estimate: {self.what}{size}, about {describe_seconds(wall)} on {self.workers} "
                 f"{'core' if self.workers == 1 else 'cores'} ({describe_seconds(cpu)} of CPU; {source})")

    def run_done(self, job, runs: int, seconds: float) -> None:
        key = _key(job)
        cost = runs * job.config.cost(job.task, job.trials)
        if cost <= 0 or seconds <= 0 or not math.isfinite(seconds):
            return
        with self.lock:
            m = self.measured.setdefault(key, [0.0, 0.0])
            m[0] += seconds
            m[1] += cost
            if self.pending and key in self.pending:
                rate = m[0] / m[1]
                left = self.pending.pop(key) * self.repeats
                if left * rate / self.workers >= ANNOUNCE_SECONDS:
                    self.say(f"estimate at this machine's rate (its first run of {job.config.method} on "
                             f"{job.task.name}): about {describe_seconds(left * rate / self.workers)} for those runs")

    def plan_steps(self, env_id: str, runs: int, probe: float, limit: float, survival: bool,
                   workers: int = 1) -> None:
        """Say what ``runs`` runs of the step-by-step Agent on ``env_id`` will take: ``probe`` environment steps
        in all at the probe's episode length, ``limit`` with every episode at its time limit. On a survival task
        (``survival``: a time-out is a success) episodes grow as the learner learns, so it takes between the
        two; on a goal task they shrink, so the probe's is the most it takes. ``workers``: processes the runs
        share."""
        key = f"agent:{env_id}"
        rate, mine = (float(self.rates[key]), True) if key in self.rates else (PROJECT_RATES["agent"], False)
        rate /= max(1, int(workers))
        high = limit if survival else probe
        if high * rate < ANNOUNCE_SECONDS:
            return
        source = "this machine's measured rate" if mine else "the rate of this project's 2-core machine"
        if survival:
            span = (f"{probe:,.0f} to {limit:,.0f} environment steps (episodes as long as the probe's, up to all at "
                    f"the time limit as it learns to last), about {describe_seconds(probe * rate)} to "
                    f"{describe_seconds(limit * rate)}")
        else:
            span = (f"at most {probe:,.0f} environment steps (episodes as long as the probe's random ones; shorter "
                    f"as it learns to reach the goal), at most about {describe_seconds(probe * rate)}")
        how = "one after another" if workers <= 1 else f"on {workers} processes"
        self.say(f"estimate: {runs:,} runs {how}, {span} ({source}: {1 / (rate * workers):,.0f} steps per second"
                 f"{' per process' if workers > 1 else ''})")

    def steps_done(self, env_id: str, steps: int, seconds: float) -> None:
        if steps > 0 and seconds > 0:
            m = self.measured.setdefault(f"agent:{env_id}", [0.0, 0.0])
            m[0] += seconds
            m[1] += steps

    def save(self) -> None:
        """This command's measured rates into the machine's file (an average with what it held)."""
        if not self.measured:
            return
        rates = _load()
        for key, (seconds, cost) in self.measured.items():
            mine = seconds / cost
            rates[key] = mine if key not in rates else 0.5 * (float(rates[key]) + mine)
        path = rates_path()
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            write_atomic(path, (json.dumps(rates, indent=1, sort_keys=True) + "\n").encode())
        except OSError:  # a read-only home: the estimates stay at their first guess
            pass


_CURRENT: _Announcer | None = None
"""The command's announcer (a process-wide slot, not a context variable: the engines' worker threads report to
it, and a thread starts with an empty context)."""


@contextlib.contextmanager
def announcing(say: Callable[[str], None], repeats: int = 1, what: str = "") -> Iterator[None]:
    """Within the block, the engines' work is announced through ``say(line)`` before it starts (once: the
    first batch the block runs, ``repeats`` times over where the command runs that many like it, a tuning's
    settings), and the rates its runs measure are kept for this machine's next estimate."""
    global _CURRENT
    announcer, before = _Announcer(say, repeats, what), _CURRENT
    _CURRENT = announcer
    try:
        yield
    finally:
        _CURRENT = before
        announcer.save()


def plan(jobs, workers: int) -> None:
    """The engine's hook before it runs ``jobs`` on ``workers`` (nothing outside :func:`announcing`)."""
    if _CURRENT is not None:
        _CURRENT.plan(jobs, workers)


def run_done(job, runs: int, seconds: float) -> None:
    """The engine's hook when ``runs`` runs of ``job`` finished in ``seconds`` of one core."""
    if _CURRENT is not None:
        _CURRENT.run_done(job, runs, seconds)


def plan_steps(env_id: str, runs: int, probe: float, limit: float, survival: bool, workers: int = 1) -> None:
    """The Agent's hook before its runs on a Gymnasium environment (nothing outside :func:`announcing`)."""
    if _CURRENT is not None:
        _CURRENT.plan_steps(env_id, runs, probe, limit, survival, workers)


def steps_done(env_id: str, steps: int, seconds: float) -> None:
    """The Agent's runs on ``env_id`` took ``seconds`` for ``steps`` environment steps."""
    if _CURRENT is not None:
        _CURRENT.steps_done(env_id, steps, seconds)
