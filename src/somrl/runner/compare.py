"""A fair comparison of learning speed: Hougen's versions and the peers on the same task.

Every method (:mod:`somrl.peers`) learns the same task from the same start states (run ``i`` of each
uses the start stream of :func:`somrl.seeds.generators`), is told only each trial's outcome,
and is measured the same way (:mod:`somrl.report.comparison` summarises a :class:`Comparison`).

A method enters with one or both of two settings (:data:`SETTINGS`):
* **as published** (entry name ``<method>``): the thesis's versions at the size where the thesis's
  own table has their best ultimate success rate on the task's case (:func:`best_units`), with
  somrl's calibrated configuration (``somrl.configure``, fitted to the thesis's tables); the peers
  with their defaults (ASE/ACE the 1983 paper's parameters, BOXES the original's K 20 and DK 0.99),
  on a task's own boxes where it has them (:meth:`somrl.peers.base.BoxPeer.published`: the cart-pole's 162);
  the deep peers with stable-baselines3's defaults;
* **tuned** (entry name ``<method>:tuned``): the best setting of the shared tuning budget, the same
  search for every method (:mod:`somrl.calibrate.tuning`), as shipped with the package
  (:func:`tuned_entry`). The deep peers are not tuned; a method with no
  shipped tuning on the task enters as published only (:attr:`Comparison.untuned` lists them).

Hougen's versions enter a third time, with the *other critic* (``LearnerConfig.critic``): as published
with the relative critic where the task's own is the thesis's (every shipped task: ``v2:relative-critic``),
and with the thesis's rule where a task's own is the relative critic (``v2:task-critic``), so that a
table always shows both.

Each method's batch is a cell of a result store when one is given, so a comparison resumes.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from somrl.data import tuned_result
from somrl.learner.config import best_units
from somrl.peers import (
    deep,  # deep.baselines_available, looked up when called
    entries,
    entry_class,
    published_config,
)
from somrl.runner.batch import BatchResult
from somrl.runner.grid import compute_batches
from somrl.stats import moving_success_rate
from somrl.tasks import Task, get_task

__all__ = ["COMPARE_METHODS", "DEFAULT_METHODS", "SETTINGS", "check_methods", "check_settings", "split_entry",
           "entry_name", "comparison_entries", "comparison_configs", "tuned_entry", "runnable_defaults", "best_units", "method_entry", "Comparison",
           "compare", "curves"]

COMPARE_METHODS = tuple(entries())
"""The names ``somrl compare --methods`` takes: every method's entries (:meth:`somrl.method.Method.entries`:
a version of Hougen's system, or a peer)."""
DEFAULT_METHODS = ("v2", "v6", "boxes", "ase-ace", "sarsa", "dqn", "ppo")


DEEP = ("dqn", "ppo")
"""The methods that need stable-baselines3 (the ``[baselines]`` extra)."""


SETTINGS = ("published", "tuned", "task-critic", "relative-critic")
"""A method's settings in a comparison: as published, tuned by the shared budget, or (Hougen's versions)
as published with the thesis's critic or with the relative one (module docstring). Each method has those of
its class's ``settings`` (:attr:`somrl.method.Method.settings`)."""
CHOICES = {"published": ("published",), "tuned": ("tuned",), "both": ("published", "tuned"),
           "critic": ("critic",), "all": ("published", "tuned", "critic")}
"""``--settings``: the settings each choice enters (``critic``: Hougen's versions with the other critic
than the task's own)."""


def other_critic(task: Task) -> str:
    """The critic setting that is not ``task``'s own: ``"relative-critic"`` where the task's default is
    the thesis's critic (every shipped task), ``"task-critic"`` where it is the relative critic
    (``task.learner_set``)."""
    return "task-critic" if task.learner_set.get("critic", "task") == "relative" else "relative-critic"


def split_entry(name: str) -> tuple[str, str]:
    """``(method, setting)`` of an entry name: ``"v2"`` is v2 as published, ``"v2:tuned"`` v2 tuned
    (``"v2:published"`` is also v2 as published); a setting must be one of the entry's class's
    (:attr:`somrl.method.Method.settings`)."""
    method, sep, setting = str(name).partition(":")
    if method not in COMPARE_METHODS:
        raise ValueError(f"methods: must be among {', '.join(COMPARE_METHODS)} (optionally with :SETTING, "
                         f"SETTING one of {', '.join(SETTINGS)}), got {name!r}")
    if not sep:
        return method, "published"
    if setting not in SETTINGS:
        raise ValueError(f"methods: the setting after ':' must be one of {', '.join(SETTINGS)}, got {name!r}")
    cls = entry_class(method)
    if setting not in cls.settings:
        why = (f"the {cls.label} entries have {', '.join(cls.settings)} only" if setting != "tuned" else
               f"{cls.label} enters with its published defaults only")
        raise ValueError(f"methods: {method} has no {setting} setting ({why}); give {method} alone")
    return method, setting


