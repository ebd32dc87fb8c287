"""The command line: `somrl tasks` and one-line errors with exit code 2."""

import json
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import somrl
from somrl.cli import main


def test_tasks_lists_every_task(capsys):
    assert main(["tasks"]) == 0
    out = capsys.readouterr().out
    for name in ("small-angles", "large-angles", "two-trailers"):
        assert name in out
    assert "U(-45°, 45°)" in out and "1000 steps" in out


def test_tasks_json(capsys):
    assert main(["tasks", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["two-trailers"]["start"]["hitch_angle_deg"] == [[-5.0, 5.0], [-5.0, 5.0]]
    assert data["two-trailers"]["failure"]["hitch_limit_deg"] == 45.0 and data["small-angles"]["success"][
        "target_radius_in"] == 3.0
    assert data["large-angles"]["failure"] == {"hitch_limit_deg": 90.0, "hitches_checked": 1, "goal_limit_deg": None,
                                               "max_steps": 1000}


def test_bad_command_is_one_line_exit_2(capsys):
    assert main(["frobnicate"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("somrl: error:") and "\n" not in err and "frobnicate" in err
    assert main(["tasks", "--nope"]) == 2


def test_console_script_runs():
    r = subprocess.run([sys.executable, "-m", "somrl", "tasks", "--bogus"], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


def test_train_json_and_save_then_evaluate(tmp_path, capsys):
    path = tmp_path / "sys.npz"
    rc = main(["train", "--task", "small-angles", "--learner-version", "2", "--units", "5", "--trials", "60",
               "--runs", "3", "--seed", "4", "--json", "--save", str(path)])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("task", "version", "units", "runs", "trials", "seed", "ultimate_success_rate",
                "success_rate_by_trial"):
        assert key in out
    assert (out["task"], out["version"], out["units"], out["runs"], out["trials"], out["seed"]) == \
        ("small-angles", 2, 5, 3, 60, 4)
    # the numbers are those of the batch itself, run again here from the printed configuration, and the
    # rates are computed from its successes by their definitions (last 50 trials of each run; per trial)
    from somrl.learner import Agent, LearnerConfig, run_agent
    from somrl.learner.presets import configure
    from somrl.runner import run_batch, run_seeds
    from somrl.tasks import TASKS

    assert out["config"] == configure(TASKS["small-angles"], 2, 5).to_dict()
    again = run_batch("small-angles", LearnerConfig.from_dict(out["config"]), runs=3, trials=60, seed=4, threads=1)
    assert out["success_by_run"] == ["".join("1" if b else "0" for b in row) for row in again.success]
    assert out["lengths_by_run"] == again.lengths.tolist()
    success = np.array([[c == "1" for c in row] for row in out["success_by_run"]])
    assert 0 < success.sum() < success.size  # both outcomes, so that the rates below can be told apart
    assert out["ultimate_success_rate"] == pytest.approx(100 * success[:, -50:].mean())
    np.testing.assert_allclose(out["success_rate_by_trial"], 100 * success.mean(axis=0))
    assert path.exists()
    assert main(["evaluate", str(path), "--trials", "20", "--seed", "1", "--json"]) == 0
    ev = json.loads(capsys.readouterr().out)
    assert ev["task"] == "small-angles" and ev["trials"] == 20
    # the saved system (run 0's), replayed without learning step by step through the environment on
    # the start positions of run 0 of seed 1
    agent = Agent.load(path)
    agent.learning = False
    replay = run_agent(agent, gym.make(somrl.ENV_ID, task="small-angles"), 20, seed=run_seeds(1, 0)[1])
    assert ev["success_rate"] == pytest.approx(100 * replay.success.mean())
    assert ev["mean_trial_length"] == pytest.approx(replay.lengths.mean())
    assert main(["evaluate", str(path), "--task", "two-trailers"]) == 2
    assert "task" in capsys.readouterr().err


def test_train_table_output(capsys):
    assert main(["train", "--task", "small-angles", "--learner-version", "1", "--units", "3", "--trials", "100",
                 "--runs", "2", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "51-100" in out and "ultimate success rate" in out



@pytest.mark.parametrize("args, field", [
    (["--learner-version", "7"], "version"), (["--learner-version", "0"], "version"), (["--units", "1"], "units"),
    (["--trials", "0"], "trials"), (["--runs", "0"], "runs"), (["--task", "nope"], "task"),
    (["--set", "half_life=0"], "half_life"), (["--set", "nonsense"], "--set"), (["--seed", "-2"], "seed"),
    (["--set", "units=3"], "units cannot be overridden"), (["--set", "version=2"], "version cannot be overridden"),
])
def test_train_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, args, field):
    path = tmp_path / "out.npz"
    assert main(["train", "--runs", "1", "--trials", "2", *args, "--save", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("somrl: error:") and "\n" not in err and field in err
    assert not path.exists() and list(tmp_path.iterdir()) == []


def test_evaluate_rejects_corrupt_file(tmp_path, capsys):
    bad = tmp_path / "x.npz"
    bad.write_text("garbage")
    assert main(["evaluate", str(bad)]) == 2
    assert "not a saved somrl system" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [
    ["train", "--runs", "1", "--trials", "2", "--save", "{dir}/taken.npz"],
    ["train", "--runs", "1", "--trials", "2", "--save", "{dir}/nodir/x.npz"],
    ["plot", "trajectory", "--trials", "2", "--out", "{dir}/nodir/x.png"],
    ["plot", "trajectory", "--trials", "2", "--out", "{dir}/taken.png"],
    ["plot", "animate", "--trials", "2", "--out", "{dir}/nodir/x.gif"],
    ["plot", "partitions", "--after", "0", "--out", "{dir}/nodir/x.png"],
])
def test_unwritable_output_paths_fail_before_training(tmp_path, capsys, argv):
    (tmp_path / "taken.npz").mkdir()
    (tmp_path / "taken.png").mkdir()
    before = sorted(tmp_path.iterdir())
    assert main([a.replace("{dir}", str(tmp_path)) for a in argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("somrl: error:") and "\n" not in err
    assert "does not exist" in err or "is a folder" in err
    assert sorted(tmp_path.iterdir()) == before


def test_grid_size_fields_are_not_overrides(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path / "g"), "--case", "1", "--units", "2", "--versions", "1",
                 "--runs", "1", "--trials", "2", "--set", "units=3", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert "units cannot be overridden" in err and "\n" not in err


@pytest.mark.parametrize("argv, message", [
    (["plot", "animate", "--trials", "2", "--fps", "0", "--out", "{dir}/a.gif"], "fps: must be an integer 1-50"),
    (["plot", "partitions", "--task", "small-angles", "--slice", "10", "--out", "{dir}/p.png"],
     "slice: only a task with three inputs has one to fix; small-angles has 2"),
    (["plot", "partitions", "--task", "two-trailers", "--slice", "200", "--out", "{dir}/p.png"],
     "slice: must be a hitch_2 in [-45, 45] deg, got 200"),
])
def test_bad_figure_options_are_one_line_exit_2(tmp_path, capsys, argv, message):
    assert main([a.replace("{dir}", str(tmp_path)) for a in argv]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err
    assert list(tmp_path.iterdir()) == []


def test_help_names_every_figure_and_the_set_fields(capsys):
    assert main(["plot", "--help"]) == 0
    out = capsys.readouterr().out
    assert "learning curves" in out and "single runs" in out
    assert main(["train", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "--set FIELD=VALUE" in out and "half_life" in out and "list[str]" not in out


def test_json_floats_are_tidy(capsys):
    assert main(["tasks", "--json"]) == 0
    text = capsys.readouterr().out
    assert "29.99999" not in text and '"steer_deg": 30.0' in text


def test_evaluate_on_a_task_with_other_bounds_says_so(tmp_path, capsys):
    path = tmp_path / "s.npz"
    assert main(["train", "--task", "small-angles", "--runs", "1", "--trials", "3", "--save", str(path),
                 "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(path), "--task", "large-angles", "--trials", "2"]) == 2
    assert "bounds its inputs otherwise" in capsys.readouterr().err
    assert main(["evaluate", str(path), "--task", "two-trailers", "--trials", "2"]) == 2
    assert "has 3 inputs; the system" in capsys.readouterr().err
