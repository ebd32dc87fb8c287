"""``somrl tune --env`` (somrl.calibrate.env_tuning): the search starts at the defaults the environment gives,
repeats, resumes with only its missing settings (after Ctrl-C and kill -9 too), scores on held-out seeds, and
writes a tuned set the CLI, the runner and the Agent load; bad input is one line."""

import json

import gymnasium as gym
import numpy as np
import pytest

from somrl.calibrate.env_tuning import setting_config, tune_env
from somrl.cli import main
from somrl.learner import Agent
from somrl.learner.env_defaults import load_env_config, setup_env
from somrl.runner.envs import env_spec, run_env

BOUNDS = "_,-3:3,_,-3.5:3.5"
SMALL = {"budget": 3, "runs": 2, "trials": 40, "seed": 1, "score_runs_": 2, "jobs": 1}


@pytest.fixture(scope="module")
def spec():
    return env_spec("CartPole-v1", BOUNDS)


@pytest.fixture(scope="module")
def small(spec):
    return tune_env(spec, **SMALL)


def test_the_search_starts_at_the_defaults_never_ends_worse_and_repeats(spec, small):
    result, data = small
    defaults = setup_env(spec, SMALL["trials"], SMALL["seed"])
    config, bounds, success = setting_config(result.defaults.fields, defaults)
    assert config == defaults.config and np.array_equal(bounds, defaults.bounds)  # setting 0 is the defaults
    assert success == defaults.success and result.defaults.fields["success_on"] == "threshold"
    assert result.defaults.number == 0 and len(result.settings) == 3
    assert result.best.score == max(s.score for s in result.settings) >= result.defaults.score
    assert tune_env(spec, **SMALL)[0].to_dict() == result.to_dict()  # deterministic
    assert set(result.held_out) == {"defaults", "best"} and result.score_seed == 0 != result.seed
    for h in result.held_out.values():
        assert h["runs"] == 2 and h["mean_return_ci"][0] <= h["mean_return"] <= h["mean_return_ci"][1]
    assert data["format"] == "somrl-env-config" and data["tuning"]["best"] == result.best.to_dict()


def test_the_readings_searched_are_those_of_the_environments_kind():
    from somrl.calibrate.env_tuning import readings

    assert readings(setup_env(env_spec("CartPole-v1", BOUNDS), 50, 0)) == ["threshold", "truncation"]
    assert readings(setup_env(env_spec("MountainCar-v0", None, "0,2"), 50, 0)) == ["termination", "threshold"]
    assert readings(setup_env(env_spec("Pendulum-v1"), 50, 0)) == ["termination"]  # no threshold
    assert readings(setup_env(env_spec("CartPole-v1", BOUNDS), 50, 0, success_on="truncation")) == ["truncation"]


def test_the_tuned_set_loads_everywhere(spec, small, tmp_path):
    result, data = small
    path = tmp_path / "cartpole.json"
    path.write_text(json.dumps(data))
    config, bounds, success = load_env_config(path, spec)
    want_config, want_bounds, want_success = setting_config(result.best.fields,
                                                            setup_env(spec, SMALL["trials"], SMALL["seed"]))
    assert config == want_config and np.array_equal(bounds, want_bounds)
    assert success.success_on == want_success.success_on == result.best.fields["success_on"]
    assert run_env(spec, config=str(path), runs=1, trials=2).config == config
    assert Agent.for_env(gym.make("CartPole-v1"), config=str(path), bounds=BOUNDS).config == config


def test_a_study_resumes_with_only_the_missing_settings_and_draws_as_one_session(spec, small, tmp_path):
    path = tmp_path / "sub" / "cp.journal"
    scored = []
    args = SMALL | {"study": path, "on_setting": scored.append}
    _two, _ = tune_env(spec, **(args | {"budget": 2}))
    assert len(scored) == 2 and path.is_file()
    three, _ = tune_env(spec, **(args | {"budget": 3}))
    assert len(scored) == 3 and [s.number for s in scored] == [0, 1, 2]
    assert [s.to_dict() for s in three.settings] == [s.to_dict() for s in small[0].settings]
    assert not list(path.parent.glob("*lock"))
    with pytest.raises(ValueError, match=r"^study: .* differs in runs from what is asked"):
        tune_env(spec, **(args | {"runs": 3}))


