"""The step-by-step learner for any Gymnasium environment with a Box observation and two actions."""

from __future__ import annotations

import io
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from somrl.env.reading import check_success_on, episode_success, spec_of
from somrl.fields import check_integer, is_integer
from somrl.files import write_atomic
from somrl.learner.config import LearnerConfig
from somrl.learner.env_defaults import setup_env
from somrl.learner.presets import configure
from somrl.learner.system import (
    N_MEASURED,
    TRIALS_DONE,
    SystemArrays,
    act,
    allocate,
    end_trial,
    init_system,
    reindex,
    system_bounds,
)
from somrl.partition.som import classify_many
from somrl.tasks import get_task
from somrl.tasks.truck import Task as _TruckTask

__all__ = ["Agent", "run_agent", "Outcomes", "FORMAT", "load_for_task"]

FORMAT = "somrl-system"
FORMAT_VERSION = 1


def _check_bounds(bounds) -> np.ndarray:
    try:
        b = np.asarray(bounds, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"bounds: must be a sequence of (lo, hi) pairs, got {bounds!r}") from None
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] < 1:
        raise ValueError(f"bounds: must be a sequence of (lo, hi) pairs, one per input, got shape {b.shape}")
    for i, (lo, hi) in enumerate(b):
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError(f"bounds[{i}]: must be finite, got ({lo}, {hi})")
        if not lo < hi:
            raise ValueError(f"bounds[{i}]: lo must be < hi, got ({lo}, {hi})")
    return b


