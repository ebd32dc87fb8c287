"""Gymnasium's ``MountainCar-v0`` as a compiled task: a plant in one file.

The car in a valley of Gymnasium's classic control (``gymnasium.envs.classic_control.mountain_car``, after
A. W. Moore, "Efficient memory-based learning for robot control", PhD thesis, Cambridge, 1990), stepped as
Gymnasium steps it, operation for operation: velocity += (action - 1) force + cos(3 position) (-gravity),
bounded by ±0.07; position += velocity, bounded to [-1.2, 0.6], where the car stops against the left wall.
A start is a uniform position in [-0.6, -0.4] at rest; the learner sees Gymnasium's observation,
``[position, velocity]`` in float32.

The learner's two actions are Gymnasium's actions 0 and 2: a push left or right (the learner's 1, as the
truck's right lock, pushes right). A trial succeeds when the car reaches the flag at position 0.5 moving
right (Gymnasium's termination) and fails when it has not after 200 steps (its time limit). Its measure is
Gymnasium's return, -1 a step. Under the same actions from the same state, the states and observations are
Gymnasium's to the last bit (the tests check it).

Everything the plant needs is here: the task (:class:`MountainCarTask`), its compiled record and episode,
and its registration (:func:`somrl.tasks.plant.register_plant`); it runs in ``somrl/Task-v0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, NamedTuple

import numpy as np
from numba import njit

from somrl.tasks.episode import (
    FAILURE,
    RIGHT,
    RUNNING,
    SUCCESS,
    Plant,
    PlantKernels,
    plant_kernels,
)
from somrl.tasks.plant import PlantTaskBase, register_plant

__all__ = ["MountainCarTask", "MountainCarParams"]

SOURCE = ("Gymnasium's MountainCar-v0 (Farama Foundation, gymnasium.envs.classic_control.mountain_car), after "
          "Moore (1990)")


class MountainCarParams(NamedTuple):
    """The car's scalars as the compiled episode takes them (Gymnasium's units)."""

    force: float
    gravity: float
    max_speed: float
    min_position: float
    max_position: float
    goal_position: float
    goal_velocity: float
    max_steps: int  # the time limit: a trial that has not succeeded by then fails


@njit(cache=True, forceinline=False)
def begin(tp: MountainCarParams, lengths: np.ndarray, values: np.ndarray, state: np.ndarray, true_inputs: np.ndarray,
          inputs: np.ndarray, mem: np.ndarray, rng_sense) -> None:
    """Start at ``values = [position, velocity]``."""
    state[0] = values[0]
    state[1] = values[1]
    for k in range(2):
        true_inputs[k] = np.float32(state[k])
        inputs[k] = true_inputs[k]


@njit(cache=True, forceinline=True)
def advance(tp: MountainCarParams, lengths: np.ndarray, state: np.ndarray, true_inputs: np.ndarray,
            inputs: np.ndarray, mem: np.ndarray, action: int, t: int, rng_sense) -> int:
    """One step of Gymnasium's MountainCar-v0 under a push right (action 1) or left (0)."""
    position, velocity = state[0], state[1]
    push = 1 if action == RIGHT else -1  # Gymnasium's (action - 1) of its actions 2 and 0
    velocity += push * tp.force + math.cos(3 * position) * (-tp.gravity)
    velocity = min(max(velocity, -tp.max_speed), tp.max_speed)
    position += velocity
    position = min(max(position, tp.min_position), tp.max_position)
    if position == tp.min_position and velocity < 0:
        velocity = 0.0
    state[0] = position
    state[1] = velocity
    for k in range(2):
        true_inputs[k] = np.float32(state[k])
        inputs[k] = true_inputs[k]
    if position >= tp.goal_position and velocity >= tp.goal_velocity:
        return SUCCESS
    if t >= tp.max_steps:
        return FAILURE
    return RUNNING


@njit(cache=True, forceinline=True)
def run_over(tp: MountainCarParams, mem: np.ndarray, trial: int, success_out: np.ndarray,
             length_out: np.ndarray) -> bool:
    return False


@njit(cache=True, forceinline=False)
def trial_measure(tp: MountainCarParams, state: np.ndarray, t: int) -> float:
    """Gymnasium's return: -1 a step."""
    return float(-t)


@njit(cache=True, forceinline=False)
def episode_arrays(tp: MountainCarParams, lengths: np.ndarray, d: int):
    return np.zeros(2), np.zeros(d), np.zeros(d), np.zeros(2), np.zeros(1)


plant_kernels(MountainCarParams, PlantKernels(episode_arrays, begin, None, advance, run_over, trial_measure))


@register_plant
@dataclass(frozen=True)
class MountainCarTask(PlantTaskBase):
    """Gymnasium's MountainCar-v0 as a task (see the module docstring); the fields are its constants."""

    plant: ClassVar[str] = "mountaincar-v0"
    input_names: ClassVar[tuple[str, ...]] = ("position", "velocity")
    input_units: ClassVar[tuple[str, ...]] = ("", "")
    start_names: ClassVar[tuple[str, ...]] = ("position", "velocity")
    state_size: ClassVar[int] = 2
    action_key: ClassVar[str] = "push"
    action_words: ClassVar[tuple[str, str]] = ("push left", "push right")
    success_words: ClassVar[tuple[str, str]] = ("the car reaches the flag within the time limit",
                                                 "the time limit without it")
    episode_memory_size: ClassVar[int] = 1
    learner_set: ClassVar[dict] = {"half_life": 20, "output_init": 2, "saturation": 130_000, "coop_trials": 25}
    """The fields the environment rule chooses for Gymnasium's MountainCar-v0 (docs/environments.md)."""
    default_version: ClassVar[int] = 2
    default_units: ClassVar[int] = 6

    name: str = "mountaincar-v0"
    section: str = "Gymnasium MountainCar-v0"
    force: float = 0.001
    gravity: float = 0.0025
    max_speed: float = 0.07
    min_position: float = -1.2
    max_position: float = 0.6
    goal_position: float = 0.5
    goal_velocity: float = 0.0
    max_steps: int = 200
    start_position: tuple[float, float] = (-0.6, -0.4)
    trials: int = 500
    case: int = 0
    description: str = field(default="Gymnasium's MountainCar-v0: reach the flag within 200 steps.", compare=False)

    @classmethod
    def named_tasks(cls) -> tuple:
        return (cls(),)

    @property
    def input_bounds(self) -> np.ndarray:
        """Gymnasium's observation space: the track and the speed limit."""
        return np.array([(self.min_position, self.max_position), (-self.max_speed, self.max_speed)])

    @property
    def observation_bounds(self) -> np.ndarray:
        """Gymnasium's observation space as it holds it, in float32 (what the environment clips to)."""
        return self.input_bounds.astype(np.float32).astype(np.float64)

    @property
    def start_low_high(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.start_position
        return np.array([float(lo), 0.0]), np.array([float(hi), 0.0])

    def action_value(self, action: int, mem=None) -> float:
        """The push of an action, in Gymnasium's units of force: +force for the learner's 1 (Gymnasium's 2)."""
        return self.force if int(action) == RIGHT else -self.force

    def kernel_params(self, run_cap: bool = True):
        lo, hi = self.start_low_high
        params = MountainCarParams(float(self.force), float(self.gravity), float(self.max_speed),
                                   float(self.min_position), float(self.max_position), float(self.goal_position),
                                   float(self.goal_velocity), int(self.max_steps))
        return Plant(params, np.zeros(0), lo, hi)

    def summary(self) -> dict:
        return super().summary() | {"source": SOURCE}
