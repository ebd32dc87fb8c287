"""The emulated real-robot experiment (§5.2) and the noise sensitivity: protocol, files, resumption, CLI."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from somrl.cli import main
from somrl.learner.presets import ROBOT_SET
from somrl.plots.curves import robot_experiment_result_figure, sensitivity_result_figures
from somrl.report.robot import write_robot_experiment, write_sensitivity
from somrl.runner.robot import check_robot_experiment, noise_sensitivity, robot_configs, robot_experiment


def robot_config(version, units=8, check_memory=True, thesis_versions=True, **fields):
    return robot_configs((version,), units, fields, check_memory, thesis_versions)[version]
from somrl.store import ResultStore
from somrl.tasks import NO_NOISE, ROBOT_NOISE


def test_the_robot_build_is_the_16_bit_learner_and_versions_3_and_4_are_refused():
    c = robot_config(6)
    assert (c.arithmetic, c.word_size, c.log_every, c.log_length, c.units) == ("integer", 16, 5, 200, 8)
    assert robot_config(2, units=6, half_life=40).half_life == 40
    for v in (3, 4):
        # a fact about the thesis, separate from the measurement (version 3 at 8 units fits 32 KB)
        with pytest.raises(ValueError, match=r"version: the thesis ran versions 1, 2, 5, 6 on the robot \(§5.2, §6.3.3\), "
                                             rf"not {v}; thesis_versions=False runs it anyway$"):
            robot_config(v)
        assert robot_config(v, thesis_versions=False).version == v
    for trials, message in ((150.9, "trials: must be an integer >= 1, got 150.9"),
                            (40, "trials: the robot's runs need at least 50 trials")):
        with pytest.raises(ValueError, match=re.escape(message)):
            check_robot_experiment(trials=trials)
    with pytest.raises(ValueError, match=r"units: version 3 at 60 units does not fit the Handyboard"):
        robot_config(3, units=60, thesis_versions=False)
    assert robot_config(3, units=60, check_memory=False, thesis_versions=False).units == 60
    with pytest.raises(ValueError, match=r"units: version 6 at 60 units does not fit the Handyboard \(37,040 B"):
        robot_config(6, units=60)
    with pytest.raises(ValueError, match=r"config: unknown field\(s\) \['colour'\]"):
        robot_config(6, colour=1)


def test_the_experiment_runs_the_protocol_and_writes_its_files(tmp_path):
    exp = robot_experiment((6, 1), runs=2, trials=60, sim_runs=3, sim_trials=70, seed=4, threads=2)
    assert sorted(exp.robot) == [1, 6] and exp.task.name == "robot" and exp.task.noise == ROBOT_NOISE
    assert exp.robot[6].success.shape == (2, 60) and exp.simulation[6].success.shape == (3, 70)
    assert exp.background_task.name == "small-angles" and exp.configs[6].to_dict() == robot_config(6).to_dict()
    rows = exp.block_means()
    assert len(rows) == 2 * 2 * 6  # versions x runs x blocks of 10
    r = next(x for x in rows if x["version"] == 6 and x["run"] == 2 and x["first_trial"] == 11)
    assert r["robot_percent"] == 100 * exp.robot[6].success[1, 10:20].mean()
    assert r["simulation_percent"] == pytest.approx(100 * exp.simulation[6].success[:, 10:20].mean())
    paths = [robot_experiment_result_figure(exp, tmp_path, "svg"), *write_robot_experiment(exp, tmp_path)]
    assert [p.name for p in paths] == ["robot-experiment-v16.svg", "robot-experiment-v16-blocks.csv",
                                       "robot-experiment-v16.npz", "robot-experiment-v16.json"]
    with np.load(paths[2], allow_pickle=False) as z:
        np.testing.assert_array_equal(z["v6_robot_success"], exp.robot[6].success)
    meta = json.loads(paths[3].read_text())
    assert meta["task"]["name"] == "robot" and meta["configs"]["6"]["word_size"] == 16 and meta["seed"] == 4
    # threads never change a result
    sm = exp.summary()[6]
    assert sm["simulation_same_trials_last50_percent"] == pytest.approx(100 * exp.simulation[6].success[:, 10:60].mean())
    assert json.loads(paths[3].read_text(), parse_constant=lambda c: pytest.fail(f"{c} in the JSON"))
    again = robot_experiment((1, 6), runs=2, trials=60, sim_runs=3, sim_trials=70, seed=4, threads=1)
    np.testing.assert_array_equal(again.robot[6].lengths, exp.robot[6].lengths)
    np.testing.assert_array_equal(again.simulation[1].success, exp.simulation[1].success)


def test_with_a_store_the_experiment_resumes_and_reuses_its_batches(tmp_path):
    store = ResultStore(tmp_path / "store")
    first = robot_experiment((5,), runs=2, trials=50, sim_runs=2, sim_trials=50, store=store, threads=1)
    assert len(list((tmp_path / "store" / "cells").glob("*.npz"))) == 2
    counted = []
    second = robot_experiment((5,), runs=2, trials=50, sim_runs=2, sim_trials=50, store=store, threads=1,
                              progress=counted.append)
    assert counted == []  # nothing recomputed
    np.testing.assert_array_equal(first.robot[5].success, second.robot[5].success)
    direct = robot_experiment((5,), runs=2, trials=50, sim_runs=2, sim_trials=50, threads=1)
    np.testing.assert_array_equal(direct.robot[5].lengths, second.robot[5].lengths)


def test_the_sensitivity_computes_level_0_once_and_scales_each_default(tmp_path):
    counted = []
    s = noise_sensitivity((6,), ("jitter", "wheel_slip"), (0, 1, 4), runs=3, trials=20, seed=1, threads=2,
                          progress=counted.append)
    assert counted[-1] == (1 + 2 * 2) * 3  # (level 0 once + 2 sources x 2 levels) x 3 runs
    np.testing.assert_allclose(s.magnitudes["jitter"], [0, ROBOT_NOISE.jitter, 4 * ROBOT_NOISE.jitter])
    np.testing.assert_allclose(s.magnitudes["wheel_slip"], [0, 0.1, 0.4])
    assert s.rates["jitter"][6][0] == s.rates["wheel_slip"][6][0]  # the same noiseless batch
    assert s.rates["jitter"][6].shape == (3,) and s.intervals["jitter"][6].shape == (3, 2)
    # each level's rate and interval, from a batch run here on the robot task with that wheel slip alone
    from somrl.report import bootstrap_ci
    from somrl.runner import run_batch
    from somrl.tasks import robot

    for i, slip in enumerate((0.0, 0.1, 0.4)):
        r = run_batch(robot(NO_NOISE.replace(wheel_slip=slip)), robot_config(6), runs=3, trials=20, seed=1)
        per_run = 100 * r.success[:, -50:].mean(axis=1)
        assert s.rates["wheel_slip"][6][i] == pytest.approx(per_run.mean())
        np.testing.assert_allclose(s.intervals["wheel_slip"][6][i], bootstrap_ci(per_run))
    assert len(set(s.rates["wheel_slip"][6])) == 3  # levels that a mix-up would swap
    paths = [*sensitivity_result_figures(s, tmp_path), write_sensitivity(s, tmp_path)]
    assert [p.name for p in paths] == ["sensitivity-jitter.png", "sensitivity-wheel_slip.png", "sensitivity.csv"]
    assert len(paths[-1].read_text().splitlines()) == 1 + 2 * 3
    with pytest.raises(ValueError, match="source: unknown noise source"):
        noise_sensitivity((6,), ("bumps",), (0, 1), runs=1, trials=2)
    with pytest.raises(ValueError, match=r"noise.wheel_slip: must be a number in \[0, 0.9\]"):
        noise_sensitivity((6,), ("wheel_slip",), (0, 10), runs=1, trials=2)
    q = noise_sensitivity((2,), ("quantisation",), (0, 2), runs=1, trials=2)
    np.testing.assert_allclose(q.magnitudes["quantisation"], [0, 2 * 180 / 256])  # one A/D count, off by default
    assert ROBOT_NOISE.quantisation == 0


def test_robot_experiment_command_end_to_end(tmp_path, capsys):
    out = tmp_path / "rx"
    args = ["robot-experiment", "--learner-version", "6", "--runs", "2", "--trials", "50", "--sim-runs", "2",
            "--sim-trials", "50", "--out", str(out), "--no-progress"]
    assert main(args + ["--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["noise"] == ROBOT_NOISE.active and len(data["versions"]["6"]["robot_last50_percent"]) == 2
    assert (out / "robot-experiment-v6.png").stat().st_size > 1000
    assert main(args + ["--no-noise", "--noise", "jitter=2"]) == 0
    assert "version 6: robot runs, last 50 trials:" in capsys.readouterr().out
    meta = json.loads((out / "robot-experiment-v6.json").read_text())
    assert meta["task"]["sensor_noise"] == 2.0 and "noise" not in meta["task"]


@pytest.mark.parametrize("extra,message", [
    (["--learner-version", "3"], "-v/--learner-version: the thesis ran versions 1, 2, 5, 6 on the robot"),
    (["--units", "60"], "units: version 1 at 60 units does not fit the Handyboard"),
    (["--trials", "20"], "trials: the robot's runs need at least 50 trials"),
    (["--trials", "300", "--sim-trials", "100"], "--sim-trials: the simulated runs must cover the robot's 300 trials"),
    (["--noise", "battery=1"], "noise: unknown source(s) ['battery']"),
    (["--noise", "wheel_slip=2"], "noise.wheel_slip: must be a number in [0, 0.9]"),
    (["--noise", "jitter"], "--noise: expected SOURCE=VALUE"),
    (["--format", "gif"], "format: must be one of png, svg, pdf"),
    (["--runs", "0"], "runs: must be"),
    (["--set", "units=4"], "set: units cannot be overridden"),
    (["--sim-runs", "0"], "--sim-runs: must be an integer >= 1, got 0"),
    (["--sim-trials", "0"], "--sim-trials: must be an integer >= 1, got 0"),
])
def test_robot_experiment_bad_input_is_one_line_and_exit_2(tmp_path, capsys, extra, message):
    out = tmp_path / "rx"
    assert main(["robot-experiment", "--out", str(out), "--no-progress"] + extra) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err
    assert not out.exists()


def test_robot_sensitivity_command_end_to_end_and_bad_input(tmp_path, capsys):
    out = tmp_path / "rs"
    assert main(["robot-sensitivity", "--learner-version", "2", "--source", "positioning", "--levels", "0,2",
                 "--runs", "2", "--trials", "20", "--out", str(out), "--no-progress"]) == 0
    assert (out / "sensitivity-positioning.png").exists() and (out / "sensitivity.csv").exists()
    capsys.readouterr()
    for extra, message in ((["--levels", "0,x"], "levels: must be comma-separated numbers >= 0"),
                           (["--levels", "-1"], "levels: must be numbers >= 0, got [-1.0]"),
                           (["--levels", ","], "levels: must be numbers >= 0, got []"),
                           (["--source", "bumps"], "source: unknown noise source(s) ['bumps']; allowed: jitter, nonlinearity"),
                           (["--levels", "0,100"], "noise.jitter: must be a number in [0, 30] degrees"),
                           (["--learner-version", "4"], "-v/--learner-version: the thesis ran versions 1, 2, 5, 6 on the robot")):
        assert main(["robot-sensitivity", "--out", str(tmp_path / "bad"), "--no-progress"] + extra) == 2
        err = capsys.readouterr().err.strip()
        assert message in err and "\n" not in err
    assert not (tmp_path / "bad").exists()
    (tmp_path / "afile").write_text("")
    assert main(["robot-sensitivity", "--out", str(tmp_path / "afile" / "sub"), "--no-progress", "--runs", "1",
                 "--trials", "2", "--learner-version", "1", "--source", "jitter", "--levels", "0"]) == 2
    assert "out: cannot create" in capsys.readouterr().err


def test_the_robot_task_is_listed_and_exported(tmp_path, capsys):
    assert main(["tasks", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["robot"]["start_from"] == "cab-front" and data["robot"]["trials_per_run"] == 150
    assert main(["memory", "--learner-version", "6", "--task", "robot", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["config"]["word_size"] == ROBOT_SET["word_size"]
    assert NO_NOISE.active == {}
    assert subprocess.run([sys.executable, "-m", "somrl", "export-c", str(tmp_path / "c"), "--task", "robot"],
                          capture_output=True).returncode == 0
    assert (tmp_path / "c" / "somrl_learner.c").exists()
