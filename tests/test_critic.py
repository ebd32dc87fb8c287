"""The trial-end critic (LearnerConfig.critic): the compiled feedback against a plain reference, and the
critic everywhere a learner runs -- the batch runner, the Agent, the environments, save and load, the CLI."""

import json
import math

import gymnasium as gym
import numpy as np
import pytest

from somrl.cli import main
from somrl.codes import CRITIC_CODES, word_range
from somrl.env import make_env
from somrl.learner import Agent, LearnerConfig, run_agent
from somrl.learner.agent import load_system
from somrl.learner.presets import configure
from somrl.learner.system import N_MEASURED, allocate
from somrl.response.critic import feedback
from somrl.runner import run_batch, run_seeds
from somrl.tasks import cart_pole


def plain_critic(cfg, outcomes):
    """(f, scale) of each trial of ``outcomes`` = [(success, measure), ...], written from
    LearnerConfig's documentation of the critic: the mean of the last K measures (all while fewer) or
    b <- b + (m - b)/D, D = 1/(1 - 2^(-1/H)); the first trial gets the task's f; ties are not better;
    integers read floor(measure) clamped to the word and divide truncating toward zero."""
    integer = cfg.arithmetic == "integer"
    lo, hi = word_range(cfg.word_size)

    def div(a, b):
        if not integer:
            return a / b
        q = abs(a) // abs(b)
        return q if (a >= 0) == (b > 0) else -q

    seen, b, out = [], None, []
    scale = int(cfg.critic_scale) if integer else float(cfg.critic_scale)
    for success, measure in outcomes:
        if cfg.critic == "measure" and seen:  # only the measure counts, but on the first trial
            success = False
        m = min(hi, max(lo, math.floor(measure))) if integer else float(measure)
        if not seen:
            better, diff = False, 0
        elif cfg.critic_baseline == "mean":
            last = seen[-cfg.critic_trials:]
            better = m * len(last) > sum(last)
            diff = div(m * len(last) - sum(last), len(last))
        else:
            better, diff = m > b, m - b
        if cfg.critic_baseline == "exponential":
            D = 1.0 / (1.0 - 0.5 ** (1.0 / cfg.critic_half_life))
            D = max(1, round(D)) if integer else D
            b = m if not seen else b + div(m - b, D)
        seen.append(m)
        if cfg.critic_signal == "binary":
            out.append((1 if success or better else -1, 1))
        elif success:
            out.append((scale, scale))
        elif len(seen) == 1:
            out.append((-scale, scale))
        else:
            out.append((max(-scale, min(scale, diff)), scale))
    return out


def compiled_critic(cfg, outcomes):
    p = cfg.kernel_params(2)
    s = allocate(p)
    out = []
    for k, (success, measure) in enumerate(outcomes):
        f, scale = feedback(p.critic, p.critic_exponential, p.critic_divisor, p.critic_graded, p.critic_scale,
                            p.word_lo, p.word_hi, s.baseline, k, success, float(measure))
        out.append((f, scale))
    return out


# measures that expose the rules' edges: ties with the mean and with the baseline, the first trial,
# a ring that wraps, negative non-integers (floor, not truncation), values beyond a 16-bit word, successes
MEASURES = [(False, 30), (False, 30), (False, 31), (False, 29.5), (True, 10), (False, 30.25), (False, -2.5),
            (False, -2.0), (False, -2.0), (False, 40000), (False, 70000), (False, -40000), (False, 12), (False, 12),
            (False, 13), (True, 0), (False, 0.999), (False, 1), (False, 14), (False, 7)]

CRITICS = [
    {"critic_baseline": "mean", "critic_trials": 1},
    {"critic_baseline": "mean", "critic_trials": 3},
    {"critic_baseline": "mean", "critic_trials": 50},
    {"critic_baseline": "exponential", "critic_half_life": 0.7},
    {"critic_baseline": "exponential", "critic_half_life": 4.0},
    {"critic_baseline": "mean", "critic_trials": 4, "critic_signal": "graded", "critic_scale": 3},
    {"critic_baseline": "exponential", "critic_half_life": 2.0, "critic_signal": "graded", "critic_scale": 5},
]
BUILDS = [{}, {"arithmetic": "integer"}, {"arithmetic": "integer", "word_size": 16}]


