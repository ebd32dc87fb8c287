"""The robot's noise models (§6.3.2) and its cab-front start (§5.2), against a plain reference.

The reference below is written from the documented models (:mod:`somrl.tasks.noise`): the order of
the draws, the forms of the curves, what is kept when a reading fails. It replays an episode of
the environment with a copy of its noise stream and the Appendix A step (tested on its own in
test_kinematics), and must give the same readings and states at every step.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import somrl  # noqa: F401  (registers the env)
from somrl.learner import LearnerConfig
from somrl.rig.kinematics import step_inplace_sc
from somrl.runner import run_batch
from somrl.tasks import NO_NOISE, NOISE_SOURCES, REFERENCE, ROBOT_NOISE, TASKS, Task, get_task, robot
from somrl.tasks.episode import sensing_generator
from somrl.tasks.kernels import observe, start_state

ROBOT = get_task("robot")


def _reference_episode(task: Task, rng_sense: np.random.Generator, values: np.ndarray, actions):
    """Readings, true inputs and states of an episode, by the documented noise models."""
    nz, rig = task.noise, task.rig
    n = rig.n_trailers
    values = np.array(values, dtype=float)
    if nz.positioning:  # one uniform per angle, goal first
        for j in range(1, len(values)):
            values[j] += math.radians(nz.positioning) * (2 * rng_sense.random() - 1)
    state = np.zeros(rig.state_size)
    start_state(values[0], values[1], values[2:], state)
    if task.start_from == "cab-front":  # the front axle on the circle of the start distance
        front = rig.joints(state)[-1] - state[:2]
        state[0] = -front[0] + math.sqrt(values[0] ** 2 - front[1] ** 2)
    last_hitch = [None] * n
    u_mech = None

    def read():
        true = np.zeros(n + 1)
        observe(state, true)
        out = true.copy()
        for k in range(n + 1):
            drop = False
            if k < n and nz.hitch_dropout:
                drop = bool(rng_sense.random() < nz.hitch_dropout) and last_hitch[k] is not None
            v = true[k]
            if nz.jitter:
                v += math.radians(nz.jitter) * rng_sense.standard_normal()
            if nz.nonlinearity:
                v += math.radians(nz.nonlinearity) * math.sin(2 * v)
            if nz.quantisation:
                q = math.radians(nz.quantisation)
                v = q * round(v / q)
            lim = task.observation_bounds[k, 1]  # a noisy reading stays in its sensor's range
            if not nz.sensing:
                pass
            elif k == n and task.goal_limit is None:
                v = v - 2 * math.pi if v > math.pi else (v + 2 * math.pi if v <= -math.pi else v)
            else:
                v = min(lim, max(-lim, v))
            if k < n:
                v = last_hitch[k] if drop else v
                last_hitch[k] = v
            out[k] = v
        return out, true

    rows = [(read(), state.copy())]
    for a in actions:
        u = rig.steer * (-1.0 if a == 1 else 1.0)
        if nz.steering_delay and u_mech is not None:
            rate = 2 * rig.steer / nz.steering_delay
            u = u_mech + max(-rate, min(rate, u - u_mech))
        u_mech = u
        if nz.steering_slop:
            u += math.radians(nz.steering_slop) * (2 * rng_sense.random() - 1)
        r = rig.r / math.cos(u) if rig.drive == "rear" else rig.r  # the driven wheels move r
        if nz.wheel_slip:
            r *= 1 - nz.wheel_slip * rng_sense.random()
        step_inplace_sc(state, rig.lengths_array, r, math.sin(u), math.cos(u), rig.sequential)
        rows.append((read(), state.copy()))
    return rows


CASES = [("robot", REFERENCE)] + [("robot", NO_NOISE.replace(**{s: getattr(REFERENCE, s)}))
                                    for s in NOISE_SOURCES] \
    + [("two-trailers", REFERENCE.replace(hitch_dropout=0.3)), ("large-angles", REFERENCE)]


@pytest.mark.parametrize("name,noise", CASES, ids=[f"{n}-{','.join(z.active)}" for n, z in CASES])
def test_the_env_reads_and_moves_as_the_documented_models(name, noise):
    task = get_task(name).replace(noise=noise)
    env = gym.make("somrl/TruckBacking-v0", task=task)
    n = task.rig.n_trailers
    steps = 0
    for seed in range(3):
        start = np.random.default_rng(100 + seed)
        goal = float(start.uniform(*task.goal_angle_range))
        hitches = [float(start.uniform(*r)) for r in task.hitch_angle_ranges]
        distance = float(np.mean(task.distance_range))
        _, info = env.reset(seed=seed, options={"distance": distance, "goal_angle": goal, "hitch_angles": hitches})
        rows_env = [(info["inputs"], info["true_inputs"], info["state"])]
        actions = start.integers(0, 2, 80)
        for a in actions:
            _, _, term, _, info = env.step(int(a))
            rows_env.append((info["inputs"], info["true_inputs"], info["state"]))
            if term:
                break
        values = [distance, math.radians(goal)] + [math.radians(h) for h in hitches]
        ref = _reference_episode(task, sensing_generator(np.random.default_rng(seed)), values,
                                 actions[: len(rows_env) - 1])
        assert len(ref) == len(rows_env) and len(values) == n + 2
        for (inp, true, st), ((rinp, rtrue), rst) in zip(rows_env, ref):
            np.testing.assert_allclose(st, rst, rtol=0, atol=1e-9)
            np.testing.assert_allclose(true, rtrue, rtol=0, atol=1e-9)
            np.testing.assert_allclose(inp, rinp, rtol=0, atol=1e-9)
            steps += 1
    assert steps > 60


def test_positioning_noise_moves_the_start_within_its_tolerance_and_only_there():
    exact = ROBOT.replace(noise=NO_NOISE)
    off = ROBOT.replace(noise=NO_NOISE.replace(positioning=3.0))
    diffs = []
    for seed in range(40):
        _, a = gym.make("somrl/TruckBacking-v0", task=exact).reset(seed=seed)
        _, b = gym.make("somrl/TruckBacking-v0", task=off).reset(seed=seed)
        diffs.append(np.degrees(b["true_inputs"] - a["true_inputs"]))
        np.testing.assert_array_equal(a["inputs"], a["true_inputs"])
    diffs = np.array(diffs)
    assert np.all(np.abs(diffs) <= 3.0) and np.all(diffs.std(axis=0) > 1.0)  # U(-3, 3): sd 1.73


def test_the_cab_front_starts_on_the_8_ft_circle():
    env = gym.make("somrl/TruckBacking-v0", task=ROBOT.replace(noise=NO_NOISE))
    for seed in range(30):
        _, info = env.reset(seed=seed)
        front = ROBOT.rig.joints(info["state"])[-1]
        assert math.hypot(*front) == pytest.approx(96.0, abs=1e-9)
    _, info = env.reset(options={"goal_angle": 0.0, "hitch_angles": 0.0})
    np.testing.assert_allclose(info["state"], [96.0 - 18.0, 0, 0, 0], atol=1e-12)
    # a cab-front start needs room for the whole rig
    with pytest.raises(ValueError, match=r"distance_range: must lie within \[19.7887"):
        ROBOT.replace(distance_range=(18.0, 18.0))


@pytest.mark.parametrize("noise", [NO_NOISE, NO_NOISE.replace(steering_slop=20.0, steering_delay=6.0)])
def test_the_rear_wheels_move_a_quarter_inch_per_step_whatever_the_steering(noise):
    # §5.2: "the distance moved by the rear (drive) wheels ... is 0.25 inches"; they sit at the hitch,
    # and slop or a swinging mechanism changes the steering angle, not the drive's travel
    env = gym.make("somrl/TruckBacking-v0", task=ROBOT.replace(noise=noise))
    _, info = env.reset(seed=1)
    for a in (0, 1, 1, 0, 0, 0, 1):
        hitch0 = ROBOT.rig.joints(info["state"])[1]
        _, _, _, _, info = env.step(a)
        assert np.linalg.norm(ROBOT.rig.joints(info["state"])[1] - hitch0) == pytest.approx(0.25, rel=2e-3)  # A.1 is a discrete step
    assert ROBOT.rig.front_travel == pytest.approx(0.25 / math.cos(math.radians(30)))


def test_steering_delay_swings_at_the_documented_rate():
    env = gym.make("somrl/TruckBacking-v0", task=ROBOT.replace(noise=NO_NOISE.replace(steering_delay=4)))
    env.reset(seed=0)
    seen = [math.degrees(env.step(a)[4]["steering"]) for a in (1, 1, 0, 0, 0, 0, 0, 1)]
    np.testing.assert_allclose(seen, [-30, -30, -15, 0, 15, 30, 30, 15], atol=1e-9)
    env.reset()  # a new trial starts at its first command
    assert math.degrees(env.step(0)[4]["steering"]) == pytest.approx(30)


def test_quantised_readings_are_multiples_of_the_step_and_a_dead_hitch_keeps_its_first_reading():
    q = 270 / 256
    task = ROBOT.replace(noise=NO_NOISE.replace(quantisation=q, hitch_dropout=1.0))
    env = gym.make("somrl/TruckBacking-v0", task=task)
    _, info = env.reset(seed=3)
    first = info["inputs"][0]
    goals = set()
    for _ in range(80):
        _, _, term, _, info = env.step(1)
        k = np.degrees(info["inputs"]) / q
        np.testing.assert_allclose(k, np.round(k), atol=1e-9)
        assert info["inputs"][0] == first
        goals.add(info["inputs"][1])
        if term:
            break
    assert len(goals) > 3 and abs(info["true_inputs"][0] - first) > math.radians(5)


def test_nonlinearity_is_exact_at_0_and_90_and_furthest_off_at_45():
    task = small = TASKS["small-angles"].replace(noise=NO_NOISE.replace(nonlinearity=2.0))
    env = gym.make("somrl/TruckBacking-v0", task=task)
    for goal, hitch, off in ((0.0, 0.0, 0.0), (45.0, 15.0, 2.0), (-45.0, -15.0, -2.0)):
        _, info = env.reset(seed=0, options={"goal_angle": goal, "hitch_angles": hitch})
        err = np.degrees(info["inputs"] - info["true_inputs"])
        assert err[1] == pytest.approx(off, abs=1e-9)
        assert err[0] == pytest.approx(2.0 * math.sin(math.radians(2 * hitch)), abs=1e-9)
    assert small.noise.sensing and not small.noise.motor


def test_without_noise_nothing_is_drawn_and_each_source_changes_the_learning():
    env = gym.make("somrl/TruckBacking-v0", task=ROBOT.replace(noise=NO_NOISE)).unwrapped
    env.reset(seed=0)
    before = env._rng_sense.bit_generator.state
    for k in range(50):
        if env.step(k % 2)[2]:
            env.reset()
    assert env._rng_sense.bit_generator.state == before
    cfg = LearnerConfig(version=6, units=8)
    base = run_batch(ROBOT.replace(noise=NO_NOISE), cfg, runs=2, trials=20, seed=0, threads=1)
    for s in NOISE_SOURCES:
        r = run_batch(ROBOT.replace(noise=NO_NOISE.replace(**{s: getattr(REFERENCE, s)})), cfg, runs=2,
                      trials=20, seed=0, threads=1)
        assert not np.array_equal(r.lengths, base.lengths), s


def test_the_runner_and_the_env_run_the_same_noisy_robot():
    from tests.test_episode import _env_run

    cfg = LearnerConfig(version=6, units=8, arithmetic="integer")
    _, outs = _env_run(ROBOT, cfg, seed=2, run=1, trials=15)
    r = run_batch(ROBOT, cfg, runs=2, trials=15, seed=2, threads=2)
    assert [(bool(s), int(n)) for s, n in zip(r.success[1], r.lengths[1])] == outs


@pytest.mark.parametrize("field,value,message", [
    ("wheel_slip", 1.0, r"noise.wheel_slip: must be a number in \[0, 0.9\]"),
    ("hitch_dropout", -0.1, r"noise.hitch_dropout: must be a number in \[0, 1\]"),
    ("steering_delay", float("inf"), r"noise.steering_delay: must be a number in \[0, 1000\] steps"),
    ("quantisation", "8 bits", r"noise.quantisation: must be a number"),
])
def test_bad_noise_is_refused_naming_the_source(field, value, message):
    with pytest.raises(ValueError, match=message):
        ROBOT.replace(noise={field: value})
    with pytest.raises(ValueError, match="noise: unknown source"):
        ROBOT.replace(noise={"battery": 0.5})
    with pytest.raises(ValueError, match=r"noise: unknown field\(s\) \['bumps'\]"):
        Task.from_dict(ROBOT.to_dict() | {"noise": {"bumps": 1.0}})


def test_the_robot_task_round_trips_and_old_task_dicts_keep_their_form():
    for task in (ROBOT, robot(NO_NOISE), ROBOT.replace(noise={"jitter": 0.0})):
        assert Task.from_dict(task.to_dict()) == task
    # the jitter has two names in a dict: sensor_noise (stored keys) or noise.jitter; they must agree
    d = TASKS["small-angles"].to_dict()
    assert Task.from_dict({**d, "sensor_noise": 2.0}).noise.jitter == 2.0
    del d["sensor_noise"]
    assert Task.from_dict({**d, "noise": {"jitter": 2.0}}).noise.jitter == 2.0
    with pytest.raises(ValueError, match="sensor_noise: 1.0 and noise.jitter 2.0 disagree"):
        Task.from_dict({**d, "sensor_noise": 1.0, "noise": {"jitter": 2.0}})
    assert ROBOT.to_dict()["rig"]["drive"] == "rear" and "drive" not in TASKS["small-angles"].to_dict()["rig"]
    d = TASKS["small-angles"].to_dict()
    assert d["sensor_noise"] == 0.0 and "noise" not in d and "start_from" not in d
    assert "noise" not in TASKS["small-angles"].summary()
    assert ROBOT.summary()["noise"] == ROBOT_NOISE.active and ROBOT.trials == 150
