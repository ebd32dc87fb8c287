"""The batch runner: determinism across threads, seeds, and identity with the step-by-step agent."""

import gymnasium as gym
import numpy as np
import pytest

import somrl
from somrl.learner import Agent, LearnerConfig, run_agent
from somrl.runner import evaluate_system, run_batch, run_seeds


@pytest.mark.parametrize("version", [2, 3, 6])
def test_same_seed_same_results_with_one_and_two_threads(version):
    cfg = LearnerConfig(version=version, units=5)
    a = run_batch("small-angles", cfg, runs=4, trials=60, seed=7, threads=1)
    b = run_batch("small-angles", cfg, runs=4, trials=60, seed=7, threads=2)
    np.testing.assert_array_equal(a.success, b.success)
    np.testing.assert_array_equal(a.lengths, b.lengths)
    c = run_batch("small-angles", cfg, runs=4, trials=60, seed=8, threads=2)
    assert not np.array_equal(a.lengths, c.lengths)
    # runs differ from one another, and run i does not depend on how many runs are in the batch
    assert not np.array_equal(a.lengths[0], a.lengths[1])
    d = run_batch("small-angles", cfg, runs=1, trials=60, seed=7, first_run=2)
    np.testing.assert_array_equal(d.lengths[0], a.lengths[2])


@pytest.mark.parametrize("task", ["small-angles", "large-angles", "two-trailers"])
@pytest.mark.parametrize("version", [1, 4, 5])
def test_batch_runner_equals_agent_on_the_env(task, version):
    cfg = LearnerConfig(version=version, units=4)
    batch = run_batch(task, cfg, runs=2, trials=30, seed=11, keep_first=True)
    for run in range(2):
        agent_seed, env_seed = run_seeds(11, run)
        env = gym.make(somrl.ENV_ID, task=task)
        agent = Agent(config=cfg, observation_space=env.observation_space, seed=agent_seed)
        out = run_agent(agent, env, 30, seed=env_seed)
        np.testing.assert_array_equal(out.success, batch.success[run])
        np.testing.assert_array_equal(out.lengths, batch.lengths[run])
        if run == 0:
            np.testing.assert_array_equal(agent.system.out_w, batch.first_system.out_w)
            np.testing.assert_array_equal(agent.system.in_w, batch.first_system.in_w)


def test_result_summaries():
    cfg = LearnerConfig(version=2, units=6)
    r = run_batch("small-angles", cfg, runs=3, trials=120, seed=0)
    assert r.success.shape == (3, 120) and r.lengths.min() > 0
    assert 0 < r.success.sum() < r.success.size  # both outcomes: the rates below can be told apart
    blocks = r.block_rates(50)
    assert [(a, b) for a, b, _ in blocks] == [(1, 50), (51, 100), (101, 120)]
    for a, b, percent in blocks:
        assert percent == pytest.approx(100 * r.success[:, a - 1:b].mean())
    assert r.ultimate_success_rate() == pytest.approx(100 * r.success[:, -50:].mean())
    np.testing.assert_allclose(r.success_rate_by_trial(), 100 * r.success.mean(axis=0))


def test_evaluate_without_learning_leaves_the_system_unchanged():
    cfg = LearnerConfig(version=6, units=5)
    r = run_batch("small-angles", cfg, runs=1, trials=100, seed=0, keep_first=True)
    s = r.first_system
    before = (s.out_w.copy(), s.in_w.copy())
    e1 = evaluate_system("small-angles", cfg, s, 50, seed=3)
    e2 = evaluate_system("small-angles", cfg, s, 50, seed=3)
    np.testing.assert_array_equal(e1.success, e2.success)
    np.testing.assert_array_equal(before[0], s.out_w)
    np.testing.assert_array_equal(before[1], s.in_w)
    with pytest.raises(ValueError, match="system"):
        evaluate_system("two-trailers", cfg, s, 5)


@pytest.mark.parametrize("kw, match", [
    ({"runs": 0}, "runs"), ({"trials": 0}, "trials"), ({"threads": 0}, "threads"), ({"seed": -1}, "seed"),
])
def test_bad_batch_arguments(kw, match):
    args = {"runs": 1, "trials": 2, "seed": 0} | kw
    with pytest.raises(ValueError, match=match):
        run_batch("small-angles", LearnerConfig(version=1, units=2), **args)


def test_unknown_task():
    with pytest.raises(ValueError, match="task: unknown task"):
        run_batch("nope", LearnerConfig(), runs=1, trials=1)


def test_the_two_trailer_set_applies_to_two_trailer_rigs_only():
    from somrl.learner.presets import configure
    from somrl.tasks import TASKS
    from somrl.tasks.truck import TWO_TRAILER_SET

    assert TWO_TRAILER_SET, "the calibrated two-trailer set is not empty"
    for name in ("small-angles", "large-angles"):
        assert configure(TASKS[name], 6, 6) == LearnerConfig(version=6, units=6)
    two = configure(TASKS["two-trailers"], 6, 6)
    assert two == LearnerConfig(version=6, units=6, **TWO_TRAILER_SET) != LearnerConfig(version=6, units=6)
    # explicit fields win over the set, and the set passes the integer build's checks at the largest size
    assert configure(TASKS["two-trailers"], half_life=9).half_life == 9
    assert configure(TASKS["two-trailers"], 4, 10).kernel_params(3).word_hi == 2 ** 15 - 1
    short = run_batch("two-trailers", two, runs=1, trials=3, seed=0)
    assert short.success.shape == (1, 3)
