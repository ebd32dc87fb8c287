"""Sign policies of the 2-unit fixed partition (somrl probe)."""

import json

import numpy as np

from somrl.cli import main
from somrl.learner import LearnerConfig
from somrl.runner.probe import policy_label, settled_policies, sign_policy_rates


def test_sign_policies_of_one_trailer():
    rates = sign_policy_rates("small-angles", trials=60, seed=2)
    assert rates.shape == (16,)
    assert rates[0] == 0.0 and rates[15] == 0.0  # always left / always right never reach the goal
    # the four sign regions are too coarse to back the rig in often (the thesis: 4.24 % and 2.34 %)
    assert 0 < rates.max() < 30
    assert np.array_equal(rates, sign_policy_rates("small-angles", trials=60, seed=2))  # seeded
    assert policy_label(0b0110, 2) == "LRRL"


def test_settled_policies_count_every_run():
    counts = settled_policies("small-angles", LearnerConfig(version=1, units=2), runs=3, seed=0)
    assert sum(counts.values()) == 3 and all(0 <= k < 16 for k in counts)


def test_probe_command(capsys):
    assert main(["probe", "--task", "small-angles", "--trials", "20", "--runs", "2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["policies"] == 16 and len(data["best"]) == 5
    assert set(data["learners_ultimate"]) == {"v1@2", "v2@2", "v1@3", "v2@3"}
    assert data["thesis"]["v1@2"] == 4.24  # Table 5.2
    assert main(["probe", "--task", "small-angles", "--start-angle", "5", "--runs", "1"]) == 2
    assert "start_angle: only the two-trailers task" in capsys.readouterr().err
