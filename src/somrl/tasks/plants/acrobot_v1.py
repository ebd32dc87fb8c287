"""Gymnasium's ``Acrobot-v1`` as a compiled task: a plant in one file.

The two-link pendulum of Gymnasium's classic control (``gymnasium.envs.classic_control.acrobot``, after
R. S. Sutton, "Generalization in reinforcement learning: successful examples using sparse coarse coding",
NIPS 1996, and Sutton & Barto's book), stepped as Gymnasium steps it, operation for operation: the "book"
dynamics, one fourth-order Runge-Kutta step of 0.2 s per action, the angles wrapped into [-pi, pi] and the
velocities bounded by 4 pi and 9 pi rad/s. A start is four uniform draws in ±0.1 (rad, rad/s), rounded to
float32 as Gymnasium's reset rounds them; the learner sees Gymnasium's observation, ``[cos theta_1, sin
theta_1, cos theta_2, sin theta_2, theta_1', theta_2']`` in float32.

The learner's two actions are Gymnasium's actions 0 and 2: a torque of -1 or +1 on the joint between the
links (action 1 of the learner, as the truck's right lock, is +1). A trial succeeds when the tip swings
above the bar (Gymnasium's termination) and fails when it has not after 500 steps (its time limit). Its
measure is Gymnasium's return, -1 for every step that does not end the trial. Under the same actions from
the same state, the states and observations are Gymnasium's to the last bit (the tests check it).

Everything the plant needs is here: the task (:class:`AcrobotTask`), its compiled record and episode, and
its registration (:func:`somrl.tasks.plant.register_plant`); it runs in ``somrl/Task-v0``.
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

__all__ = ["AcrobotTask", "AcrobotParams"]

SOURCE = ("Gymnasium's Acrobot-v1 (Farama Foundation, gymnasium.envs.classic_control.acrobot), after Sutton (1996) "
          "and Sutton & Barto")


class AcrobotParams(NamedTuple):
    """The acrobot's scalars as the compiled episode takes them (SI units, radians)."""

    dt: float  # s, one Runge-Kutta step per action
    torque: float  # N m, the magnitude of an action's torque
    mass_1: float  # kg
    mass_2: float
    length_1: float  # m, of the first link
    com_1: float  # m, its centre of mass from the pivot
    com_2: float
    moment: float  # kg m^2, each link's moment of inertia
    gravity: float  # m/s^2
    max_vel_1: float  # rad/s
    max_vel_2: float
    max_steps: int  # the time limit: a trial that has not succeeded by then fails
    square: float  # 2.0, the exponent of Gymnasium's squares (see _derivatives)


@njit(cache=True, forceinline=True)
def _derivatives(tp: AcrobotParams, y: np.ndarray, a: float, out: np.ndarray) -> None:
    # Gymnasium's AcrobotEnv._dsdt, "book" form, in its order of operations. Its squares of variables are
    # Python's x ** 2, C's pow(x, 2.0), which rounds otherwise than x * x about once in a thousand: pow with
    # the exponent read from the record (which the compiler cannot fold into x * x) gives the same bits
    m1, m2, l1, lc1, lc2, i1, i2, g = tp.mass_1, tp.mass_2, tp.length_1, tp.com_1, tp.com_2, tp.moment, tp.moment, \
        tp.gravity
    theta1, theta2, dtheta1, dtheta2 = y[0], y[1], y[2], y[3]
    d1 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * math.cos(theta2)) + i1 + i2
    d2 = m2 * (lc2**2 + l1 * lc2 * math.cos(theta2)) + i2
    phi2 = m2 * lc2 * g * math.cos(theta1 + theta2 - math.pi / 2.0)
    phi1 = (-m2 * l1 * lc2 * math.pow(dtheta2, tp.square) * math.sin(theta2) - 2 * m2 * l1 * lc2 * dtheta2 * dtheta1 * math.sin(theta2)
            + (m1 * lc1 + m2 * l1) * g * math.cos(theta1 - math.pi / 2) + phi2)
    ddtheta2 = ((a + d2 / d1 * phi1 - m2 * l1 * lc2 * math.pow(dtheta1, tp.square) * math.sin(theta2) - phi2)
                / (m2 * lc2**2 + i2 - math.pow(d2, tp.square) / d1))
    out[0] = dtheta1
    out[1] = dtheta2
    out[2] = -(d2 * ddtheta2 + phi1) / d1
    out[3] = ddtheta2


