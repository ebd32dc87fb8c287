"""The estimate a command says before its runs (somrl.runner.estimate), and the rates it keeps."""

import json

from somrl.cli import main
from somrl.runner import estimate
from somrl.runner.engines import Job, LocalEngine


def test_a_first_estimate_is_the_projects_rate_then_this_machines(tmp_path, monkeypatch):
    monkeypatch.setenv("SOMRL_CACHE_DIR", str(tmp_path))
    from somrl.learner.presets import configure

    job = Job.make("small-angles", configure("small-angles", 2, 4), runs=4, trials=50, seed=0)
    said = []
    monkeypatch.setattr(estimate, "ANNOUNCE_SECONDS", 0.0)  # say it however short
    with estimate.announcing(said.append):
        LocalEngine(2).run([job])
    assert len(said) >= 1 and said[0].startswith("estimate: 4 runs, about ")
    assert "the rate of this project's 2-core machine" in said[0]
    rates = json.loads((tmp_path / "rates.json").read_text())
    assert set(rates) == {"hougen:small-angles"} and rates["hougen:small-angles"] > 0
    said.clear()
    with estimate.announcing(said.append, repeats=3):
        LocalEngine(2).run([job])
        LocalEngine(2).run([job])  # alike: said once, for the three
    assert len(said) == 1 and "4 runs per setting, 3 settings" in said[0] and "this machine's measured rate" in said[0]


def test_the_library_alone_says_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("SOMRL_CACHE_DIR", str(tmp_path))
    from somrl.runner import run_batch

    run_batch("small-angles", runs=2, trials=5, seed=0)
    assert not (tmp_path / "rates.json").exists()


def test_a_long_command_says_its_estimate_before_its_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SOMRL_CACHE_DIR", str(tmp_path))
    (tmp_path / "rates.json").write_text(json.dumps({"hougen:small-angles": 1.0}))  # a slow machine
    assert main(["reproduce", "--out", str(tmp_path / "g"), "--case", "1", "--units", "4", "--versions", "2",
                 "--runs", "2", "--trials", "60"]) == 0
    err = capsys.readouterr().err
    assert "estimate: 2 runs, about 60 s on 2 cores (2 min of CPU; at this machine's measured rate)" in err
    assert json.loads((tmp_path / "rates.json").read_text())["hougen:small-angles"] < 0.6  # averaged with today's


def test_the_agents_runs_on_an_environment_are_estimated_by_the_kind_of_task(tmp_path, monkeypatch):
    monkeypatch.setenv("SOMRL_CACHE_DIR", str(tmp_path))
    said = []
    with estimate.announcing(said.append):
        estimate.plan_steps("CartPole-v1", 10, 10 * 500 * 22, 10 * 500 * 500, survival=True)  # grows: a range
        estimate.plan_steps("Acrobot-v1", 10, 10 * 2000 * 490, 10 * 2000 * 500, survival=False)  # shrinks: at most
        estimate.steps_done("Acrobot-v1", 1000, 0.05)
    assert said[0].startswith("estimate: 10 runs one after another, 110,000 to 2,500,000 environment steps (episodes "
                              "as long as the probe's, up to all at the time limit as it learns to last), about 4 s "
                              "to 2 min")
    assert said[1].startswith("estimate: 10 runs one after another, at most 9,800,000 environment steps (episodes as "
                              "long as the probe's random ones; shorter as it learns to reach the goal), at most about "
                              "7 min (the rate of this project's 2-core machine: 25,000 steps per second)")
    assert json.loads((tmp_path / "rates.json").read_text()) == {"agent:Acrobot-v1": 5e-05}


def test_durations_read_as_a_reader_would_say_them():
    assert [estimate.describe_seconds(s) for s in (0.2, 45, 89, 90, 600, 5399, 5400, 36000)] == [
        "1 s", "45 s", "89 s", "2 min", "10 min", "90 min", "1.5 h", "10.0 h"]


def test_runs_on_several_processes_share_the_time(tmp_path, monkeypatch):
    monkeypatch.setenv("SOMRL_CACHE_DIR", str(tmp_path))
    said = []
    with estimate.announcing(said.append):
        estimate.plan_steps("MountainCar-v0", 100, 100 * 1500 * 200, 100 * 1500 * 200, False, workers=2)
    line = ("estimate: 100 runs on 2 processes, at most 30,000,000 environment steps (episodes as long as the "
            "probe's random ones; shorter as it learns to reach the goal), at most about 10 min (the rate of "
            "this project's 2-core machine: 25,000 steps per second per process)")
    assert said == [line]
