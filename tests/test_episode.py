"""The episode contract: one compiled step serves the env, the runner and the figures; the
sensing stage has its own stream and, without noise, changes nothing."""

import hashlib

import gymnasium as gym
import numpy as np
import pytest

import somrl  # noqa: F401  (registers the env)
from somrl.learner import Agent, LearnerConfig
from somrl.runner import run_batch, run_seeds
from somrl.tasks import TASKS, Noise

# success bits and trial lengths of 3 runs x 40 trials, seed 11, 5 units, as computed before the
# episode contract existed (the runner then stepped the plant itself): neither the contract nor the
# speed work since (borrowed views in the step loop, the direct maps' search) may change a single bit.
BEFORE = {
    ("small-angles", 1): "cd21efecd54b888c", ("small-angles", 4): "185539b10fed6557",
    ("small-angles", 6): "3ea2bc7ba9fbd04a", ("large-angles", 1): "f138fe1b96d959fc",
    ("large-angles", 4): "318b66f8c8cdb2ee", ("large-angles", 6): "e5f4bddae6fac53b",
    ("two-trailers", 1): "32754c337708d36e", ("two-trailers", 4): "76a9e69b91fa456a",
    ("two-trailers", 6): "7a2e0db1aa46e36a",
}


# the configurations and tasks those digests were computed with: the calibrated defaults of the time
# (one-trailer point and two-trailer set) on the tasks before somrl.tasks.TASK_READINGS. Every field of
# LearnerConfig but version and units is given, so that a recalibration of today's defaults leaves the
# digests alone (test_the_pinned_configurations_name_every_field keeps the list whole).
PINNED = {"arithmetic": "float", "input_resolution": 1.4, "word_size": 32, "overflow": "saturate",
          "base_eligibility": 1000, "saturation": 16058, "half_life": 212, "decay": "half-life",
          "fire_on": "every-step", "output_init": 375, "sign_zero": "positive", "som_width_start": 6.0,
          "som_width_trials": 163, "som_width_shape": "linear", "som_init": "random", "som_update": "joint",
          "coop_width": 2, "coop_trials": 250, "schedule": "staircase", "log_length": 1000, "log_every": 1, "boxes": "grid",
          "critic": "task", "critic_baseline": "mean", "critic_trials": 10, "critic_half_life": 10.0,
          "critic_signal": "binary", "critic_scale": 1.0}
PREVIOUS_ONE = PINNED | {"saturation": 9225, "output_init": 176, "half_life": 271, "som_width_start": 6.0,
                         "som_width_trials": 49, "sign_zero": "negative"}
PREVIOUS_TWO = PINNED | {"arithmetic": "integer", "input_resolution": 3.6860272152435787, "word_size": 16,
                         "overflow": "saturate", "base_eligibility": 285, "saturation": 369, "output_init": 230,
                         "half_life": 57, "fire_on": "entry", "som_width_start": 4.0, "som_width_trials": 47,
                         "som_update": "joint", "sign_zero": "negative"}


def test_the_pinned_configurations_name_every_field():
    import dataclasses

    fields = {f.name for f in dataclasses.fields(LearnerConfig)} - {"version", "units"}
    for pinned in (PREVIOUS_ONE, PREVIOUS_TWO):
        assert set(pinned) == fields, (f"pin every LearnerConfig field (a new one with the value that keeps "
                                       f"BEFORE): {sorted(fields ^ set(pinned))}")


@pytest.mark.parametrize("name,version", sorted(BEFORE))
def test_without_noise_the_results_are_bitwise_those_before_the_contract(name, version):
    from somrl.tasks import literal_task

    t = literal_task(name)
    fields = PREVIOUS_TWO if t.rig.n_trailers == 2 else PREVIOUS_ONE
    r = run_batch(t, LearnerConfig(version=version, units=5, **fields), runs=3, trials=40, seed=11, threads=1)
    assert hashlib.sha256(r.success.tobytes() + r.lengths.tobytes()).hexdigest()[:16] == BEFORE[(name, version)]


def _env_run(task, config, seed, run, trials):
    """Run ``run`` of a batch replayed step by step through the env (the env's own episode)."""
    agent_seed, env_seed = run_seeds(seed, run)
    env = gym.make("somrl/TruckBacking-v0", task=task)
    agent = Agent(config=config, observation_space=env.observation_space, seed=agent_seed)
    starts, outcomes = [], []
    for k in range(trials):
        _, info = env.reset(seed=env_seed if k == 0 else None)
        starts.append(info["state"])
        while True:
            _obs, _, terminated, _, info = env.step(agent.act(info["inputs"]))
            if terminated:
                break
        agent.end_trial(info["is_success"])
        outcomes.append((info["is_success"], info["t"]))
    return np.array(starts), outcomes


def test_sensor_noise_draws_from_its_own_stream_and_env_equals_runner():
    exact = TASKS["small-angles"]
    noisy = exact.replace(noise={"jitter": 2.0})
    cfg = LearnerConfig(version=6, units=5)
    starts_exact, out_exact = _env_run(exact, cfg, seed=4, run=1, trials=12)
    starts_noisy, out_noisy = _env_run(noisy, cfg, seed=4, run=1, trials=12)
    # the noise never shifts the start states, but it does change what the learner does
    np.testing.assert_array_equal(starts_exact, starts_noisy)
    assert out_exact != out_noisy
    # the env and the compiled runner are one episode: same outcomes, trial by trial
    for task, outs in ((exact, out_exact), (noisy, out_noisy)):
        r = run_batch(task, cfg, runs=2, trials=12, seed=4, threads=1)
        assert [(bool(s), int(n)) for s, n in zip(r.success[1], r.lengths[1])] == outs


def test_the_learner_sees_jittered_inputs_and_the_outcome_uses_the_true_state():
    env = gym.make("somrl/TruckBacking-v0", task=TASKS["small-angles"].replace(noise={"jitter": 5.0}))
    obs, info = env.reset(seed=0)
    diff = np.degrees(info["inputs"] - info["true_inputs"])
    assert np.all(diff != 0) and np.all(np.abs(diff) < 40)
    obs, _, _, _, info = env.step(1)
    assert info["steering"] == pytest.approx(np.radians(-30))
    np.testing.assert_allclose(obs, np.clip(info["inputs"], env.observation_space.low, env.observation_space.high))


@pytest.mark.parametrize("noise", [-1.0, float("nan"), 31.0, True, "1"])
def test_bad_jitter_is_refused(noise):
    with pytest.raises(ValueError, match=r"noise.jitter: must be a number in \[0, 30\] degrees"):
        TASKS["small-angles"].replace(noise={"jitter": noise})
    with pytest.raises(ValueError, match="noise: must be a somrl.tasks.Noise"):
        TASKS["small-angles"].replace(noise=1.0)
    # a mapping changes those sources of the task's noise, keeping the others
    robot = TASKS["robot"].replace(noise={"jitter": 1.0})
    assert robot.noise == TASKS["robot"].noise.replace(jitter=1.0) and robot.noise.wheel_slip > 0
    assert Noise(jitter=1) == Noise(jitter=1.0)
