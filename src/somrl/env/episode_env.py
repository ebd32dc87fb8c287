"""What every plant's Gymnasium environment shares: a task's compiled episode, stepped one action at a time.

:class:`EpisodeEnv` holds the task (:class:`somrl.tasks.plant.PlantTask`), its spaces, and the reset and
step of the compiled episode (:mod:`somrl.tasks.episode`) that the batch runner runs, so that a seeded
environment and agent reproduce a batch run exactly. A plant's environment names its registered id
(``env_id``, which must be its tasks' ``task.env_id``), draws its frames, and adds what it tells of an
action (:meth:`EpisodeEnv._action_info`) -- nothing of the episode itself.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from somrl.tasks import get_task
from somrl.tasks.episode import (
    advance,
    begin,
    episode_memory,
    sensing_generator,
    status_reward,
    trial_measure,
)
from somrl.tasks.kernels import RUNNING, SUCCESS

__all__ = ["EpisodeEnv"]


class EpisodeEnv(gym.Env):
    """A task's episode as a Gymnasium environment (see the plants' environments for each one's spaces).

    Rewards: +1 on success, -1 on failure, 0 on every other step (the learner is told nothing until
    the trial ends, thesis §5). ``terminated`` on success or failure; never truncated. A task's run cap
    does not apply: a run is the caller's loop over episodes.
    """

    env_id: ClassVar[str]
    """The registered id this class is (:mod:`somrl.package`); a task it runs has this ``env_id``."""
    action_key: ClassVar[str]
    """The ``info`` key of what the last action did (the truck's ``"steering"``, the cart-pole's ``"force"``)."""

    def __init__(self, task, render_mode: str | None = None) -> None:
        self.task = get_task(task)
        if self.task.env_id != self.env_id:
            raise ValueError(f"task: {self.task.name!r} runs in {self.task.env_id}, not in {self.env_id}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: must be one of {self.metadata['render_modes']} or None, got {render_mode!r}"
            )
        self.render_mode = render_mode
        plant = self.task.kernel_params()
        self._params = plant.params._replace(run_cap=0)  # no run cap: a run is the caller's loop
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
        self._mem = episode_memory(self.task)
        self._t = 0
        self._status = RUNNING
        self._action_value: float | None = None

    def _obs(self) -> np.ndarray:
        return np.clip(self._inputs, self.observation_space.low, self.observation_space.high)

    def _info(self) -> dict[str, Any]:
        return {"is_success": self._status == SUCCESS, "state": self.state.copy(), "inputs": self._inputs.copy(),
                "true_inputs": self._true_inputs.copy(), self.action_key: self._action_value, "t": self._t,
                "measure": float(trial_measure(self._params, self.state, self._t))}

    def _action_info(self, action: int) -> float:
        """What ``action`` does, for ``info[action_key]`` (read after the step)."""
        raise NotImplementedError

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
        begin(self._params, self._lengths, values, self.state, self._true_inputs, self._inputs, self._mem,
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
        self._status = advance(self._params, self._lengths, self.state, self._true_inputs, self._inputs, self._mem,
                               int(action), self._t, self._rng_sense)
        self._action_value = self._action_info(int(action))
        reward = status_reward(self._status)
        if self.render_mode == "human":  # a live window draws every step (not a method call per step)
            self.render()
        return self._obs(), reward, self._status != RUNNING, False, self._info()
