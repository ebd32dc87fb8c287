"""The step-by-step agent on any Gymnasium env; saving and loading."""

import json
import re
import zipfile

import gymnasium as gym
import numpy as np
import pytest

import somrl
from somrl.learner import Agent, LearnerConfig, run_agent
from somrl.learner.agent import load_system


def test_agent_defaults_to_the_observation_space_bounds():
    env = gym.make(somrl.ENV_ID, task="large-angles")
    agent = Agent(version=6, units=6, observation_space=env.observation_space, seed=0)
    np.testing.assert_allclose(agent.bounds, [[-np.pi / 2, np.pi / 2], [-np.pi, np.pi]])
    assert agent.system.out_w.shape == (36,) and agent.system.in_w.shape == (2, 6)
    assert Agent.for_env(env, version=3, units=4, seed=0).system.in_w.shape == (16, 2)


class _TwoActuators(gym.Env):
    """An environment of two actuators: a Box action of two dimensions, which the learner cannot drive."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (2,))
    action_space = gym.spaces.Box(-1.0, 1.0, (2,))


def test_agent_errors():
    cart = gym.make("CartPole-v1")
    with pytest.raises(ValueError, match="bounds: CartPole-v1's observation is unbounded in input"):
        Agent.for_env(cart)
    with pytest.raises(ValueError, match=r"bounds\[1\]: lo must be < hi"):
        Agent(bounds=[(0, 1), (2, 2)])
    with pytest.raises(ValueError, match="bounds: give bounds"):
        Agent()
    with pytest.raises(ValueError, match=r"^env: .* acts in Box\(-1.0, 1.0, \(2,\), float32\); the learner takes "
                                         r"Discrete\(n\) \(two of its actions\) or a one-dimensional Box"):
        Agent.for_env(_TwoActuators())
    a = Agent(bounds=[(0, 1)], version=1, units=3, seed=0)
    with pytest.raises(ValueError, match="obs: expected 1 inputs"):
        a.act([0.1, 0.2])
    with pytest.raises(ValueError, match="obs: inputs must be finite"):
        a.act([np.nan])
    with pytest.raises(ValueError, match="version"):
        Agent(bounds=[(0, 1)], version=9)


def test_agent_on_cartpole_truncation_counts_as_success():
    env = gym.make("CartPole-v1", max_episode_steps=30)
    bounds = [(-2.4, 2.4), (-3.0, 3.0), (-0.21, 0.21), (-3.0, 3.0)]
    agent = Agent(version=2, units=3, bounds=bounds, seed=0)
    out = run_agent(agent, env, 40, seed=0)
    assert out.success.shape == (40,)
    assert np.all(out.success == (out.lengths == 30))  # survived to the time limit <=> success
    assert out.success.any() and agent.trials_done == 40


def test_same_seed_same_agent_different_seed_different_agent():
    a = Agent(bounds=[(-1, 1), (-1, 1)], version=4, units=4, seed=3)
    b = Agent(bounds=[(-1, 1), (-1, 1)], version=4, units=4, seed=3)
    c = Agent(bounds=[(-1, 1), (-1, 1)], version=4, units=4, seed=4)
    np.testing.assert_array_equal(a.system.in_w, b.system.in_w)
    assert not np.array_equal(a.system.out_w, c.system.out_w)


@pytest.mark.parametrize("version", [1, 4, 6])
def test_save_load_evaluate_round_trip(tmp_path, version):
    env = gym.make(somrl.ENV_ID, task="small-angles")
    agent = Agent.for_env(env, version=version, units=5, seed=1)
    run_agent(agent, env, 30, seed=2)
    path = tmp_path / "sys.npz"
    agent.save(path, task="small-angles")
    loaded = Agent.load(path)
    assert loaded.config == agent.config and loaded.trials_done == 30
    pts = np.random.default_rng(0).uniform(agent.bounds[:, 0], agent.bounds[:, 1], (500, 2))
    np.testing.assert_array_equal(agent.actions(pts), loaded.actions(pts))
    agent.learning = loaded.learning = False
    a = run_agent(agent, env, 20, seed=5)
    b = run_agent(loaded, env, 20, seed=5)
    np.testing.assert_array_equal(a.success, b.success)
    np.testing.assert_array_equal(a.lengths, b.lengths)
    # the file is an open format: a zip of .npy arrays and a JSON header, no pickle
    with zipfile.ZipFile(path) as z:
        assert sorted(z.namelist()) == ["header.npy", "in_w.npy", "out_w.npy"]
    with np.load(path, allow_pickle=False) as z:
        assert json.loads(str(z["header"][()]))["format"] == "somrl-system"


def test_load_rejects_corrupt_and_foreign_files(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="is not a saved somrl system"):
        load_system(bad)
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, header=np.array(json.dumps({"format": "other"})), out_w=np.zeros(4), in_w=np.zeros((2, 2)))
    with pytest.raises(ValueError, match="no 'somrl-system' header"):
        load_system(foreign)
    wrong = tmp_path / "wrong.npz"
    hdr = {"format": "somrl-system", "format_version": 1, "config": LearnerConfig(units=3).to_dict(),
           "bounds": [[-1, 1], [-1, 1]]}
    np.savez(wrong, header=np.array(json.dumps(hdr)), out_w=np.zeros(4), in_w=np.zeros((2, 3)))
    with pytest.raises(ValueError, match="wrong shape"):
        load_system(wrong)
    with pytest.raises(ValueError, match="does not exist"):
        load_system(tmp_path / "missing.npz")
    for change, message in (({"config": {**hdr["config"], "version": 9}},
                             r"holds a config that is not valid \(version: must be an integer 1-6"),
                            ({"bounds": [[1, -1], [-1, 1]]},
                             r"holds input bounds that are not valid \(bounds\[0\]: lo must be < hi")):
        np.savez(wrong, header=np.array(json.dumps(hdr | change)), out_w=np.zeros(4), in_w=np.zeros((2, 3)))
        with pytest.raises(ValueError, match=f"^file: {re.escape(str(wrong))} {message}"):
            load_system(wrong)


def test_saved_files_get_the_usual_permissions(tmp_path):
    import os
    import stat

    agent = Agent(bounds=[(0, 1)], version=1, units=2, seed=0)
    path = tmp_path / "a.npz"
    agent.save(path)
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask
    assert [p.name for p in tmp_path.iterdir()] == ["a.npz"]  # no temporary file left


@pytest.mark.parametrize("success", ["yes", "", None, 2, 0.5, [True]])
def test_end_trial_refuses_a_success_that_is_not_a_bool(success):
    agent = Agent(bounds=[(-1, 1), (-1, 1)], version=2, units=4, seed=0)
    agent.act(np.zeros(2))
    before = agent.system.out_w.copy()
    with pytest.raises(ValueError, match=r"^success: must be a bool \(or 0 or 1\), got "):
        agent.end_trial(success)
    assert np.array_equal(agent.system.out_w, before)  # nothing learnt
    for ok in (True, np.bool_(False), 1, np.int64(0)):
        agent.end_trial(ok)


def test_save_into_a_missing_folder_names_the_file_not_its_temporary(tmp_path):
    agent = Agent(bounds=[(-1, 1), (-1, 1)], version=2, units=4, seed=0)
    target = tmp_path / "missing" / "system.npz"
    with pytest.raises(FileNotFoundError, match=rf"cannot write {re.escape(str(target))} \(No such file"):
        agent.save(target)
    assert not (tmp_path / "missing").exists()


def test_a_system_saved_from_python_names_its_task_for_evaluate(tmp_path, capsys):
    """Agent.save records the task the agent was made for, so `somrl evaluate FILE` needs no --task; a changed
    task is recorded with its fields, a task-less agent names none (and evaluate asks for one)."""
    import json

    from somrl.cli import main
    from somrl.learner.agent import load_for_task
    from somrl.tasks import TASKS

    agent = somrl.Agent(version=6, units=4, task="small-angles", seed=0)
    agent.save(tmp_path / "named.npz")
    assert somrl.Agent.load(tmp_path / "named.npz").metadata["task"] == "small-angles"
    assert "task_fields" not in somrl.Agent.load(tmp_path / "named.npz").metadata
    assert main(["evaluate", str(tmp_path / "named.npz"), "--trials", "5", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["task"] == "small-angles"

    wide = TASKS["small-angles"].replace(target_radius=1.5)
    somrl.Agent(version=2, units=4, task=wide, seed=0).save(tmp_path / "wide.npz")
    _, t = load_for_task(tmp_path / "wide.npz")
    assert t == wide and t != TASKS["small-angles"]

    somrl.Agent(version=2, units=4, bounds=[(-1, 1), (-1, 1)], seed=0).save(tmp_path / "bare.npz")
    assert main(["evaluate", str(tmp_path / "bare.npz"), "--trials", "5"]) == 2
    assert "names no task; give one" in capsys.readouterr().err
