"""``somrl tune --env``: the shared tuning budget on a user's own Gymnasium environment.

The same search as :mod:`somrl.calibrate.tuning` gives a task, on an environment: exactly ``budget``
settings of the learner's open parameters (:func:`env_space`), drawn by Optuna's TPE (multivariate,
seeded afresh for each setting from the tuning seed and the settings finished, so a study made in
several sessions draws what one session draws), the first of them the defaults the environment gives
(:func:`somrl.learner.env_defaults.setup_env` on the tuning seed), so that the best is never worse than
them on the tuning seed. Each setting is scored on ``runs`` runs of ``trials`` episodes on the tuning
seed: the mean over the runs of each run's mean return over all its episodes (the area under its
learning curve: higher is better, and a setting that learns sooner scores more).

The search space holds the version, the size, the half-life, the critic (the thesis's, the relative
or the measure critic, with its baseline), the initial weights and the saturation, cooperation's length,
the SOM's schedule (versions 5 and 6), the width of the partition's input range (a factor on the rule's
ranges about their middle), and, where the environment has a ``reward_threshold``, which episodes the
learner is told are successes (:func:`readings`: the goal reached or the threshold reached on a goal task,
the time limit or the threshold on a survival task). The score counts returns, whatever the reading.

Then the defaults and the best setting are scored again on ``score_runs`` runs on the scoring seed,
which no setting was scored on (each run's last-100-episode mean return and its mean return, with a
95 % bootstrap interval of the mean over runs), and the result is a tuned set
(:func:`somrl.learner.env_defaults.env_config_data`, with the scores) that ``somrl train --env ID
--config FILE``, :func:`somrl.runner.envs.run_env` (``config=``) and :meth:`somrl.Agent.for_env`
(``config=``) load.

With ``study`` a path the search runs in an Optuna journal file, as the task tuning does (the lock and
the file helpers of :mod:`somrl.calibrate.journal`): a study killed at any moment loses only the
setting in progress, and the same call resumes it; Ctrl-C keeps the finished settings. A study file
holds one environment, reading, runs, trials and seed; it is refused with others.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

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
from somrl.env.reading import EnvSpec, SuccessReading, given_success
from somrl.fields import check_integer
from somrl.learner.config import LearnerConfig
from somrl.learner.env_defaults import EnvDefaults, env_config_data, setup_env
from somrl.learner.presets import configure
from somrl.runner import estimate
from somrl.runner.envs import env_run
from somrl.runner.results import check_count
from somrl.stats import bootstrap_ci

__all__ = ["ENV_TUNING_VERSION", "EnvSetting", "EnvTuneResult", "env_space", "setting_config", "tune_env",
           "score_runs", "DEFAULT_SCORE_SEED"]

ENV_TUNING_VERSION = "somrl-env-space-2"
STUDY_NAME = "somrl-env-tuning"
STARTUP = 10
"""Settings TPE draws at random before it models the scores (Optuna's default); the defaults are the
first of them."""
DEFAULT_SCORE_SEED = 0
"""The seed the defaults and the best setting are scored on afterwards (the tuning seed is 1 by default)."""
LAST = 100
"""Episodes of a run's last-episodes mean (Gymnasium's "solved" window)."""


def readings(setup: EnvDefaults) -> list[str]:
    """The success readings a search may take on ``setup``'s environment: the one read from it, and the
    other of its kind where the environment has a ``reward_threshold`` (reaching the goal at all, or the
    threshold; lasting to the time limit, or the threshold). A reading of the other kind of task is not
    searched: its successes would be the environment's failures."""
    own = setup.success.success_on
    if setup.spec.reward_threshold is None or setup.success.source in ("given", "is_success"):
        return [own]
    end = "truncation" if setup.success.kind == "survival" else "termination"
    return [own] + [r for r in (end, "threshold") if r != own]


