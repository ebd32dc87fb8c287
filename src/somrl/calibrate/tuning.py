"""One tuning budget for every method: the same search for Hougen's versions and the classic peers.

``somrl compare`` enters every method twice: *as published* (Hougen's versions with the thesis's
calibration, the peers with their published values) and *tuned*, by the search of :func:`tune`,
the same for every method:

* **the same budget**: exactly ``budget`` settings of the method's open parameters
  (:data:`somrl.calibrate.methods.TUNING_SPACES`), drawn by Optuna's TPE (multivariate, seeded from ``seed``; the first
  :data:`STARTUP` settings are random draws, as TPE's default). The first setting is always the
  method's *as published* configuration (:func:`published_params`: the peer's published values,
  :func:`somrl.peers.published_config`; the thesis calibration of ``somrl.configure`` at the
  thesis's best size), so the search includes it
  and the best is never worse than it;
* **the same seeds**: every setting is scored on ``runs`` runs of ``trials`` trials on the tuning
  seed (1 by default; never 0, the seed of the comparison's table), the same runs for every
  setting and every method (run i starts from the same states);
* **the same score**, the comparison's headline on the task (``task.headline``): on the truck the
  trials to 80 % (:func:`somrl.report.comparison.trials_to_threshold`: each run's first trial whose
  last-50-trial success is >= 80 %), on the cart-pole the 1983 paper's measure, the first trial
  that balances the pole (:func:`somrl.report.comparison.first_success`): the median over the
  runs, a run that never gets there counted as
  ``trials + 1``, so that a setting most of whose runs never get there still ranks below one that
  gets more of them there (lower is better). Settings with the same score are ranked by the runs
  that got there (more first), then by the mean success over each run's last 50 trials (higher
  first), then by their order (the as-published setting wins a tie).

The search runs in an Optuna study, in memory or, with ``study`` a path, in a journal file, as
the calibration studies do (:mod:`somrl.calibrate.study`, whose lock and file helpers it uses): a
study killed at any moment loses only the setting in progress, and the same call resumes it, adding
only the settings that are missing to make up the budget; a larger budget later adds only the new
ones. The sampler is seeded afresh for each setting from (``seed``, settings finished), so a study
made in several sessions draws exactly what one session draws: the first ``budget`` settings of a
larger study are those of a study of ``budget`` settings. A study file holds one method, task,
runs, trials and seed; it is refused with others.

The deep methods (DQN, PPO) are not tuned here: they enter the comparison with stable-baselines3's
defaults.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from somrl.calibrate.journal import (
    check_study_file,
    complete_trials,
    fail_interrupted,
    interrupt,
    locked,
    make_folder,
    open_search,
    release_study_files,
    tpe_sampler,
)
from somrl.calibrate.methods import (
    TUNING_SPACES,
    TUNING_VERSION,
    check_method,
    fields_of,
    published_params,
    tuned_config,
)
from somrl.calibrate.study import REPORT_SEED
from somrl.data import tuned_result
from somrl.fields import check_integer
from somrl.files import check_writable
from somrl.peers import entry_method
from somrl.thesis import ULTIMATE_TRIALS

__all__ = ["STARTUP", "TuneResult", "TunedSetting", "tune", "setting_score", "shipped_tuning", "shipped_config"]

STUDY_NAME = "somrl-tuning"
STARTUP = 10
"""Settings TPE draws at random before it models the scores (Optuna's default); the as-published
setting is the first of them."""

def setting_score(success, trials: int, headline: str = "to-80", lengths=None) -> tuple[float, int, float]:
    """``(score, reached, final)`` of one setting's runs (``success``: runs x trials): the median
    over the runs of the task's headline trials (:func:`somrl.report.comparison.headline_trials`:
    the trials to 80 %, or on the cart-pole the first balanced trial; a run that never gets there
    counts ``trials + 1``), the runs that got there, and the mean success over each run's last 50
    trials (percent)."""
    import numpy as np

    from somrl.report.comparison import headline_trials

    s = np.asarray(success, dtype=np.float64)
    to = headline_trials(s, headline, lengths)
    reached = int(np.isfinite(to).sum())
    score = float(np.median(np.where(np.isfinite(to), to, trials + 1)))
    final = float(100.0 * s[:, -ULTIMATE_TRIALS:].mean())
    return score, reached, final


# ---------------------------------------------------------------- results
@dataclass
class TunedSetting:
    """One setting of a search: its study trial ``number``, its configuration ``fields`` and its score
    (with the runs that reached 80 % and their final success, the tie-breakers)."""

    number: int
    fields: dict
    score: float
    reached: int
    final: float

    @property
    def key(self) -> tuple:
        return (self.score, -self.reached, -self.final, self.number)

    def to_dict(self) -> dict:
        return {"number": self.number, "fields": dict(self.fields), "score": self.score, "reached": self.reached,
                "final": self.final}

    @classmethod
    def from_dict(cls, d: dict) -> TunedSetting:
        return cls(int(d["number"]), dict(d["fields"]), float(d["score"]), int(d["reached"]), float(d["final"]))


@dataclass
class TuneResult:
    """A search's outcome: the best setting, the as-published one and every setting, in order.

    ``best_fields`` are the fields to give :func:`tuned_config` (``best_config`` is the whole
    configuration they make); scores are the median trials by the task's ``headline`` (the trials to
    80 %, or the first success) over ``runs`` runs of ``trials``
    trials on ``seed``, a run that never gets there counted ``trials + 1`` (lower is better).

    ``entry`` is what was tuned: a peer's name or a version of Hougen's (``"v2"``), the names
    ``somrl tune --method`` and ``somrl compare --methods`` take; :attr:`method` is the method's one name
    (the result store's: ``"hougen"`` for ``"v2"``). Files written before this carry the entry under
    ``"method"`` alone, and load unchanged (:meth:`from_dict`)."""

    entry: str
    task: str
    budget: int
    runs: int
    trials: int
    seed: int
    best_fields: dict
    best_score: float
    published_fields: dict
    published_score: float
    best_config: dict
    settings: list[TunedSetting] = field(default_factory=list)
    space: str = TUNING_VERSION
    headline: str = "to-80"

    @property
    def headline_label(self) -> str:
        """What the scores count: "trials to 80 %" or "first success" (the task's headline)."""
        from somrl.report.comparison import HEADLINES

        return HEADLINES[self.headline][0]

    @property
    def method(self) -> str:
        """The method's one name (:func:`somrl.peers.entry_method`: ``"hougen"`` for ``"v2"``)."""
        return entry_method(self.entry)

    @property
    def best(self) -> TunedSetting:
        return min(self.settings, key=lambda s: s.key)

    def to_dict(self) -> dict:
        return {"entry": self.entry, "method": self.method, "task": self.task, "space": self.space, "budget": self.budget,
                "runs": self.runs, "trials": self.trials, "seed": self.seed,
                "headline": self.headline,
                "scoring": f"median over runs of the {self.headline_label} (a run that never gets there: trials + 1)",
                "best_fields": dict(self.best_fields), "best_score": self.best_score,
                "published_fields": dict(self.published_fields), "published_score": self.published_score,
                "best_config": dict(self.best_config), "settings": [s.to_dict() for s in self.settings]}

    @classmethod
    def from_dict(cls, d: dict) -> TuneResult:
        # the key migration: a file without "entry" holds the entry under "method" (every shipped file)
        return cls(d.get("entry", d["method"]), d["task"], int(d["budget"]), int(d["runs"]), int(d["trials"]), int(d["seed"]),
                   dict(d["best_fields"]), float(d["best_score"]), dict(d["published_fields"]),
                   float(d["published_score"]), dict(d["best_config"]),
                   [TunedSetting.from_dict(s) for s in d["settings"]], d.get("space", TUNING_VERSION),
                   d.get("headline", "to-80"))

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2) + "\n"


# ---------------------------------------------------------------- the shipped results
def shipped_tuning(method: str, task) -> TuneResult | None:
    """The shipped result of the shared tuning budget for ``method`` on ``task`` (a name or a
    :class:`~somrl.tasks.Task`; :func:`somrl.data.tuned_result`), or ``None`` when the package
    holds none for them."""

    data = tuned_result(method, task if isinstance(task, str) else task.name)
    return None if data is None else TuneResult.from_dict(data)


def shipped_config(method: str, task):
    """The configuration ``method`` enters the comparison with as *tuned* on ``task``
    (:func:`somrl.runner.compare.tuned_entry`, which reads the shipped result's ``best_config``, the
    setting exactly as it was scored); ``None`` when none is shipped. A test checks that every
    shipped ``best_config`` is still what :func:`tuned_config` makes of its ``best_fields``, so that
    a change of the calibrated defaults beneath a tuned setting is caught rather than shipped."""
    from somrl.runner.compare import tuned_entry

    return tuned_entry(check_method(method), task)


# ---------------------------------------------------------------- the search
def _spec(method: str, task, runs: int, trials: int, seed: int) -> dict:
    spec = {"space": TUNING_VERSION, "method": method, "task": task.to_dict(), "runs": int(runs),
            "trials": int(trials), "seed": int(seed)}
    if task.headline != "to-80":  # the truck's studies keep the spec they were made with
        spec["headline"] = task.headline
    return spec


def check_tune(method, task, budget: int, runs: int, trials: int | None, seed: int, threads: int | None = None,
               study=None) -> int:
    """Every argument of :func:`tune` checked, before any work: one :class:`ValueError` naming the field, and
    the study file's folder tried (``somrl.files.check_writable``). Returns the trials per run."""
    from somrl.tasks import get_task

    trials = _check(method, budget, runs, trials, seed, threads, get_task(task))
    if study is not None:
        check_writable(check_study_file(study), "study", make_folders=True)
    return trials


def _check(method, budget, runs, trials, seed, threads, task):
    from somrl.runner.batch import check_count, check_run_arguments

    check_method(method)
    check_integer("budget", budget, "an integer >= 1 (settings to try)", lo=1, plain=True)
    check_count("runs", runs)
    trials = task.trials if trials is None else trials
    check_count("trials", trials)
    if trials < ULTIMATE_TRIALS:
        raise ValueError(f"trials: must be >= {ULTIMATE_TRIALS} (the window of the trials to 80 %), got {trials}")
    check_integer("seed", seed, "an integer >= 0", lo=0, plain=True)
    if seed == REPORT_SEED:
        raise ValueError(f"seed: {REPORT_SEED} is the seed of the comparison's table; tune on another (default 1)")
    check_run_arguments(threads=threads)
    return int(trials)


def _open(path: Path, spec: dict, published: dict):
    """The tuning study at ``path``, created with ``spec`` (and the as-published setting queued),
    or loaded: one whose spec differs is refused."""
    return open_search(path, STUDY_NAME, "tuning", spec, TUNING_VERSION, "tuning spaces", published, "minimize",
                       lambda d: f"{d['method']} on {d['task'].get('name')}, {d['runs']} runs of {d['trials']} "
                                 f"trials, seed {d['seed']}")


def _search(study, method, task, budget, runs, trials, seed, threads, engine, progress, on_setting, finished):
    """Add settings to ``study`` until it holds ``budget`` finished ones."""
    from somrl.runner.grid import compute_batches

    for params, _ in fail_interrupted(study):  # a killed session's setting: scored again first
        study.enqueue_trial(params)
    done = len(complete_trials(study))
    missing = max(0, budget - done)
    space = TUNING_SPACES[method]
    for k in range(missing):
        study.sampler = tpe_sampler(STARTUP, seed, done + k)
        trial = study.ask()
        fields = space(trial, task)
        config = tuned_config(method, task, fields)
        on_runs = (lambda n, k=k: progress(k * runs + n, missing * runs)) if progress else None
        res = compute_batches([(task, config, runs, trials, seed)], threads=threads, progress=on_runs,
                              engine=engine)[0]
        score, reached, final = setting_score(res.success, trials, task.headline, res.lengths)
        trial.set_user_attr("fields", fields)
        trial.set_user_attr("reached", reached)
        trial.set_user_attr("final", final)
        study.tell(trial, score)
        finished[0] += 1
        if on_setting:
            on_setting(TunedSetting(trial.number, fields, score, reached, final))


def _result(study, method, task, budget, runs, trials, seed, published: dict) -> TuneResult:
    settings = [TunedSetting(t.number, dict(t.user_attrs["fields"]), float(t.value), int(t.user_attrs["reached"]),
                             float(t.user_attrs["final"])) for t in complete_trials(study)[:budget]]
    first = next((s for s in settings if s.fields == published), settings[0])
    best = min(settings, key=lambda s: s.key)
    return TuneResult(method, task.name, budget, runs, trials, seed, best.fields, best.score, first.fields,
                      first.score, tuned_config(method, task, best.fields).to_dict(), settings,
                      headline=task.headline)


def tune(method: str, task, budget: int, runs: int, trials: int | None = None, seed: int = 1,
         study: str | Path | None = None, engine=None, threads: int | None = None,
         progress: Callable[[int, int], None] | None = None,
         on_setting: Callable[[TunedSetting], None] | None = None) -> TuneResult:
    """Search ``budget`` settings of ``method`` on ``task`` (the module docstring says how).

    Parameters
    ----------
    method:
        One of :data:`TUNED_METHODS` (``v2``, ``v6``, ``boxes``, ``ase-ace``, ``sarsa``).
    task:
        A task name or :class:`somrl.tasks.Task`.
    budget:
        Settings in the search, in total: a resumed study adds only those it is missing (one that
        holds more reports its first ``budget``).
    runs, trials:
        Each setting's runs, of ``trials`` trials each (default: the task's), on ``seed``.
    seed:
        The tuning seed, of the runs and of the sampler (1; 0 is the comparison's, refused).
    study:
        ``None``: an in-memory study; a path: an Optuna journal file, created or resumed.
    engine, threads:
        Where the runs are computed (:func:`somrl.runner.engines.run_many`): an entered engine, or
        ``threads`` local threads (default: all cores).
    progress:
        ``progress(done, total)``: runs finished of those this call computes.
    on_setting:
        Called with each :class:`TunedSetting` as it is scored.

    Ctrl-C in a study file raises :class:`somrl.errors.Interrupted` once the finished settings are
    safe in the journal (a new study that finished none is removed).
    """
    import optuna

    from somrl.tasks import get_task

    task = get_task(task)
    trials = _check(method, budget, runs, trials, seed, threads, task)
    published = published_params(method, task)
    published_fields = fields_of(method, task, published)
    args = (method, task, budget, runs, trials, seed, threads, engine, progress, on_setting)
    if study is None:
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        st = optuna.create_study(direction="minimize")
        st.enqueue_trial(published)
        _search(st, *args, [0])
        return _result(st, method, task, budget, runs, trials, seed, published_fields)
    path = check_study_file(study)
    new = not path.exists() or path.stat().st_size == 0
    if new:
        make_folder(path)
    finished = [0]
    spec = _spec(method, task, runs, trials, seed)
    try:
        with locked(path):
            try:
                st = _open(path, spec, published)
                _search(st, *args, finished)
            except ValueError:
                if new:
                    release_study_files(path)
                raise
            return _result(st, method, task, budget, runs, trials, seed, published_fields)
    except KeyboardInterrupt:
        raise interrupt(path, new, finished[0]) from None
