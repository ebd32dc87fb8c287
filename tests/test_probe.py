"""Sign policies of the 2-unit fixed partition (somrl probe)."""

import json
from collections import Counter

import numpy as np
import pytest

from somrl.cli import main
from somrl.learner import LearnerConfig
from somrl.runner.probe import policy_label, settled_policies, sign_policy_rates


def test_sign_policies_of_one_trailer():
    rates = sign_policy_rates("small-angles", trials=60, seed=2)
    assert rates.shape == (16,)
    assert rates[0] == 0.0 and rates[15] == 0.0  # always left / always right never reach the goal
    # the four sign regions are too coarse to back the rig in often (the thesis: 4.24 % and 2.34 %)
    assert 0 < rates.max() < 30
    assert policy_label(0b0110, 2) == "LRRL"


def test_sign_policy_rates_are_the_policies_driven_through_the_gymnasium_environment():
    """An independent count: each fixed sign policy as an Agent (learning off) on the environment,
    started from the same 60 states (the env stream of run 0 of the seed)."""
    from somrl.env import make_env
    from somrl.learner import Agent, run_agent
    from somrl.seeds import run_seeds
    from somrl.tasks import TASKS

    task = TASKS["small-angles"]
    rates = sign_policy_rates(task, trials=60, seed=2)
    for policy in range(16):
        agent = Agent(bounds=task.input_bounds, version=1, units=2, seed=0)
        agent.system.out_w[:] = [1.0 if (policy >> u) & 1 else -1.0 for u in range(4)]
        agent.learning = False
        outcomes = run_agent(agent, make_env(task), trials=60, seed=run_seeds(2, 0)[1])
        assert rates[policy] == pytest.approx(outcomes.success_rate), policy
    assert len(set(rates)) > 2  # the policies differ


def test_settled_policies_count_every_run():
    """Each run's settled policy, read here from the actions of its trained system (run_snapshots after
    the run's 500 trials) at the centre of each of the 4 regions, region u steering right <=> bit u."""
    from somrl.learner import Agent
    from somrl.runner import run_snapshots
    from somrl.tasks import TASKS

    task, cfg = TASKS["small-angles"], LearnerConfig(version=1, units=2)
    counts = settled_policies(task, cfg, runs=3, seed=0)
    lo, hi = task.input_bounds[:, 0], task.input_bounds[:, 1]
    centres = [lo + (np.array([j, k]) + 0.5) * (hi - lo) / 2 for j in (0, 1) for k in (0, 1)]  # label 2j + k
    expected = Counter()
    for run in range(3):
        (_, system), = run_snapshots(task, cfg, [task.trials], seed=0, run=run)
        agent = Agent.from_system(cfg, task.input_bounds, system)
        agent.learning = False
        expected[sum(agent.act(x) << u for u, x in enumerate(centres))] += 1
    assert counts == expected and sum(counts.values()) == 3


def test_probe_command(capsys):
    assert main(["probe", "--task", "small-angles", "--trials", "20", "--runs", "2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["policies"] == 16 and len(data["best"]) == 5
    assert set(data["learners_ultimate"]) == {"v1@2", "v2@2", "v1@3", "v2@3"}
    assert data["thesis"]["v1@2"] == 4.24  # Table 5.2
    assert main(["probe", "--task", "small-angles", "--start-angle", "5", "--runs", "1"]) == 2
    assert "start_angle: only the two-trailers task" in capsys.readouterr().err
