"""What every plant's Gymnasium environment shares: a task's compiled episode, stepped one action at a time.

:class:`EpisodeEnv` holds the task (:class:`somrl.tasks.plant.PlantTask`), its spaces, and the reset and
step of the compiled episode (:mod:`somrl.tasks.episode`) that the batch runner runs, so that a seeded
environment and agent reproduce a batch run exactly. What an action does comes from the task
(``task.action_key`` and ``task.action_value``). A plant's own environment names its registered id
(``env_id``, which must be its tasks' ``task.env_id``) and draws its frames; a plant without one runs in
:class:`TaskEnv`, ``somrl/Task-v0``, which draws none.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from somrl.package import TASK_ENV_ID
from somrl.tasks import get_task
from somrl.tasks.episode import (
    RUNNING,
    SUCCESS,
    measure_trial,
    sensing_generator,
    start_trial,
    status_reward,
    step_trial,
)

__all__ = ["EpisodeEnv", "TaskEnv"]


class EpisodeEnv(gym.Env):
    """A task's episode as a Gymnasium environment (see the plants' environments for each one's spaces).

    Rewards: +1 on success, -1 on failure, 0 on every other step (the learner is told nothing until
    the trial ends, thesis §5). ``terminated`` on success or failure; never truncated. A task's run cap
    does not apply: a run is the caller's loop over episodes.
    """

    env_id: ClassVar[str]
    """The registered id this class is (:mod:`somrl.package`); a task it runs has this ``env_id``."""

    def __init__(self, task, render_mode: str | None = None) -> None:
        self.task = get_task(task)
        if self.task.env_id != self.env_id:
            raise ValueError(f"task: {self.task.name!r} runs in {self.task.env_id}, not in {self.env_id}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: must be one of {self.metadata['render_modes']} or None, got {render_mode!r}"
            )
        self.render_mode = render_mode
        plant = self.task.kernel_params(run_cap=False)  # no run cap: a run is the caller's loop
        self._params = plant.params
        self._lengths = plant.lengths
        self._rng_sense: np.random.Generator | None = None
        # an unbounded input (a cart-pole's velocities): the largest finite float stands for infinity, as in
        # Gymnasium's own CartPole (an infinite bound draws its checker's warning)
        big = np.finfo(np.float64).max
        bounds = np.clip(self.task.observation_bounds, -big, big)
        self.observation_space = spaces.Box(bounds[:, 0].copy(), bounds[:, 1].copy(), dtype=np.float64)
        self.action_space = spaces.Discrete(2)
        self.state = np.zeros(self.task.state_size)
        self._inputs = np.zeros(self.task.n_inputs)
        self._true_inputs = np.zeros(self.task.n_inputs)
        self._mem = self.task.episode_memory()
        self._t = 0
        self._status = RUNNING
        self._action_value: float | None = None

    def _obs(self) -> np.ndarray:
        return np.clip(self._inputs, self.observation_space.low, self.observation_space.high)

    def _info(self) -> dict[str, Any]:
        return {"is_success": self._status == SUCCESS, "state": self.state.copy(), "inputs": self._inputs.copy(),
                "true_inputs": self._true_inputs.copy(), self.task.action_key: self._action_value, "t": self._t,
                "measure": float(measure_trial(self._params, self.state, self._t))}

    def _shown(self) -> None:
        """After a reset: the plant's frames start again (a live window draws the first)."""

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if seed is not None or self._rng_sense is None:
            self._rng_sense = sensing_generator(self.np_random)  # never drawn from on an exact plant
        if options:
            values = self.task.start_from_options(options, self.np_random)
        else:
            values = self.task.sample_start(self.np_random)
        start_trial(self._params, self._lengths, values, self.state, self._true_inputs, self._inputs, self._mem,
              self._rng_sense)
        self._t = 0
        self._status = RUNNING
        self._action_value = None
        self._shown()
        return self._obs(), self._info()

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"action: must be 0 (left) or 1 (right), got {action!r}")
        if self._status != RUNNING:
            raise RuntimeError("step() called after the trial ended; call reset() first")
        self._t += 1
        self._status = step_trial(self._params, self._lengths, self.state, self._true_inputs, self._inputs, self._mem,
                               int(action), self._t, self._rng_sense)
        self._action_value = self.task.action_value(int(action), self._mem)
        reward = status_reward(self._status)
        if self.render_mode == "human":  # a live window draws every step (not a method call per step)
            self.render()
        return self._obs(), reward, self._status != RUNNING, False, self._info()


class TaskEnv(EpisodeEnv):
    """The environment of a plant without one of its own (``somrl/Task-v0``): its task's episode, stepped.

    ``gymnasium.make("somrl/Task-v0", task="acrobot-v1")``: observations are the task's inputs (its
    ``observation_bounds``), actions ``Discrete(2)``, the rewards and ends those of every somrl environment
    (+1 on success, -1 on failure, 0 on every other step; ``terminated`` when the trial ends, never
    truncated), ``info`` the outcome, the state, what the action did and the trial's measure."""

    metadata: ClassVar[dict] = {"render_modes": [], "render_fps": 30}
    env_id: ClassVar[str] = TASK_ENV_ID

    def __init__(self, task, render_mode: str | None = None) -> None:
        super().__init__(task, render_mode)

    def render(self):
        return None
