"""The cart-pole of Barto, Sutton & Anderson (1983), a second plant on the episode contract: its
dynamics against a plain reference written from the paper, its failure bounds, the env and the batch
runner as one episode, every compiled peer on it, the trial and run caps, and bad input."""

from __future__ import annotations

import json
import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import somrl
from reference import bsa_cart_pole_step
from somrl.cli import main
from somrl.learner import Agent, LearnerConfig, run_agent
from somrl.learner.presets import configure
from somrl.peers import method_config
from somrl.runner import run_batch, run_many, run_seeds
from somrl.tasks import TASKS, CartPoleTask, Task, get_task
from somrl.tasks.cart_pole import POLE_SET
from somrl.tasks.cart_pole_episode import CartPoleParams, cart_pole_outcome, cart_pole_step
from somrl.tasks.episode import CUT, FAILURE, RUNNING, SUCCESS, new_episode_arrays, start_trial, step_trial
from somrl.tasks.truck_episode import TruckParams

CART = get_task("cart-pole")
LIMIT = math.radians(12.0)
PEERS = ("boxes", "ase-ace", "sarsa")


def _compiled_step(state, action):
    s = np.array(state, dtype=np.float64)
    p = CART.kernel_params().params
    cart_pole_step(s, p.force if action == 1 else -p.force, p.mass_cart, p.mass_pole, p.half_length,
                   p.friction_cart, p.friction_pole, p.gravity, p.tau)
    return s


# ---- the plant

def test_the_task_is_the_papers():
    assert isinstance(CART, CartPoleTask) and CART.name == "cart-pole" and CART.n_inputs == 4
    assert (CART.mass_cart, CART.mass_pole, CART.half_length, CART.force, CART.tau) == (1.0, 0.1, 0.5, 10.0, 0.02)
    assert (CART.friction_cart, CART.friction_pole, CART.gravity) == (0.0005, 0.000002, 9.8)
    assert (CART.x_limit, CART.theta_limit, CART.trial_cap, CART.run_cap, CART.trials, CART.case) == \
        (2.4, 12.0, 100_000, None, 100, 0)
    assert CART.input_names == ("x", "x_dot", "theta", "theta_dot") and not CART.noise.active
    np.testing.assert_allclose(CART.input_bounds, [[-2.4, 2.4], [-1.5, 1.5], [-LIMIT, LIMIT],
                                                   [-math.radians(150), math.radians(150)]])
    assert isinstance(CART.kernel_params().params, CartPoleParams)
    assert isinstance(TASKS["small-angles"].kernel_params().params, TruckParams)
    assert "cart-pole" not in TASKS  # TASKS is the thesis's tasks; get_task finds the others too


def _states():
    rng = np.random.default_rng(7)
    out = [(0.0, 0.0, 0.0, 0.0), (0.0, 0.3, 0.0, 0.0), (0.0, -0.3, 0.0, 0.0)]
    for _ in range(400):
        x = rng.uniform(-2.4, 2.4)
        x_dot = rng.choice([-1.0, 1.0]) * rng.uniform(0.0, 2.0)
        theta = rng.uniform(-LIMIT, LIMIT)
        out.append((x, x_dot, theta, rng.uniform(-3.0, 3.0)))
    for theta in (LIMIT, -LIMIT, np.nextafter(LIMIT, 0.0), 0.99 * LIMIT, -0.99 * LIMIT):  # near the bounds
        for x_dot in (0.0, 0.5, -0.5):
            out.append((2.3, x_dot, theta, 1.2))
    return out


@pytest.mark.parametrize("action", [0, 1])
def test_the_compiled_step_is_the_papers_equations(action):
    for state in _states():
        expected = bsa_cart_pole_step(*state, action)
        np.testing.assert_allclose(_compiled_step(state, action), expected, rtol=1e-13, atol=1e-15,
                                   err_msg=f"state {state}, action {action}")


def test_the_step_reads_as_physics():
    # g = +9.8: a pole leaning right with nothing pushing falls further right
    s = _compiled_step((0.0, 0.0, 0.1, 0.0), 1)
    free = bsa_cart_pole_step(0.0, 0.0, 0.1, 0.0, 1, f_mag=0.0)
    assert free[3] > 0.0
    # pushing right accelerates the cart right and the pole left, relative to pushing left
    left, right = _compiled_step((0.0, 0.0, 0.0, 0.0), 0), _compiled_step((0.0, 0.0, 0.0, 0.0), 1)
    assert right[1] > 0.0 > left[1] and right[3] < 0.0 < left[3]
    # Euler from the old state: positions move by the old velocities
    assert s[0] == 0.0 and s[2] == pytest.approx(0.1)
    # the mirror image of a state under the mirror action is mirrored (friction's sgn included)
    for state in _states()[:50]:
        mirrored = _compiled_step(tuple(-v for v in state), 0)
        np.testing.assert_allclose(mirrored, -_compiled_step(state, 1), rtol=1e-12, atol=1e-15)
    # friction: sgn(x_dot) matters, and sgn(0) = 0
    moving = bsa_cart_pole_step(0.0, 1e-9, 0.0, 0.0, 1)
    still = bsa_cart_pole_step(0.0, 0.0, 0.0, 0.0, 1)
    assert moving[1] < still[1] and _compiled_step((0.0, 0.0, 0.0, 0.0), 1)[1] == still[1]