def entry_name(method: str, setting: str) -> str:
    """The entry name of ``method`` with ``setting`` (the inverse of :func:`split_entry`)."""
    return method if setting == "published" else f"{method}:{setting}"


def check_settings(settings) -> tuple[str, ...]:
    """``settings`` as a tuple of ``"published"``, ``"tuned"`` and ``"critic"`` (Hougen's versions with
    the other critic, :func:`other_critic`): one of :data:`CHOICES` (``"both"``: published and tuned;
    ``"all"``: the three), or a sequence of those three."""
    if isinstance(settings, str):
        if settings not in CHOICES:
            raise ValueError(f"settings: must be one of {', '.join(CHOICES)}, got {settings!r}")
        settings = CHOICES[settings]
    out = tuple(dict.fromkeys(settings))
    if not out or any(x not in CHOICES["all"] for x in out):
        raise ValueError(f"settings: must be one of {', '.join(CHOICES)}, got {settings!r}")
    return out


def check_methods(names: Sequence[str]) -> list[str]:
    """``names`` checked: at least one, each a comparison method (optionally ``method:setting``),
    and the deep ones installed."""
    names = list(names)
    if not names:
        raise ValueError(f"methods: give at least one of {', '.join(COMPARE_METHODS)}")
    methods = [split_entry(m)[0] for m in names]
    if any(m in DEEP for m in methods) and not deep.baselines_available():
        raise ValueError("methods: dqn and ppo need stable-baselines3; install the baselines extra "
                         "(pip install 'somrl[baselines]') or leave them out")
    return names


def comparison_entries(task: Task, names: Sequence[str], settings="all") -> tuple[list[str], list[str]]:
    """The entries of a comparison of ``names`` on ``task`` with ``settings``, and the methods left
    as published only because they have no tuned setting on ``task`` (the deep peers, and any method
    the package ships no tuning for on the task).

    A name with a setting (``"v2:tuned"``) is that entry alone; asking for a tuned setting that is not
    shipped is a ``ValueError``. A bare name gets every setting of ``settings`` it has, in order."""

    settings = check_settings(settings)
    entries: list[str] = []
    untuned: list[str] = []
    for name in check_methods(names):
        method, setting = split_entry(name)
        cls = entry_class(method)
        has_tuned = "tuned" in cls.settings and tuned_result(method, task.name) is not None
        if ":" in name:
            if setting == "tuned" and not has_tuned:
                raise ValueError(f"methods: no tuned setting of {method} on {task.name} is shipped; tune it "
                                 f"(somrl tune --method {method} --task {task.name}) or ask for {method} as published")
            wanted = [setting]
        else:
            critics = other_critic(task) in cls.settings
            wanted = [x for x in settings if x == "published" or (x == "tuned" and has_tuned)
                      or (x == "critic" and critics)]
            wanted = [other_critic(task) if x == "critic" else x for x in wanted]
            if "tuned" in settings and not has_tuned:
                untuned.append(method)
            if not wanted:  # tuned (or the other critic) only, and none: as published, said in ``untuned``
                wanted = ["published"]
        entries += [entry_name(method, x) for x in wanted]
    return list(dict.fromkeys(entries)), list(dict.fromkeys(untuned))


def runnable_defaults() -> tuple[list[str], list[str]]:
    """``DEFAULT_METHODS`` split into those this install can run and those it cannot (the deep
    methods without stable-baselines3)."""

    deep_ok = deep.baselines_available()
    kept = [m for m in DEFAULT_METHODS if deep_ok or m not in DEEP]
    return kept, [m for m in DEFAULT_METHODS if m not in kept]


def tuned_entry(method: str, task):
    """The configuration ``method`` (an entry name) enters as *tuned* on ``task`` (a name or a task): the best
    setting of its shipped tuning result (:func:`somrl.data.tuned_result`, the shared budget of
    :mod:`somrl.calibrate.tuning`), exactly as it was scored (its ``best_config``); ``None`` when none
    is shipped."""

    data = tuned_result(method, task if isinstance(task, str) else task.name)
    if data is None:
        return None
    return entry_class(method).from_dict(data["best_config"])


def method_entry(name: str, task: Task):
    """The configuration the entry ``name`` (``method`` or ``method:setting``, :func:`split_entry`)
    enters the comparison on ``task`` with: its class's :meth:`~somrl.method.Method.published`, or the
    shipped tuned setting."""

    method, setting = split_entry(name)
    if setting == "tuned":
        config = tuned_entry(method, task)
        if config is None:
            raise ValueError(f"methods: no tuned setting of {method} on {task.name} is shipped")
        return config
    return published_config(method, task, setting)


