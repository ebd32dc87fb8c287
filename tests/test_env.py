"""The Gymnasium environment: API conformance, determinism, explicit starts, rendering."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import somrl
from somrl.env import LEFT, RIGHT, TruckBackingEnv
from somrl.tasks import TASKS

TASK_NAMES = list(TASKS)


@pytest.mark.parametrize("task", TASK_NAMES)
def test_check_env_passes_without_warnings(task):
    env = gym.make(somrl.ENV_ID, task=task)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


def _rollout(task, seed, n_trials=3):
    env = gym.make(somrl.ENV_ID, task=task)
    rng = np.random.default_rng(seed)
    obs_log = []
    obs, _ = env.reset(seed=seed)
    for _ in range(n_trials):
        done = False
        while not done:
            obs, _r, term, trunc, _info = env.step(int(rng.integers(2)))
            obs_log.append(obs.copy())
            done = term or trunc
        obs, _ = env.reset()
    return np.array(obs_log)


@pytest.mark.parametrize("task", TASK_NAMES)
def test_seeded_rollouts_are_identical(task):
    a, b, c = _rollout(task, 1), _rollout(task, 1), _rollout(task, 2)
    np.testing.assert_array_equal(a, b)
    assert a.shape != c.shape or not np.array_equal(a, c)


def test_explicit_start_is_honoured():
    env = gym.make(somrl.ENV_ID, task="two-trailers")
    obs, info = env.reset(seed=0, options={"distance": 30.0, "goal_angle": -4.0, "hitch_angles": [2.5, -1.0]})
    np.testing.assert_allclose(np.degrees(obs), [2.5, -1.0, -4.0], atol=1e-12)
    assert math.hypot(*info["state"][:2]) == pytest.approx(30.0)
    assert info["state"].shape == (5,) and not info["is_success"]
    # a partial option draws the rest from the seeded distribution
    obs, _ = env.reset(seed=0, options={"goal_angle": 3.0})
    assert math.degrees(obs[2]) == pytest.approx(3.0)


@pytest.mark.parametrize("options, field", [
    ({"goal_angle": 46.0}, "goal_angle"), ({"hitch_angles": [float("nan")]}, "hitch_angles"),
    ({"distance": float("inf")}, "distance"),
])
def test_bad_explicit_start_raises(options, field):
    env = gym.make(somrl.ENV_ID, task="small-angles")
    with pytest.raises(ValueError, match=field):
        env.reset(seed=0, options=options)


def test_unknown_task_and_bad_arguments():
    with pytest.raises(ValueError, match="task: unknown task"):
        gym.make(somrl.ENV_ID, task="three-trailers")
    with pytest.raises(ValueError, match="render_mode"):
        TruckBackingEnv(render_mode="ascii")
    env = TruckBackingEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(2)


def test_rewards_and_termination_by_outcome():
    env = gym.make(somrl.ENV_ID, task="small-angles")
    # hard left from a straight start jack-knifes: failure, reward -1, terminated
    env.reset(seed=0, options={"goal_angle": 0.0, "hitch_angles": 0.0})
    total, steps = 0.0, 0
    while True:
        obs, r, term, trunc, info = env.step(LEFT)
        steps += 1
        total += r
        assert not trunc
        if term:
            break
        assert r == 0.0
    assert r == -1.0 and not info["is_success"] and info["t"] == steps
    assert np.all(np.abs(obs) <= math.pi / 2)  # clipped to the box
    assert abs(info["inputs"][0]) > math.pi / 2  # the unclipped hitch angle is past 90 deg
    with pytest.raises(RuntimeError):
        env.step(LEFT)


def _keep_straight(obs):
    """Turn the cab back in line with the trailer: right (u < 0) raises the hitch angle."""
    return RIGHT if obs[0] < 0 else LEFT


def test_a_simple_controller_reaches_the_goal():
    """Aim the trailer at the goal: the goal angle drives a target hitch angle (a classic
    hand-made controller for this rig). The trial must end in success with reward +1."""
    env = gym.make(somrl.ENV_ID, task="small-angles")
    successes = 0
    for seed in range(10):
        obs, _ = env.reset(seed=seed)
        while True:
            hitch, goal = obs
            target = np.clip(-2.0 * goal, -0.6, 0.6)  # hitch that turns the trailer toward the goal
            # h' ~ h - r sin(u)/l_c + A sin(h)/l_1: left (u > 0) lowers the hitch angle
            obs, r, term, _, info = env.step(LEFT if hitch > target else RIGHT)
            if term:
                break
        successes += info["is_success"]
        assert (r == 1.0) == info["is_success"]
    assert successes >= 8


def test_large_angles_step_limit_terminates_as_failure():
    """Backing away from the goal (goal straight ahead of the cab) while holding the hitch near
    zero neither jack-knifes nor reaches the goal: the 1000th step fails the trial."""
    env = gym.make(somrl.ENV_ID, task="large-angles")
    obs, _ = env.reset(seed=0, options={"goal_angle": 180.0, "hitch_angles": 0.0})
    steps = 0
    while True:
        obs, r, term, trunc, info = env.step(_keep_straight(obs))
        steps += 1
        if term or trunc:
            break
    assert steps == 1000 and term and not trunc and r == -1.0 and not info["is_success"]


def test_rgb_array_frames():
    env = gym.make(somrl.ENV_ID, task="two-trailers", render_mode="rgb_array", render_size=(320, 240))
    env.reset(seed=0)
    f0 = env.render()
    for _ in range(40):
        if env.step(LEFT)[2]:  # a trial may end first (two trailers fold past 45 deg)
            break
    f1 = env.render()
    assert f0.shape == (240, 320, 3) and f0.dtype == np.uint8
    assert f0.std() > 5 and not np.array_equal(f0, f1)  # something is drawn, and it moves
    env.close()


def test_human_mode_shows_the_rgb_frames_without_extra_dependencies():
    env = gym.make(somrl.ENV_ID, task="small-angles", render_mode="human", render_size=(200, 200))
    twin = gym.make(somrl.ENV_ID, task="small-angles", render_mode="rgb_array", render_size=(200, 200))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env.reset(seed=0)
        env.step(LEFT)
    twin.reset(seed=0)
    twin.render()  # the view is set on the first frame, as the human env's
    twin.step(LEFT)
    shown = env.unwrapped._renderer._image.get_array()
    np.testing.assert_array_equal(shown, twin.render())
    env.close()
    twin.close()


@pytest.mark.parametrize("task", ["small-angles", "two-trailers"])
def test_the_frame_shows_each_body_and_the_goal_where_the_geometry_puts_them(task):
    """Pixels read at points the state gives: each body's centre in its colour (a blend with white, as
    it is drawn at 0.75 alpha), the goal's centre red, and a corner far from both left white."""
    from matplotlib.colors import to_rgb

    from somrl.env.scene import BODY_COLORS, body_outlines

    env = gym.make(somrl.ENV_ID, task=task, render_mode="rgb_array", render_size=(400, 300))
    env.reset(seed=3)
    frame = env.render()
    inner = env.unwrapped
    renderer, state = inner._renderer, inner.state
    h = frame.shape[0]

    def pixel(x, y):
        px, py = renderer.ax.transData.transform((x, y))
        return frame[round(h - py), round(px)].astype(float) / 255

    for i, corners in enumerate(body_outlines(inner.task.rig, state)):
        want = 0.75 * np.array(to_rgb(BODY_COLORS[i])) + 0.25  # alpha 0.75 over white
        got = pixel(*corners.mean(axis=0))
        assert np.abs(got - want).max() < 0.08, (i, got, want)
    q = 0.4 * inner.task.target_radius  # inside the goal disc, off its cross (the disc at alpha 0.35)
    assert np.abs(pixel(q, q) - (0.35 * np.array(to_rgb("#c0392b")) + 0.65)).max() < 0.08
    x0, x1 = renderer.ax.get_xlim()
    y0, y1 = renderer.ax.get_ylim()
    assert pixel(x0 + 0.02 * (x1 - x0), y1 - 0.02 * (y1 - y0)).min() > 0.95  # the view's far corner: white
    env.close()
