"""Hougen's system on any Gymnasium environment (somrl.env.reading, somrl.learner.env_defaults, somrl.runner.envs,
somrl train --env): the checks, the probe and the success reading, the rule's defaults and their account, the
runs, the warnings, the CLI's table, JSON and saved system, tuned sets, and bad input as one line."""

import json

import gymnasium as gym
import numpy as np
import pytest

from somrl.cli import main
from somrl.env.reading import (
    PROBE_STEP_CAP,
    EnvSpec,
    contradiction,
    episode_success,
    parse_action_map,
    parse_bounds,
    probe_env,
    read_success,
)
from somrl.learner import Agent, LearnerConfig, run_agent
from somrl.learner.agent import load_system
from somrl.learner.env_defaults import RULE, env_config_data, load_env_config, probe_seed, setup_env
from somrl.runner import run_seeds
from somrl.runner.envs import env_spec, evaluate_env, run_env

BOUNDS = "_,-3:3,_,-3.5:3.5"
"""CartPole-v1's velocities, which its observation space leaves unbounded."""


# ------------------------------------------------------------------ spaces
def test_the_spec_fills_bounds_from_the_space_and_checks_the_actions():
    spec = env_spec("CartPole-v1", "_,-1.5:1.5,_,-2.6:2.6")
    space = gym.make("CartPole-v1").observation_space
    np.testing.assert_array_equal(spec.bounds[[0, 2]], np.stack([space.low, space.high], axis=1)[[0, 2]])
    np.testing.assert_array_equal(spec.bounds[[1, 3]], [[-1.5, 1.5], [-2.6, 2.6]])
    assert spec.action_map == (0, 1) and spec.actions == (0, 1) and spec.bounds_given == (1, 3)
    assert spec.max_episode_steps == 500 and spec.reward_threshold == 475.0
    assert env_spec("MountainCar-v0", action_map="0,2").action_map == (0, 2)
    assert parse_bounds("_, 1:2") == [None, (1.0, 2.0)] and parse_action_map("2,0") == (2, 0)
    assert parse_action_map("-2,2.5") == (-2, 2.5) and parse_action_map("-1.0,1") == (-1.0, 1)


def test_a_one_dimensional_box_action_is_driven_by_two_values():
    spec = env_spec("Pendulum-v1")  # by default its low and high: hard left and hard right
    assert spec.action_kind == "box" and spec.action_map == (-2, 2) and spec.action_shape == (1,)
    left, right = spec.actions
    assert left.dtype == np.float32 and left.tolist() == [-2.0] and right.tolist() == [2.0]
    assert env_spec("Pendulum-v1", action_map="-1,0.5").action_map == (-1, 0.5)
    result = run_env("MountainCarContinuous-v0", runs=1, trials=2, seed=0, max_steps=30)
    assert result.lengths.tolist() == [[30, 30]] and result.setup.spec.action_map == (-1, 1)
    np.testing.assert_allclose(result.returns, -0.1 * 30, rtol=1e-5)  # a push of +-1 costs 0.1 a step