@pytest.mark.parametrize("kind", ["relative", "measure"])
@pytest.mark.parametrize("build", BUILDS, ids=["float", "int32", "int16"])
@pytest.mark.parametrize("critic", CRITICS, ids=lambda c: "-".join(str(v) for v in c.values()))
def test_the_compiled_critic_is_the_documented_rule(critic, build, kind):
    cfg = LearnerConfig(version=1, units=2, critic=kind, **critic, **build)
    got, want = compiled_critic(cfg, MEASURES), plain_critic(cfg, MEASURES)
    np.testing.assert_allclose(np.array(got, dtype=float), np.array(want, dtype=float), rtol=1e-12, atol=0)
    assert any(f > 0 for (f, _), (ok, _) in zip(want, MEASURES) if not ok)  # a failure beat the baseline
    assert any(f < 0 for f, _ in want)


def test_the_measure_critic_rewards_a_success_only_when_its_measure_is_better():
    # a goal reached in 50 steps, then in 80 (returns -50, -80): the relative critic says +1 to both,
    # the measure critic -1 to the later, slower arrival; the first trial gets the task's f under both
    runs = [(True, -50.0), (True, -80.0), (True, -40.0), (False, -30.0)]
    rel = compiled_critic(LearnerConfig(critic="relative", critic_trials=1), runs)
    mea = compiled_critic(LearnerConfig(critic="measure", critic_trials=1), runs)
    assert [f for f, _ in rel] == [1, 1, 1, 1]
    assert [f for f, _ in mea] == [1, -1, 1, 1]
    first_failure = compiled_critic(LearnerConfig(critic="measure"), [(False, 5.0), (False, 6.0)])
    assert [f for f, _ in first_failure] == [-1, 1]


def test_the_tasks_critic_is_the_outcome_and_leaves_the_baseline_alone():
    cfg = LearnerConfig(version=1, units=2)
    assert compiled_critic(cfg, MEASURES) == [(1 if ok else -1, 1) for ok, _ in MEASURES]
    p = cfg.kernel_params(2)
    s = allocate(p)
    feedback(p.critic, p.critic_exponential, p.critic_divisor, p.critic_graded, p.critic_scale, p.word_lo, p.word_hi,
             s.baseline, 0, False, 123.0)
    assert not s.baseline.any()


def test_the_baseline_memory_is_k_words_or_one():
    mean = LearnerConfig(critic="relative", critic_trials=7, arithmetic="integer", word_size=16)
    s = allocate(mean.kernel_params(2))
    assert s.baseline.shape == (7,) and s.baseline.dtype == np.int16
    exp = allocate(mean.replace(critic_baseline="exponential").kernel_params(2))
    assert exp.baseline.shape == (1,) and exp.baseline.dtype == np.int16
    assert allocate(LearnerConfig().kernel_params(2)).baseline.shape == (1,)


def test_the_config_stores_the_critic_only_when_it_is_used():
    assert not any(k.startswith("critic") for k in LearnerConfig().to_dict())  # stored keys stay what they were
    rel = LearnerConfig(critic="relative", critic_trials=4).to_dict()
    assert {k: rel[k] for k in rel if k.startswith("critic")} == {
        "critic": "relative", "critic_baseline": "mean", "critic_trials": 4, "critic_half_life": 10.0,
        "critic_signal": "binary", "critic_scale": 1.0}
    assert LearnerConfig.from_dict(rel) == LearnerConfig(critic="relative", critic_trials=4)
    assert set(CRITIC_CODES) == {"task", "relative", "measure"}
    mea = LearnerConfig(critic="measure").to_dict()
    assert mea["critic"] == "measure" and all(k in mea for k in ("critic_baseline", "critic_trials"))
    assert LearnerConfig.from_dict(mea) == LearnerConfig(critic="measure")