@njit(cache=True, forceinline=True)
def _wrap(x: float, lo: float, hi: float) -> float:
    diff = hi - lo
    while x > hi:
        x = x - diff
    while x < lo:
        x = x + diff
    return x


@njit(cache=True, forceinline=True)
def _observe(state: np.ndarray, inputs: np.ndarray) -> None:
    inputs[0] = np.float32(math.cos(state[0]))
    inputs[1] = np.float32(math.sin(state[0]))
    inputs[2] = np.float32(math.cos(state[1]))
    inputs[3] = np.float32(math.sin(state[1]))
    inputs[4] = np.float32(state[2])
    inputs[5] = np.float32(state[3])


@njit(cache=True, forceinline=False)
def begin(tp: AcrobotParams, lengths: np.ndarray, values: np.ndarray, state: np.ndarray, true_inputs: np.ndarray,
          inputs: np.ndarray, mem: np.ndarray, rng_sense) -> None:
    """Start at ``values = [theta_1, theta_2, theta_1', theta_2']`` (rad, rad/s), rounded to float32 as
    Gymnasium's reset rounds its draws."""
    for k in range(4):
        state[k] = np.float32(values[k])
    _observe(state, true_inputs)
    for k in range(6):
        inputs[k] = true_inputs[k]


@njit(cache=True, forceinline=False)
def _step(tp: AcrobotParams, state: np.ndarray, torque: float, t: int, mem: np.ndarray) -> int:
    # Gymnasium's rk4 over [0, dt] on the state and the torque (whose derivative is 0), then the wrap, the
    # bounds and the test of the tip's height; mem holds the stages
    k1, k2, k3, k4, y = mem[0:4], mem[4:8], mem[8:12], mem[12:16], mem[16:20]
    dt = tp.dt
    dt2 = dt / 2.0
    _derivatives(tp, state, torque, k1)
    for i in range(4):
        y[i] = state[i] + dt2 * k1[i]
    _derivatives(tp, y, torque, k2)
    for i in range(4):
        y[i] = state[i] + dt2 * k2[i]
    _derivatives(tp, y, torque, k3)
    for i in range(4):
        y[i] = state[i] + dt * k3[i]
    _derivatives(tp, y, torque, k4)
    for i in range(4):
        state[i] = state[i] + dt / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i])
    state[0] = _wrap(state[0], -math.pi, math.pi)
    state[1] = _wrap(state[1], -math.pi, math.pi)
    state[2] = min(max(state[2], -tp.max_vel_1), tp.max_vel_1)
    state[3] = min(max(state[3], -tp.max_vel_2), tp.max_vel_2)
    if -math.cos(state[0]) - math.cos(state[1] + state[0]) > 1.0:
        return SUCCESS
    if t >= tp.max_steps:
        return FAILURE
    return RUNNING


@njit(cache=True, forceinline=True)
def advance(tp: AcrobotParams, lengths: np.ndarray, state: np.ndarray, true_inputs: np.ndarray, inputs: np.ndarray,
            mem: np.ndarray, action: int, t: int, rng_sense) -> int:
    """One step: the torque of ``action`` (+1 for 1, -1 for 0), Gymnasium's step, its observation."""
    status = _step(tp, state, tp.torque if action == RIGHT else -tp.torque, t, mem)
    _observe(state, true_inputs)
    for k in range(6):
        inputs[k] = true_inputs[k]
    return status


@njit(cache=True, forceinline=True)
def run_over(tp: AcrobotParams, mem: np.ndarray, trial: int, success_out: np.ndarray, length_out: np.ndarray) -> bool:
    return False