class Agent:
    """Hougen's learning system as a step-by-step agent.

    >>> import gymnasium as gym, somrl
    >>> env = gym.make("somrl/TruckBacking-v0", task="small-angles")
    >>> agent = somrl.Agent(version=6, units=6, task="small-angles", seed=0)
    >>> obs, _ = env.reset(seed=1)
    >>> agent.act(obs) in (0, 1)
    True

    Parameters
    ----------
    version, units:
        Table 5.1 version (1-6) and units per input dimension (eta >= 2).
    bounds:
        ``[(lo, hi), ...]`` per input: the range split by fixed partitioning and the range of
        the SOMs' random initial weights. Defaults to the task's (``task``), else to
        ``observation_space``'s bounds when they are finite.
    task:
        One of the thesis's tasks (a name or a :class:`somrl.tasks.Task`): the configuration is the
        task's calibrated one (:func:`somrl.learner.presets.configure`, the same as ``run_batch``
        and the CLI give for the same request) and the bounds are the task's fixed partition.
        Without a task, the configuration is :class:`LearnerConfig`'s defaults, calibrated to the
        one-trailer truck (see its docstring for a starting point on other plants). The agent keeps
        it (``agent.task``), and :meth:`save` records it, so that ``somrl evaluate FILE`` runs the
        saved system on it.
    observation_space:
        A 1-D ``gymnasium.spaces.Box``, used for the bounds when neither ``bounds`` nor ``task``
        is given.
    seed:
        Seeds the generator of the initial weights (the only random draws the learner makes).
    config:
        A full :class:`LearnerConfig`; ``version``/``units``/``overrides`` replace its fields.
    **overrides:
        Any other :class:`LearnerConfig` field, e.g. ``half_life=40``.

    ``act(obs)`` returns 1 (the output weight is positive: "right" in the truck task) or 0;
    ``end_trial(success)`` applies the end-of-trial learning. Set ``learning = False`` to use
    the trained system without changing it.
    """

    def __init__(self, version: int | None = None, units: int | None = None, bounds=None, *, task=None,
                 observation_space=None, seed: int | None = None, config: LearnerConfig | None = None,
                 box_table=None, **overrides) -> None:
        if task is not None:
            task = get_task(task)
        self.task = task  # the task it was made for (None: bounds or an observation space only)
        if task is not None and bounds is None:
            bounds = task.input_bounds
        if config is None and task is not None:
            self.config = configure(task, version, units, **overrides)
        else:
            base = config if config is not None else LearnerConfig()
            changes = dict(overrides)
            if version is not None:
                changes["version"] = version
            if units is not None:
                changes["units"] = units
            self.config = base.replace(**changes) if changes else base
        if bounds is None:
            if observation_space is None:
                raise ValueError("bounds: give bounds=[(lo, hi), ...] or an observation_space with finite bounds")
            low = np.asarray(getattr(observation_space, "low", None), dtype=np.float64)
            high = np.asarray(getattr(observation_space, "high", None), dtype=np.float64)
            if low.ndim != 1:
                raise ValueError("observation_space: must be a 1-D Box; give bounds=[(lo, hi), ...] instead")
            if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
                raise ValueError(
                    "bounds: the observation space is unbounded; give bounds=[(lo, hi), ...] explicitly"
                )
            bounds = np.stack([low, high], axis=1)
        self.bounds = _check_bounds(bounds)
        self.d = self.bounds.shape[0]
        if box_table is None and task is not None:
            box_table = self.config.box_table(task)
        self.box_table = None if self.config.boxes == "grid" else box_table
        self._p = self.config.kernel_params(self.d, self.box_table)
        self.system: SystemArrays = allocate(self._p)
        self.learning = True
        self.seed = seed
        self.setup = None  # Agent.for_env's: what the environment gave (somrl.learner.env_defaults.EnvDefaults)
        self.env_actions: tuple = (0, 1)  # the environment's actions for the agent's 0 and 1
        self.success_on = "truncation"  # which end of an episode is a success, where its info does not say
        self.success_threshold: float | None = None  # the return at which an episode succeeds (success_on="threshold")
        self._rng = np.random.default_rng(seed)
        lo, hi = system_bounds(self._p, self.bounds[:, 0], self.bounds[:, 1])
        init_system(self._rng, self._p, lo, hi, self.system)

    @classmethod
    def for_env(cls, env, config=None, *, seed: int | None = None, bounds=None, action_map=None,
                success_on: str | None = None, trials: int = 500, **overrides) -> Agent:
        """An agent for the Gymnasium environment ``env``.

        On one of somrl's own environments (``somrl/TruckBacking-v0``, ``somrl/CartPole1983-v0``) the
        learner is its task's calibrated one (``task.learner_set`` on top of the defaults), on the
        observation space's bounds. On any other, the learner is what the environment gives
        (:func:`somrl.learner.env_defaults.setup_env`): a probe of a few episodes of random actions on a
        new environment of the same spec (on ``env`` itself when it has none), which end of an episode
        is a success (``success_on``, or read from the environment), and the rule of
        :data:`somrl.learner.env_defaults.RULE` for runs of ``trials`` episodes; or ``config``, a
        :class:`LearnerConfig` or a tuned set's path (``somrl tune --env``). ``bounds`` and
        ``action_map`` are :func:`somrl.env.reading.env_spec`'s; ``overrides`` are fields on top
        (``version=2``, ``half_life=5``). ``seed`` seeds the initial weights and the probe.

        The agent keeps what it was set up with: ``agent.setup`` (the reading, the rule's choices and
        why), ``agent.env_actions`` (the environment's actions for its 0 and 1) and
        ``agent.success_on``, which :func:`run_agent` uses by default.
        """
        task = getattr(getattr(env, "unwrapped", env), "task", None)
        if task is not None and hasattr(task, "learner_set"):  # one of somrl's environments: its task's set
            n = getattr(env.action_space, "n", None)
            if n != 2:
                raise ValueError(f"env: the action space must be Discrete(2), got {env.action_space}")
            kwargs = dict(overrides)
            if task.box_table is not None:
                kwargs.setdefault("box_table", task.box_table)  # used only with boxes="task"
            if config is None:
                kwargs = dict(task.learner_set) | kwargs
            else:
                kwargs["config"] = config
            return cls(observation_space=env.observation_space, seed=seed, **kwargs)
        spec = spec_of(env, bounds, action_map)
        probe_on = None if getattr(env, "spec", None) is not None else env
        setup = setup_env(spec, trials, 0 if seed is None else seed, config, success_on, overrides, env=probe_on)
        agent = cls(config=setup.config, bounds=setup.bounds, seed=seed)
        agent.setup, agent.env_actions, agent.success_on = setup, spec.actions, setup.success_on
        agent.success_threshold = setup.success.threshold
        return agent

    @property
    def trials_done(self) -> int:
        return int(self.system.counters[TRIALS_DONE])

    def act(self, obs) -> int:
        """The action for observation ``obs`` (and, when learning, log and fire; §4.1)."""
        x = np.asarray(obs, dtype=np.float64).reshape(-1)
        if x.shape[0] != self.d:
            raise ValueError(f"obs: expected {self.d} inputs, got {x.shape[0]}")
        if not np.all(np.isfinite(x)):
            raise ValueError(f"obs: inputs must be finite, got {x}")
        return int(act(self._p, self.system, x, self.learning))

    def end_trial(self, success: bool, measure: float | None = None) -> None:
        """End the current trial and learn: ``success`` is the task's outcome, ``measure`` the
        trial's measure (larger is better: its return, its length, ...), which the relative critic
        compares with the recent trials' (``LearnerConfig.critic``; the task's critic ignores it)."""
        if not (isinstance(success, (bool, np.bool_)) or (is_integer(success) and success in (0, 1))):
            raise ValueError(f"success: must be a bool (or 0 or 1), got {success!r}")
        if isinstance(measure, (str, bytes, bool, np.bool_)):
            raise ValueError(f"measure: must be a finite number, got {measure!r}")
        if measure is None:
            if self.config.has_baseline:
                raise ValueError(f"measure: the {self.config.critic} critic compares each trial's measure with the recent "
                                 "trials'; give end_trial(success, measure), e.g. the trial's return")
            measure = 0.0
        try:
            m = float(measure)
        except (TypeError, ValueError):
            raise ValueError(f"measure: must be a finite number, got {measure!r}") from None
        if not math.isfinite(m):
            raise ValueError(f"measure: must be a finite number, got {measure!r}")
        if self.learning:
            end_trial(self._p, self.system, bool(success), m)

    def units_of(self, points) -> np.ndarray:
        """The responding unit (flat label) for each input point ``(n, d)``, without learning."""

        pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, self.d))
        out = np.empty(pts.shape[0], dtype=np.int64)
        s = self.system
        classify_many(self._p.partition, s.in_w, pts, self._p.input_scale, np.zeros_like(s.xq), s.order, s.keys,
                      s.cert, self._p.box_counts, out)
        return out

    def input_weights(self) -> np.ndarray:
        """The input weights in the observation's units (radians for the truck tasks), as floats."""
        return self.system.in_w / (self._p.input_scale if self._p.integer else 1.0)

    def actions(self, points) -> np.ndarray:
        """Actions for many input points ``(n, d)`` without learning: 1 where the unit's weight > 0."""
        return (self.system.out_w[self.units_of(points)] > 0).astype(np.int64)

    # ------------------------------------------------------------------ persistence
    def save(self, path: str | os.PathLike, **metadata) -> None:
        """Write the trained system to ``path`` (npz: arrays plus a JSON header), atomically. The header
        records the agent's task where it has one (its name, and its fields when it is not the named task
        unchanged), so that :func:`load_for_task` and ``somrl evaluate FILE`` find it; ``metadata`` adds
        to the header (plain data) or replaces what it records."""
        if self.task is not None:
            metadata = task_record(self.task) | metadata
        if self.box_table is not None:
            metadata = {"box_table": {"thresholds": np.asarray(self.box_table[0]).tolist(),
                                      "counts": np.asarray(self.box_table[1]).tolist()}} | metadata
        save_system(path, self.config, self.bounds, self.system, **metadata)

    @classmethod
    def from_system(cls, config: LearnerConfig, bounds, system: SystemArrays, box_table=None) -> Agent:
        """An agent holding a copy of a trained system's weights (e.g. a batch run's first system);
        ``box_table``: the task's thresholds, for ``boxes="task"``."""
        agent = cls(config=config, bounds=bounds, seed=0, box_table=box_table)
        for name in ("out_w", "in_w", "baseline"):
            getattr(agent.system, name)[...] = getattr(system, name)
        reindex(agent._p, agent.system)
        agent.system.counters[TRIALS_DONE] = system.counters[TRIALS_DONE]
        agent.system.counters[N_MEASURED] = system.counters[N_MEASURED]
        return agent

    @classmethod
    def load(cls, path: str | os.PathLike) -> Agent:
        """An agent with the system saved at ``path`` (learning continues from it)."""
        config, bounds, system, meta = load_system(path)
        agent = cls.from_system(config, bounds, system, _stored_table(meta))
        agent.metadata = meta
        return agent


