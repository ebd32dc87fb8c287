"""The learner's defaults on a user's own environment, set by one rule from what the environment gives.

The thesis's tasks and somrl's shipped tasks carry calibrated sets (:func:`somrl.learner.presets.configure`).
An environment a user brings has none; its defaults come from :func:`env_defaults`, which reads

* the environment's observation space (and the ``--bounds`` given for inputs it leaves unbounded) and
  its time limit (``max_episode_steps``);
* the episodes of random actions of :func:`somrl.env.reading.probe_env`: their lengths, their returns,
  how they ended and the inputs they visited;
* which end of an episode is a success (:func:`somrl.env.reading.read_success`);
* the run's length in episodes,

and sets the step- and trial-valued parameters from them by the rule written out in :data:`RULE`
(each value with the reason the output prints). It is one rule, not a table of environments: the
constants in it were found by a search over Gymnasium's classic control environments and checked on
environments the search did not use (``benchmarks/env_rule.py``; docs/environments.md). Every value it
chooses can be overridden (``--set FIELD=VALUE``, or keyword arguments of the library's calls); a tuned
set (``somrl tune --env``) replaces the rule's fields with its own (:func:`load_env_config`).

:func:`setup_env` composes the reading and the rule: the one path from an environment to a learner's
configuration and bounds, which ``somrl train --env``, :func:`somrl.runner.envs.run_env` and
:meth:`somrl.Agent.for_env` all take.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from somrl.env.reading import (
    PROBE_EPISODES,
    EnvSpec,
    Probe,
    SuccessReading,
    given_success,
    probe_env,
    read_success,
)
from somrl.fields import check_integer, show_number
from somrl.learner.config import LearnerConfig, checked_overrides
from somrl.learner.presets import configure

__all__ = ["RULE", "EnvDefaults", "env_defaults", "setup_env", "probe_seed", "load_env_config", "ENV_CONFIG_FORMAT",
           "env_config_data"]

RULE = {
    "quantile": 0.05,
    "units_cap": 100,
    "half_life_share": 0.1,
    "coop_share": 0.05,
    "output_init": 2,
    "saturation": 130_000,
}
"""The rule's constants (**ours**, found by measurement: ``benchmarks/env_rule.py``, docs/environments.md):

