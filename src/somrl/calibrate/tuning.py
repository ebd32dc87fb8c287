"""One tuning budget for every method: the same search for Hougen's versions and the classic peers.

``somrl compare`` enters every method twice: *as published* (Hougen's versions with the thesis's
calibration, the peers with their published values) and *tuned*, by the search of :func:`tune`,
the same for every method:

* **the same budget**: exactly ``budget`` settings of the method's open parameters
  (:data:`TUNING_SPACES`), drawn by Optuna's TPE (multivariate, seeded from ``seed``; the first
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
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from somrl.calibrate.journal import (
    fail_interrupted,
    interrupt,
    locked,
    make_folder,
    open_journal,
    release_study_files,
    stored_spec,
)
from somrl.calibrate.space import WIDTHS
from somrl.calibrate.study import REPORT_SEED
from somrl.data import tuned_result
from somrl.fields import check_integer
from somrl.learner.config import word_range
from somrl.learner.presets import configure
from somrl.peers import entry_version, method_config, published_config
from somrl.thesis import ULTIMATE_TRIALS

__all__ = ["TUNING_SPACES", "TUNED_METHODS", "TUNING_VERSION", "STARTUP", "TuneResult", "TunedSetting", "tune",
           "published_params", "tuned_config", "setting_score", "shipped_tuning", "shipped_config"]

TUNING_VERSION = "somrl-tuning-2"
"""Name of the tuning spaces below. A study made with other spaces is refused; change it whenever a
parameter, a range or a mapping of :data:`TUNING_SPACES` changes."""

STUDY_NAME = "somrl-tuning"
STARTUP = 10
"""Settings TPE draws at random before it models the scores (Optuna's default); the as-published
setting is the first of them."""

DEEP = ("dqn", "ppo")


def _horizon(x: float) -> float:
    """A decay ``1 - 1/h`` of a horizon ``h`` steps, to 6 decimals (so that 10 steps read 0.9)."""
    return round(1.0 - 1.0 / x, 6)


def _decoder(trial, task, fields: dict, units: int) -> dict:
    """On a task with boxes of its own (the cart-pole's 162), the decoder of a method on fixed
    boxes (BOXES, ASE/ACE, Hougen's version 2) is searched too: ``boxes`` ``"task"`` (its
    thresholds; ``units`` is then unused and set to its default ``units``, so that one decoder is
    one configuration) or ``"grid"`` (``units`` intervals per input)."""
    if task.box_table is None:
        return fields
    boxes = trial.suggest_categorical("boxes", ["task", "grid"])
    if boxes == "task":
        fields["units"] = units
    return fields | {"boxes": boxes}


PEER_UNITS = 6
"""The box peers' default ``units`` (:class:`somrl.peers.boxes.BoxesConfig`, :class:`somrl.peers.ase.AseAceConfig`)."""


def _boxes(trial, task) -> dict:
    """BOXES: K (``trust``) 0.5-500, log; dk (``decay``) 0.8-1 (1: no ageing); the ``merit``, the
    original's ``"life"`` or the ``"outcome"``; ``units`` 4-16 intervals per input (and the decoder,
    :func:`_decoder`)."""
    return _decoder(trial, task, {"units": trial.suggest_int("units", 4, 16),
                                  "trust": trial.suggest_float("trust", 0.5, 500.0, log=True),
                                  "decay": trial.suggest_float("decay", 0.8, 1.0),
                                  "merit": trial.suggest_categorical("merit", ["life", "outcome"])}, PEER_UNITS)


ASE_ALPHA = 1000.0
"""ASE/ACE's ``alpha`` while it is tuned: the 1983 value, held (see :func:`_ase_ace`)."""


def _ase_ace(trial, task) -> dict:
    """ASE/ACE: the ACE's discount ``gamma`` 0.8-1.0; the ASE's eligibility decay ``delta`` and the
    ACE's trace decay ``lam`` as horizons 1/(1 - x) of 2-1000 steps, log (0.5-0.999: the 1983
    values, 0.9 and 0.8, are horizons of 10 and 5 steps, and a truck trial lasts 190-950 steps);
    the noise ``sigma`` 1e-4-100, log, with ``alpha`` held at 1000; ``units`` 4-16 (and the decoder,
    :func:`_decoder`).

    sigma and alpha are one axis: the ASE acts by sign(w + sigma n), n ~ N(0, 1), and its weights
    start at 0 and move by alpha r^ e, where neither r^ (the critic's) nor e depends on w; so w is
    alpha times what it would be with alpha = 1, and the decisions depend on sigma / alpha only.
    Searching both would spend the budget on a line of identical learners; sigma is searched on a
    log scale at the published alpha (alpha = 100, sigma = 0.1 is sigma = 1 here).
    The critic's rate ``beta`` stays at the published 0.5."""
    return _decoder(trial, task, {"units": trial.suggest_int("units", 4, 16),
                                  "gamma": trial.suggest_float("gamma", 0.8, 1.0),
                                  "delta": _horizon(trial.suggest_float("delta_horizon", 2.0, 1000.0, log=True)),
                                  "lam": _horizon(trial.suggest_float("lam_horizon", 2.0, 1000.0, log=True)),
                                  "alpha": ASE_ALPHA,
                                  "sigma": trial.suggest_float("sigma", 1e-4, 100.0, log=True)}, PEER_UNITS)


def _sarsa(trial, task) -> dict:
    """SARSA(lambda): the step size ``alpha`` 0.01-1, log; ``lam`` one of 0.5-1.0 (1.0 included:
    an earlier sweep chose it on two tasks); ``tiles`` per input 8, 16, 32 or 64; ``tilings`` 4, 8 or 16;
    ``epsilon`` 0-0.2."""
    return {"alpha": trial.suggest_float("alpha", 0.01, 1.0, log=True),
            "lam": trial.suggest_categorical("lam", [0.5, 0.8, 0.9, 0.95, 0.98, 0.99, 1.0]),
            "tiles": trial.suggest_categorical("tiles", [8, 16, 32, 64]),
            "tilings": trial.suggest_categorical("tilings", [4, 8, 16]),
            "epsilon": trial.suggest_float("epsilon", 0.0, 0.2)}


def _hougen(version: int) -> Callable:
    def space(trial, task) -> dict:
        """Hougen's version {v}: the open parameters the calibration fitted to the thesis's tables
        (:class:`somrl.learner.config.LearnerConfig`, search space :mod:`somrl.calibrate.space`),
        now fitted to learning speed: ``units`` 2-10 per input (the thesis's sizes); L
        (``half_life``) 1-1000 steps, log; the saturation and the initial output weights as ratios
        to the base eligibility of the task's calibrated set (1-256 and 0.001-100, log; only the
        ratios matter in float systems, and integer ones keep their base); when a unit fires
        (``fire_on``); cooperation's width (``coop_width``) 1-6 and its end (``coop_trials``)
        1-1000 trials, log{som}; the critic (``critic``, the task's or the relative one) and, for the
        relative one, its baseline (the mean of the last 1-50 trials, log, or an exponential average
        with a half-life of 0.5-50 trials, log) and its signal (binary, or graded with a scale of
        1-10,000 of the task's measure units, log); and, for the fixed partition on a task with boxes
        of its own, the decoder (:func:`_decoder`). The rest (arithmetic, sign(0), the schedule, ...)
        stay as ``somrl.configure`` calibrates them for the task."""

        base = configure(task, version, 6)
        units = trial.suggest_int("units", 2, 10)
        half_life = trial.suggest_int("half_life", 1, 1000, log=True)
        sat = trial.suggest_float("saturation_ratio", 1.0, 256.0, log=True)
        init = trial.suggest_float("output_init_ratio", 1e-3, 100.0, log=True)
        fields = {"units": units, "half_life": half_life,
                  "fire_on": trial.suggest_categorical("fire_on", ["every-step", "entry"]),
                  "coop_width": trial.suggest_int("coop_width", 1, 6),
                  "coop_trials": trial.suggest_int("coop_trials", 1, 1000, log=True)}
        fields |= _critic(trial, base.integer)
        b = base.base_eligibility
        if base.integer:
            hi = word_range(base.word_size)[1]
            fields |= {"saturation": min(hi, max(int(b), round(b * sat))), "output_init": min(hi, max(1, round(b * init)))}
        else:
            fields |= {"saturation": round(b * sat, 3), "output_init": round(b * init, 3)}
        if base.partition == "indexed":
            width = trial.suggest_categorical("som_width_start", list(WIDTHS))
            fields |= {"som_width_start": None if width == "whole" else float(width),
                       "som_width_trials": trial.suggest_int("som_width_trials", 2, 500, log=True)}
        if base.partition == "fixed":
            fields = _decoder(trial, task, fields, 6)
        return fields

    space.__doc__ = space.__doc__.format(
        v=version, som="; W(1) (``som_width_start``) 0-8 or the whole map and the trial W(T) reaches 0 "
                       "(``som_width_trials``) 2-500, log" if version in (5, 6) else "")
    return space


def _critic(trial, integer: bool) -> dict:
    """The critic of Hougen's versions (``LearnerConfig.critic``; see :func:`_hougen`); an integer build's
    graded scale is a whole number."""
    critic = trial.suggest_categorical("critic", ["task", "relative"])
    if critic == "task":
        return {"critic": "task"}
    fields = {"critic": "relative", "critic_baseline": trial.suggest_categorical("critic_baseline", ["mean", "exponential"]),
              "critic_signal": trial.suggest_categorical("critic_signal", ["binary", "graded"])}
    if fields["critic_baseline"] == "mean":
        fields["critic_trials"] = trial.suggest_int("critic_trials", 1, 50, log=True)
    else:
        fields["critic_half_life"] = round(trial.suggest_float("critic_half_life", 0.5, 50.0, log=True), 4)
    if fields["critic_signal"] == "graded":
        scale = trial.suggest_float("critic_scale", 1.0, 1e4, log=True)
        fields["critic_scale"] = float(round(scale)) if integer else round(scale, 3)
    return fields


TUNING_SPACES: dict[str, Callable] = {
    "v2": _hougen(2),
    "v6": _hougen(6),
    "boxes": _boxes,
    "ase-ace": _ase_ace,
    "sarsa": _sarsa,
}
"""Per method, ``space(trial, task) -> fields``: the fields of the method's configuration an Optuna
trial draws (for Hougen's versions on top of ``somrl.configure(task, version, units)``, for the
peers on top of their defaults, :func:`somrl.peers.method_config`). The task is needed only by
Hougen's versions, whose ratios scale the task's calibrated base eligibility."""

TUNED_METHODS: tuple[str, ...] = tuple(TUNING_SPACES)


def check_method(method: str) -> str:
    if method in DEEP:
        raise ValueError(f"method: {method} is not tuned here: the deep methods (dqn, ppo) enter the comparison "
                         f"with stable-baselines3's defaults; tune one of {', '.join(TUNED_METHODS)}")
    if method not in TUNING_SPACES:
        raise ValueError(f"method: must be one of {', '.join(TUNED_METHODS)}, got {method!r}")
    return method


def published_params(method: str, task) -> dict:
    """The parameters of ``method``'s space that give its *as published* configuration on ``task``:
    the peer's published values (:func:`somrl.peers.published_config`: ASE/ACE's and BOXES's the
    1983 paper's, SARSA's ours; on the cart-pole the paper's 162 boxes), or, for
    Hougen's versions, ``somrl.configure(task, version, units)`` at the size where the thesis's
    table gives the version its best rate (:func:`somrl.runner.compare.best_units`), as ``somrl
    compare`` enters it."""

    check_method(method)
    v = entry_version(method)
    if v is not None:
        from somrl.runner.compare import best_units

        c = configure(task, v, best_units(task, v))
        params = {"units": c.units, "half_life": c.half_life, "saturation_ratio": c.saturation / c.base_eligibility,
                  "output_init_ratio": c.output_init / c.base_eligibility, "fire_on": c.fire_on,
                  "coop_width": c.coop_width, "coop_trials": c.coop_trials, "critic": c.critic}
        if c.critic == "relative":
            params |= {"critic_baseline": c.critic_baseline, "critic_signal": c.critic_signal}
            params |= ({"critic_trials": c.critic_trials} if c.critic_baseline == "mean"
                       else {"critic_half_life": c.critic_half_life})
            if c.critic_signal == "graded":
                params["critic_scale"] = c.critic_scale
        if c.partition == "indexed":
            w = c.som_width_start
            params |= {"som_width_start": "whole" if w is None else f"{w:g}", "som_width_trials": c.som_width_trials}
        if c.partition == "fixed" and task.box_table is not None:
            params["boxes"] = c.boxes
        return params
    c = published_config(method, task)
    decoder = {} if task.box_table is None else {"boxes": getattr(c, "boxes", None)}
    if method == "boxes":
        return {"units": c.units, "trust": c.trust, "decay": c.decay, "merit": c.merit} | decoder
    if method == "ase-ace":
        return {"units": c.units, "gamma": c.gamma, "delta_horizon": 1.0 / (1.0 - c.delta),
                "lam_horizon": 1.0 / (1.0 - c.lam), "sigma": c.sigma * ASE_ALPHA / c.alpha} | decoder
    return {"alpha": c.alpha, "lam": c.lam, "tiles": c.tiles, "tilings": c.tilings, "epsilon": c.epsilon}


def fields_of(method: str, task, params: dict) -> dict:
    """The configuration fields of stored trial parameters (the same mapping as the space)."""
    import optuna

    return TUNING_SPACES[method](optuna.trial.FixedTrial(params), task)


def tuned_config(method: str, task, fields: dict):
    """The configuration of ``method`` with ``fields`` (a setting's): ``somrl.configure(task,
    version, units, **rest)`` for Hougen's versions, ``method_config(method, **fields)`` for a peer."""
    check_method(method)
    v = entry_version(method)
    if v is not None:
        rest = dict(fields)
        units = rest.pop("units")
        return configure(task, v, units, **rest)

    return method_config(method, **fields)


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
    trials on ``seed``, a run that never gets there counted ``trials + 1`` (lower is better)."""

    method: str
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
    def best(self) -> TunedSetting:
        return min(self.settings, key=lambda s: s.key)

    def to_dict(self) -> dict:
        return {"method": self.method, "task": self.task, "space": self.space, "budget": self.budget,
                "runs": self.runs, "trials": self.trials, "seed": self.seed,
                "headline": self.headline,
                "scoring": f"median over runs of the {self.headline_label} (a run that never gets there: trials + 1)",
                "best_fields": dict(self.best_fields), "best_score": self.best_score,
                "published_fields": dict(self.published_fields), "published_score": self.published_score,
                "best_config": dict(self.best_config), "settings": [s.to_dict() for s in self.settings]}

    @classmethod
    def from_dict(cls, d: dict) -> TuneResult:
        return cls(d["method"], d["task"], int(d["budget"]), int(d["runs"]), int(d["trials"]), int(d["seed"]),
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


def _sampler(seed: int, finished: int):
    """TPE for the next setting, seeded from (``seed``, settings finished): the same draws whether a
    study is made in one session or several."""

    import numpy as np
    import optuna

    state = int(np.random.SeedSequence([seed, finished]).generate_state(1)[0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        return optuna.samplers.TPESampler(seed=state, multivariate=True, n_startup_trials=STARTUP)


def _open(path: Path, spec: dict, published: dict):
    """The tuning study at ``path``, created with ``spec`` (and the as-published setting queued),
    or loaded: one whose spec differs is refused."""
    import optuna

    storage, exists = open_journal(path, STUDY_NAME, "tuning")
    if not exists:
        study = optuna.create_study(storage=storage, study_name=STUDY_NAME, direction="minimize")
        study.set_user_attr("spec", spec)
        study.enqueue_trial(published)
        return study
    study = optuna.load_study(study_name=STUDY_NAME, storage=storage)
    stored = stored_spec(study, path, TUNING_VERSION, "tuning spaces", "tunes with")
    diffs = [k for k in spec if stored.get(k) != spec[k]]
    if diffs:
        raise ValueError(f"study: {path} differs in {', '.join(diffs)} from what is asked "
                         f"(it holds {stored['method']} on {stored['task'].get('name')}, {stored['runs']} runs of "
                         f"{stored['trials']} trials, seed {stored['seed']}); ask for those, or start a new study file")
    return study


def _complete(study) -> list:
    from optuna.trial import TrialState

    return sorted(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)), key=lambda t: t.number)


def _search(study, method, task, budget, runs, trials, seed, threads, engine, progress, on_setting, finished):
    """Add settings to ``study`` until it holds ``budget`` finished ones."""
    from somrl.runner.grid import compute_batches

    for params, _ in fail_interrupted(study):  # a killed session's setting: scored again first
        study.enqueue_trial(params)
    done = len(_complete(study))
    missing = max(0, budget - done)
    space = TUNING_SPACES[method]
    for k in range(missing):
        study.sampler = _sampler(seed, done + k)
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
                             float(t.user_attrs["final"])) for t in _complete(study)[:budget]]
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
    path = Path(study)
    if path.exists() and not path.is_file():
        raise ValueError(f"study: {path} is not a file")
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
