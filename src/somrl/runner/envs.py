"""Hougen's system on any Gymnasium environment: runs of the step-by-step :class:`~somrl.Agent`.

The thesis's tasks and the cart-poles run compiled (:func:`somrl.runner.run_batch`). Any other
environment with a 1-D ``Box`` observation and discrete actions, or a one-dimensional ``Box`` action
driven by two values, runs here, one Python step at a time: each run is a fresh agent on a fresh
environment (``gymnasium.make``), trained over ``trials`` episodes by
:func:`somrl.learner.agent.run_agent`, and the runs make a :class:`~somrl.runner.batch.BatchResult`
like any batch (the same table, JSON and saved system).

What the environment must offer is checked before anything runs (:func:`somrl.env.reading.env_spec`,
one-line errors). The learner's defaults on it come from the environment itself
(:func:`somrl.learner.env_defaults.setup_env`: a probe of a few episodes of random actions, which end
of an episode is a success, and the rule of :data:`somrl.learner.env_defaults.RULE`), unless a
configuration or a tuned set is given. While the runs go on, episodes that contradict the success
reading (its successes return less than its failures) give a warning line
(:func:`somrl.env.reading.contradiction`), kept in the result.

Seeds: run ``i`` of a batch seeded with ``seed`` seeds its agent and its environment's first reset
with :func:`somrl.seeds.run_seeds`, as every batch does; the probe has a seed of its own
(:func:`somrl.learner.env_defaults.probe_seed`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from somrl.env.reading import (
    UNBOUNDED,
    EnvSpec,
    SuccessReading,
    check_success_on,
    contradiction,
    env_spec,
    given_success,
    parse_action_map,
    parse_bounds,
)
from somrl.learner.agent import Agent, run_agent
from somrl.learner.config import LearnerConfig
from somrl.learner.env_defaults import EnvDefaults, setup_env
from somrl.runner import estimate
from somrl.runner.batch import BatchResult, check_count, check_run_arguments
from somrl.seeds import run_seeds

__all__ = ["EnvSpec", "env_spec", "parse_bounds", "parse_action_map", "UNBOUNDED", "setup_env", "run_env",
           "evaluate_env", "check_env_arguments", "EnvRun", "env_run"]


def check_env_arguments(runs: int, trials: int, seed: int, max_steps: int | None, success_on: str | None) -> None:
    """The checks of :func:`run_env` on its run arguments (its defaults are its own), for callers that want
    them before any other work (a progress display, a compile)."""
    check_run_arguments(runs, trials, None, seed)
    if max_steps is not None:
        check_count("max_steps", max_steps)
    if success_on is not None:
        check_success_on(success_on)


@dataclass
class EnvRun(BatchResult):
    """A batch on a user's environment: a :class:`BatchResult` with the environment's spec and what the
    learner was set up with (``setup``: :class:`~somrl.learner.env_defaults.EnvDefaults`)."""

    spec: EnvSpec | None = None
    setup: EnvDefaults | None = None


def run_env(env: str | EnvSpec, config: LearnerConfig | str | None = None, runs: int = 10, trials: int = 500,
            seed: int = 0, bounds=None, action_map=None, max_steps: int | None = None,
            progress: Callable[[int], None] | None = None, keep_first: bool = False, success_on: str | None = None,
            *, version: int | None = None, units: int | None = None, overrides: dict | None = None,
            setup: EnvDefaults | None = None, on_warning: Callable[[str], None] | None = None,
            **env_kwargs) -> BatchResult:
    """``runs`` runs of ``trials`` episodes of the Gymnasium environment ``env`` (an id, or an
    :func:`env_spec`) with Hougen's system.

    Parameters
    ----------
    config:
        ``None``: the defaults the environment gives (:func:`somrl.learner.env_defaults.setup_env`);
        a :class:`LearnerConfig`, used whole; or the path of a tuned set (``somrl tune --env``).
    version, units, overrides:
        Fields set on top of the defaults or the tuned set (``--set``).
    success_on:
        Which end of an episode is a success, ``"truncation"`` (a survival task) or ``"termination"``
        (a goal task); ``None``: read from the environment (:func:`somrl.env.reading.read_success`).
    setup:
        An :class:`EnvDefaults` made already (the CLI prints it first); the arguments above are then not
        read again.
    progress, on_warning:
        ``progress(n)`` is called with the episodes done over all runs, ``on_warning(line)`` once when
        the episodes contradict the success reading (the line is also in the result's ``warnings``).
    keep_first:
        Keep the first run's trained system (``BatchResult.first_system``).

    >>> r = run_env("CartPole-v1", runs=2, trials=3, bounds="_,-3:3,_,-3.5:3.5")
    >>> r.lengths.shape, r.setup.success.success_on, bool((r.returns == r.lengths).all())
    ((2, 3), 'threshold', True)
    """
    spec = env if isinstance(env, EnvSpec) else env_spec(env, bounds, action_map, **env_kwargs)
    check_env_arguments(runs, trials, seed, max_steps, success_on)
    if setup is None:
        fields = dict(overrides or {})
        fields |= {k: v for k, v in (("version", version), ("units", units)) if v is not None}
        setup = setup_env(spec, trials, seed, config, success_on, fields)
    config, success_on = setup.config, setup.success_on

    success = np.zeros((runs, trials), dtype=np.bool_)
    lengths = np.zeros((runs, trials), dtype=np.int64)
    returns = np.zeros((runs, trials))
    warnings: list[str] = []
    first = None
    limit = max_steps or spec.max_episode_steps
    if setup.probe is not None:  # the work said before it starts, where a command asks (somrl.runner.estimate)
        probe = runs * trials * setup.probe.mean_length
        estimate.plan_steps(spec.env_id, runs, probe, runs * trials * limit if limit else probe,
                            survival=success_on == "truncation")
    started = time.perf_counter()
    for i in range(runs):

        def on_trial(k, ok, ret, _steps, i=i):
            success[i, k], returns[i, k] = ok, ret
            if not warnings and (k + 1) % 10 == 0:
                said = contradiction(success[:i + 1].reshape(-1)[:i * trials + k + 1],
                                     returns[:i + 1].reshape(-1)[:i * trials + k + 1], success_on)
                if said is not None:
                    warnings.append(said)
                    if on_warning is not None:
                        on_warning(said)

        done = i * trials
        out, agent = env_run(spec, config, setup.bounds, setup.success, trials, seed, i, max_steps,
                             None if progress is None else (lambda k, done=done: progress(done + k)), on_trial)
        success[i], lengths[i], returns[i] = out.success, out.lengths, out.returns
        if keep_first and i == 0:
            first = agent.system
    estimate.steps_done(spec.env_id, int(lengths.sum()), time.perf_counter() - started)
    return EnvRun(spec.env_id, config, int(seed), success, lengths, first, returns=returns, warnings=warnings,
                  spec=spec, setup=setup)


def env_run(spec: EnvSpec, config: LearnerConfig, bounds: np.ndarray, success: SuccessReading, trials: int,
            seed: int, run: int, max_steps: int | None = None, progress=None, on_trial=None):
    """``(outcomes, agent)``: run ``run`` of a batch seeded with ``seed`` (:func:`somrl.seeds.run_seeds`), a
    fresh agent of ``config`` on ``bounds`` trained for ``trials`` episodes on a fresh environment of ``spec``,
    successes by ``success`` (:func:`somrl.learner.agent.run_agent`); the one run of :func:`run_env` and of the
    environment tuning's workers."""
    agent_seed, env_seed = run_seeds(seed, run)
    agent = Agent(config=config, bounds=bounds, seed=agent_seed)
    env = spec.make()
    try:
        out = run_agent(agent, env, trials, seed=env_seed, max_steps=max_steps, action_map=spec.actions,
                        progress=progress, success_on=success.success_on, on_trial=on_trial,
                        threshold=success.threshold)
    finally:
        env.close()
    return out, agent


def evaluate_env(agent, trials: int, seed: int = 0) -> BatchResult:
    """Run a system saved by ``somrl train --env`` (``agent``, :meth:`somrl.Agent.load`; its metadata
    names the environment, its actions and how it was made) for ``trials`` episodes without learning,
    the environment's first reset seeded with ``seed``."""
    check_run_arguments(trials=trials, seed=seed)  # before the environment is made
    meta = agent.metadata
    success_on = meta.get("success_on", "truncation")
    threshold = meta.get("success_threshold")
    try:
        given_success(success_on, threshold)
    except ValueError as e:  # what the file holds, named as the file's, not as an argument's
        raise ValueError(f"file: the saved system's metadata holds a success_on that is not valid ({e})") from None
    kind = meta.get("action_kind", "discrete")
    spec = EnvSpec(meta["env"], agent.bounds, tuple(meta.get("action_map", (0, 1))), dict(meta.get("env_kwargs", {})),
                   kind, action_shape=tuple(meta.get("action_shape", ())))
    agent.learning = False
    e = spec.make()
    try:
        out = run_agent(agent, e, trials, seed=seed, action_map=spec.actions, success_on=success_on,
                        threshold=threshold)
    finally:
        e.close()
    return BatchResult(spec.env_id, agent.config, int(seed), out.success[None, :], out.lengths[None, :],
                       returns=out.returns[None, :])
