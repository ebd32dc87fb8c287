"""Gymnasium's Acrobot-v1 and MountainCar-v0 as compiled plants (somrl.tasks.plants): each is Gymnasium's plant to
the last bit under the same actions, ends where Gymnasium ends, and runs in the batch runner and in somrl/Task-v0
with the same episodes."""

import gymnasium as gym
import numpy as np
import pytest

from somrl.learner import Agent, run_agent
from somrl.learner.presets import configure
from somrl.runner import run_batch, run_seeds
from somrl.tasks import PLANT_TASKS, get_task

PLANTS = {"acrobot-v1": "Acrobot-v1", "mountaincar-v0": "MountainCar-v0"}
GYM_ACTIONS = (0, 2)  # the learner's 0 and 1


@pytest.mark.parametrize("name", PLANTS)
def test_each_is_gymnasiums_plant_to_the_last_bit(name):
    ours = gym.make("somrl/Task-v0", task=name).unwrapped
    theirs = gym.make(PLANTS[name])
    rng = np.random.default_rng(0)
    steps = ends = 0
    for episode in range(8):
        obs, _ = theirs.reset(seed=episode)
        ours.reset(seed=episode)
        ours.state[:] = np.asarray(theirs.unwrapped.state, dtype=np.float64)  # the same start
        for t in range(1, 600):
            # random actions, and in every other episode mostly a swinging policy that reaches the goal (the sign
            # of the second joint's velocity on the acrobot, of the velocity on the car)
            good = int(obs[-1] > 0)
            a = good if episode % 2 and rng.random() < 0.9 else int(rng.integers(2))
            obs, _, terminated, truncated, _ = theirs.step(GYM_ACTIONS[a])
            mine, _, ended, _, info = ours.step(a)
            np.testing.assert_array_equal(ours.state, np.asarray(theirs.unwrapped.state, dtype=np.float64))
            np.testing.assert_array_equal(mine, obs)  # the observation Gymnasium gives, float32 and all
            steps += 1
            assert ended == (terminated or truncated)
            if ended:
                assert info["is_success"] == terminated  # success is Gymnasium's termination
                ends += terminated
                break
    assert steps > 1000 and ends >= 2


@pytest.mark.parametrize("name", PLANTS)
def test_the_task_is_found_stored_and_run(name):
    task = get_task(name)
    assert name in PLANT_TASKS and type(task).from_dict(task.to_dict()) == task
    assert task.action_value(1) == -task.action_value(0) > 0  # the learner's 1 is Gymnasium's 2
    result = run_batch(task, configure(task), runs=2, trials=20, seed=3)
    assert result.success.shape == (2, 20) and result.lengths.max() <= task.max_steps
    # the environment with the Agent reproduces the runner's runs exactly
    for run in range(2):
        agent_seed, env_seed = run_seeds(3, run)
        agent = Agent(config=result.config, task=task, seed=agent_seed)
        out = run_agent(agent, gym.make("somrl/Task-v0", task=task), 20, seed=env_seed)
        np.testing.assert_array_equal(out.lengths, result.lengths[run])
        np.testing.assert_array_equal(out.success, result.success[run])


def test_a_changed_task_runs_its_own_dynamics():
    light = get_task("mountaincar-v0").replace(gravity=0.0, max_steps=50)
    env = gym.make("somrl/Task-v0", task=light)
    env.reset(seed=0)
    _, _, _, _, info = env.step(1)
    assert info["push"] == 0.001 and info["state"][1] == pytest.approx(0.001, rel=1e-12)  # no gravity: the push alone