@dataclass
class Comparison:
    """The outcomes of every method on one task, as data. The statistics, the table and its files
    are the report's (:mod:`somrl.report.comparison`: ``summarise_comparison``, ``comparison_table``,
    ``write_comparison``), the curves the plots' (:func:`somrl.plots.curves.comparison_result_figure`)."""

    task: Task
    names: list[str]
    configs: dict[str, object]
    results: dict[str, BatchResult]
    seed: int
    after: int = 500
    untuned: list[str] = field(default_factory=list)
    """Methods asked for tuned that entered as published only (no tuned setting on the task)."""

    @property
    def request(self) -> dict:
        """What determines the comparison's numbers, as plain data: the task's fields, the seed, and each
        entry's configuration, runs and trials (in the comparison's order)."""
        return {"task": self.task.to_dict(), "seed": self.seed, "after": self.after,
                "entries": [[n, self.configs[n].to_dict(), self.results[n].runs, self.results[n].trials]
                            for n in self.names]}

    @property
    def name(self) -> str:
        """The stem of the comparison's files, named by the request so that another comparison on the same task
        never replaces them: ``compare-<task>-<10 hex digits of the request's SHA-256>`` (the same request,
        re-run, writes the same files)."""
        text = json.dumps(self.request, sort_keys=True, separators=(",", ":"), default=str)
        return f"compare-{self.task.name}-{hashlib.sha256(text.encode()).hexdigest()[:10]}"


RUNS = 30
"""Runs per method when a comparison is not told otherwise."""


def _per_entry(values: dict[str, int], entries: list[str], what: str) -> dict[str, int]:
    """``{entry: value}`` from values keyed by method (every entry of that method) or by entry (that
    entry; it wins over its method's)."""
    methods = {split_entry(e)[0] for e in entries}
    unknown = sorted(k for k in values if k not in entries and k not in methods)
    if unknown:
        raise ValueError(f"{what}: {', '.join(unknown)} not among the methods compared")
    out = {e: values[split_entry(e)[0]] for e in entries if split_entry(e)[0] in values}
    return out | {e: values[e] for e in entries if e in values}


def _changed(config, fields: dict, method: str):
    """``config`` (of ``method``, as the comparison names it) with ``fields`` set, validated; an
    unknown field names the allowed ones."""

    allowed = [f.name for f in dataclasses.fields(config) if f.name not in ("version",)]
    unknown = sorted(set(fields) - set(allowed))
    if unknown:
        raise ValueError(f"set: unknown field(s) {unknown} of {method}; allowed: {', '.join(allowed)}")
    return config.replace(**fields)


def comparison_configs(task: Task, methods: Sequence[str], settings="all", changes: dict[str, dict] | None = None
                       ) -> tuple[list[str], dict[str, object], list[str]]:
    """The entries of a comparison (:func:`comparison_entries`), the configuration of each
    (:func:`method_entry`, with ``changes`` set on every entry of their method) and the methods left
    as published only: all that :func:`compare` checks before it runs anything."""
    names, untuned = comparison_entries(task, list(dict.fromkeys(methods)), settings)
    changes = dict(changes or {})
    unknown = sorted(set(changes) - {split_entry(n)[0] for n in names})
    if unknown:
        raise ValueError(f"set: {', '.join(unknown)} not among the methods compared")
    configs = {n: method_entry(n, task) for n in names}
    for n in names:
        fields = changes.get(split_entry(n)[0])
        if fields:
            configs[n] = _changed(configs[n], fields, split_entry(n)[0])
    return names, configs, untuned


def compare(task: str | Task, methods: Sequence[str] = DEFAULT_METHODS, runs: int | dict[str, int] = RUNS,
            budgets: dict[str, int] | None = None, seed: int = 0, store=None, threads: int | None = None,
            progress: Callable[[int], None] | None = None, engine=None, after: int = 500,
            settings="all", changes: dict[str, dict] | None = None) -> Comparison:
    """Every entry's runs on ``task``: each method of ``methods`` with each of ``settings`` it has
    (:func:`comparison_entries`; ``"all"``: as published, tuned and, for Hougen's versions, with the other
    critic), ``runs`` (or ``runs[key]``) runs
    of ``budgets[key]`` trials (default: the task's trials), a key being a method (all its entries) or
    an entry (``"v2:tuned"``); an entry ``runs`` leaves out gets :data:`RUNS`. The ultimate rate is
    measured after ``after`` trials. ``changes``: ``{method: {field: value}}`` set on every entry of
    that method (as published and tuned; ``{"ase-ace": {"gamma": 1.0}}``), validated as the
    method's configuration."""
    task = get_task(task)
    names, configs, untuned = comparison_configs(task, methods, settings, changes)
    budgets = _per_entry(budgets or {}, names, "budget")
    counts = _per_entry(runs if isinstance(runs, dict) else {}, names, "runs")
    if not isinstance(runs, dict):
        counts = {n: runs for n in names}
    batches = [(task, configs[n], int(counts.get(n, RUNS)), int(budgets.get(n, task.trials)), seed) for n in names]
    results = compute_batches(batches, store, threads, progress, engine)
    return Comparison(task, names, configs, dict(zip(names, results)), int(seed), int(after), untuned)


curves = moving_success_rate
"""The success rate (percent) over the last ``window`` trials at each trial, mean over runs
(:func:`somrl.stats.moving_success_rate`)."""
