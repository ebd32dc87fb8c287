"""Hougen's system on any Gymnasium environment: runs of the step-by-step :class:`~somrl.Agent`.

The thesis's tasks and the cart-poles run compiled (:func:`somrl.runner.run_batch`). Any other
environment with a 1-D ``Box`` observation and discrete actions runs here, one Python step at a time:
each run is a fresh agent on a fresh environment (``gymnasium.make``), trained over ``trials``
episodes by :func:`somrl.learner.agent.run_agent`, and the runs make a
:class:`~somrl.runner.batch.BatchResult` like any batch (the same table, JSON and saved system).

What the environment must offer, each checked before anything runs (one-line errors):
* a 1-D ``Box`` observation with finite bounds on every input, or ``bounds`` for those it leaves
  unbounded (an infinite bound, or one at float32's largest value, Gymnasium's "unbounded"): the
  range the fixed partition splits and the SOMs start in;
* ``Discrete(2)`` actions, or ``Discrete(n)`` and an ``action_map`` of the two actions to use.

Episodes: by default a truncated episode (a time limit) is a success and a terminated one a failure
unless its ``info["is_success"]`` says otherwise, a survival task's reading; ``success_on="termination"``
reads a goal task (reaching the goal ends the episode; :func:`~somrl.learner.agent.run_agent`). The learner's default
here is :data:`ENV_SET`: the relative critic on each episode's return, since an environment without
a success state would give the thesis's critic failures only.

Seeds: run ``i`` of a batch seeded with ``seed`` seeds its agent and its environment's first reset
with :func:`somrl.seeds.run_seeds`, as every batch does.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from somrl.learner.agent import Agent, check_success_on, run_agent
from somrl.learner.config import LearnerConfig, checked_overrides
from somrl.learner.presets import ENV_SET, configure
from somrl.runner.batch import BatchResult, check_count, check_run_arguments
from somrl.seeds import run_seeds

__all__ = ["ENV_SET", "EnvSpec", "env_spec", "parse_bounds", "parse_action_map", "run_env", "evaluate_env"]

UNBOUNDED = float(np.finfo(np.float32).max)
"""Bounds at or beyond this are unbounded (Gymnasium writes an unbounded float32 Box with it)."""


@dataclass(frozen=True)
class EnvSpec:
    """An environment checked for the learner: its id, the input bounds and the two actions."""

    env_id: str
    bounds: np.ndarray  # (d, 2): the observation space's, with the given ones where it had none
    action_map: tuple[int, int]
    kwargs: dict

    def make(self):
        import gymnasium as gym

        return gym.make(self.env_id, **self.kwargs)

    def to_dict(self) -> dict:
        return {"env": self.env_id, "bounds": self.bounds.tolist(), "action_map": list(self.action_map),
                "env_kwargs": dict(self.kwargs)}


def parse_bounds(text: str | None) -> list[tuple[float, float] | None] | None:
    """``"LO:HI,_,LO:HI"`` (one entry per input; ``_`` keeps the observation space's) as a list."""
    if text is None:
        return None
    out: list[tuple[float, float] | None] = []
    for item in str(text).split(","):
        item = item.strip()
        if item in ("_", ""):
            out.append(None)
            continue
        lo, sep, hi = item.partition(":")
        try:
            pair = (float(lo), float(hi))
        except ValueError:
            pair = None
        if not sep or pair is None:
            raise ValueError(f"bounds: expected LO:HI or _ for each input, separated by commas, got {item!r}")
        out.append(pair)
    return out


def parse_action_map(text: str | Sequence[int] | None) -> tuple[int, int] | None:
    """``"A,B"`` (the environment's actions for the learner's 0 and 1) as a pair."""
    if text is None:
        return None
    items = str(text).split(",") if isinstance(text, str) else list(text)
    try:
        pair = tuple(int(str(a).strip()) for a in items)
    except ValueError:
        pair = ()
    if len(pair) != 2:
        raise ValueError(f"action-map: expected two actions A,B (the environment's for the learner's 0 and 1), "
                         f"got {text!r}")
    return pair  # type: ignore[return-value]


def env_spec(env_id: str, bounds=None, action_map=None, **kwargs) -> EnvSpec:
    """Check that ``env_id`` (with ``gymnasium.make`` keyword ``kwargs``) fits the learner, and fill its
    bounds and actions; see the module docstring. ``bounds``: one ``(lo, hi)`` or ``None`` per input
    (or ``"LO:HI,_,..."``)."""
    import gymnasium as gym
    from gymnasium import spaces

    if isinstance(bounds, str):
        bounds = parse_bounds(bounds)
    if isinstance(action_map, str):
        action_map = parse_action_map(action_map)
    try:
        env = gym.make(env_id, **kwargs)
    except Exception as e:  # an unknown id, a missing dependency, bad kwargs: one line
        raise ValueError(f"env: cannot make {env_id!r} ({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''})"
                         ) from None
    try:
        obs, act = env.observation_space, env.action_space
    finally:
        env.close()
    if not isinstance(obs, spaces.Box) or len(obs.shape) != 1:
        raise ValueError(f"env: {env_id} observes {obs}; the learner needs a 1-D Box observation")
    if not isinstance(act, spaces.Discrete):
        raise ValueError(f"env: {env_id} acts in {act}; the learner needs Discrete actions (two of them)")
    n = int(act.n)
    start = int(getattr(act, "start", 0))
    if action_map is None:
        if n != 2:
            raise ValueError(f"action-map: {env_id} has {n} actions ({act}); give the two to use, e.g. "
                             f"--action-map {start},{start + n - 1}")
        action_map = (start, start + 1)
    action_map = tuple(int(a) for a in action_map)
    if len(action_map) != 2 or action_map[0] == action_map[1] or any(not act.contains(a) for a in action_map):
        raise ValueError(f"action-map: must be two different actions of {act}, got {action_map}")
    d = obs.shape[0]
    low, high = np.asarray(obs.low, dtype=np.float64), np.asarray(obs.high, dtype=np.float64)
    given = list(bounds) if bounds is not None else [None] * d
    if len(given) != d:
        raise ValueError(f"bounds: {env_id} has {d} inputs; give {d} entries (LO:HI, or _ for the space's), "
                         f"got {len(given)}")
    out = np.zeros((d, 2))
    missing = []
    for i in range(d):
        if given[i] is not None:
            lo, hi = (float(x) for x in given[i])
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"bounds: input {i} must be finite with LO < HI, got {lo:g}:{hi:g}")
            out[i] = lo, hi
        elif abs(low[i]) >= UNBOUNDED or abs(high[i]) >= UNBOUNDED or not (np.isfinite(low[i]) and np.isfinite(high[i])):
            missing.append(i)
        else:
            out[i] = low[i], high[i]
    if missing:
        raise ValueError(f"bounds: {env_id}'s observation is unbounded in input(s) {', '.join(map(str, missing))}; "
                         f"give --bounds with LO:HI for them (_ keeps the space's), e.g. "
                         f"--bounds={','.join('LO:HI' if i in missing else '_' for i in range(d))}")
    return EnvSpec(env_id, out, action_map, dict(kwargs))  # type: ignore[arg-type]