@pytest.mark.parametrize("fields,match", [
    ({"critic": "better"}, "critic: must be one of 'task', 'relative'"),
    ({"critic_trials": 0}, "critic_trials: must be an integer >= 1"),
    ({"critic_half_life": 0}, "critic_half_life: must be a finite number > 0"),
    ({"critic_half_life": -3.0}, "critic_half_life"),
    ({"critic_baseline": "median"}, "critic_baseline: must be one of 'mean', 'exponential'"),
    ({"critic_signal": "soft"}, "critic_signal"),
    ({"critic_scale": math.inf}, "critic_scale"),
    ({"arithmetic": "integer", "critic_signal": "graded", "critic_scale": 2.5}, "critic_scale: must be a whole number"),
])
def test_bad_critic_parameters_name_the_field(fields, match):
    with pytest.raises(ValueError, match=match):
        LearnerConfig(**fields)


@pytest.mark.parametrize("arg,match", [
    ("critic_trials=0", "critic_trials: must be an integer >= 1"),
    ("critic_half_life=0", "critic_half_life: must be a finite number > 0"),
    ("critic=smart", "critic: must be one of 'task', 'relative'"),
])
def test_the_cli_refuses_bad_critic_parameters_in_one_line(arg, match, capsys):
    assert main(["train", "--task", "cart-pole", "--set", arg, "--runs", "1", "--trials", "1"]) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


# ---- the critic everywhere a learner runs

def _env_runs(task, config, seed, runs, trials):
    out = []
    for run in range(runs):
        agent_seed, env_seed = run_seeds(seed, run)
        agent = Agent(config=config, task=task, seed=agent_seed)
        out.append((run_agent(agent, make_env(task), trials, seed=env_seed), agent))
    return out


@pytest.mark.parametrize("task,version,fields", [
    ("cart-pole", 2, {"critic": "relative", "critic_trials": 1}),  # against the trial before
    (cart_pole(trial_cap=300, theta_range=(-3.0, 3.0)), 6, {"critic": "relative", "critic_baseline": "exponential",
                                                            "critic_half_life": 3.0,
                                                            "critic_signal": "graded", "critic_scale": 20.0}),
    ("small-angles", 5, {"critic": "relative", "critic_trials": 2}),
    ("two-trailers", 6, {"critic": "relative", "critic_baseline": "exponential"}),  # the 16-bit build
])
def test_the_runner_and_the_env_with_the_agent_agree_bit_for_bit(task, version, fields):
    config = configure(task, version, 4, **fields)
    assert config.critic == "relative"
    batch = run_batch(task, config, runs=2, trials=25, seed=1, threads=1, keep_first=True)
    for run, (out, agent) in enumerate(_env_runs(task, config, 1, 2, 25)):
        np.testing.assert_array_equal(out.success, batch.success[run])
        np.testing.assert_array_equal(out.lengths, batch.lengths[run])
        if run == 0:
            for a, b in zip(agent.system, batch.first_system):
                np.testing.assert_array_equal(a, b)
            assert agent.system.counters[N_MEASURED] == 25


def test_the_relative_critic_changes_what_is_learned():
    base = configure("small-angles", 2, 4)
    a = run_batch("small-angles", base, runs=2, trials=60, seed=0, threads=1)
    c = run_batch("small-angles", base.replace(critic="relative"), runs=2, trials=60, seed=0, threads=1)
    assert not np.array_equal(a.lengths, c.lengths)
    assert np.array_equal(a.lengths[:, 0], c.lengths[:, 0])  # the first trial: the same learner, no baseline yet


def test_the_agent_needs_a_measure_with_the_relative_critic():
    agent = Agent(version=1, units=2, bounds=[(-1, 1)], critic="relative", seed=0)
    agent.act([0.1])
    with pytest.raises(ValueError, match="measure: the relative critic"):
        agent.end_trial(False)
    with pytest.raises(ValueError, match="measure: must be a finite number"):
        agent.end_trial(False, math.nan)
    agent.end_trial(False, 3.0)
    assert agent.system.counters[N_MEASURED] == 1
    task_critic = Agent(version=1, units=2, bounds=[(-1, 1)], seed=0)
    task_critic.act([0.1])
    task_critic.end_trial(True)  # the task's critic needs none


