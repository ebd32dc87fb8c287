"""Reading a user's Gymnasium environment: what it observes, the learner's two actions in it, how long
its episodes last and what they return, and which end of an episode is a success.

Hougen's learner sees a vector of inputs and chooses one of two actions; it is told nothing until an
episode ends, and then only whether it succeeded (and, with a critic that keeps a baseline, a measure of
the episode: its return). A user's environment gives none of that as such. This module reads it:

* :func:`env_spec` checks the spaces (one-line errors, before any episode) and fixes the input bounds
  and the two actions: ``Discrete(n)`` through two of its actions, a one-dimensional ``Box`` through two
  values (its low and high unless given: hard left and hard right, as the truck's steering is driven);
* :func:`probe_env` plays a few episodes of random actions (seeded) and records their lengths, returns,
  ends and the range of the inputs they visit: the environment's own time scale, what the learner's
  step- and trial-valued defaults are set from (:func:`somrl.learner.presets.env_defaults`);
* :func:`read_success` tells a survival task from a goal task from what the environment gives
  (:class:`SuccessReading`), and :func:`contradiction` says when the episodes contradict the reading
  while a run goes on.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from somrl.fields import check_choice

__all__ = ["EnvSpec", "env_spec", "spec_of", "parse_bounds", "parse_action_map", "UNBOUNDED", "Probe", "probe_env",
           "PROBE_EPISODES", "PROBE_STEP_CAP", "SuccessReading", "read_success", "given_success", "contradiction", "SUCCESS_ON",
           "check_success_on", "episode_success"]

UNBOUNDED = float(np.finfo(np.float32).max)
"""Bounds at or beyond this are unbounded (Gymnasium writes an unbounded float32 Box with it)."""

SUCCESS_ON = ("truncation", "termination", "threshold")
"""Which episodes are successes where the last ``info`` has no ``"is_success"``: those that reach the
time limit (``"truncation"``, a survival task), those the environment ends itself (``"termination"``, a
goal task), or those whose return reaches a threshold (``"threshold"``: by default the environment's
``spec.reward_threshold``, Gymnasium's "solved", read per episode)."""

PROBE_EPISODES = 10
"""Episodes of random actions :func:`probe_env` plays by default."""
PROBE_STEP_CAP = 20_000
"""The probe's steps in all at most (an environment without a time limit whose random episodes last
long); the episode under way when the cap is reached ends there, as a truncation."""


def check_success_on(success_on: str) -> str:
    """``success_on`` if it is one of :data:`SUCCESS_ON`; else the one-line error."""
    return check_choice("success_on", success_on, SUCCESS_ON, f"one of {', '.join(SUCCESS_ON)}")


def episode_success(terminated: bool, info: dict, success_on: str, ret: float = 0.0,
                    threshold: float | None = None) -> bool:
    """An episode's outcome: its last ``info["is_success"]`` where the environment gives one (somrl's
    environments, Gymnasium-Robotics'), else by ``success_on``: ``"truncation"``, a survival task (the
    time limit reached is a success, the environment's own end a failure); ``"termination"``, a goal
    task (the environment's end is reaching the goal; the time limit a failure); ``"threshold"``, its
    return ``ret`` reaches ``threshold``."""
    if "is_success" in info:
        return bool(info["is_success"])
    if success_on == "threshold":
        if threshold is None:
            raise ValueError("success_on: 'threshold' needs a threshold (the environment's reward_threshold)")
        return ret >= threshold
    return (success_on == "termination") == bool(terminated)


# ------------------------------------------------------------------ spaces
@dataclass(frozen=True)
class EnvSpec:
    """An environment checked for the learner: its id, the input bounds, the two actions and how they
    were chosen, its time limit.

    ``action_map`` holds the two actions as numbers (the learner's 0 and 1: Gymnasium's action ids of
    a ``Discrete`` space, or the values of a one-dimensional ``Box``); :attr:`actions` as the
    environment takes them."""

    env_id: str
    bounds: np.ndarray  # (d, 2): the observation space's, with the given ones where it had none
    action_map: tuple
    kwargs: dict
    action_kind: str = "discrete"  # "discrete" or "box"
    max_episode_steps: int | None = None
    bounds_given: tuple = ()  # the inputs whose bounds were given (--bounds), not the space's
    action_shape: tuple = ()  # a Box's shape: () or (1,)
    reward_threshold: float | None = None  # the environment's spec.reward_threshold (Gymnasium's "solved")

    def make(self):
        import gymnasium as gym

        return gym.make(self.env_id, **self.kwargs)

    @property
    def d(self) -> int:
        return int(self.bounds.shape[0])

    @property
    def actions(self) -> tuple:
        """The two actions as ``env.step`` takes them: ints, or arrays of the Box's shape."""
        if self.action_kind == "discrete":
            return tuple(int(a) for a in self.action_map)
        return tuple(np.full(self.action_shape, float(a), dtype=np.float32) for a in self.action_map)

    def to_dict(self) -> dict:
        out = {"env": self.env_id, "bounds": self.bounds.tolist(), "action_map": list(self.action_map),
               "env_kwargs": dict(self.kwargs)}
        if self.action_kind != "discrete":
            out["action_kind"] = self.action_kind
            out["action_shape"] = list(self.action_shape)
        return out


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


def parse_action_map(text: str | Sequence | None) -> tuple | None:
    """``"A,B"`` (the environment's actions for the learner's 0 and 1: two action ids of a ``Discrete``
    space, or two values of a one-dimensional ``Box``) as a pair of numbers (ints where whole)."""
    if text is None:
        return None
    items = str(text).split(",") if isinstance(text, str) else list(text)
    pair: tuple = ()
    try:
        values = [float(str(a).strip()) for a in items]
        if all(math.isfinite(v) for v in values):
            pair = tuple(int(v) if v == int(v) and "." not in str(a) and "e" not in str(a).lower() else v
                         for v, a in zip(values, items))
    except ValueError:
        pair = ()
    if len(pair) != 2:
        raise ValueError(f"action-map: expected two actions A,B (the environment's for the learner's 0 and 1: "
                         f"two action ids, or two values of a 1-D Box), got {text!r}")
    return pair


ACCEPTED_ACTIONS = "Discrete(n) (two of its actions) or a one-dimensional Box (two values)"


def _actions(env_id: str, act, action_map) -> tuple[str, tuple, tuple]:
    """``(kind, action_map, box shape)`` for the action space ``act``; the one-line errors."""
    from gymnasium import spaces

    if isinstance(act, spaces.Discrete):
        n, start = int(act.n), int(act.start)
        if action_map is None:
            if n != 2:
                raise ValueError(f"action-map: {env_id} has {n} actions ({act}); give the two to use, e.g. "
                                 f"--action-map {start},{start + n - 1}")
            action_map = (start, start + 1)
        if any(not float(a).is_integer() for a in action_map):
            raise ValueError(f"action-map: {env_id}'s actions are the integers of {act}, got {tuple(action_map)}")
        pair = tuple(int(a) for a in action_map)
        if len(pair) != 2 or pair[0] == pair[1] or any(not act.contains(a) for a in pair):
            raise ValueError(f"action-map: must be two different actions of {act}, got {pair}")
        return "discrete", pair, ()
    if isinstance(act, spaces.Box) and act.shape in ((), (1,)) and np.issubdtype(act.dtype, np.floating):
        low, high = float(np.min(act.low)), float(np.max(act.high))
        if action_map is None:
            if not (math.isfinite(low) and math.isfinite(high)) or max(abs(low), abs(high)) >= UNBOUNDED:
                raise ValueError(f"action-map: {env_id}'s actions {act} are unbounded; give the two values to use, "
                                 f"e.g. --action-map=-1,1")
            action_map = (low, high)
        pair = tuple(float(a) for a in action_map)
        if len(pair) != 2 or pair[0] == pair[1] or any(not low <= a <= high for a in pair):
            raise ValueError(f"action-map: must be two different values within {env_id}'s action range "
                             f"[{low:g}, {high:g}], got {tuple(action_map)}")
        return "box", tuple(int(a) if a.is_integer() else a for a in pair), tuple(act.shape)
    raise ValueError(f"env: {env_id} acts in {act}; the learner takes {ACCEPTED_ACTIONS}")


def env_spec(env_id: str, bounds=None, action_map=None, **kwargs) -> EnvSpec:
    """Check that ``env_id`` (with ``gymnasium.make`` keyword ``kwargs``) fits the learner, and fill its
    bounds and actions. What it must offer, each a one-line error before anything runs:

    * a 1-D ``Box`` observation with finite bounds on every input, or ``bounds`` for those it leaves
      unbounded (an infinite bound, or one at float32's largest value, Gymnasium's "unbounded"): the
      range the fixed partition splits and the SOMs start in. ``bounds``: one ``(lo, hi)`` or ``None``
      per input, or ``"LO:HI,_,..."``;
    * ``Discrete(2)`` actions, or ``Discrete(n)`` and an ``action_map`` of the two to use; or a
      one-dimensional ``Box``, whose two actions are ``action_map``'s values, by default its low and
      high."""
    import gymnasium as gym

    try:
        env = gym.make(env_id, **kwargs)
    except Exception as e:  # an unknown id, a missing dependency, bad kwargs: one line
        raise ValueError(f"env: cannot make {env_id!r} ({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''})"
                         ) from None
    try:
        return spec_of(env, bounds, action_map, env_id=env_id, kwargs=kwargs)
    finally:
        env.close()


def spec_of(env, bounds=None, action_map=None, *, env_id: str | None = None, kwargs: dict | None = None) -> EnvSpec:
    """:func:`env_spec` of an environment already made (its spaces and its ``spec``: the id and keywords
    that make another like it; one without a ``spec`` is named by its class)."""
    from gymnasium import spaces

    if isinstance(bounds, str):
        bounds = parse_bounds(bounds)
    if isinstance(action_map, str):
        action_map = parse_action_map(action_map)
    gspec = getattr(env, "spec", None)
    if env_id is None:
        env_id = gspec.id if gspec is not None else type(getattr(env, "unwrapped", env)).__name__
    if kwargs is None:
        kwargs = dict(gspec.kwargs) if gspec is not None else {}
    obs, act = env.observation_space, env.action_space
    limit = getattr(gspec, "max_episode_steps", None) if gspec is not None else None
    solved = getattr(gspec, "reward_threshold", None) if gspec is not None else None
    if not isinstance(obs, spaces.Box) or len(obs.shape) != 1:
        raise ValueError(f"env: {env_id} observes {obs}; the learner needs a 1-D Box observation")
    kind, action_map, shape = _actions(env_id, act, action_map)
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
    return EnvSpec(env_id, out, action_map, dict(kwargs), kind, None if limit is None else int(limit),
                   tuple(i for i in range(d) if given[i] is not None), shape,
                   None if solved is None else float(solved))


# ------------------------------------------------------------------ the probe
@dataclass(frozen=True)
class Probe:
    """What :func:`probe_env`'s episodes of random actions showed: each episode's length, return and
    end (``terminated``), whether its last ``info`` said ``is_success`` (None where it has no such
    key), and the range of every input over all their steps."""

    lengths: np.ndarray
    returns: np.ndarray
    terminated: np.ndarray
    is_success: tuple
    low: np.ndarray
    high: np.ndarray
    seed: int
    max_episode_steps: int | None = None
    states: np.ndarray | None = field(default=None, repr=False)  # (steps + resets, d): every input seen

    def central(self, quantile: float) -> tuple[np.ndarray, np.ndarray]:
        """Each input's ``quantile`` and ``1 - quantile`` quantiles over every state the probe saw."""
        states = np.stack([self.low, self.high]) if self.states is None else self.states
        return np.quantile(states, quantile, axis=0), np.quantile(states, 1.0 - quantile, axis=0)

    @property
    def episodes(self) -> int:
        return int(self.lengths.size)

    @property
    def steps(self) -> int:
        return int(self.lengths.sum())

    @property
    def mean_length(self) -> float:
        return float(self.lengths.mean())

    @property
    def reward_per_step(self) -> float:
        return float(self.returns.sum() / max(1, self.steps))

    def to_dict(self) -> dict:
        return {"episodes": self.episodes, "steps": self.steps, "seed": self.seed,
                "lengths": self.lengths.tolist(), "returns": self.returns.tolist(),
                "terminated": self.terminated.tolist(), "low": self.low.tolist(), "high": self.high.tolist(),
                "max_episode_steps": self.max_episode_steps}


def probe_env(env, actions: Sequence, episodes: int = PROBE_EPISODES, seed: int = 0,
              max_steps: int | None = None, step_cap: int = PROBE_STEP_CAP, until_ended: bool = True) -> Probe:
    """Play ``episodes`` episodes of ``env`` choosing each step's action uniformly from ``actions``
    (the learner's two, :attr:`EnvSpec.actions`), the environment's first reset and the draws seeded
    with ``seed``; an episode also ends after ``max_steps`` steps (a truncation), and the probe after
    ``step_cap`` steps in all. With ``until_ended``, a probe none of whose episodes the environment
    ended itself (each reached the time limit) goes on until one does, or to ``step_cap``: whether
    random actions ever reach the environment's own end (a goal) is part of the reading
    (:func:`read_success`)."""
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    seen = [np.asarray(obs, dtype=np.float64).reshape(-1)]
    lengths, returns, ends, said = [], [], [], []
    total = 0
    k = 0
    while True:
        t, ret = 0, 0.0
        while True:
            obs, reward, terminated, truncated, info = env.step(actions[int(rng.integers(2))])
            t += 1
            total += 1
            ret += float(reward)
            seen.append(np.asarray(obs, dtype=np.float64).reshape(-1))
            if (max_steps is not None and t >= max_steps) or total >= step_cap:
                truncated = True
            if terminated or truncated:
                break
        lengths.append(t)
        returns.append(ret)
        ends.append(bool(terminated))
        said.append(bool(info["is_success"]) if "is_success" in info else None)
        k += 1
        if total >= step_cap or (k >= episodes and not (until_ended and not any(ends))):
            break
        obs, _ = env.reset()
        seen.append(np.asarray(obs, dtype=np.float64).reshape(-1))
    states = np.stack(seen)
    limit = getattr(getattr(env, "spec", None), "max_episode_steps", None)
    return Probe(np.array(lengths, dtype=np.int64), np.array(returns), np.array(ends, dtype=bool), tuple(said),
                 states.min(axis=0), states.max(axis=0), int(seed), None if limit is None else int(limit), states)


# ------------------------------------------------------------------ which end is a success
_OTHERS = {"truncation": "termination", "termination": "truncation", "threshold": "truncation or termination"}
"""The readings the output offers instead of each."""


@dataclass(frozen=True)
class SuccessReading:
    """Which episodes are successes (``success_on``, :data:`SUCCESS_ON`, with its ``threshold``), whether
    the task is a survival or a goal task (``kind``), what told it (``source``: ``"given"``,
    ``"is_success"``, ``"ends"``, ``"rewards"``, ``"none"`` or ``"file"``) and why, in a sentence
    (``why``)."""

    success_on: str
    source: str
    why: str
    kind: str = "survival"  # "survival" or "goal"
    threshold: float | None = None

    @property
    def line(self) -> str:
        """One line: the reading, why, and how to change it."""
        if self.source == "is_success":
            return f"success: the episodes' info['is_success'] ({self.why})"
        task = ("a survival task (reaching the time limit is lasting; the environment ends a failing episode)"
                if self.kind == "survival" else
                "a goal task (the environment ends an episode at its goal; the time limit is not reaching it)")
        if self.success_on == "threshold":
            what = f"an episode succeeds when its return reaches {self.threshold:g}, the environment's reward_threshold"
        elif self.success_on == "truncation":
            what = "an episode succeeds when it reaches the time limit"
        else:
            what = "an episode succeeds when the environment ends it"
        how = "" if self.source == "given" else f" (--success-on {_OTHERS[self.success_on]} reads it otherwise)"
        return f"success: {task}, {self.why}; {what}{how}"

    def to_dict(self) -> dict:
        return {"success_on": self.success_on, "threshold": self.threshold, "kind": self.kind, "source": self.source,
                "why": self.why}


def given_success(success_on: str, threshold: float | None = None, kind: str | None = None) -> SuccessReading:
    """The reading a user gave (``--success-on``), checked; ``"threshold"`` needs its threshold."""
    check_success_on(success_on)
    if success_on == "threshold":
        if threshold is None or not math.isfinite(float(threshold)):
            raise ValueError("success_on: 'threshold' needs a finite threshold; the environment gives no "
                             "reward_threshold")
        threshold = float(threshold)
    else:
        threshold = None
    if kind is None:
        kind = "survival" if success_on == "truncation" else "goal"
    return SuccessReading(success_on, "given", "as given", kind, threshold)


def read_success(probe: Probe, given: str | None = None, reward_threshold: float | None = None) -> SuccessReading:
    """Tell a survival task from a goal task, and choose which episodes are successes, from what the
    environment gives, in this order:

    1. ``given`` (``--success-on``): the user's reading;
    2. ``info["is_success"]`` at the episodes' ends: the environment says it;
    3. the kind of task, from the probe's episodes: with both ends seen, the end whose episodes return
       more is the success (a goal reached returns more than a time-out; a pole that falls returns
       less than one balanced to the limit); with one end seen, the sign of the reward per step: below
       zero every step costs, so ending sooner is better and the environment's end is the goal
       (Acrobot, MountainCar); above zero every step earns, so lasting is better (CartPole); zero
       tells nothing and the survival reading is taken, said as a guess;
    4. where the environment gives a ``reward_threshold`` (its ``spec.reward_threshold``: the return at
       which Gymnasium calls it solved), an episode succeeds when its return reaches it
       (``"threshold"``) on a survival task, and on a goal task whose goal the probe's random actions
       reached at least once: reaching the goal is not yet doing it well, and a learner told only its
       successes then learns to do it well. On a goal task whose goal random actions never reached
       (the probe goes on until they do, to :data:`PROBE_STEP_CAP` steps), and without a threshold,
       the kind of task decides (``"truncation"`` or ``"termination"``): a threshold no episode comes
       near would tell the learner of failures only.
    """
    if given is not None:
        return given_success(given, reward_threshold)
    said = [s for s in probe.is_success if s is not None]
    if said:
        return SuccessReading("truncation", "is_success", f"{len(said)} of {probe.episodes} probe episodes said it")
    term, trunc = probe.terminated, ~probe.terminated
    n = probe.episodes
    if term.any() and trunc.any():
        r_term, r_trunc = float(probe.returns[term].mean()), float(probe.returns[trunc].mean())
        kind, source = ("goal" if r_term > r_trunc else "survival"), "ends"
        why = (f"of {n} probe episodes of random actions, the {int(term.sum())} the environment ended returned "
               f"{r_term:.4g} on average, the {int(trunc.sum())} cut at the time limit {r_trunc:.4g}")
    else:
        r = probe.reward_per_step
        ended = "all ended by themselves" if term.all() else "all reached the time limit"
        source = "rewards"
        if r < 0:
            kind, why = "goal", (f"{n} probe episodes of random actions {ended} at a reward of {r:.3g} a step: every "
                                 f"step costs, so ending sooner is the aim")
        elif r > 0:
            kind, why = "survival", (f"{n} probe episodes of random actions {ended} at a reward of {r:.3g} a step: "
                                     f"every step earns, so lasting is the aim")
        else:
            kind, source, why = "survival", "none", (f"{n} probe episodes of random actions {ended} and returned "
                                                     f"nothing, which tells neither kind: a guess")
    if reward_threshold is not None and math.isfinite(float(reward_threshold)):
        if kind == "survival" or term.any():
            return SuccessReading("threshold", source, why, kind, float(reward_threshold))
        why += (f"; random actions never reached the goal in {n} episodes, so an episode that reaches it at all is a "
                f"success (the reward_threshold, {float(reward_threshold):g}, would tell the learner of failures only)")
    return SuccessReading("truncation" if kind == "survival" else "termination", source, why, kind)


CONTRADICTION_MIN = 10
"""Episodes of each outcome :func:`contradiction` needs before it speaks."""


def contradiction(success: np.ndarray, returns: np.ndarray, success_on: str,
                  minimum: int = CONTRADICTION_MIN) -> str | None:
    """A warning when the episodes so far contradict the reading: the "successes" return less on
    average than the failures (with at least ``minimum`` of each); else ``None``."""
    success = np.asarray(success, dtype=bool).reshape(-1)
    returns = np.asarray(returns, dtype=np.float64).reshape(-1)
    n_ok, n_bad = int(success.sum()), int((~success).sum())
    if n_ok < minimum or n_bad < minimum:
        return None
    r_ok, r_bad = float(returns[success].mean()), float(returns[~success].mean())
    if r_ok >= r_bad:
        return None
    others = _OTHERS[success_on]
    return (f"warning: the episodes contradict the reading success_on={success_on}: its {n_ok} successes "
            f"returned {r_ok:.4g} on average, its {n_bad} failures {r_bad:.4g}; --success-on {others} reads them "
            f"otherwise")