* ``quantile``: each input's range for the partition is centred on the middle of its observation space
  (or of the given bounds), and reaches as far as the farther of the probe's ``quantile`` and 1 -
  ``quantile`` quantiles of that input (over all the probe's steps), within the space's bounds.
  Gymnasium's spaces bound what an input can be, not what it is: CartPole-v1 bounds its pole's angle at
  twice the angle at which an episode ends, and a grid over the space puts the whole balancing range in
  one box. The range stays centred on the space's middle so that an even grid has a boundary there (at
  an input's zero where the space is symmetric: the sign of an angle, of a velocity), as the thesis's
  grids have at a hitch angle of zero;
* ``units_cap``: the units per input are the most (2 to 6, the thesis's default size) whose output
  network, units^d units, stays within this many: 3 for four inputs, 2 for six, 6 for two;
* ``half_life_share``: L, in steps, is this share of the probe's mean episode (at least 1): eq 4.3 then
  blames (or credits) what the system did in about the last tenth of an episode, the time scale on which
  a random episode goes wrong (a pole falls) or reaches its end;
* ``coop_share``: cooperation (eq 4.10, width 2) for this share of the run's episodes (at least 1): it
  spreads the first signs over the lattice, then leaves the learned ones alone;
* ``output_init``: initial output weights within +-2 (of a base eligibility of 1000): a region's first
  feedback sets its sign;
* ``saturation``: 130 x the base eligibility, which these half-lives do not reach.

The version is 2 (fixed boxes, cooperative response learning) and the critic the thesis's (f = +1 on a
success, -1 on a failure), the pair that learns a cart-pole from failure alone
(:data:`somrl.tasks.cart_pole.POLE_SET`); the success reading (:func:`somrl.env.reading.read_success`)
says which episodes are successes.
"""


def probe_seed(seed: int) -> int:
    """The probe's seed for a batch (or an agent) seeded with ``seed``: a child of its own, so that it
    draws nothing any run draws (:func:`somrl.seeds.run_seeds` gives the runs theirs)."""
    return int(np.random.SeedSequence([int(seed), 0x9E0BE]).generate_state(1)[0])


@dataclass(frozen=True)
class EnvDefaults:
    """What the learner runs on an environment with: the configuration, the input bounds it splits, and
    the success reading, with where each came from.

    ``chosen`` holds the fields the rule set and ``reasons`` why (the output's lines); ``overrides``
    those the caller set on top; ``source`` is ``"rule"``, ``"file"`` (a tuned set) or ``"config"``
    (a configuration given whole)."""

    spec: EnvSpec
    config: LearnerConfig
    bounds: np.ndarray
    success: SuccessReading
    probe: Probe | None = None
    chosen: dict = field(default_factory=dict)
    reasons: dict = field(default_factory=dict)
    overrides: dict = field(default_factory=dict)
    source: str = "rule"
    path: str | None = None

    @property
    def success_on(self) -> str:
        return self.success.success_on

    def lines(self) -> list[str]:
        """The output's account: what was read, the success reading, and every value the rule chose and
        why (or the file it came from), and what the caller set."""
        out = []
        p = self.probe
        limit = self.spec.max_episode_steps
        if p is not None:
            out.append(f"read {self.spec.env_id} from {p.episodes} episodes of random actions ({p.steps:,} steps): "
                       f"mean episode {p.mean_length:.4g} steps, mean return {float(p.returns.mean()):.4g}"
                       + (f", time limit {limit} steps" if limit else ", no time limit"))
        out.append(self.success.line)
        if self.source == "file":
            out.append(f"settings: the tuned set {self.path} (somrl tune --env)")
        elif self.source == "config":
            out.append("settings: the configuration given")
        else:
            out.append("defaults chosen for it by somrl's rule (--set FIELD=VALUE overrides any):")
            out.extend(f"  {name} = {_show(self.chosen[name])}: {self.reasons[name]}" for name in self.chosen)
        if self.overrides:
            out.append("set: " + ", ".join(f"{k} = {_show(v)}" for k, v in self.overrides.items()))
        return out

    def to_dict(self) -> dict:
        return {"source": self.source, "path": self.path, "success": self.success.to_dict(),
                "probe": None if self.probe is None else self.probe.to_dict(),
                "chosen": {k: _plain(v) for k, v in self.chosen.items()}, "reasons": dict(self.reasons),
                "overrides": {k: _plain(v) for k, v in self.overrides.items()}, "bounds": self.bounds.tolist()}


def _plain(value):
    return value.tolist() if isinstance(value, np.ndarray) else value


def _show(value) -> str:
    if isinstance(value, np.ndarray):
        return "[" + ", ".join(f"{show_number(float(lo))}:{show_number(float(hi))}" for lo, hi in value) + "]"
    return show_number(value)


def partition_bounds(spec: EnvSpec, probe: Probe, quantile: float = RULE["quantile"]) -> np.ndarray:
    """Each input's range for the partition (see :data:`RULE`): centred on the middle of the space's (or
    the given) bounds, as far as the farther of the probe's central quantiles, within those bounds. An
    input the probe saw at the middle only keeps the whole range."""
    outer = spec.bounds
    mid = outer.mean(axis=1)
    lo, hi = probe.central(quantile)
    half = np.maximum(np.abs(lo - mid), np.abs(hi - mid))
    out = np.stack([np.maximum(mid - half, outer[:, 0]), np.minimum(mid + half, outer[:, 1])], axis=1)
    flat = ~(out[:, 1] > out[:, 0])
    out[flat] = outer[flat]
    return out


def env_defaults(spec: EnvSpec, probe: Probe, success: SuccessReading, trials: int) -> tuple[dict, dict, np.ndarray]:
    """``(fields, reasons, bounds)``: the rule of :data:`RULE` on an environment read by ``probe`` (and
    ``spec``, ``success``), for runs of ``trials`` episodes. ``fields`` are :class:`LearnerConfig`
    fields (``version`` and ``units`` among them), ``reasons`` one sentence for each, ``bounds`` the
    input ranges the partition splits, whose reason is ``reasons["bounds"]``."""
    check_integer("trials", trials, "an integer >= 1", lo=1, plain=True)
    d, q = spec.d, RULE["quantile"]
    bounds = partition_bounds(spec, probe)
    reasons = {"bounds": f"centred on the middle of each input's {'given or ' if spec.bounds_given else ''}observation "
                         f"bounds, out to the farther of the probe's {q:.0%} and {1 - q:.0%} quantiles"}
    units = 2
    while units < 6 and (units + 1) ** d <= RULE["units_cap"]:
        units += 1
    L = max(1, round(RULE["half_life_share"] * probe.mean_length))
    coop = max(1, round(RULE["coop_share"] * trials))
    fields = {"version": 2, "units": units, "half_life": L, "critic": "task", "output_init": RULE["output_init"],
              "saturation": RULE["saturation"], "coop_trials": coop}
    reasons |= {
        "version": "fixed boxes with cooperation (Table 5.1), which learns from its successes and failures alone",
        "units": f"the most units per input (2-6) whose output network, units^{d}, stays within "
                 f"{RULE['units_cap']} units ({units ** d})",
        "half_life": f"steps, {RULE['half_life_share']:g} of the probe's mean episode ({probe.mean_length:.4g} steps): "
                     f"eq 4.3 blames or credits what the system did just before an episode ended",
        "critic": "the thesis's: f = +1 on a success, -1 on a failure (the success line above says which is which)",
        "output_init": "initial output weights within +-2 of a base eligibility of 1000: a region's first "
                       "feedback sets its sign",
        "saturation": "130 x the base eligibility, not reached at this half-life",
        "coop_trials": f"cooperation (eq 4.10) for the first {RULE['coop_share']:.0%} of the run's {trials} episodes: "
                       f"it spreads the first signs, then stops",
    }
    return fields, reasons, bounds


ENV_CONFIG_FORMAT = "somrl-env-config"
ENV_CONFIG_VERSION = 1


def env_config_data(spec: EnvSpec, config: LearnerConfig, bounds: np.ndarray, success: SuccessReading,
                    **extra) -> dict:
    """A tuned set as plain data (``somrl tune --env`` writes it; :func:`load_env_config` reads it)."""
    return {"format": ENV_CONFIG_FORMAT, "format_version": ENV_CONFIG_VERSION, "env": spec.env_id,
            "observation_size": spec.d, "action_map": list(spec.action_map), "env_kwargs": dict(spec.kwargs),
            "bounds": np.asarray(bounds).tolist(), "success_on": success.success_on,
            "success_threshold": success.threshold, "kind": success.kind, "config": config.to_dict(), **extra}


def load_env_config(path, spec: EnvSpec) -> tuple[LearnerConfig, np.ndarray, SuccessReading]:
    """``(config, bounds, success)`` of the tuned set in ``path`` (:func:`env_config_data`), checked to
    be made for ``spec``'s environment and observation size; one-line errors naming the file."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"config: {path} does not exist") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"config: {path} is not a tuned set (not JSON: {type(e).__name__}; a truncated file?)") from None
    if not isinstance(data, dict) or data.get("format") != ENV_CONFIG_FORMAT:
        raise ValueError(f"config: {path} is not a tuned set (no '{ENV_CONFIG_FORMAT}' format; somrl tune --env writes one)")
    if data.get("format_version") != ENV_CONFIG_VERSION:
        raise ValueError(f"config: {path} has format version {data.get('format_version')!r}; this somrl reads "
                         f"{ENV_CONFIG_VERSION}")
    if data.get("env") != spec.env_id:
        raise ValueError(f"config: {path} was tuned for {data.get('env')!r}, not {spec.env_id!r}")
    if data.get("observation_size") != spec.d:
        raise ValueError(f"config: {path} was tuned for {data.get('observation_size')!r} inputs; {spec.env_id} "
                         f"observes {spec.d}")
    if [float(a) for a in data.get("action_map", [])] != [float(a) for a in spec.action_map]:
        raise ValueError(f"config: {path} was tuned with the actions {data.get('action_map')}; these are "
                         f"{list(spec.action_map)} (--action-map)")
    try:
        config = LearnerConfig.from_dict(data.get("config"))
        bounds = np.asarray(data.get("bounds"), dtype=np.float64)
        if bounds.shape != (spec.d, 2) or not np.all(np.isfinite(bounds)) or not np.all(bounds[:, 0] < bounds[:, 1]):
            raise ValueError(f"bounds: {spec.d} finite (lo, hi) pairs with lo < hi")
        success = given_success(data.get("success_on"), data.get("success_threshold"), data.get("kind"))
    except (ValueError, TypeError) as e:
        raise ValueError(f"config: {path} holds a set that is not valid ({e})") from None
    return config, bounds, success


def setup_env(spec: EnvSpec, trials: int = 500, seed: int = 0, config=None, success_on: str | None = None,
              overrides: dict | None = None, probe_episodes: int = PROBE_EPISODES, env=None) -> EnvDefaults:
    """The learner for ``spec``'s environment (:class:`EnvDefaults`): the one path the CLI, the runner and
    the Agent take.

    ``config``: ``None`` (the rule, :func:`env_defaults`, on a probe of ``probe_episodes`` episodes seeded
    from ``seed`` by :func:`probe_seed`), a :class:`LearnerConfig` (used whole, with the space's bounds
    and no probe unless the success reading needs one), or a tuned set's path (:func:`load_env_config`).
    ``success_on``: the reading, or ``None`` to read it from the environment. ``overrides``: fields set
    on top (``--set``). ``env``: an environment to probe instead of a new one of ``spec``."""
    overrides = dict(overrides or {})
    chosen_size = {k: overrides.pop(k) for k in ("version", "units") if k in overrides}
    overrides = checked_overrides(overrides) | chosen_size
    LearnerConfig.from_dict(overrides)  # each value checked before any episode (the whole again once chosen)
    given = None if success_on is None else given_success(success_on, spec.reward_threshold)
    probe = None
    if config is None or given is None and not isinstance(config, (str, Path)):
        probe = _probe(spec, seed, probe_episodes, env)
    if isinstance(config, (str, Path)):
        base, bounds, stored = load_env_config(config, spec)
        success = given or SuccessReading(stored.success_on, "file", f"as tuned in {config}", stored.kind,
                                          stored.threshold)
        cfg = base.replace(**overrides) if overrides else base
        return EnvDefaults(spec, cfg, bounds, success, probe, overrides=overrides, source="file", path=str(config))
    success = given or read_success(probe, None, spec.reward_threshold)
    if isinstance(config, LearnerConfig):
        cfg = config.replace(**overrides) if overrides else config
        return EnvDefaults(spec, cfg, spec.bounds.copy(), success, probe, overrides=overrides, source="config")
    if config is not None:
        raise ValueError(f"config: must be a LearnerConfig or a tuned set's path, got {type(config).__name__}")
    chosen, reasons, bounds = env_defaults(spec, probe, success, trials)
    layers = chosen | overrides
    cfg = configure(None, layers.pop("version"), layers.pop("units"), **layers)
    shown = {"bounds": bounds, **chosen}
    return EnvDefaults(spec, cfg, bounds, success, probe, shown, reasons, overrides)


def _probe(spec: EnvSpec, seed: int, episodes: int, env=None) -> Probe:
    check_integer("probe_episodes", episodes, "an integer >= 1", lo=1, plain=True)
    own = env is None
    e = spec.make() if own else env
    try:
        return probe_env(e, spec.actions, episodes, seed=probe_seed(seed))
    finally:
        if own:
            e.close()

