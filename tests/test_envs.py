"""Hougen's system on any Gymnasium environment (somrl.runner.envs, somrl train --env): the checks, the runs,
the CLI's table, JSON and saved system, and bad input as one line."""

import json

import gymnasium as gym
import numpy as np
import pytest

from somrl.cli import main
from somrl.learner import Agent, run_agent
from somrl.learner.agent import load_system
from somrl.runner import run_seeds
from somrl.runner.envs import (
    EnvSpec,
    env_config,
    env_spec,
    evaluate_env,
    parse_action_map,
    parse_bounds,
    run_env,
)

BOUNDS = "-2.4:2.4,-1.5:1.5,-0.21:0.21,-2.6:2.6"


def test_the_spec_fills_bounds_from_the_space_and_checks_the_actions():
    spec = env_spec("CartPole-v1", "_,-1.5:1.5,_,-2.6:2.6")
    space = gym.make("CartPole-v1").observation_space
    np.testing.assert_array_equal(spec.bounds[[0, 2]], np.stack([space.low, space.high], axis=1)[[0, 2]])
    np.testing.assert_array_equal(spec.bounds[[1, 3]], [[-1.5, 1.5], [-2.6, 2.6]])
    assert spec.action_map == (0, 1)
    assert env_spec("MountainCar-v0", action_map="0,2").action_map == (0, 2)
    assert parse_bounds("_, 1:2") == [None, (1.0, 2.0)] and parse_action_map("2,0") == (2, 0)