def test_failure_is_exceeding_the_bounds():
    def status(x, theta, t=1, cap=100_000):
        return cart_pole_outcome(np.array([x, 0.0, theta, 0.0]), 2.4, LIMIT, t, cap)

    for sign in (1.0, -1.0):
        assert status(sign * 2.4, 0.0) == RUNNING and status(0.0, sign * LIMIT) == RUNNING
        assert status(sign * np.nextafter(2.4, 3.0), 0.0) == FAILURE
        assert status(0.0, sign * np.nextafter(LIMIT, 1.0)) == FAILURE
    assert status(0.0, 0.0, t=99_999) == RUNNING and status(0.0, 0.0, t=100_000) == SUCCESS
    assert status(2.5, 0.0, t=100_000) == FAILURE  # failure is tested first, at the cap too
    # through the episode: from 12 deg exactly, still rising, the next step fails
    plant = CART.kernel_params()
    state, true_inputs, inputs, values, mem = new_episode_arrays(plant.params, plant.lengths, 4)
    values[:] = (0.0, 0.0, LIMIT, 0.5)
    start_trial(plant.params, plant.lengths, values, state, true_inputs, inputs, mem, np.random.default_rng(0))
    np.testing.assert_array_equal(inputs, values)
    assert step_trial(plant.params, plant.lengths, state, true_inputs, inputs, mem, 1, 1,
                   np.random.default_rng(0)) == FAILURE
    np.testing.assert_allclose(inputs, bsa_cart_pole_step(0.0, 0.0, LIMIT, 0.5, 1), rtol=1e-13)


# ---- one episode for the env and the runner

def _env_run(task, config, seed, run, trials):
    agent_seed, env_seed = run_seeds(seed, run)
    env = gym.make(somrl.CART_POLE_ENV_ID, task=task)
    agent = Agent(config=config, task=task, seed=agent_seed)
    out = run_agent(agent, env, trials, seed=env_seed)
    return out, agent


@pytest.mark.parametrize("task,version,trials", [
    ("cart-pole", 2, 5),
    (CART.replace(x_range=(-0.5, 0.5), theta_range=(-3.0, 3.0), theta_dot_range=(-20.0, 20.0)), 6, 12),
])
def test_the_env_and_the_runner_run_one_episode(task, version, trials):
    batch = run_batch(task, version=version, units=6, runs=2, trials=trials, seed=0, threads=1, keep_first=True)
    assert batch.config == configure(task, version, 6) == LearnerConfig(version=version, units=6, **POLE_SET)
    for run in range(2):
        out, agent = _env_run(task, batch.config, 0, run, trials)
        np.testing.assert_array_equal(out.success, batch.success[run])
        np.testing.assert_array_equal(out.lengths, batch.lengths[run])
        if run == 0:  # the same learner too: its weights, bit for bit
            for a, b in zip(agent.system, batch.first_system):
                np.testing.assert_array_equal(a, b)
    assert batch.lengths.min() >= 1