def save_system(path, config: LearnerConfig, bounds: np.ndarray, system: SystemArrays, **metadata) -> None:
    header = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "config": config.to_dict(),
        "bounds": np.asarray(bounds).tolist(),
        "trials_done": int(system.counters[TRIALS_DONE]),
        **metadata,
    }
    arrays = {"out_w": system.out_w, "in_w": system.in_w}
    if config.has_baseline:  # the critic's memory: its baseline and how many trials it has seen
        header["trials_measured"] = int(system.counters[N_MEASURED])
        arrays["baseline"] = system.baseline
    buf = io.BytesIO()
    np.savez(buf, header=np.array(json.dumps(header)), **arrays)
    write_atomic(path, buf.getvalue())


def _stored_table(header: dict):
    """The ``(thresholds, counts)`` a saved system of ``boxes="task"`` keeps in its header (None
    for the grid)."""
    t = header.get("box_table")
    if t is None:
        return None
    return np.asarray(t["thresholds"], dtype=np.float64), np.asarray(t["counts"], dtype=np.int64)


def load_system(path) -> tuple[LearnerConfig, np.ndarray, SystemArrays, dict]:
    """Read a file written by :func:`save_system`; ``ValueError`` if it is not one."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            header = json.loads(str(z["header"][()]))
            out_w = np.array(z["out_w"])
            in_w = np.array(z["in_w"])
            baseline = np.array(z["baseline"]) if "baseline" in z.files else None
    except FileNotFoundError:
        raise ValueError(f"file: {path} does not exist") from None
    except Exception as e:  # zip/npz/JSON errors of every kind
        raise ValueError(f"file: {path} is not a saved somrl system ({type(e).__name__})") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise ValueError(f"file: {path} is not a saved somrl system (no '{FORMAT}' header)")
    if header.get("format_version") != FORMAT_VERSION:
        raise ValueError(f"file: {path} has format version {header.get('format_version')!r}; "
                         f"this somrl reads {FORMAT_VERSION}")
    try:  # what the file holds is named as the file's, not as an argument's
        config = LearnerConfig.from_dict(header.get("config"))
    except ValueError as e:
        raise ValueError(f"file: {path} holds a config that is not valid ({e})") from None
    try:
        bounds = _check_bounds(header.get("bounds"))
    except ValueError as e:
        raise ValueError(f"file: {path} holds input bounds that are not valid ({e})") from None
    try:
        p = config.kernel_params(bounds.shape[0], _stored_table(header))
    except (ValueError, TypeError, KeyError) as e:
        raise ValueError(f"file: {path}: {e}") from None
    system = allocate(p)
    if out_w.shape != system.out_w.shape or in_w.shape != system.in_w.shape:
        raise ValueError(f"file: {path} has networks of the wrong shape for its config")
    for name, arr in (("out_w", out_w), ("in_w", in_w)):
        if arr.dtype.kind not in "biuf" or not np.all(np.isfinite(arr)):
            raise ValueError(f"file: {path} holds non-finite or non-numeric weights ({name})")
        stored = arr.astype(system.out_w.dtype)
        if not np.array_equal(stored, arr):
            raise ValueError(f"file: {path}: its {name} do not fit the {config.arithmetic} system of its config "
                             f"({system.out_w.dtype} words)")
        getattr(system, name)[...] = stored
    system.counters[TRIALS_DONE] = int(header.get("trials_done", 0))
    if config.has_baseline:  # a file saved before the critic existed has the task's critic
        measured = header.get("trials_measured")
        if baseline is None or not is_integer(measured, plain=True) or measured < 0:
            raise ValueError(f"file: {path} has the {config.critic} critic but not its baseline")
        if baseline.shape != system.baseline.shape or baseline.dtype.kind not in "biuf" \
                or not np.all(np.isfinite(baseline)) or not np.array_equal(baseline.astype(system.baseline.dtype),
                                                                           baseline):
            raise ValueError(f"file: {path} has a critic baseline that does not fit its config")
        system.baseline[...] = baseline.astype(system.baseline.dtype)
        system.counters[N_MEASURED] = measured
    meta = {k: v for k, v in header.items() if k not in ("config", "bounds")}
    return config, bounds, system, meta


@dataclass
class Outcomes:
    """Per-trial results of :func:`run_agent`."""

    success: np.ndarray  # bool, one per trial
    lengths: np.ndarray  # steps per trial
    returns: np.ndarray | None = None  # the sum of the environment's rewards per trial
    measures: np.ndarray | None = None  # the measure the critic was given per trial (see run_agent)

    @property
    def success_rate(self) -> float:
        return float(100.0 * self.success.mean()) if self.success.size else float("nan")


def run_agent(agent: Agent, env, trials: int, seed: int | None = None, max_steps: int | None = None,
              action_map=None, progress=None, success_on: str | None = None, on_trial=None,
              threshold: float | None = None) -> Outcomes:
    """Run ``agent`` on ``env`` for ``trials`` trials (episodes) and return their outcomes.

    The environment is reset with ``seed`` once, before the first trial. A trial ends when the
    env terminates or truncates (or after ``max_steps`` steps, read as a time limit). Its outcome
    is its last ``info["is_success"]`` where the environment gives one and ended the trial itself
    (somrl's environments do), else ``success_on`` decides (:func:`somrl.env.reading.episode_success`): ``"truncation"``
    (default), a survival task's reading: an episode that reaches its time limit succeeded, one
    that terminates failed (CartPole); ``"termination"``, a goal task's: terminating is reaching the
    goal (MountainCar, Acrobot), and the time limit a failure; ``"threshold"``: the episode's return
    reaches ``threshold`` (the environment's ``reward_threshold``). With ``agent.learning`` the agent
    learns at the end of each trial, told its success and its *measure* (what a critic with a
    baseline compares, ``LearnerConfig.critic``): the last step's ``info["measure"]`` where the
    environment gives one (somrl's environments: the task's measure), else the trial's return, the
    sum of its rewards.

    ``action_map``: the environment's actions for the agent's 0 and 1, as ``env.step`` takes them,
    e.g. ``(0, 2)`` for an environment of three actions, or two arrays for a ``Box``
    (:attr:`somrl.env.reading.EnvSpec.actions`); default the agent's ``env_actions`` (an agent of
    :meth:`Agent.for_env`), else the actions 0 and 1 themselves. ``success_on`` defaults to the agent's
    reading (:meth:`Agent.for_env`), else ``"truncation"``, and ``threshold`` to its
    ``success_threshold``.
    ``progress(k)`` is called after each trial with the number of trials done, ``on_trial(k, success,
    ret, steps)`` with the trial's index, outcome, return and length; when it returns ``True`` the run
    stops after that trial (a budget of steps, say), and the outcomes hold the trials run.
    """
    check_integer("trials", trials, "an integer >= 1", lo=1)
    if success_on is None:
        success_on = agent.success_on
    check_success_on(success_on)
    if threshold is None:
        threshold = agent.success_threshold
    actions = agent.env_actions if action_map is None else tuple(action_map)
    if len(actions) != 2:
        raise ValueError(f"action_map: must hold two actions, got {action_map!r}")
    success = np.zeros(trials, dtype=bool)
    lengths = np.zeros(trials, dtype=np.int64)
    returns = np.zeros(trials)
    measures = np.zeros(trials)
    obs, _ = env.reset(seed=seed)
    for k in range(trials):
        t = 0
        ret = 0.0
        while True:
            obs, reward, terminated, truncated, info = env.step(actions[agent.act(obs)])
            t += 1
            ret += float(reward)
            if terminated or truncated:
                ok = episode_success(terminated, info, success_on, ret, threshold)
                break
            if max_steps is not None and t >= max_steps:  # cut here: a time limit, the environment's info aside
                ok = episode_success(False, {}, success_on, ret, threshold)
                break
        measure = float(info["measure"]) if "measure" in info else ret
        agent.end_trial(ok, measure)
        success[k] = ok
        lengths[k] = t
        returns[k] = ret
        measures[k] = measure
        stop = bool(on_trial(k, ok, ret, t)) if on_trial is not None else False
        if progress is not None:
            progress(k + 1)
        if stop:
            n = k + 1
            return Outcomes(success[:n], lengths[:n], returns[:n], measures[:n])
        obs, _ = env.reset()
    return Outcomes(success, lengths, returns, measures)


def check_fits(bounds: np.ndarray, task, source: str) -> None:
    """A system trained with input ``bounds`` (from ``source``, for the message) runs on ``task``
    only if the task has as many inputs, bounded the same way (the partition covers those angles)."""
    bounds = np.asarray(bounds)
    if bounds.shape != task.input_bounds.shape:
        raise ValueError(f"task: {task.name!r} has {task.n_inputs} inputs; the system in {source} was trained on "
                         f"{bounds.shape[0]}")
    if not np.allclose(bounds, task.input_bounds):
        raise ValueError(f"task: {task.name!r} bounds its inputs otherwise than the task the system in {source} "
                         f"was trained on (its partition covers other angles)")


def task_from_dict(data: dict):
    """A task from its recorded fields (any plant's: ``Task.from_dict`` reads its ``"plant"``)."""
    return _TruckTask.from_dict(data)


def task_record(task) -> dict:
    """What a saved system's header records of the task it was trained on: its name, and its fields
    (``task_fields``, :meth:`somrl.tasks.Task.to_dict`) when it is not the catalogue's task of that name."""
    task = get_task(task)
    try:
        named = get_task(task.name)
    except ValueError:
        named = None
    return {"task": task.name} | ({} if task == named else {"task_fields": task.to_dict()})


def load_for_task(path, task=None):
    """``(agent, task)``: the system saved at ``path`` and the task to run it on -- ``task`` (a name
    or a :class:`somrl.tasks.Task`), or the one it was trained on -- checked to fit it
    (:func:`check_fits`)."""

    agent = Agent.load(path)
    fields = agent.metadata.get("task_fields") if task is None else None
    name = task if task is not None else agent.metadata.get("task")
    if name is None:
        raise ValueError(f"task: {path} names no task; give one")
    t = get_task(name) if fields is None else task_from_dict(fields)
    check_fits(agent.bounds, t, str(path))
    return agent, t