@pytest.mark.parametrize("call,match", [
    (lambda: env_spec("CartPole-v1"), r"bounds: CartPole-v1's observation is unbounded in input\(s\) 1, 3"),
    (lambda: env_spec("CartPole-v1", "1:2"), "bounds: CartPole-v1 has 4 inputs; give 4 entries"),
    (lambda: env_spec("CartPole-v1", "_,2:1,_,_"), "bounds: input 1 must be finite with LO < HI"),
    (lambda: parse_bounds("1-2,_"), "bounds: expected LO:HI or _"),
    (lambda: env_spec("MountainCar-v0"), r"action-map: MountainCar-v0 has 3 actions .* --action-map 0,2"),
    (lambda: env_spec("MountainCar-v0", action_map="0,0"), "action-map: must be two different actions"),
    (lambda: env_spec("MountainCar-v0", action_map="0,3"), "action-map: must be two different actions"),
    (lambda: parse_action_map("0"), "action-map: expected two actions"),
    (lambda: env_spec("FrozenLake-v1"), "env: FrozenLake-v1 observes Discrete"),
    (lambda: env_spec("Pendulum-v1"), "needs Discrete actions"),
    (lambda: env_spec("NoSuchEnv-v7"), "env: cannot make 'NoSuchEnv-v7'"),
    (lambda: run_env("CartPole-v1", bounds=BOUNDS, runs=1, trials=1, success_on="goal"), "success_on: must be one of"),
])
def test_bad_environments_and_arguments_say_what_is_needed(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_a_batch_is_runs_of_the_agent_with_each_runs_seeds():
    result = run_env("CartPole-v1", runs=2, trials=15, seed=4, bounds=BOUNDS, keep_first=True)
    assert result.task == "CartPole-v1" and result.config == env_config() and result.config.critic == "relative"
    np.testing.assert_array_equal(result.returns, result.lengths)  # CartPole-v1: +1 a step
    spec = env_spec("CartPole-v1", BOUNDS)
    for run in range(2):
        agent_seed, env_seed = run_seeds(4, run)
        agent = Agent(config=result.config, bounds=spec.bounds, seed=agent_seed)
        out = run_agent(agent, gym.make("CartPole-v1"), 15, seed=env_seed)
        np.testing.assert_array_equal(out.lengths, result.lengths[run])
        np.testing.assert_array_equal(out.success, result.success[run])
        if run == 0:
            np.testing.assert_array_equal(agent.system.out_w, result.first_system.out_w)
    again = run_env("CartPole-v1", runs=2, trials=15, seed=4, bounds=BOUNDS)
    np.testing.assert_array_equal(again.lengths, result.lengths)


def test_which_end_is_a_success():
    short = {"max_episode_steps": 12}
    survive = run_env("CartPole-v1", runs=1, trials=30, bounds=BOUNDS, **short)
    goal = run_env("CartPole-v1", runs=1, trials=30, bounds=BOUNDS, success_on="termination", **short)
    # the first trial is the same learner either way: reaching the limit is a success, or a failure
    assert survive.lengths[0, 0] == goal.lengths[0, 0]
    np.testing.assert_array_equal(survive.success[0], survive.lengths[0] == 12)
    assert survive.success[0, 0] != goal.success[0, 0]
    np.testing.assert_array_equal(goal.success[0], goal.lengths[0] < 12)


def test_the_cli_trains_on_an_environment(tmp_path, capsys, monkeypatch):
    out = tmp_path / "system.npz"
    assert main(["train", "--env", "CartPole-v1", f"--bounds={BOUNDS}", "-v", "2", "-u", "3", "--runs", "2",
                 "--trials", "10", "--seed", "4", "--json", "--save", str(out)]) == 0
    data = json.loads(capsys.readouterr().out)
    lib = run_env("CartPole-v1", env_config(2, 3), runs=2, trials=10, seed=4, bounds=BOUNDS, keep_first=True)
    assert data["task"] == data["env"] == "CartPole-v1" and data["action_map"] == [0, 1]
    assert data["lengths_by_run"] == lib.lengths.tolist() and data["returns_by_run"] == lib.returns.tolist()
    assert data["critic"].startswith("relative, a trial's return") and data["config"] == lib.config.to_dict()
    config, bounds, system, meta = load_system(out)
    assert config == lib.config and meta["env"] == "CartPole-v1" and bounds.tolist() == data["bounds"]
    np.testing.assert_array_equal(system.out_w, lib.first_system.out_w)  # the first run's trained system
    assert main(["evaluate", str(out), "--trials", "4", "--json"]) == 0  # on the environment it was trained on
    ev = json.loads(capsys.readouterr().out)
    assert ev["task"] == "CartPole-v1" and ev["trials"] == 4 and ev["mean_trial_length"] >= 8
    with monkeypatch.context() as m:  # the library's check, before the environment is made
        m.setattr(EnvSpec, "make", lambda self: pytest.fail("the environment was made before trials was checked"))
        assert main(["evaluate", str(out), "--trials", "0"]) == 2
    assert capsys.readouterr().err.strip() == "somrl: error: trials: must be an integer >= 1, got 0"
    bad = Agent.load(out)
    bad.metadata["success_on"] = "goal"
    with pytest.raises(ValueError, match=r"^file: the saved system's metadata holds a success_on that is not valid "
                                         r"\(success_on: must be one of truncation, termination, got 'goal'\)$"):
        evaluate_env(bad, trials=2)
    with pytest.raises(ValueError, match="seed: must be an integer >= 0, got -1"):
        evaluate_env(Agent.load(out), trials=2, seed=-1)
    assert main(["train", "--env", "CartPole-v1", f"--bounds={BOUNDS}", "--runs", "1", "--trials", "3",
                 "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "a user's environment: critic: relative" in text and "mean return" in text


@pytest.mark.parametrize("args,match", [
    (["--env", "CartPole-v1"], "bounds: CartPole-v1's observation is unbounded"),
    (["--env", "MountainCar-v0"], "action-map: MountainCar-v0 has 3 actions"),
    (["--env", "CartPole-v1", "--task", "cart-pole"], "env: give a task (--task) or a Gymnasium environment"),
    (["--task", "cart-pole", "--bounds=_,_"], "bounds: is for a Gymnasium environment (--env)"),
    (["--task", "cart-pole", "--success-on", "termination"], "success-on: is for a Gymnasium environment"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--success-on", "goal"], "--success-on: must be one of"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--success-on", ""], "termination, got ''"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--max-steps", "0"], "max_steps: must be an integer >= 1, got 0"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--set", "critic_trials=0"], "critic_trials: must be"),
    (["--env", "Nope-v0"], "env: cannot make 'Nope-v0'"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--threads", "2"], "threads: is for a task; a Gymnasium"),
])
def test_the_cli_refuses_bad_input_in_one_line(args, match, capsys, tmp_path):
    save = tmp_path / "never.npz"
    assert main(["train", *args, "--runs", "1", "--trials", "2", "--save", str(save)]) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not save.exists()