def test_the_cli_trains_on_the_cart_pole(capsys):
    assert main(["train", "--task", "cart-pole", "-v", "4", "-u", "3", "--runs", "2", "--trials", "6", "--seed", "5",
                 "--threads", "1", "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    batch = run_batch("cart-pole", version=4, units=3, runs=2, trials=6, seed=5, threads=1)
    assert cli["task"] == "cart-pole" and cli["lengths_by_run"] == batch.lengths.tolist()


def test_the_env_passes_gymnasiums_checks_and_renders_small():
    env = gym.make(somrl.CART_POLE_ENV_ID, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    obs, info = env.reset(seed=0)
    assert obs.tolist() == [0.0, 0.0, 0.0, 0.0] and info["force"] is None
    obs, reward, term, trunc, info = env.step(1)
    assert info["force"] == 10.0 and reward == 0.0 and not term and not trunc
    np.testing.assert_allclose(obs, bsa_cart_pole_step(0, 0, 0, 0, 1), rtol=1e-13)
    frame = env.render()
    assert frame.shape == (120, 240, 3) and frame.dtype == np.uint8 and (frame != 255).any()
    obs, _ = env.reset(options={"theta": 5.0, "x_dot": -0.2})
    assert obs[2] == pytest.approx(math.radians(5.0)) and obs[1] == -0.2
    for bad, message in (({"theta": 13.0}, r"theta: must be a finite number within ±12 \(degrees\), got 13.0"),
                         ({"x": 2.5}, r"x: must be a finite number within ±2.4 \(m\)"),
                         ({"x": -2.5}, r"x: must be a finite number within ±2.4"),
                         ({"x_dot": math.inf}, r"x_dot: must be a finite number \(m/s\), got inf"),
                         ({"theta": True}, r"theta: must be a finite number"),
                         ({"x": "0.1"}, r"x: must be a finite number within ±2.4 \(m\), got '0.1'"),
                         ({"hitch_angles": 1.0}, r"options: unknown key\(s\) \['hitch_angles'\]")):
        with pytest.raises(ValueError, match=message):
            env.reset(options=bad)
    assert env.reset(options={"x": 2.4, "theta": np.float32(-12.0)})[0][0] == 2.4  # the limits themselves start
    with pytest.raises(ValueError, match="task: 'small-angles' runs in somrl/TruckBacking-v0, not in somrl/CartPole1983-v0"):
        gym.make(somrl.CART_POLE_ENV_ID, task="small-angles")
    with pytest.raises(ValueError, match="task: 'cart-pole' runs in somrl/CartPole1983-v0, not in somrl/TruckBacking-v0"):
        gym.make(somrl.ENV_ID, task="cart-pole")


# ---- the peers and the policy scorer

@pytest.mark.parametrize("method", PEERS)
def test_each_compiled_peer_runs_on_the_cart_pole(method):
    cfg = method_config(method)
    a, = run_many([(CART, cfg, 2, 6, 1)], threads=2)
    assert a.lengths.shape == (2, 6) and a.lengths.min() >= 1 and not a.success.any()
    assert not np.array_equal(a.lengths[0], a.lengths[1])  # two runs, two seeds
    # the store's key gives the task back, and a worker's run (from the dicts, on its own) is run 1
    from somrl.runner.engines import compute_runs

    s, n, _ = compute_runs(CART.to_dict(), cfg.to_dict(), 6, 1, 1, 1, method)
    np.testing.assert_array_equal(n[0], a.lengths[1])
    np.testing.assert_array_equal(s[0], a.success[1])


def test_the_policy_scorer_runs_on_the_cart_pole():
    from somrl.runner.policy import PolicySystem

    task = CART.replace(trial_cap=300)
    ps = PolicySystem(task, LearnerConfig(version=1, units=2))
    assert ps.n_units == 16
    starts = np.array([[0.0, 0.0, 0.0, 0.0], [0.1, 0.0, math.radians(2.0), 0.0], [0.0, 0.1, 0.0, -0.2]])
    rng = np.random.default_rng(0)
    policies = rng.integers(0, 2, size=(6, 16)).astype(np.uint8)
    policies[0] = [(u >> 0) & 1 for u in range(16)]  # push right iff theta_dot > 0 (the last input)
    scores = ps.score(policies, starts)
    env = gym.make(somrl.CART_POLE_ENV_ID, task=task)
    for policy, score in zip(policies, scores):
        wins = 0
        for start in starts:
            env.reset(seed=0, options={"x": start[0], "x_dot": start[1], "theta": math.degrees(start[2]),
                                       "theta_dot": math.degrees(start[3])})
            obs = start
            while True:  # version 1 at 2 units: each input's region is whether it is above 0
                region = sum(int(v > 0) << (3 - k) for k, v in enumerate(obs))
                obs, _, term, _, info = env.step(int(policy[region]))
                if term:
                    break
            wins += info["is_success"]
        assert wins == score


# ---- the caps

def test_the_trial_cap_ends_a_trial_as_balanced():
    task = CART.replace(trial_cap=7)
    for method in ("hougen", *PEERS):
        cfg = LearnerConfig(version=6, units=3) if method == "hougen" else method_config(method)
        (r,) = run_many([(task, cfg, 2, 4, 0)], threads=1)
        assert r.success.all() and (r.lengths == 7).all(), method  # 7 steps from rest cannot fail
    r = run_batch(CART.replace(trial_cap=1), version=2, units=6, runs=1, trials=3, threads=1)
    assert r.success.all() and (r.lengths == 1).all()
    env = gym.make(somrl.CART_POLE_ENV_ID, task=task)
    env.reset(seed=0)
    for k in range(7):
        _, reward, term, _, info = env.step(k % 2)
    assert term and info["is_success"] and reward == 1.0 and info["t"] == 7


def _capped(success, lengths, cap):
    """What a run cap of ``cap`` steps makes of an uncapped run (the rule, written out)."""
    s, n, used = success.copy(), lengths.copy(), 0
    for k in range(n.shape[0]):
        if used >= cap:
            s[k], n[k] = False, 0
            continue
        if used + n[k] > cap:  # still running when the run's steps reached the cap: cut there
            s[k], n[k] = False, cap - used
        used += n[k]
    return s, n


def test_the_run_cap_stops_the_run():
    # trials of 6 balanced steps (no policy fails from rest that soon): the cap cuts the third trial and
    # leaves the rest unrun; a cap the second trial reaches by balancing leaves it a success
    task = CART.replace(trial_cap=6)
    for cap, lengths, success in ((15, [6, 6, 3, 0, 0], [1, 1, 0, 0, 0]), (12, [6, 6, 0, 0, 0], [1, 1, 0, 0, 0]),
                                  (1, [1, 0, 0, 0, 0], [0, 0, 0, 0, 0])):
        for method in ("hougen", *PEERS):
            cfg = LearnerConfig(version=2, units=6) if method == "hougen" else method_config(method)
            (r,) = run_many([(task.replace(run_cap=cap), cfg, 2, 5, 0)], threads=1)
            assert r.lengths.tolist() == [lengths] * 2 and r.success.astype(int).tolist() == [success] * 2, \
                (method, cap)


@pytest.mark.parametrize("method", ["hougen", *PEERS])
def test_a_run_cap_changes_nothing_before_it(method):
    cfg = LearnerConfig(version=6, units=4) if method == "hougen" else method_config(method)
    (free,) = run_many([(CART, cfg, 2, 30, 3)], threads=1)
    for run in range(2):
        cap = int(free.lengths[run].sum() * 0.6)
        (capped,) = run_many([(CART.replace(run_cap=cap), cfg, 2, 30, 3)], threads=1)
        s, n = _capped(free.success[run], free.lengths[run], cap)
        np.testing.assert_array_equal(capped.lengths[run], n)
        np.testing.assert_array_equal(capped.success[run], s)
        assert capped.lengths[run].sum() == cap and (capped.lengths[run] == 0).any()


def test_the_cut_status_is_distinct():
    assert CUT not in (RUNNING, SUCCESS, FAILURE)
    plant = CART.replace(run_cap=3).kernel_params()
    state, true_inputs, inputs, values, mem = new_episode_arrays(plant.params, plant.lengths, 4)
    start_trial(plant.params, plant.lengths, values, state, true_inputs, inputs, mem, np.random.default_rng(0))
    rng = np.random.default_rng(0)
    out = [step_trial(plant.params, plant.lengths, state, true_inputs, inputs, mem, 1, t, rng) for t in (1, 2, 3)]
    assert out == [RUNNING, RUNNING, CUT]


# ---- plain data and bad input

def test_the_task_round_trips_as_plain_data():
    for task in (CART, CART.replace(run_cap=500_000, theta_range=(-1.0, 1.0))):
        d = json.loads(json.dumps(task.to_dict()))
        assert d["plant"] == "cart-pole"
        back = Task.from_dict(d)
        assert isinstance(back, CartPoleTask) and back == task and CartPoleTask.from_dict(d) == task
        assert get_task(back) is back
    assert "plant" not in TASKS["small-angles"].to_dict()  # a truck's stored key is unchanged
    assert Task.from_dict(TASKS["small-angles"].to_dict() | {"plant": "truck"}) == TASKS["small-angles"]
    s = CART.summary()
    assert s["name"] == "cart-pole" and s["failure"] == {"x_limit_m": 2.4, "theta_limit_deg": 12.0}
    assert configure("cart-pole", 6, 6) == LearnerConfig(version=6, units=6, **POLE_SET)


@pytest.mark.parametrize("changes,field", [
    ({"trial_cap": 0}, "trial_cap"), ({"trial_cap": -5}, "trial_cap"), ({"trial_cap": 2.5}, "trial_cap"),
    ({"trial_cap": True}, "trial_cap"), ({"trial_cap": None}, "trial_cap"),
    ({"run_cap": 0}, "run_cap"), ({"run_cap": -1}, "run_cap"), ({"run_cap": "10"}, "run_cap"),
    ({"theta_limit": 0}, "theta_limit"), ({"x_limit": -2.4}, "x_limit"), ({"tau": math.nan}, "tau"),
    ({"velocity_bound": 0}, "velocity_bound"), ({"friction_cart": -1e-3}, "friction_cart"),
    ({"x_range": (3.0, 3.0)}, "x_range"), ({"theta_range": (2.0, 1.0)}, "theta_range"),
    ({"colour": 1}, "task"),
])
def test_bad_input_names_the_field(changes, field):
    with pytest.raises(ValueError, match=rf"^{field}: "):
        CART.replace(**changes)
    if field != "task":
        with pytest.raises(ValueError, match=rf"^{field}: "):
            Task.from_dict(CART.to_dict() | changes)
    with pytest.raises(ValueError, match=r"^plant: "):
        Task.from_dict(CART.to_dict() | {"plant": "bicycle"})
