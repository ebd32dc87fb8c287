"""Gymnasium's CartPole-v1 as a compiled task (somrl.tasks.cart_pole_v1): Gymnasium's own states, step by
step, and the task's reading of its episodes (starts, the 500-step cap, the 'solved' headline)."""

import math

import gymnasium as gym
import numpy as np
import pytest

from somrl.cli import main
from somrl.env import make_env
from somrl.learner import Agent, run_agent
from somrl.learner.presets import configure
from somrl.report.comparison import episodes_to_solve, headline_trials, steps_to_solve
from somrl.runner import run_batch, run_seeds
from somrl.tasks import Task, get_task
from somrl.tasks.cart_pole_v1 import REWARD_THRESHOLD, SOLVE_EPISODES, CartPoleV1Task

V1 = get_task("cartpole-v1")


def _episode(actions_rng, start, cap=600):
    """Gymnasium's CartPole-v1 and ours from ``start``, under the same actions: both trajectories."""
    ours = make_env(V1).unwrapped
    ours.reset(seed=0)
    ours.state[:] = start  # the same start: the task's start draw is ours, the plant must be Gymnasium's
    ours._inputs[:] = start
    theirs = gym.make("CartPole-v1")
    theirs.reset(seed=0)
    theirs.unwrapped.state = np.array(start, dtype=np.float64)
    a_states, b_states, a_end, b_end = [], [], None, None
    for t in range(1, cap + 1):
        action = int(actions_rng.integers(2))
        _, _, a_done, _, info = ours.step(action)
        _, _, b_term, b_trunc, _ = theirs.step(action)
        a_states.append(ours.state.copy())
        b_states.append(np.array(theirs.unwrapped.state, dtype=np.float64))
        if a_done or b_term or b_trunc:
            a_end = ("success" if info["is_success"] else "failure", t) if a_done else None
            b_end = ("failure" if b_term else "success", t)
            break
    return np.array(a_states), np.array(b_states), a_end, b_end


@pytest.mark.parametrize("seed", range(8))
def test_the_compiled_plant_is_gymnasiums_cartpole_step_by_step(seed):
    rng = np.random.default_rng(seed)
    start = rng.uniform(-0.05, 0.05, 4)
    a, b, a_end, b_end = _episode(np.random.default_rng(100 + seed), start)
    assert len(a) == len(b) > 5
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
    assert a_end == b_end  # the same step fails, as Gymnasium terminates it


def test_a_balancing_policy_reaches_the_cap_as_gymnasium_truncates():
    # a linear controller balances from a small start; both end at step 500: ours a success, Gymnasium's a truncation
    ours, theirs = make_env(V1).unwrapped, gym.make("CartPole-v1")
    ours.reset(seed=1)
    start = ours.state.copy()
    theirs.reset(seed=0)
    theirs.unwrapped.state = start.copy()
    for t in range(1, 501):
        s = ours.state
        action = int(s[0] * 0.5 + s[1] * 1.0 + s[2] * 20.0 + s[3] * 3.0 > 0)
        _, _, done, _, info = ours.step(action)
        _, _, term, trunc, _ = theirs.step(action)
        np.testing.assert_allclose(ours.state, theirs.unwrapped.state, rtol=0, atol=1e-12)
        if done or term or trunc:
            break
    assert t == 500 and done and info["is_success"] and trunc and not term


def test_the_task_reads_cartpole_v1():
    assert isinstance(V1, CartPoleV1Task) and V1.plant == "cartpole-v1" and V1.headline == "solved"
    assert (V1.friction_cart, V1.friction_pole, V1.trial_cap, V1.trials) == (0.0, 0.0, 500, 500)
    assert V1.theta_limit_rad == 12 * 2 * math.pi / 360  # Gymnasium's conversion, not math.radians(12)
    lo, hi = V1.start_low_high
    np.testing.assert_allclose(lo, -0.05, rtol=1e-15)
    np.testing.assert_allclose(hi, 0.05, rtol=1e-15)
    draws = np.array([V1.sample_start(np.random.default_rng(k)) for k in range(200)])
    assert np.all(np.abs(draws) <= 0.05 + 1e-15) and draws.std(axis=0).min() > 0.02  # uniform in +-0.05
    assert Task.from_dict(V1.to_dict()) == V1
    assert Task.from_dict(get_task("cart-pole").to_dict()) == get_task("cart-pole")  # the 1983 task as it was
    assert get_task("cart-pole").friction_cart == 0.0005 and get_task("cart-pole").headline == "first-success"
    assert V1.summary()["solved"] == {"mean_length_steps": REWARD_THRESHOLD, "over_episodes": SOLVE_EPISODES}
    # both cart-poles: the pole's set (POLE_SET) with the thesis's critic, version 2 at 3 units
    assert configure(V1) == configure(V1, 2, 3) == configure("cart-pole") and configure(V1).critic == "task"
    assert configure(V1).half_life == 2 and configure(V1) != configure(None, 2, 3)
    with pytest.raises(ValueError, match="Gymnasium's CartPole-v1 has no friction"):
        V1.replace(friction_cart=0.1)


def test_the_env_with_the_agent_is_the_batch_runner():
    config = configure(V1, 6, 4)
    batch = run_batch(V1, config, runs=2, trials=20, seed=2, threads=1)
    for run in range(2):
        agent_seed, env_seed = run_seeds(2, run)
        out = run_agent(Agent(config=config, task=V1, seed=agent_seed), make_env(V1), 20, seed=env_seed)
        np.testing.assert_array_equal(out.lengths, batch.lengths[run])
        np.testing.assert_array_equal(out.success, batch.success[run])
        np.testing.assert_array_equal(out.measures, batch.lengths[run])  # the measure is the length
    assert batch.lengths.max() <= 500


def test_solved_is_gymnasiums_criterion():
    lengths = np.full((3, 250), 500)
    lengths[0, :50] = 20  # a window of 100 may hold at most 5 of these: (95 * 500 + 5 * 20) / 100 = 476
    lengths[1, :] = 474  # never: a mean of 474 < 475
    lengths[2, 120] = 0  # a failure after the first 100 perfect episodes: solved at episode 100
    ep = episodes_to_solve(lengths)
    want0 = 145  # episodes 46-145: 5 of 20 steps, 95 of 500
    assert lengths[0, want0 - 100:want0].mean() >= 475 > lengths[0, want0 - 101:want0 - 1].mean()
    assert ep.tolist() == [want0, math.inf, 100]
    assert steps_to_solve(lengths)[0] == lengths[0, :want0].sum() and np.isinf(steps_to_solve(lengths)[1])
    np.testing.assert_array_equal(headline_trials(lengths >= 500, "solved", lengths), ep)
    with pytest.raises(ValueError, match="lengths"):
        headline_trials(lengths >= 500, "solved")


def test_the_cli_trains_and_lists_it(capsys):
    assert main(["tasks", "--json"]) == 0
    assert '"cartpole-v1"' in capsys.readouterr().out
    assert main(["train", "--task", "cartpole-v1", "-v", "2", "-u", "3", "--runs", "1", "--trials", "4",
                 "--no-progress"]) == 0
    assert "cartpole-v1" in capsys.readouterr().out
