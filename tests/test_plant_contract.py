"""The plant contract (somrl.tasks.plant): every plant gives the same things, a new plant is one class and
its registration, and no code outside the tasks asks a task which plant it is."""

import ast
import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import gymnasium as gym
import numpy as np
import pytest

import somrl
from somrl.learner.presets import configure
from somrl.runner import run_batch
from somrl.tasks import PLANT_TASKS, PLANTS, TASKS, CartPoleTask, PlantTask, Task, get_task, register_plant
from somrl.tasks.episode import PlantKernels

SRC = Path(somrl.__file__).parent


@pytest.mark.parametrize("name", [*TASKS, *PLANT_TASKS])
def test_every_shipped_task_gives_the_contract(name):
    task = get_task(name)
    assert isinstance(task, PlantTask) and PLANTS[task.plant] is type(task)
    plant = task.kernel_params()
    lo, hi = task.start_low_high
    assert plant.start_lo.shape == lo.shape == (lo.shape[0],) and np.all(lo <= hi)
    assert task.input_bounds.shape == task.observation_bounds.shape == (task.n_inputs, 2)
    assert type(task).from_dict(task.to_dict()) == task == Task.from_dict(task.to_dict())
    assert gym.spec(task.env_id) is not None


def test_each_plant_has_a_record_of_its_own_that_carries_its_compiled_episode():
    # no shared record: a plant's record holds its own numbers only, and its class its compiled functions
    pole = PLANT_TASKS["cart-pole"].kernel_params().params
    truck = TASKS["small-angles"].kernel_params().params
    assert type(pole) is not type(truck) and not set(pole._fields) & set(truck._fields)
    assert pole.mass_pole == 0.1 and truck.r == 0.25
    for record in (pole, truck):
        assert isinstance(type(record).kernels, PlantKernels)
    assert type(PLANT_TASKS["cartpole-v1"].kernel_params().params) is type(pole)  # Gymnasium's form: one flag


@register_plant
@dataclass(frozen=True)
class ShortPoleTask(CartPoleTask):
    """A plant added by a test: a pole half as long, registered under its own name (one class and its
    registration; nothing else is edited)."""

    plant: ClassVar[str] = "short-pole"
    name: str = "short-pole"
    half_length: float = 0.25
    trials: int = 20


def test_a_new_plant_is_one_class_and_its_registration():
    task = ShortPoleTask()
    try:
        stored = Task.from_dict(task.to_dict())  # the result store's key finds the plant by its name
        assert stored == task and type(stored) is ShortPoleTask
        assert get_task(task) is task and configure(task).half_life == configure("cart-pole").half_life
        result = run_batch(task, version=2, units=3, runs=2, seed=0)
        assert result.success.shape == (2, 20) and result.lengths.min() >= 1
        env = gym.make(task.env_id, task=task)
        obs, _ = env.reset(seed=0)
        assert obs.shape == (4,)
        # its own dynamics run: from rest, a push gives the pole an angular acceleration in 1/l (eq of the
        # 1983 appendix at theta = 0), so after one Euler step theta' is twice the 1983 pole's (l = 0.5 m)
        short_dot = env.step(1)[0][3]
        long_env = gym.make(PLANT_TASKS["cart-pole"].env_id, task="cart-pole")
        long_env.reset(seed=0)
        long_dot = long_env.step(1)[0][3]
        assert short_dot < 0 and short_dot == pytest.approx(2.0 * long_dot, rel=1e-12)
        with pytest.raises(ValueError, match="plant: 'short-pole' is registered already, by ShortPoleTask"):
            register_plant(dataclasses.make_dataclass("Other", [], bases=(CartPoleTask,), frozen=True,
                                                      namespace={"plant": "short-pole"}))
    finally:
        assert PLANTS["short-pole"] is ShortPoleTask


def test_no_code_outside_the_tasks_asks_a_task_its_plant():
    asked = []
    for path in SRC.rglob("*.py"):
        if "tasks" in path.relative_to(SRC).parts[:1]:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            text = ast.unparse(node) if isinstance(node, (ast.Compare, ast.Call)) else ""
            if isinstance(node, ast.Compare) and ".plant" in ast.unparse(node.left):
                asked.append(f"{path.relative_to(SRC)}:{node.lineno}: {text}")
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in ("isinstance", "getattr") \
                    and any(w in text for w in ("CartPoleTask", "CartPoleV1Task", "'plant'", "'box_table'")):
                asked.append(f"{path.relative_to(SRC)}:{node.lineno}: {text}")
    assert not asked, "\n".join(asked)
