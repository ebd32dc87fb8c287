"""The tuning's search space of each method (:mod:`somrl.calibrate.tuning`): what an Optuna trial draws
for Hougen's versions and for each peer, the parameters of a method's *as published* setting in that
space, and the configuration a setting makes. The study, its scores and its results are
:mod:`somrl.calibrate.tuning`'s."""

from __future__ import annotations

from collections.abc import Callable

from somrl.calibrate.space import WIDTHS
from somrl.codes import word_range
from somrl.learner.presets import configure
from somrl.peers import entry_class, published_config

__all__ = ["TUNING_SPACES", "TUNED_METHODS", "TUNING_VERSION", "DEEP", "PEER_UNITS", "check_method",
           "published_params", "fields_of", "tuned_config"]

TUNING_VERSION = "somrl-tuning-2"
"""Name of the tuning spaces below. A study made with other spaces is refused; change it whenever a
parameter, a range or a mapping of :data:`TUNING_SPACES` changes."""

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


def _hougen_params(c, task) -> dict:
    """The space's parameters of a configuration of Hougen's system (the inverse of :func:`_hougen`)."""
    params = {"units": c.units, "half_life": c.half_life, "saturation_ratio": c.saturation / c.base_eligibility,
              "output_init_ratio": c.output_init / c.base_eligibility, "fire_on": c.fire_on,
              "coop_width": c.coop_width, "coop_trials": c.coop_trials, "critic": c.critic}
    if c.has_baseline:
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


def _decoder_params(c, task) -> dict:
    return {} if task.box_table is None else {"boxes": getattr(c, "boxes", None)}


def _boxes_params(c, task) -> dict:
    return {"units": c.units, "trust": c.trust, "decay": c.decay, "merit": c.merit} | _decoder_params(c, task)


def _ase_ace_params(c, task) -> dict:
    return {"units": c.units, "gamma": c.gamma, "delta_horizon": 1.0 / (1.0 - c.delta),
            "lam_horizon": 1.0 / (1.0 - c.lam), "sigma": c.sigma * ASE_ALPHA / c.alpha} | _decoder_params(c, task)


def _sarsa_params(c, task) -> dict:
    return {"alpha": c.alpha, "lam": c.lam, "tiles": c.tiles, "tilings": c.tilings, "epsilon": c.epsilon}


SPACE_PARAMS: dict[str, Callable] = {"v2": _hougen_params, "v6": _hougen_params, "boxes": _boxes_params,
                                     "ase-ace": _ase_ace_params, "sarsa": _sarsa_params}
"""Per method of :data:`TUNING_SPACES`, ``params(config, task)``: the space's parameters that give ``config``,
the inverse of the space's mapping."""


def published_params(method: str, task) -> dict:
    """The parameters of ``method``'s space that give its *as published* configuration on ``task``
    (:func:`somrl.peers.published_config`, as ``somrl compare`` enters it): the peer's published values
    (ASE/ACE's and BOXES's the 1983 paper's, SARSA's ours; on the cart-pole the paper's 162 boxes), or,
    for Hougen's versions, ``somrl.configure(task, version, units)`` at the size where the thesis's table
    gives the version its best rate (:func:`somrl.learner.config.best_units`)."""

    check_method(method)
    return SPACE_PARAMS[method](published_config(method, task), task)


def fields_of(method: str, task, params: dict) -> dict:
    """The configuration fields of stored trial parameters (the same mapping as the space)."""
    import optuna

    return TUNING_SPACES[method](optuna.trial.FixedTrial(params), task)


def tuned_config(method: str, task, fields: dict):
    """The configuration of ``method`` with ``fields`` (a setting's): its class's
    :meth:`~somrl.method.Method.tuned` (Hougen's versions: ``somrl.configure(task, version, units, **rest)``;
    a peer: its defaults with ``fields``)."""
    check_method(method)
    return entry_class(method).tuned(method, task, fields)