def test_the_relative_critic_round_trips_through_save_and_load(tmp_path):
    task = "cart-pole"
    config = configure(task, 2, 4, critic="relative", critic_trials=3)
    agent = Agent(config=config, task=task, seed=4)
    env = make_env(task)
    run_agent(agent, env, 7, seed=2)
    agent.save(tmp_path / "a.npz", task=task)
    again = Agent.load(tmp_path / "a.npz")
    assert again.config == config
    np.testing.assert_array_equal(again.system.baseline, agent.system.baseline)
    assert again.system.counters[N_MEASURED] == 7
    # learning goes on as it would have: both continue on the same episodes
    a = run_agent(agent, env, 6, seed=9)
    b = run_agent(again, make_env(task), 6, seed=9)
    np.testing.assert_array_equal(a.lengths, b.lengths)
    np.testing.assert_array_equal(again.system.out_w, agent.system.out_w)


def test_an_old_saved_file_loads_with_the_tasks_critic(tmp_path):
    import io

    agent = Agent(version=2, units=3, task="small-angles", seed=0)
    header = {"format": "somrl-system", "format_version": 1, "config": {"version": 2, "units": 3},
              "bounds": agent.bounds.tolist(), "trials_done": 0}
    buf = io.BytesIO()
    np.savez(buf, header=np.array(json.dumps(header)), out_w=agent.system.out_w, in_w=agent.system.in_w)
    (tmp_path / "old.npz").write_bytes(buf.getvalue())
    config, *_ = load_system(tmp_path / "old.npz")
    assert config.critic == "task"
    # a relative critic saved without its baseline is refused
    header["config"] |= {"critic": "relative"}
    buf = io.BytesIO()
    np.savez(buf, header=np.array(json.dumps(header)), out_w=agent.system.out_w, in_w=agent.system.in_w)
    (tmp_path / "bad.npz").write_bytes(buf.getvalue())
    with pytest.raises(ValueError, match="relative critic but not its baseline"):
        load_system(tmp_path / "bad.npz")


def test_a_users_environment_takes_the_relative_critic_on_the_return_when_asked():
    env = gym.make("CartPole-v1", max_episode_steps=40)
    bounds = [(-2.4, 2.4), (-3.0, 3.0), (-0.21, 0.21), (-3.0, 3.0)]
    env.observation_space = gym.spaces.Box(np.array([b[0] for b in bounds]), np.array([b[1] for b in bounds]),
                                           dtype=np.float64)
    assert Agent.for_env(env, seed=0).config.critic == "task"  # the rule's: the thesis's critic
    agent = Agent.for_env(env, version=2, units=3, seed=0, critic="relative")
    assert agent.config.critic == "relative"
    out = run_agent(agent, env, 12, seed=0)
    np.testing.assert_array_equal(out.measures, out.returns)  # CartPole-v1 gives no measure: the return
    np.testing.assert_array_equal(out.returns, out.lengths)  # (+1 a step)
    assert Agent.for_env(make_env("small-angles"), version=2, units=3).config.critic == "task"


def test_the_cli_says_which_critic(capsys):
    assert main(["train", "--task", "cart-pole", "-v", "2", "-u", "3", "--runs", "1", "--trials", "3",
                 "--no-progress", "--set", "critic=relative"]) == 0
    assert "critic: relative, a trial's length (steps) against the mean of the last" in capsys.readouterr().out
    assert main(["train", "--task", "small-angles", "-v", "2", "-u", "3", "--runs", "1", "--trials", "3",
                 "--no-progress", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["critic"].startswith("the task's")
    assert main(["train", "--task", "cart-pole", "--runs", "1", "--trials", "3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)  # a cart-pole's default: the thesis's critic
    assert "critic" not in data["config"] and data["critic"].startswith("the task's")
    assert data["config"]["half_life"] == 2 and data["config"]["version"] == 2
