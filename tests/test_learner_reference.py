"""The compiled batch runner against the independent plain-Python reference learner."""

import numpy as np
import pytest

from reference_learner import ReferenceLearner
from somrl.env import make_env
from somrl.learner import LearnerConfig
from somrl.runner import run_batch, run_seeds
from somrl.tasks import TASKS, cart_pole, literal_task

LARGE_NEAR = TASKS["large-angles"].replace(distance_range=(24.0, 24.0))
# the cart-pole from random starts (the relative critic's ties and wins both), trials of at most 400 steps
CART_SHORT = cart_pole(trial_cap=400, x_range=(-0.5, 0.5), theta_range=(-3.0, 3.0))
TWO_NEAR = TASKS["two-trailers"].replace(distance_range=(12.0, 12.0))

CASES = {
    # id: (task, units, trials, seed, extra config)
    "small-angles": ("small-angles", 4, 40, 0, {}),
    # large angles from 2 ft, so that both outcomes occur within a short run
    "large-near": (LARGE_NEAR, 4, 40, 1, {"som_width_trials": 8, "coop_trials": 12, "half_life": 7,
                                          "schedule": "smooth"}),
    "large-near-grid-exp": (LARGE_NEAR, 4, 40, 1, {"som_width_trials": 20, "som_width_shape": "exponential",
                                                   "som_init": "grid", "som_width_start": 6.0,
                                                   "som_update": "gamma-first"}),
    # (the two-trailer task as the text states it: with hitches failing past 45 deg these 25 trials hold no success)
    "two-trailers": (literal_task("two-trailers"), 3, 25, 2, {"fire_on": "entry", "decay": "exact", "base_eligibility": 1.0,
                                                "saturation": 2.5, "som_width_start": 2.0, "half_life": 20,
                                                "output_init": 1.0, "sign_zero": "zero"}),
    # integer systems (C division, quantised inputs, words)
    "int-small-angles": ("small-angles", 4, 40, 0, {"arithmetic": "integer", "sign_zero": "positive",
                                                    "output_init": 1}),
    "int-large-near-zero": (LARGE_NEAR, 4, 40, 1, {"arithmetic": "integer", "input_resolution": 8.0,
                                                   "base_eligibility": 64, "saturation": 256, "output_init": 3,
                                                   "sign_zero": "zero", "som_width_trials": 8, "coop_trials": 12,
                                                   "half_life": 7}),
    # 16-bit words near their limit: output weights wrap (or saturate) within a few successes
    "int16-wrap": (LARGE_NEAR, 4, 40, 1, {"arithmetic": "integer", "word_size": 16, "overflow": "wrap",
                                          "base_eligibility": 20000, "saturation": 30000, "output_init": 30000,
                                          "som_update": "gamma-first", "som_init": "grid", "som_width_start": 6.0,
                                          "som_width_trials": 20, "som_width_shape": "exponential",
                                          "input_resolution": 50.0}),
    "int16-saturate": (LARGE_NEAR, 4, 40, 1, {"arithmetic": "integer", "word_size": 16,
                                              "base_eligibility": 20000, "saturation": 30000,
                                              "output_init": 30000, "input_resolution": 3.0}),
    # the robot's log (§6.2): every fifth state, a short log that fills before most trials end
    "int16-log-every-5": (LARGE_NEAR, 4, 40, 1, {"arithmetic": "integer", "word_size": 16, "log_every": 5,
                                                 "log_length": 12, "base_eligibility": 200, "saturation": 900,
                                                 "output_init": 100, "input_resolution": 3.0,
                                                 "som_width_trials": 8, "coop_trials": 12, "half_life": 7}),
    "int-two-trailers-near": (TWO_NEAR, 3, 25, 11, {"arithmetic": "integer", "fire_on": "entry", "decay": "exact",
                                                    "base_eligibility": 10, "saturation": 25, "som_width_start": 2.0, "half_life": 20,
                                                    "output_init": 10, "som_update": "alpha-first",
                                                    "word_size": 16, "input_resolution": 100.0}),
    # the relative critic (LearnerConfig.critic): the truck's nearness (a float measure), the mean of
    # the last K over a ring that wraps; the exponential baseline; the graded signal; integers
    "critic-mean-truck": (LARGE_NEAR, 4, 40, 1, {"critic": "relative", "critic_trials": 3, "half_life": 7,
                                                 "som_width_trials": 8, "coop_trials": 12}),
    "critic-exp-graded-truck": ("small-angles", 4, 40, 0, {"critic": "relative", "critic_baseline": "exponential",
                                                           "critic_half_life": 2.5, "critic_signal": "graded",
                                                           "critic_scale": 30.0}),
    "critic-cart-pole": (CART_SHORT, 3, 40, 0, {"critic": "relative", "critic_trials": 4, "half_life": 9}),
    "critic-cart-pole-graded": (CART_SHORT, 3, 40, 2, {"critic": "relative", "critic_baseline": "exponential",
                                                       "critic_half_life": 1.7, "critic_signal": "graded",
                                                       "critic_scale": 9.0, "half_life": 30}),
    "int-critic-cart-pole": (CART_SHORT, 3, 40, 0, {"arithmetic": "integer", "critic": "relative", "critic_trials": 5,
                                                    "critic_signal": "graded", "critic_scale": 60, "input_resolution": 8.0,
                                                    "base_eligibility": 64, "saturation": 256, "output_init": 40,
                                                    "half_life": 9}),
    # 16-bit words: the measures (up to 400 steps) read into words; the exponential baseline's divisor
    "int16-critic-exp-truck": (LARGE_NEAR, 4, 40, 1, {"arithmetic": "integer", "word_size": 16, "critic": "relative",
                                                      "critic_baseline": "exponential", "critic_half_life": 3.0,
                                                      "base_eligibility": 200, "saturation": 900, "output_init": 100,
                                                      "input_resolution": 3.0, "half_life": 7}),
}