def env_space(trial, spec: EnvSpec, trials: int, setup: EnvDefaults | None = None) -> dict:
    """The fields of one setting drawn by an Optuna ``trial`` (see the module docstring); ``range_scale``
    widens (> 1) or narrows the rule's input ranges about their middles; ``success_on`` is one of
    :func:`readings` (of ``setup``)."""
    d = spec.d
    top = 2
    while top < 10 and (top + 1) ** d <= 4096:
        top += 1
    version = trial.suggest_categorical("version", [1, 2, 5, 6])
    limit = spec.max_episode_steps or 1000
    fields = {"version": version, "units": trial.suggest_int("units", 2, top),
              "half_life": trial.suggest_int("half_life", 1, max(2, limit), log=True),
              "output_init": round(trial.suggest_float("output_init", 1.0, 1000.0, log=True), 3),
              "saturation": round(1000.0 * trial.suggest_float("saturation_ratio", 1.0, 200.0, log=True), 1),
              "coop_trials": trial.suggest_int("coop_trials", 0, trials)}
    critic = trial.suggest_categorical("critic", ["task", "relative", "measure"])
    fields["critic"] = critic
    if critic != "task":
        fields["critic_trials"] = trial.suggest_int("critic_trials", 1, 50, log=True)
    if version >= 5:
        fields["som_width_trials"] = trial.suggest_int("som_width_trials", 1, trials, log=True)
        fields["som_width_start"] = round(trial.suggest_float("som_width_start", 0.0, 2.0 * (fields["units"] - 1)), 3)
    fields["range_scale"] = round(trial.suggest_float("range_scale", 0.5, 3.0, log=True), 4)
    choices = readings(setup) if setup is not None else []
    if len(choices) > 1:
        fields["success_on"] = trial.suggest_categorical("success_on", choices)
    return fields


def _published(setup: EnvDefaults) -> dict:
    """The Optuna parameters of the defaults (the search's first setting)."""
    c = setup.config
    params = {"version": c.version, "units": c.units, "half_life": c.half_life, "output_init": float(c.output_init),
              "saturation_ratio": c.saturation / c.base_eligibility, "coop_trials": c.coop_trials,
              "critic": c.critic, "range_scale": 1.0}
    if c.has_baseline:
        params["critic_trials"] = c.critic_trials
    if c.version >= 5:
        params |= {"som_width_trials": c.som_width_trials, "som_width_start": c.som_width_start}
    if len(readings(setup)) > 1:
        params["success_on"] = setup.success_on
    return params


def setting_config(fields: dict, setup: EnvDefaults) -> tuple[LearnerConfig, np.ndarray, SuccessReading]:
    """The configuration, the input bounds and the success reading a setting's ``fields`` make on the rule's
    ``setup``."""
    rest = dict(fields)
    scale = float(rest.pop("range_scale", 1.0))
    on = rest.pop("success_on", setup.success_on)
    version, units = rest.pop("version"), rest.pop("units")
    config = configure(None, version, units, **rest)
    b = setup.bounds
    mid, half = b.mean(axis=1), (b[:, 1] - b[:, 0]) / 2.0 * scale
    outer = setup.spec.bounds
    bounds = np.stack([np.maximum(mid - half, outer[:, 0]), np.minimum(mid + half, outer[:, 1])], axis=1)
    success = setup.success if on == setup.success_on else given_success(
        on, setup.spec.reward_threshold, setup.success.kind)
    return config, bounds, success


# ---------------------------------------------------------------- runs
def _one_run(job) -> tuple[list, list]:
    """One seeded run in a worker (the environment made there by its id): its episodes' returns and lengths."""
    out, _ = env_run(*job)
    return out.returns.tolist(), out.lengths.tolist()


def score_runs(spec: EnvSpec, config: LearnerConfig, bounds: np.ndarray, success, trials: int, seed: int, runs: int,
               pool=None, progress: Callable[[int], None] | None = None) -> np.ndarray:
    """``returns[run, episode]`` of ``runs`` seeded runs (a process pool's workers, or here)."""
    jobs = [(spec, config, bounds, success, trials, seed, i) for i in range(runs)]
    out = []
    mapped = pool.map(_one_run, jobs) if pool is not None else map(_one_run, jobs)
    for k, (returns, _lengths) in enumerate(mapped):
        out.append(returns)
        if progress is not None:
            progress(k + 1)
    return np.array(out, dtype=np.float64)