@pytest.mark.parametrize("call,match", [
    (lambda: env_spec("CartPole-v1"), (r"^bounds: CartPole-v1's observation is unbounded in input\(s\) 1, 3; give "
                                      r"--bounds with LO:HI for them \(_ keeps the space's\), e.g. "
                                      r"--bounds=_,LO:HI,_,LO:HI$")),
    (lambda: env_spec("CartPole-v1", "1:2"), "bounds: CartPole-v1 has 4 inputs; give 4 entries"),
    (lambda: env_spec("CartPole-v1", "_,2:1,_,_"), "bounds: input 1 must be finite with LO < HI"),
    (lambda: parse_bounds("1-2,_"), "bounds: expected LO:HI or _"),
    (lambda: env_spec("MountainCar-v0"), r"action-map: MountainCar-v0 has 3 actions .* --action-map 0,2"),
    (lambda: env_spec("MountainCar-v0", action_map="0,0"), "action-map: must be two different actions"),
    (lambda: env_spec("MountainCar-v0", action_map="0,3"), (r"action-map: must be two different actions of "
                                                           r"Discrete\(3\), got \(0, 3\)")),
    (lambda: env_spec("MountainCar-v0", action_map="0,1.5"), "action-map: MountainCar-v0's actions are the integers"),
    (lambda: env_spec("Pendulum-v1", action_map="-3,2"), (r"action-map: must be two different values within "
                                                         r"Pendulum-v1's action range \[-2, 2\], got \(-3, 2\)")),
    (lambda: parse_action_map("0"), "action-map: expected two actions"),
    (lambda: parse_action_map("a,b"), "action-map: expected two actions"),
    (lambda: env_spec("FrozenLake-v1"), "env: FrozenLake-v1 observes Discrete"),
    (lambda: env_spec("Blackjack-v1"), "env: Blackjack-v1 observes Tuple"),
    (lambda: env_spec("NoSuchEnv-v7"), "env: cannot make 'NoSuchEnv-v7'"),
    (lambda: run_env("CartPole-v1", bounds=BOUNDS, runs=1, trials=1, success_on="goal"), "success_on: must be one of"),
])
def test_bad_environments_and_arguments_say_what_is_needed(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# ------------------------------------------------------------------ the probe and the success reading
class _Said(gym.Env):
    """Ends at step 3 saying whether it succeeded (a goal when the first action was 1)."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (1,))
    action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t, self.first = 0, None
        return np.zeros(1, dtype=np.float32), {}

    def step(self, action):
        self.t += 1
        self.first = action if self.first is None else self.first
        done = self.t == 3
        return np.zeros(1, dtype=np.float32), 0.0, done, False, ({"is_success": self.first == 1} if done else {})


class _Silent(_Said):
    """Ends at step 3 returning nothing and saying nothing."""

    def step(self, action):
        self.t += 1
        return np.zeros(1, dtype=np.float32), 0.0, self.t == 3, False, {}


def test_the_probe_is_seeded_and_sees_lengths_returns_ends_and_inputs():
    env = gym.make("CartPole-v1")
    a, b = probe_env(env, (0, 1), 6, seed=3), probe_env(gym.make("CartPole-v1"), (0, 1), 6, seed=3)
    np.testing.assert_array_equal(a.lengths, b.lengths)
    np.testing.assert_array_equal(a.states, b.states)
    assert a.episodes == 6 and a.steps == a.lengths.sum() == a.states.shape[0] - 6  # a state per step and reset
    assert a.terminated.all() and (a.returns == a.lengths).all() and a.reward_per_step == 1.0
    np.testing.assert_array_equal(a.low, a.states.min(axis=0))
    lo, _hi = a.central(0.05)
    np.testing.assert_array_equal(lo, np.quantile(a.states, 0.05, axis=0))
    assert not np.array_equal(probe_env(env, (0, 1), 6, seed=4).lengths, a.lengths)


def test_a_probe_whose_episodes_all_reach_the_time_limit_goes_on_to_the_cap():
    p = probe_env(gym.make("MountainCar-v0"), (0, 2), 10, seed=0)  # random actions never reach its goal
    assert p.steps == PROBE_STEP_CAP and p.episodes == PROBE_STEP_CAP // 200 and not p.terminated.any()
    q = probe_env(gym.make("MountainCar-v0"), (0, 2), 10, seed=0, until_ended=False)
    assert q.episodes == 10 and q.steps == 2000


@pytest.mark.parametrize("env_id,actions,success_on,kind,threshold,source", [
    ("CartPole-v1", (0, 1), "threshold", "survival", 475.0, "rewards"),  # +1 a step: lasting is the aim
    ("Acrobot-v1", (0, 2), "threshold", "goal", -100.0, "ends"),  # -1 a step; random actions reach the goal
    ("MountainCar-v0", (0, 2), "termination", "goal", None, "rewards"),  # they never do: the goal at all
])
def test_survival_and_goal_tasks_are_told_apart_from_what_the_environment_gives(env_id, actions, success_on, kind,
                                                                                 threshold, source):
    env = gym.make(env_id)
    probe = probe_env(env, actions, 10, seed=probe_seed(0))
    reading = read_success(probe, reward_threshold=env.spec.reward_threshold)
    assert (reading.success_on, reading.kind, reading.threshold, reading.source) == (success_on, kind, threshold,
                                                                                     source)
    assert reading.line.startswith(f"success: a {kind} task") and "--success-on" in reading.line
    assert read_success(probe).success_on == ("truncation" if kind == "survival" else "termination")
    assert read_success(probe, "truncation").source == "given" and "--success-on" not in \
        read_success(probe, "truncation").line


def test_both_ends_seen_the_one_that_returns_more_is_the_success():
    probe = probe_env(gym.make("CartPole-v1", max_episode_steps=12), (0, 1), 20, seed=1)
    assert probe.terminated.any() and (~probe.terminated).any()
    reading = read_success(probe)
    assert (reading.success_on, reading.source) == ("truncation", "ends") and "cut at the time limit 12" in reading.why


def test_the_environments_own_word_and_a_silent_environment():
    said = read_success(probe_env(_Said(), (0, 1), 4, seed=0))
    assert said.source == "is_success" and "4 of 4 probe episodes said it" in said.line
    silent = read_success(probe_env(_Silent(), (0, 1), 4, seed=0))
    assert (silent.success_on, silent.source) == ("truncation", "none") and "a guess" in silent.why
    assert episode_success(True, {"is_success": False}, "termination") is False
    assert episode_success(False, {}, "threshold", -90.0, -100.0) and not episode_success(True, {}, "threshold", -101.0,
                                                                                          -100.0)
    with pytest.raises(ValueError, match="'threshold' needs a threshold"):
        episode_success(True, {}, "threshold", 0.0)


def test_a_warning_when_the_successes_return_the_least():
    ok = np.array([True] * 10 + [False] * 10)
    assert contradiction(ok, np.r_[np.full(10, -500.0), np.full(10, -200.0)], "truncation").startswith(
        "warning: the episodes contradict the reading success_on=truncation: its 10 successes returned -500 on "
        "average, its 10 failures -200; --success-on termination reads them otherwise")
    assert contradiction(ok, np.r_[np.full(10, 5.0), np.full(10, 1.0)], "truncation") is None
    assert contradiction(ok[5:], np.zeros(15), "truncation") is None  # too few successes to say


class _Walk(gym.Env):
    """A goal task: a walk on [0, 1] from 0.7 that ends at the goal x >= 1, a step of +0.1 for action 1 and -0.1
    for action 0, each the other way round 40 % of the time; every step returns -1 (registered with a time limit
    of 12 steps, so its time-outs return least)."""

    observation_space = gym.spaces.Box(0.0, 1.0, (1,))
    action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x = 0.7
        return np.array([self.x], dtype=np.float32), {}

    def step(self, action):
        step = 0.1 if action == 1 else -0.1
        self.x = min(1.0, max(0.0, self.x + (step if self.np_random.random() > 0.4 else -step)))
        return np.array([self.x], dtype=np.float32), -1.0, self.x >= 1.0 - 1e-9, False, {}


gym.register("SomrlTestWalk-v0", entry_point=_Walk, max_episode_steps=12)


def test_the_walk_is_read_as_a_goal_task():
    reading = read_success(probe_env(gym.make("SomrlTestWalk-v0"), (0, 1), 10, seed=0))
    assert (reading.kind, reading.success_on) == ("goal", "termination")


def test_a_wrong_reading_warns_while_the_run_goes_on_and_in_its_result(capsys):
    said = []
    args = {"runs": 1, "trials": 60, "success_on": "truncation", "overrides": {"units": 3}}
    r = run_env("SomrlTestWalk-v0", on_warning=said.append, **args)
    assert len(said) == 1 and r.warnings == said and "contradict the reading success_on=truncation" in said[0]
    cli = ["train", "--env", "SomrlTestWalk-v0", "--success-on", "truncation", "-u", "3", "--runs", "1",
           "--trials", "60"]
    assert main([*cli, "--no-progress"]) == 0
    out, err = capsys.readouterr()
    assert err.count("warning: the episodes contradict the reading") == 1  # while running, beside the progress
    assert out.count("warning: the episodes contradict the reading") == 1  # and again with the table
    assert main([*cli, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["warnings"] == said
    assert run_env("SomrlTestWalk-v0", **(args | {"success_on": "termination"})).warnings == []


# ------------------------------------------------------------------ the rule
def test_the_rule_reads_the_time_scale_and_the_ranges_from_the_probe():
    spec = env_spec("CartPole-v1", BOUNDS)
    setup = setup_env(spec, trials=400, seed=7)
    probe = setup.probe
    assert probe.seed == probe_seed(7) and setup.source == "rule"
    # written out independently of the rule's code: the range about the middle of each input's bounds, as far as
    # the farther central quantile
    lo, hi = np.quantile(probe.states, 0.05, axis=0), np.quantile(probe.states, 0.95, axis=0)
    mid = spec.bounds.mean(axis=1)
    half = np.maximum(mid - lo, hi - mid)
    np.testing.assert_allclose(setup.bounds, np.stack([mid - half, mid + half], axis=1))
    c = setup.config
    assert (c.version, c.units, c.critic) == (2, 3, "task")  # 3^4 = 81 <= 100 < 4^4
    assert c.half_life == max(1, round(0.1 * probe.lengths.mean())) and c.coop_trials == 20  # 5 % of 400
    assert (c.output_init, c.saturation) == (RULE["output_init"], RULE["saturation"])
    assert setup.success_on == "threshold" and setup.success.threshold == 475.0
    lines = setup.lines()
    assert lines[0].startswith("read CartPole-v1 from 10 episodes of random actions") and "time limit 500" in lines[0]
    for name in ("bounds", "version", "units", "half_life", "critic", "output_init", "saturation", "coop_trials"):
        assert any(line.startswith(f"  {name} = ") for line in lines), name  # every value chosen, and why
    assert setup.to_dict()["chosen"]["half_life"] == c.half_life


@pytest.mark.parametrize("env_id,action_map,units", [("Acrobot-v1", "0,2", 2), ("MountainCar-v0", "0,2", 6)])
def test_the_units_follow_the_inputs(env_id, action_map, units):
    setup = setup_env(env_spec(env_id, None, action_map), trials=100, seed=0)
    assert setup.config.units == units and setup.config.units ** setup.spec.d <= RULE["units_cap"]
    assert np.all(setup.bounds[:, 0] >= setup.spec.bounds[:, 0]) and np.all(setup.bounds[:, 1] <= setup.spec.bounds[:, 1])


def test_set_overrides_any_value_the_rule_chose():
    spec = env_spec("CartPole-v1", BOUNDS)
    setup = setup_env(spec, 100, 0, overrides={"half_life": 9, "version": 6, "units": 4})
    assert (setup.config.half_life, setup.config.version, setup.config.units) == (9, 6, 4)
    assert setup.config.output_init == RULE["output_init"]  # the rest is the rule's
    assert setup.lines()[-1] == "set: half_life = 9, version = 6, units = 4"
    with pytest.raises(ValueError, match="set: unknown field"):
        setup_env(spec, 100, 0, overrides={"nope": 1})


def test_the_library_the_agent_and_the_cli_take_the_same_defaults(capsys):
    spec = env_spec("CartPole-v1", BOUNDS)
    setup = setup_env(spec, 500, 3)
    env = gym.make("CartPole-v1")
    agent = Agent.for_env(env, seed=3, bounds=BOUNDS)
    assert agent.config == setup.config and np.array_equal(agent.bounds, setup.bounds)
    assert agent.success_on == "threshold" and agent.success_threshold == 475.0 and agent.env_actions == (0, 1)
    short = setup_env(spec, 2, 3)  # the trial-valued fields follow the run's length
    assert short.config == setup.config.replace(coop_trials=1)
    r = run_env("CartPole-v1", runs=1, trials=2, seed=3, bounds=BOUNDS)
    assert r.config == short.config and np.array_equal(r.setup.bounds, setup.bounds)
    assert main(["train", "--env", "CartPole-v1", f"--bounds={BOUNDS}", "--runs", "1", "--trials", "2", "--seed", "3",
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["config"] == short.config.to_dict()
    np.testing.assert_allclose(data["bounds"], setup.bounds, rtol=1e-9)
    assert data["defaults"]["success"]["success_on"] == "threshold"


def test_a_batch_is_runs_of_the_agent_with_each_runs_seeds():
    result = run_env("CartPole-v1", runs=2, trials=15, seed=4, bounds=BOUNDS, keep_first=True)
    np.testing.assert_array_equal(result.returns, result.lengths)  # CartPole-v1: +1 a step
    for run in range(2):
        agent_seed, env_seed = run_seeds(4, run)
        agent = Agent(config=result.config, bounds=result.setup.bounds, seed=agent_seed)
        out = run_agent(agent, gym.make("CartPole-v1"), 15, seed=env_seed, success_on="threshold", threshold=475.0)
        np.testing.assert_array_equal(out.lengths, result.lengths[run])
        np.testing.assert_array_equal(out.success, result.success[run])
        if run == 0:
            np.testing.assert_array_equal(agent.system.out_w, result.first_system.out_w)
    again = run_env("CartPole-v1", runs=2, trials=15, seed=4, bounds=BOUNDS)
    np.testing.assert_array_equal(again.lengths, result.lengths)


def test_which_episodes_are_successes():
    short = {"max_episode_steps": 12}
    survive = run_env("CartPole-v1", runs=1, trials=30, bounds=BOUNDS, success_on="truncation", **short)
    goal = run_env("CartPole-v1", runs=1, trials=30, bounds=BOUNDS, success_on="termination", **short)
    # the first trial is the same learner either way: reaching the limit is a success, or a failure
    assert survive.lengths[0, 0] == goal.lengths[0, 0]
    np.testing.assert_array_equal(survive.success[0], survive.lengths[0] == 12)
    assert survive.success[0, 0] != goal.success[0, 0]
    np.testing.assert_array_equal(goal.success[0], goal.lengths[0] < 12)
    solved = run_env("CartPole-v1", runs=1, trials=30, bounds=BOUNDS, success_on="threshold", **short)
    np.testing.assert_array_equal(solved.success[0], solved.returns[0] >= 475)  # never, at 12 steps


# ------------------------------------------------------------------ the CLI
def test_the_cli_trains_on_an_environment(tmp_path, capsys, monkeypatch):
    out = tmp_path / "system.npz"
    assert main(["train", "--env", "CartPole-v1", f"--bounds={BOUNDS}", "-v", "2", "-u", "3", "--runs", "2",
                 "--trials", "10", "--seed", "4", "--json", "--save", str(out)]) == 0
    data = json.loads(capsys.readouterr().out)
    lib = run_env("CartPole-v1", runs=2, trials=10, seed=4, bounds=BOUNDS, keep_first=True, version=2, units=3)
    assert data["task"] == data["env"] == "CartPole-v1" and data["action_map"] == [0, 1]
    assert data["lengths_by_run"] == lib.lengths.tolist() and data["returns_by_run"] == lib.returns.tolist()
    assert data["critic"].startswith("the task's") and data["config"] == lib.config.to_dict()
    config, bounds, system, meta = load_system(out)
    assert config == lib.config and meta["env"] == "CartPole-v1"
    np.testing.assert_allclose(bounds, data["bounds"], rtol=1e-9)
    assert meta["success_on"] == "threshold" and meta["success_threshold"] == 475.0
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
                                         r"\(success_on: must be one of truncation, termination, threshold, got 'goal'\)$"):
        evaluate_env(bad, trials=2)
    with pytest.raises(ValueError, match="seed: must be an integer >= 0, got -1"):
        evaluate_env(Agent.load(out), trials=2, seed=-1)
    assert main(["train", "--env", "CartPole-v1", f"--bounds={BOUNDS}", "--runs", "1", "--trials", "3",
                 "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("read CartPole-v1 from 10 episodes of random actions")
    assert "defaults chosen for it by somrl's rule" in text and "  half_life = " in text and "mean return" in text


def test_a_box_environment_trains_saves_and_evaluates_from_the_cli(tmp_path, capsys):
    out = tmp_path / "pendulum.npz"
    assert main(["train", "--env", "Pendulum-v1", "--action-map=-2,2", "--runs", "1", "--trials", "3",
                 "--no-progress", "--save", str(out)]) == 0
    text = capsys.readouterr().out
    assert "read Pendulum-v1" in text and "no reward_threshold" not in text
    assert main(["evaluate", str(out), "--trials", "2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["mean_trial_length"] == 200


@pytest.mark.parametrize("args,match", [
    (["--env", "CartPole-v1"], "bounds: CartPole-v1's observation is unbounded"),
    (["--env", "MountainCar-v0"], "action-map: MountainCar-v0 has 3 actions"),
    (["--env", "MountainCar-v0", "--action-map", "0,5"], "action-map: must be two different actions of Discrete(3)"),
    (["--env", "Pendulum-v1", "--action-map=-9,2"], "action-map: must be two different values within"),
    (["--env", "FrozenLake-v1"], "env: FrozenLake-v1 observes Discrete(16); the learner needs a 1-D Box"),
    (["--env", "CartPole-v1", "--task", "cart-pole"], "env: give a task (--task) or a Gymnasium environment"),
    (["--task", "cart-pole", "--bounds=_,_"], "bounds: is for a Gymnasium environment (--env)"),
    (["--task", "cart-pole", "--success-on", "termination"], "success-on: is for a Gymnasium environment"),
    (["--task", "cart-pole", "--config", "x.json"], "config: is for a Gymnasium environment"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--success-on", "goal"], "--success-on: must be one of"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--success-on", ""], "threshold, got ''"),
    (["--env", "Pendulum-v1", "--success-on", "threshold"], "'threshold' needs a finite threshold"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--max-steps", "0"], "max_steps: must be an integer >= 1, got 0"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--set", "critic_trials=0"], "critic_trials: must be"),
    (["--env", "Nope-v0"], "env: cannot make 'Nope-v0'"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--threads", "2"], "threads: is for a task; a Gymnasium"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--config", "missing.json"], "config: missing.json does not exist"),
])
def test_the_cli_refuses_bad_input_in_one_line(args, match, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    save = tmp_path / "never.npz"
    monkeypatch.setattr("somrl.learner.env_defaults.probe_env", lambda *a, **k: pytest.fail("an episode ran"))
    monkeypatch.setattr("somrl.runner.envs.run_agent", lambda *a, **k: pytest.fail("an episode ran"))
    assert main(["train", *args, "--runs", "1", "--trials", "2", "--save", str(save)]) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not save.exists()


# ------------------------------------------------------------------ tuned sets
def _tuned(tmp_path, **change):
    spec = env_spec("CartPole-v1", BOUNDS)
    setup = setup_env(spec, 100, 0)
    config = setup.config.replace(half_life=7)
    data = env_config_data(spec, config, setup.bounds, setup.success) | change
    path = tmp_path / "tuned.json"
    path.write_text(json.dumps(data))
    return spec, path, config, setup


def test_a_tuned_set_loads_in_the_library_the_agent_and_the_cli(tmp_path, capsys):
    spec, path, config, setup = _tuned(tmp_path)
    got, bounds, success = load_env_config(path, spec)
    assert got == config and np.array_equal(bounds, setup.bounds) and success.threshold == 475.0
    r = run_env("CartPole-v1", config=str(path), runs=1, trials=3, bounds=BOUNDS)
    assert r.config == config and r.setup.source == "file" and r.setup.probe is None
    agent = Agent.for_env(gym.make("CartPole-v1"), config=str(path), bounds=BOUNDS, seed=0)
    assert agent.config == config and np.array_equal(agent.bounds, setup.bounds)
    assert main(["train", "--env", "CartPole-v1", f"--bounds={BOUNDS}", "--config", str(path), "--runs", "1",
                 "--trials", "2", "--no-progress", "--set", "coop_trials=3"]) == 0
    text = capsys.readouterr().out
    assert f"settings: the tuned set {path} (somrl tune --env)" in text and "set: coop_trials = 3" in text


@pytest.mark.parametrize("change,match", [
    ({"env": "Acrobot-v1"}, "was tuned for 'Acrobot-v1', not 'CartPole-v1'"),
    ({"observation_size": 6}, "was tuned for 6 inputs; CartPole-v1 observes 4"),
    ({"action_map": [1, 0]}, r"was tuned with the actions \[1, 0\]"),
    ({"format": "other"}, "is not a tuned set"),
    ({"config": {"version": 9}}, r"holds a set that is not valid \(version: must be"),
    ({"bounds": [[0, 1]]}, "holds a set that is not valid"),
])
def test_a_tuned_set_for_another_environment_is_refused(tmp_path, change, match):
    spec, path, _, _ = _tuned(tmp_path, **change)
    with pytest.raises(ValueError, match=f"^config: {path} {match}"):
        load_env_config(path, spec)


def test_a_truncated_tuned_set_is_one_line(tmp_path, capsys):
    spec, path, _, _ = _tuned(tmp_path)
    path.write_text(path.read_text()[:40])
    with pytest.raises(ValueError, match=r"is not a tuned set \(not JSON: JSONDecodeError; a truncated file\?\)"):
        load_env_config(path, spec)
    assert main(["train", "--env", "CartPole-v1", f"--bounds={BOUNDS}", "--config", str(path), "--runs", "1"]) == 2
    assert "is not a tuned set" in capsys.readouterr().err


def test_a_given_config_is_used_whole():
    config = LearnerConfig(version=1, units=2)
    r = run_env("CartPole-v1", config=config, runs=1, trials=2, bounds=BOUNDS)
    assert r.config == config and r.setup.source == "config" and np.array_equal(r.setup.bounds, r.setup.spec.bounds)


def test_an_environment_made_by_hand_is_probed_itself():
    env = _Walk()  # no spec: nothing to make another from
    agent = Agent.for_env(env, seed=2)
    assert agent.setup.spec.env_id == "_Walk" and agent.setup.probe.episodes >= 10
    assert agent.success_on == "termination" and agent.env_actions == (0, 1)
    out = run_agent(agent, gym.wrappers.TimeLimit(env, 12), 5, seed=0)
    assert out.lengths.shape == (5,)