def test_an_interrupted_study_keeps_its_settings_and_resumes_to_the_same_result(spec, small, tmp_path):
    from somrl.errors import Interrupted

    path = tmp_path / "cp.journal"

    def stop_in_the_second_setting(done, total):
        if done > SMALL["runs"]:
            raise KeyboardInterrupt

    with pytest.raises(Interrupted, match="kept in"):
        tune_env(spec, **SMALL, study=path, progress=stop_in_the_second_setting)
    assert path.is_file() and not list(tmp_path.glob("*lock"))
    scored = []
    resumed, _ = tune_env(spec, **SMALL, study=path, on_setting=scored.append)
    assert len(scored) == 2  # the interrupted setting again, and the last
    assert [(s.fields, s.score) for s in resumed.settings] == [(s.fields, s.score) for s in small[0].settings]


def test_kill_9_during_a_setting_loses_only_that_setting(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    from somrl.calibrate.journal import open_journal

    study = tmp_path / "k.journal"
    args = [sys.executable, "-m", "somrl", "tune", "--env", "CartPole-v1", f"--bounds={BOUNDS}", "--runs", "2",
            "--trials", "150", "--score-runs", "1", "--threads", "1", "--study", str(study), "--no-progress"]
    proc = subprocess.Popen([*args, "--budget", "4"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 120
        while time.time() < deadline:  # until the second setting is running
            if study.exists() and study.stat().st_size:
                storage, _ = open_journal(study, "somrl-env-tuning", "environment tuning")
                states = [t.state.name for t in storage.get_all_trials(storage.get_all_studies()[0]._study_id)]
                if states.count("COMPLETE") >= 1 and "RUNNING" in states:
                    break
            time.sleep(0.1)
        else:
            pytest.fail("the study never started a second setting")
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    done = subprocess.run([*args, "--budget", "2", "--json"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert [s["number"] for s in data["tuning"]["settings"]] == [0, 2]  # setting 1 was killed; it was run again


def test_somrl_tune_env_writes_and_prints_the_tuned_set(tmp_path, capsys):
    out = tmp_path / "sets" / "cp.json"
    assert main(["tune", "--env", "CartPole-v1", f"--bounds={BOUNDS}", "--budget", "2", "--runs", "1", "--trials",
                 "30", "--score-runs", "2", "--threads", "1", "--out", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "defaults: " in text and "best: " in text and "held out (seed 0, 2 runs each" in text
    assert f"tuned set: {out} (somrl train --env CartPole-v1 --config {out})" in text
    assert main(["train", "--env", "CartPole-v1", f"--bounds={BOUNDS}", "--config", str(out), "--runs", "1",
                 "--trials", "2", "--no-progress"]) == 0
    assert f"settings: the tuned set {out}" in capsys.readouterr().out


@pytest.mark.parametrize("argv,match", [
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--method", "v6"], "method: is for tuning a method on a task"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--seed", "0"], ("seed: the tuning seed must differ from the "
                                                                    "scoring seed (0)")),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--budget", "0"], "budget: must be an integer >= 1"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--score-runs", "0"], "score_runs: must be an integer >= 1"),
    (["--env", "CartPole-v1"], "bounds: CartPole-v1's observation is unbounded"),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--out", "{file}/sets/cp.json"], "out: "),
    (["--env", "CartPole-v1", f"--bounds={BOUNDS}", "--study", "{file}/sets/cp.journal"], "study: "),
    (["--method", "v6", "--success-on", "threshold"], "success-on: is for a Gymnasium environment (--env)"),
    (["--task", "small-angles"], "method: give --method"),
])
def test_somrl_tune_env_bad_input_is_one_line_before_any_work(argv, match, capsys, monkeypatch, tmp_path):
    import somrl.calibrate.env_tuning as et

    file = tmp_path / "a-file"  # a folder cannot be made under a file
    file.write_text("")
    argv = [a.replace("{file}", str(file)) for a in argv]
    monkeypatch.setattr(et, "score_runs", lambda *a, **k: pytest.fail("a run was scored"))
    assert main(["tune", *argv, "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