def _score(returns: np.ndarray) -> tuple[float, float]:
    """``(score, final)``: the mean over runs of each run's mean return, and of its last-100 mean."""
    return float(returns.mean()), float(returns[:, -LAST:].mean())


# ---------------------------------------------------------------- results
@dataclass
class EnvSetting:
    """One setting of a search: its study trial ``number``, its ``fields`` and its scores."""

    number: int
    fields: dict
    score: float
    final: float

    def to_dict(self) -> dict:
        return {"number": self.number, "fields": dict(self.fields), "score": self.score, "final": self.final}


@dataclass
class EnvTuneResult:
    """A search's outcome on an environment: the best setting, the defaults, every setting, and both
    scored again on the scoring seed (``held_out``: per set, its per-run means and last-100 means and
    their intervals)."""

    env: str
    budget: int
    runs: int
    trials: int
    seed: int
    score_seed: int
    best: EnvSetting
    defaults: EnvSetting
    settings: list[EnvSetting] = field(default_factory=list)
    held_out: dict = field(default_factory=dict)
    space: str = ENV_TUNING_VERSION

    def to_dict(self) -> dict:
        return {"env": self.env, "space": self.space, "budget": self.budget, "runs": self.runs, "trials": self.trials,
                "seed": self.seed, "score_seed": self.score_seed,
                "scoring": "mean over runs of each run's mean return over its episodes (higher is better)",
                "best": self.best.to_dict(), "defaults": self.defaults.to_dict(),
                "settings": [s.to_dict() for s in self.settings], "held_out": self.held_out}


def _held_out(returns: np.ndarray) -> dict:
    means, finals = returns.mean(axis=1), returns[:, -LAST:].mean(axis=1)
    return {"runs": int(returns.shape[0]), "mean_return": float(means.mean()),
            "mean_return_ci": list(bootstrap_ci(means)), "last_100": float(finals.mean()),
            "last_100_ci": list(bootstrap_ci(finals)), "last_100_by_run": finals.tolist()}


# ---------------------------------------------------------------- the search
def _open(path: Path, spec: dict, params: dict):
    return open_search(path, STUDY_NAME, "environment tuning", spec, ENV_TUNING_VERSION, "search space", params,
                       "maximize", lambda d: f"{d.get('env')}, {d.get('runs')} runs of {d.get('trials')} episodes, "
                                             f"seed {d.get('seed')}")


def _search(study, spec, setup, budget, runs, trials, seed, pool, progress, on_setting, finished) -> None:
    for params, _ in fail_interrupted(study):  # a killed session's setting: scored again first
        study.enqueue_trial(params)
    done = len(complete_trials(study))
    missing = max(0, budget - done)
    for k in range(missing):
        study.sampler = tpe_sampler(STARTUP, seed, done + k, 0xE7)
        trial = study.ask()
        fields = env_space(trial, spec, trials, setup)
        config, bounds, success = setting_config(fields, setup)
        on_runs = (lambda n, k=k: progress(k * runs + n, missing * runs)) if progress else None
        returns = score_runs(spec, config, bounds, success, trials, seed, runs, pool, on_runs)
        score, final = _score(returns)
        trial.set_user_attr("fields", fields)
        trial.set_user_attr("final", final)
        study.tell(trial, score)
        finished[0] += 1
        if on_setting:
            on_setting(EnvSetting(trial.number, fields, score, final))


def check_tune_env(budget: int, runs: int, trials: int, seed: int, score_seed: int, score_runs_: int) -> None:
    """The one-line checks of :func:`tune_env`'s counts and seeds, before anything runs."""
    check_integer("budget", budget, "an integer >= 1 (settings to try)", lo=1, plain=True)
    check_count("runs", runs)
    check_count("trials", trials)
    check_count("score_runs", score_runs_)
    check_integer("seed", seed, "an integer >= 0", lo=0, plain=True)
    check_integer("score_seed", score_seed, "an integer >= 0", lo=0, plain=True)
    if seed == score_seed:
        raise ValueError(f"seed: the tuning seed must differ from the scoring seed ({score_seed}): the held-out "
                         f"scores are on seeds no setting was chosen on")