@njit(cache=True, forceinline=False)
def trial_measure(tp: AcrobotParams, state: np.ndarray, t: int) -> float:
    """Gymnasium's return: -1 for each of the ``t`` steps but one that swung the tip up."""
    up = -math.cos(state[0]) - math.cos(state[1] + state[0]) > 1.0
    return float(-(t - 1) if up else -t)


@njit(cache=True, forceinline=False)
def episode_arrays(tp: AcrobotParams, lengths: np.ndarray, d: int):
    return np.zeros(4), np.zeros(d), np.zeros(d), np.zeros(4), np.zeros(20)  # mem: the Runge-Kutta stages


plant_kernels(AcrobotParams, PlantKernels(episode_arrays, begin, None, advance, run_over, trial_measure))


@register_plant
@dataclass(frozen=True)
class AcrobotTask(PlantTaskBase):
    """Gymnasium's Acrobot-v1 as a task (see the module docstring); the fields are its constants."""

    plant: ClassVar[str] = "acrobot-v1"
    input_names: ClassVar[tuple[str, ...]] = ("cos theta_1", "sin theta_1", "cos theta_2", "sin theta_2",
                                              "theta_1'", "theta_2'")
    input_units: ClassVar[tuple[str, ...]] = ("", "", "", "", "rad/s", "rad/s")
    start_names: ClassVar[tuple[str, ...]] = ("theta_1", "theta_2", "theta_1_dot", "theta_2_dot")
    state_size: ClassVar[int] = 4
    action_key: ClassVar[str] = "torque"
    action_words: ClassVar[tuple[str, str]] = ("torque -1", "torque +1")
    success_words: ClassVar[tuple[str, str]] = ("the tip swings above the bar within the time limit",
                                                 "the time limit without it")
    learner_set: ClassVar[dict] = {"half_life": 49, "output_init": 2, "saturation": 130_000, "coop_trials": 25}
    """The fields the environment rule chooses for Gymnasium's Acrobot-v1 (docs/environments.md)."""
    default_version: ClassVar[int] = 2
    default_units: ClassVar[int] = 2

    name: str = "acrobot-v1"
    section: str = "Gymnasium Acrobot-v1"
    dt: float = 0.2
    torque: float = 1.0
    mass_1: float = 1.0
    mass_2: float = 1.0
    length_1: float = 1.0
    com_1: float = 0.5
    com_2: float = 0.5
    moment: float = 1.0
    gravity: float = 9.8
    max_steps: int = 500
    start: tuple[float, float] = (-0.1, 0.1)
    trials: int = 500
    case: int = 0
    description: str = field(default="Gymnasium's Acrobot-v1: swing the tip above the bar within 500 steps.",
                             compare=False)

    @classmethod
    def named_tasks(cls) -> tuple:
        return (cls(),)

    @property
    def input_bounds(self) -> np.ndarray:
        """Gymnasium's observation space: ±1 for the cosines and sines, ±4 pi and ±9 pi rad/s."""
        return np.array([(-1.0, 1.0)] * 4 + [(-4 * math.pi, 4 * math.pi), (-9 * math.pi, 9 * math.pi)])

    @property
    def observation_bounds(self) -> np.ndarray:
        """Gymnasium's observation space as it holds it, in float32 (what the environment clips to)."""
        return self.input_bounds.astype(np.float32).astype(np.float64)

    @property
    def start_low_high(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.start
        return np.full(4, float(lo)), np.full(4, float(hi))

    def action_value(self, action: int, mem=None) -> float:
        """The torque of an action, N m: +1 for the learner's 1 (Gymnasium's 2), -1 for 0 (Gymnasium's 0)."""
        return self.torque if int(action) == RIGHT else -self.torque

    def kernel_params(self, run_cap: bool = True):
        lo, hi = self.start_low_high
        params = AcrobotParams(float(self.dt), float(self.torque), float(self.mass_1), float(self.mass_2),
                               float(self.length_1), float(self.com_1), float(self.com_2), float(self.moment),
                               float(self.gravity), 4 * math.pi, 9 * math.pi, int(self.max_steps), 2.0)
        return Plant(params, np.zeros(0), lo, hi)

    def summary(self) -> dict:
        return super().summary() | {"source": SOURCE}