def env_config(version: int = 6, units: int = 6, **fields) -> LearnerConfig:
    """The learner for a user's environment: :class:`LearnerConfig`'s defaults, :data:`ENV_SET` (the
    relative critic), then ``fields``."""
    return configure(None, version, units, **(ENV_SET | checked_overrides(fields)))


def check_env_arguments(runs: int, trials: int, seed: int, max_steps: int | None, success_on: str) -> None:
    """The checks of :func:`run_env` on its run arguments (its defaults are its own), for callers that want
    them before any other work (a progress display, a compile)."""
    check_run_arguments(runs, trials, None, seed)
    if max_steps is not None:
        check_count("max_steps", max_steps)
    check_success_on(success_on)


def run_env(env: str | EnvSpec, config: LearnerConfig | None = None, runs: int = 10, trials: int = 500,
            seed: int = 0, bounds=None, action_map=None, max_steps: int | None = None,
            progress: Callable[[int], None] | None = None, keep_first: bool = False, success_on: str = "truncation",
            *, version: int | None = None, units: int | None = None, **env_kwargs) -> BatchResult:
    """``runs`` runs of ``trials`` episodes of the Gymnasium environment ``env`` (an id, or an
    :func:`env_spec`) with Hougen's system: ``config``, or :func:`env_config` of ``version`` and
    ``units`` (default 6 and 6). ``progress(n)`` is called with the episodes done over all runs.
    ``keep_first`` keeps the first run's trained system (``BatchResult.first_system``). ``success_on``:
    which end of an episode is a success, ``"truncation"`` (a survival task) or ``"termination"`` (a
    goal task; :func:`~somrl.learner.agent.run_agent`).

    >>> r = run_env("CartPole-v1", runs=2, trials=3, bounds="_,-3:3,_,-3.5:3.5")
    >>> r.lengths.shape, r.config.critic, bool((r.returns == r.lengths).all())
    ((2, 3), 'relative', True)
    """
    spec = env if isinstance(env, EnvSpec) else env_spec(env, bounds, action_map, **env_kwargs)
    if config is None:
        config = env_config(6 if version is None else version, 6 if units is None else units)
    elif version is not None or units is not None:
        raise ValueError("config: give either a config or version/units, not both")
    check_env_arguments(runs, trials, seed, max_steps, success_on)

    success = np.zeros((runs, trials), dtype=np.bool_)
    lengths = np.zeros((runs, trials), dtype=np.int64)
    returns = np.zeros((runs, trials))
    first = None
    for i in range(runs):
        agent_seed, env_seed = run_seeds(seed, i)
        agent = Agent(config=config, bounds=spec.bounds, seed=agent_seed)
        e = spec.make()
        try:
            done = i * trials
            out = run_agent(agent, e, trials, seed=env_seed, max_steps=max_steps, action_map=spec.action_map,
                            progress=None if progress is None else (lambda k, done=done: progress(done + k)),
                            success_on=success_on)
        finally:
            e.close()
        success[i], lengths[i], returns[i] = out.success, out.lengths, out.returns
        if keep_first and i == 0:
            first = agent.system
    return BatchResult(spec.env_id, config, int(seed), success, lengths, first, returns=returns)


def evaluate_env(agent, trials: int, seed: int = 0) -> BatchResult:
    """Run a system saved by ``somrl train --env`` (``agent``, :meth:`somrl.Agent.load`; its metadata
    names the environment, its actions and how it was made) for ``trials`` episodes without learning,
    the environment's first reset seeded with ``seed``."""
    check_run_arguments(trials=trials, seed=seed)  # before the environment is made
    meta = agent.metadata
    success_on = meta.get("success_on", "truncation")
    try:
        check_success_on(success_on)
    except ValueError as e:  # what the file holds, named as the file's, not as an argument's
        raise ValueError(f"file: the saved system's metadata holds a success_on that is not valid ({e})") from None
    spec = EnvSpec(meta["env"], agent.bounds, tuple(meta.get("action_map", (0, 1))), dict(meta.get("env_kwargs", {})))
    agent.learning = False
    e = spec.make()
    try:
        out = run_agent(agent, e, trials, seed=seed, action_map=spec.action_map,
                        success_on=success_on)
    finally:
        e.close()
    return BatchResult(spec.env_id, agent.config, int(seed), out.success[None, :], out.lengths[None, :],
                       returns=out.returns[None, :])