def tune_env(spec: EnvSpec, budget: int = 20, runs: int = 4, trials: int = 500, seed: int = 1,
             score_seed: int = DEFAULT_SCORE_SEED, score_runs_: int = 10, success_on: str | None = None,
             study: str | Path | None = None, jobs: int | None = None,
             progress: Callable[[int, int], None] | None = None,
             on_setting: Callable[[EnvSetting], None] | None = None) -> tuple[EnvTuneResult, dict]:
    """Search ``budget`` settings on ``spec``'s environment (the module docstring says how); returns the
    result and the tuned set's data (:func:`somrl.learner.env_defaults.env_config_data`, the result in it).

    ``jobs``: worker processes for the runs (default: all cores; 1 runs them here). ``progress(done,
    total)``: runs finished of those this call computes (the search's, then the held-out scoring's).
    Ctrl-C in a study file raises :class:`somrl.errors.Interrupted` once the finished settings are safe
    in the journal (a new study that finished none is removed)."""
    import optuna

    check_tune_env(budget, runs, trials, seed, score_seed, score_runs_)
    setup = setup_env(spec, trials, seed, None, success_on)
    params = _published(setup)
    jobs = (os.cpu_count() or 1) if jobs is None else check_integer("jobs", jobs, "an integer >= 1", lo=1, plain=True)
    pool = ProcessPoolExecutor(max_workers=jobs) if jobs > 1 else None
    total = budget * runs + 2 * score_runs_  # the search's runs, then the defaults' and the best's held out
    limit = spec.max_episode_steps or setup.probe.mean_length
    estimate.plan_steps(spec.env_id, total, total * trials * setup.probe.mean_length, total * trials * limit,
                        setup.success_on == "truncation", workers=jobs)
    finished = [0]
    try:
        if study is None:
            optuna.logging.set_verbosity(optuna.logging.WARNING)
            st = optuna.create_study(direction="maximize")
            st.enqueue_trial(params)
            _search(st, spec, setup, budget, runs, trials, seed, pool, progress, on_setting, finished)
            settings = _settings(st, budget)
        else:
            path = check_study_file(study)
            new = not path.exists() or path.stat().st_size == 0
            if new:
                make_folder(path)
            key = {"space": ENV_TUNING_VERSION, "env": spec.env_id, "env_kwargs": dict(spec.kwargs),
                   "action_map": list(spec.action_map), "success_on": setup.success_on, "runs": int(runs),
                   "trials": int(trials), "seed": int(seed)}
            try:
                with locked(path):
                    try:
                        st = _open(path, key, params)
                        _search(st, spec, setup, budget, runs, trials, seed, pool, progress, on_setting, finished)
                    except ValueError:
                        if new:
                            release_study_files(path)
                        raise
                    settings = _settings(st, budget)
            except KeyboardInterrupt:
                raise interrupt(path, new, finished[0]) from None
        first = settings[0]
        best = max(settings, key=lambda s: (s.score, s.final, -s.number))
        held = {}
        done = budget * runs
        for name, setting in (("defaults", first), ("best", best)):
            if name == "defaults":
                held_setup = setup_env(spec, trials, score_seed, None, success_on)  # what a user with that seed gets
                config, bounds, success = held_setup.config, held_setup.bounds, held_setup.success
            else:
                config, bounds, success = setting_config(setting.fields, setup)
            on_runs = (lambda n, base=done: progress(base + n, budget * runs + 2 * score_runs_)) if progress else None
            returns = score_runs(spec, config, bounds, success, trials, score_seed, score_runs_, pool, on_runs)
            done += score_runs_
            held[name] = _held_out(returns)
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    result = EnvTuneResult(spec.env_id, budget, runs, trials, seed, score_seed, best, first, settings, held)
    config, bounds, success = setting_config(best.fields, setup)
    data = env_config_data(spec, config, bounds, success, tuning=result.to_dict())
    return result, data


def _settings(study, budget: int) -> list[EnvSetting]:
    return [EnvSetting(t.number, dict(t.user_attrs["fields"]), float(t.value), float(t.user_attrs["final"]))
            for t in complete_trials(study)[:budget]]

