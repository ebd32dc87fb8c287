"""stable-baselines3's DQN and PPO on the Gymnasium environment, unchanged (the ``[baselines]`` extra).

A run trains one model on the task's environment (:func:`somrl.env.make_env`), in a process of its own, and
counts its training episodes as trials. The outcome of each episode is recorded while the model learns, which is what the
tables record for every other method: success during learning, trial by trial. Training stops
after ``trials`` episodes (a callback; SB3 itself counts steps). The environment is seeded with the
run's start seed (:func:`somrl.seeds.run_seeds`), so its trials start where every other
method's run ``i`` starts. The model is seeded with the run's learner seed, and torch is held to one
thread, so a run repeats bitwise on the same machine.

The reward is the environment's: +1 on success, -1 on failure, 0 on every other step, the
terminal-only signal every method gets. The observations are the angles in radians.

``hyperparameters`` go to the SB3 constructor as they are; ``{}`` is SB3's defaults. SB3 trains
for a number of steps, and its schedules (DQN's exploration, for one) run over that number, so a
run plans for ``steps_per_trial`` steps per episode (ours: 300, about a trial's length on the
one-trailer tasks once it backs well), then goes on in quarters of that until its episodes are done. ``policy``
may be ``"stub"``: a two-parameter policy of our own with no torch. It drives the same code path
(the episode counting, the seeding, the result rows) so that the tests run without the extra, but
it is not a peer and never appears in a comparison table.
"""

from __future__ import annotations

import importlib.util
import math
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from importlib import metadata
from typing import ClassVar

import numpy as np

from somrl.env import make_env
from somrl.peers import config_from_dict
from somrl.peers.base import PeerConfig, check_positive
from somrl.seeds import run_seeds
from somrl.tasks import Task

__all__ = ["DQNConfig", "PPOConfig", "baselines_available", "torch_build"]


def baselines_available() -> bool:
    """Whether stable-baselines3 (the ``[baselines]`` extra) can be imported."""

    return importlib.util.find_spec("stable_baselines3") is not None


def torch_build() -> str:
    """Which build of PyTorch is installed, in one line, read from its package metadata (torch is not
    imported): a CPU build (a ``+cpu`` version, or no NVIDIA libraries among its requirements), or a CUDA
    build, whose NVIDIA wheels take several GB, while DQN and PPO here run on the CPU either way."""
    try:
        version = metadata.version("torch")
    except metadata.PackageNotFoundError:
        return "torch is not installed (pip install 'somrl[baselines]'; docs/comparison.md has the CPU-only install)"
    nvidia = [r for r in metadata.requires("torch") or [] if r.lower().startswith("nvidia-")]
    if version.endswith("+cpu") or not nvidia:
        return f"torch {version}: a CPU build"
    return (f"torch {version}: a CUDA build ({len(nvidia)} NVIDIA libraries, several GB); DQN and PPO run on the CPU "
            "here, and docs/comparison.md has the CPU-only install")


@dataclass(frozen=True)
class _DeepConfig(PeerConfig):
    settings: ClassVar[tuple[str, ...]] = ("published",)  # stable-baselines3's defaults; not tuned here

    policy: str = "MlpPolicy"
    hyperparameters: dict = field(default_factory=dict)
    steps_per_trial: int = 300
    learn: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.policy, str) or not self.policy:
            raise ValueError(f"policy: must be an SB3 policy name or 'stub', got {self.policy!r}")
        if not isinstance(self.hyperparameters, dict):
            raise ValueError(f"hyperparameters: must be a mapping of {self.label} arguments, got "
                             f"{type(self.hyperparameters).__name__}")
        check_positive("steps_per_trial", self.steps_per_trial, integer=True)
        for key in ("env", "policy", "seed", "device", "verbose"):
            if key in self.hyperparameters:
                raise ValueError(f"hyperparameters: {key!r} is set by somrl, not a hyperparameter")

    def describe(self) -> str:
        text = self.label + (", SB3 defaults" if not self.hyperparameters else
                             " (" + ", ".join(f"{k}={v}" for k, v in self.hyperparameters.items()) + ")")
        return text + ("" if self.learn else ", learn=False")

    def cost(self, task, trials: int) -> float:
        return 1000.0 * trials  # a network step costs about a thousand of the compiled learners' steps

    def prepare(self, task):
        return task

    def run_one(self, prepared, seed: int, run: int, trials: int, success_row, length_row) -> None:
        agent_seed, env_seed = run_seeds(seed, run)
        if self.policy == "stub":
            _run_stub(prepared, agent_seed, env_seed, trials, self.learn, success_row, length_row)
            return
        if not baselines_available():
            raise ValueError(f"method: {self.method} needs stable-baselines3; install the baselines extra: "
                             f"pip install 'somrl[baselines]'")
        args = (self.method, self.to_dict(), prepared.to_dict(), agent_seed, env_seed, trials)

        if multiprocessing.current_process().daemon:  # a Dask worker's process: one task at a time already
            success, lengths = _sb3_run(*args)
        else:
            # SB3 seeds torch's, numpy's and Python's global generators, so two models trained side by
            # side in one process (the engines' threads) would draw from each other's streams: each run
            # gets a process of its own, which also lets runs use every core

            with ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn")) as pool:
                success, lengths = pool.submit(_sb3_run, *args).result()
        success_row[:] = success
        length_row[:] = lengths


