"""One request, one learner: the CLI, ``run_batch`` and the env with ``Agent`` give bitwise the same
runs for the same task, version and size, because all three get their configuration from
``somrl.learner.presets.configure``."""

import json

import gymnasium as gym
import numpy as np
import pytest

import somrl
from somrl.cli import main
from somrl.learner import Agent, run_agent
from somrl.learner.config import LearnerConfig
from somrl.learner.presets import configure
from somrl.runner import run_batch, run_seeds
from somrl.tasks import TASKS
from somrl.tasks.truck import TWO_TRAILER_SET

SEED, RUNS, TRIALS, UNITS = 3, 2, 15, 4


@pytest.mark.parametrize("task", sorted(TASKS))
@pytest.mark.parametrize("version", [2, 4, 6])
def test_the_cli_run_batch_and_the_env_run_the_same_learner(task, version, capsys):
    assert main(["train", "--task", task, "-v", str(version), "-u", str(UNITS), "--runs", str(RUNS),
                 "--trials", str(TRIALS), "--seed", str(SEED), "--threads", "1", "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    batch = run_batch(task, version=version, units=UNITS, runs=RUNS, trials=TRIALS, seed=SEED, threads=1)
    assert cli["config"] == batch.config.to_dict() == configure(task, version, UNITS).to_dict()
    assert cli["success_by_run"] == ["".join("1" if b else "0" for b in row) for row in batch.success]
    assert cli["lengths_by_run"] == batch.lengths.tolist()
    for run in range(RUNS):
        agent_seed, env_seed = run_seeds(SEED, run)
        env = gym.make(somrl.ENV_ID, task=task)
        agent = Agent(version=version, units=UNITS, task=task, seed=agent_seed)
        assert agent.config == batch.config
        out = run_agent(agent, env, TRIALS, seed=env_seed)
        np.testing.assert_array_equal(out.success, batch.success[run])
        np.testing.assert_array_equal(out.lengths, batch.lengths[run])


def test_configure_layers_the_task_set_the_build_and_the_fields():
    one = configure("small-angles", 6, 6)
    assert one == LearnerConfig(version=6, units=6)
    two = configure("two-trailers", 6, 6)
    assert all(getattr(two, k) == v for k, v in TWO_TRAILER_SET.items())
    assert configure(TASKS["two-trailers"], 6, 6) == two  # a name or a Task
    assert configure("two-trailers", 4, 10, half_life=9).half_life == 9  # fields win over the task's set
    robot = configure("robot", 6, 8, build="robot")
    assert (robot.arithmetic, robot.word_size, robot.log_every, robot.log_length) == ("integer", 16, 5, 200)
    assert configure("robot", 6, 8, build="robot", word_size=32).word_size == 32
    assert configure(None, 1, 3) == LearnerConfig(version=1, units=3)  # another plant: the defaults


@pytest.mark.parametrize("call,match", [
    (lambda: configure("three-trailers", 6, 6), "task: unknown task"),
    (lambda: configure("small-angles", 6, 6, build="arduino"), "build: must be one of"),
    (lambda: configure("small-angles", 6, 6, colour=1), "colour"),
    (lambda: run_batch("small-angles", LearnerConfig(), version=2, runs=1, trials=1), "config: give either"),
])
def test_configure_errors_name_the_field(call, match):
    with pytest.raises(ValueError, match=match):
        call()