def _reference_run(task, cfg, seed, run, trials):
    agent_seed, env_seed = run_seeds(seed, run)
    env = make_env(task)
    learner = ReferenceLearner(cfg, env.unwrapped.task.input_bounds, agent_seed)
    obs, _ = env.reset(seed=env_seed)
    success, lengths = [], []
    for _ in range(trials):
        t = 0
        while True:
            obs, _, term, trunc, info = env.step(learner.act(obs))
            t += 1
            if term or trunc:
                break
        learner.end_trial(info["is_success"], info["measure"])
        success.append(info["is_success"])
        lengths.append(t)
        obs, _ = env.reset()
    return np.array(success), np.array(lengths), learner


@pytest.mark.parametrize("version", [1, 2, 3, 4, 5, 6])
@pytest.mark.parametrize("case", list(CASES))
def test_runner_reproduces_the_reference_trial_by_trial(version, case):
    task, units, trials, seed, extra = CASES[case]
    cfg = LearnerConfig(version=version, units=units, **extra)
    batch = run_batch(task, cfg, runs=2, trials=trials, seed=seed, threads=1, keep_first=True)
    for run in range(2):
        # run 1 (other streams) is replayed over its first half only: the plain reference is slow, and a
        # run's first k trials do not depend on how many follow
        replayed = trials if run == 0 else trials // 2
        success, lengths, ref = _reference_run(task, cfg, seed, run, replayed)
        np.testing.assert_array_equal(batch.lengths[run, :replayed], lengths)
        np.testing.assert_array_equal(batch.success[run, :replayed], success)
        if run == 0:
            if cfg.arithmetic == "integer":  # exact, and the words never left their range
                np.testing.assert_array_equal(batch.first_system.out_w, ref.w)
                np.testing.assert_array_equal(batch.first_system.in_w, np.array(ref.v))
            else:
                np.testing.assert_allclose(batch.first_system.out_w, ref.w, rtol=1e-9, atol=1e-12)
                np.testing.assert_allclose(batch.first_system.in_w, np.array(ref.v), rtol=1e-9, atol=1e-12)
            if cfg.partition != "fixed":  # the replay of eq 4.6 did run
                assert not np.allclose(ref.v, ref.v0)
    fs = ref.feedback
    if cfg.critic == "task":  # both branches of eq 4.3 (f = +1 and f = -1) were exercised
        assert batch.success.any() and not batch.success.all()
    else:  # the relative critic rewarded failed trials that beat the baseline, and punished others
        assert any(f > 0 and not ok for f, _, ok in fs) and any(f < 0 for f, _, ok in fs)
        if cfg.critic_signal == "graded":  # and scaled some steps
            assert any(0 < abs(f) < scale for f, scale, _ in fs)