@dataclass(frozen=True)
class DQNConfig(_DeepConfig):
    """stable-baselines3's DQN. ``hyperparameters``: arguments of ``stable_baselines3.DQN``."""

    method: ClassVar[str] = "dqn"
    label: ClassVar[str] = "DQN (SB3)"


@dataclass(frozen=True)
class PPOConfig(_DeepConfig):
    """stable-baselines3's PPO. ``hyperparameters``: arguments of ``stable_baselines3.PPO``."""

    method: ClassVar[str] = "ppo"
    label: ClassVar[str] = "PPO (SB3)"


def _make_env(task):
    return make_env(task)


def _sb3_run(method: str, config: dict, task: dict, agent_seed: int, env_seed: int, trials: int):
    """One SB3 run from plain arguments (a fresh process runs it): ``(success, lengths)``."""

    success = np.zeros(trials, dtype=np.bool_)
    lengths = np.zeros(trials, dtype=np.int64)
    _run_sb3(config_from_dict(method, config), Task.from_dict(task), agent_seed, env_seed, trials, success, lengths)
    return success, lengths


def _run_sb3(config: _DeepConfig, task, agent_seed: int, env_seed: int, trials: int, success_row, length_row) -> None:
    import torch
    from stable_baselines3 import DQN, PPO
    from stable_baselines3.common.callbacks import BaseCallback

    class _Episodes(BaseCallback):
        """Records each finished training episode and stops after ``trials``."""

        def __init__(self) -> None:
            super().__init__()
            self.done = 0

        def _on_step(self) -> bool:
            for d, info in zip(self.locals["dones"], self.locals["infos"]):
                if d and self.done < trials:
                    success_row[self.done] = bool(info.get("is_success", False))
                    length_row[self.done] = int(info.get("t", 0))
                    self.done += 1
            return self.done < trials

    torch.set_num_threads(1)
    cls = DQN if config.method == "dqn" else PPO
    model = cls(config.policy, _make_env(task), seed=agent_seed, device="cpu", verbose=0,
                **config.hyperparameters)
    model.get_env().seed(env_seed)  # the run's start stream, not one derived from the model's seed
    if not config.learn:  # the "update disabled" control: act, never train
        model.learning_rate = 0.0
        model.lr_schedule = lambda _: 0.0
    callback = _Episodes()
    # SB3 schedules (DQN's exploration, any decaying rate) run over total_timesteps: plan for
    # ``steps_per_trial`` steps per episode, then go on, in quarters, until the episodes are done
    model.learn(total_timesteps=trials * config.steps_per_trial, callback=callback)
    while callback.done < trials:
        model.learn(total_timesteps=max(1, trials * config.steps_per_trial // 4), callback=callback,
                    reset_num_timesteps=False)


def _run_stub(task, agent_seed: int, env_seed: int, trials: int, learn: bool, success_row, length_row) -> None:
    """A logistic policy on the goal angle, trained by a REINFORCE step at each episode's end:
    the deep path's bookkeeping without torch (see the module docstring)."""
    rng = np.random.default_rng(agent_seed)
    env = _make_env(task)
    theta = np.zeros(2)
    obs, _ = env.reset(seed=env_seed)
    for k in range(trials):
        grads = np.zeros(2)
        while True:
            x = np.array([obs[-1] / 0.25, 1.0])  # the goal angle, about 1 at 15 deg
            p_right = 1.0 / (1.0 + math.exp(-max(-30.0, min(30.0, float(theta @ x)))))
            a = int(rng.random() < p_right)
            grads += (a - p_right) * x
            obs, reward, terminated, truncated, info = env.step(a)
            if terminated or truncated:
                break
        success_row[k] = bool(info["is_success"])
        length_row[k] = int(info["t"])
        if learn:
            theta += 2.0 * reward * grads / math.sqrt(info["t"])
        obs, _ = env.reset()
