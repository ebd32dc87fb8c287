"""`somrl calibrate`: a tiny study end to end, resumption, and refusals."""

import json

import pytest

from somrl.calibrate import SPACE_VERSION, StudySpec, point_from_params, score_point, suggest
from somrl.calibrate.space import BASELINES, TASK_READINGS
from somrl.calibrate.study import open_study, rescore, run_study
from somrl.cli import main
from somrl.learner import LearnerConfig

TINY = ["--case", "1", "--units", "4", "--versions", "1,6", "--runs", "2"]  # 2 cells


def test_tiny_calibration_end_to_end(tmp_path, capsys):
    study, report = tmp_path / "study.journal", tmp_path / "calibration.md"
    assert main(["calibrate", "--study", str(study), "--trials", "2", *TINY, "--no-progress"]) == 0
    out = capsys.readouterr()
    assert "trial 0: MAD" in out.err and "trial 1: MAD" in out.err
    best = out.out.splitlines()[-1]
    assert best.startswith("best: trial")
    config = json.loads(best.split("config ", 1)[1].split("; task", 1)[0])
    LearnerConfig(version=6, units=4, **config)  # the best point is a valid configuration
    # ... and it is the point of the trial with the lowest MAD, its number and MAD printed with it
    st, _ = open_study(study)
    number = int(best.split("best: trial ", 1)[1].split(",", 1)[0])
    done = [t for t in st.trials if t.state.name == "COMPLETE"]
    assert len(done) == 2 and st.trials[number].value == min(t.value for t in done)
    assert f"MAD {st.trials[number].value:.2f};" in best
    assert config == point_from_params(st.trials[number].params).config
    # resume: two more trials, one re-scored finalist, and the report
    assert main(["calibrate", "--study", str(study), "--trials", "1", "--rescore", "1", "--rescore-runs", "2",
                 "--report", str(report), "--no-progress"]) == 0
    text = report.read_text()
    assert f"search space `{SPACE_VERSION}`" in text and "3 complete" in text
    assert "Finalists re-scored on disjoint seeds" in text and "| 20000 |" in text
    st, spec = open_study(study)
    assert spec.cells == [(1, 4, 1), (1, 4, 6)] and [t.state.name for t in st.trials[:3]] == ["COMPLETE"] * 3
    # the first trials are the baselines: today's defaults, then the previous calibration's
    assert st.trials[0].params == BASELINES["one-trailer"][0] and st.trials[1].params == BASELINES["one-trailer"][1]
    assert [t.params["arithmetic"] for t in st.trials[:2]] == ["float", "float"]


def test_the_screen_score_is_the_mad_over_every_cell():
    spec = StudySpec.make((1,), (3, 4), (1, 2), 2, 7)
    sc = score_point(point_from_params(BASELINES["one-trailer"][0]), spec)
    target = spec.target_values
    assert set(sc.rates) == set(target)
    assert sc.mad == pytest.approx(sum(abs(sc.rates[k] - target[k]) for k in target) / 4)
    again = score_point(point_from_params(BASELINES["one-trailer"][0]), spec, threads=1)
    assert again.rates == sc.rates  # seeded: the same whatever the threads


def test_an_interrupted_trial_is_run_again(tmp_path):
    """A study killed mid-trial leaves that trial RUNNING in the journal; the next start fails it
    and queues its point again, so only the trial in progress is lost."""
    path = tmp_path / "s.journal"
    spec = StudySpec.make((1,), (3,), (1,), 1, 11)
    st, _ = open_study(path, spec)
    killed = st.ask()  # the first baseline, as a process killed during its runs would leave it
    suggest(killed, spec.scope)
    params = dict(killed.params)
    assert params["arithmetic"] == "float"
    st, _ = run_study(path, None, 2)
    complete = sorted((t for t in st.trials if t.state.name == "COMPLETE"), key=lambda t: t.datetime_complete)
    assert st.trials[0].state.name == "FAIL" and len(complete) == 2
    assert complete[0].params == params and complete[0].user_attrs["rerun"]  # the killed point, scored first


def test_an_interrupted_point_is_kept_when_no_trial_is_run(tmp_path):
    path = tmp_path / "s.journal"
    st, spec = open_study(path, StudySpec.make((1,), (3,), (1,), 1, 11))
    killed = st.ask()
    suggest(killed, spec.scope)
    run_study(path, None, 0)  # e.g. `somrl calibrate --rescore ...` with no new trials
    st, _ = open_study(path)
    waiting = [t for t in st.trials if t.state.name == "WAITING"]
    assert st.trials[0].state.name == "FAIL" and waiting[-1].system_attrs["fixed_params"] == killed.params


@pytest.mark.parametrize("fields, message", [
    ({"versions": (7,)}, "versions: must be among 1-6 (Table 5.1), got [7]"),
    ({"versions": ()}, "versions: must be among 1-6 (Table 5.1), got []"),
    ({"versions": (True,)}, "versions: must be among 1-6 (Table 5.1), got [True]"),
    ({"units": (1, 4)}, "units: must be integers >= 2, got [1, 4]"),
    ({"units": (4.0,)}, "units: must be integers >= 2, got [4.0]"),
])
def test_a_study_spec_checks_its_cells(fields, message):
    """A study file's spec is checked as it is read, so a version it holds is named as the study's
    versions, not as a learner's version (the CLI's -v)."""
    with pytest.raises(ValueError) as e:
        StudySpec(**{"cases": (1,), "units": (3,), "versions": (1,), "runs": 1, "seed": 11} | fields)
    assert str(e.value) == message


def test_refusals(tmp_path, capsys):
    study = tmp_path / "s.journal"
    assert main(["calibrate", "--study", str(study), "--trials", "1", *TINY, "--no-progress"]) == 0
    capsys.readouterr()

    def error(args):
        assert main(["calibrate", "--study", str(study), *args]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("somrl: error: ") and "\n" not in err and "Traceback" not in err
        return err

    assert "measures other runs than asked" in error(["--runs", "3"])
    assert "cases: one study fits one parameter set" in error(["--case", "1,3"])
    assert "seed: a re-score's must differ from the screening seed" in error(["--rescore", "1", "--rescore-seed", "10000"])
    assert "target: nope.csv is not a file" in error(["--target", "nope.csv"])
    assert error(["--rescore", "1", "--rescore-runs", "0"]).endswith("--rescore-runs: must be an integer >= 1, got 0")
    assert "seed: 0 is the report's seed" in error(["--case", "1", "--seed", "0"])
    # a study from another search space is refused, not mixed
    st, _ = open_study(study)
    st.set_user_attr("spec", {**st.user_attrs["spec"], "space": "somrl-space-0"})
    assert "was made with search space 'somrl-space-0'" in error(["--trials", "1"])
    garbage = tmp_path / "garbage.journal"
    garbage.write_text("not a journal\n")
    assert main(["calibrate", "--study", str(garbage)]) == 2
    assert "is not a somrl calibration study" in capsys.readouterr().err


def test_another_target_table(tmp_path):
    csv = tmp_path / "target.csv"
    csv.write_text("case,units_per_dim,v1,v2,v3,v4,v5,v6\n1,4,100,100,100,100,100,100\n")
    spec = StudySpec.make((1,), (4,), (1, 2), 1, 5, str(csv))
    assert spec.target_values == {(1, 4, 1): 100.0, (1, 4, 2): 100.0} and spec.target_name == "target.csv"
    sc = score_point(point_from_params(BASELINES["one-trailer"][0]), spec)
    assert sc.mad == pytest.approx(100 - (sc.rates[(1, 4, 1)] + sc.rates[(1, 4, 2)]) / 2)
    with pytest.raises(ValueError, match="target: .* has no value for case 1, 5 units, version 1"):
        StudySpec.make((1,), (5,), (1,), 1, 5, str(csv))


def test_a_study_can_hold_parameters_fixed(tmp_path, capsys):
    study = tmp_path / "int.journal"
    assert main(["calibrate", "--study", str(study), "--trials", "7", *TINY, "--fix", "arithmetic=integer",
                 "--fix", "word_size=16", "--no-progress"]) == 0
    st, spec = open_study(study)
    assert dict(spec.fixed) == {"arithmetic": "integer", "word_size": 16}
    done = [t for t in st.trials if t.state.name == "COMPLETE"]
    assert len(done) == 7 and all(t.params["arithmetic"] == "integer" and t.params["word_size"] == 16 for t in done)
    capsys.readouterr()
    assert main(["calibrate", "--study", str(tmp_path / "x.journal"), *TINY, "--fix", "gamma=1"]) == 2
    assert "fix: gamma: not a parameter of the search space" in capsys.readouterr().err


def test_a_study_can_start_from_another_studys_best_point(tmp_path, capsys):
    one = tmp_path / "one.journal"
    assert main(["calibrate", "--study", str(one), "--trials", "2", *TINY, "--no-progress"]) == 0
    st_one, _spec_one = open_study(one)
    best = min((t for t in st_one.trials if t.value is not None), key=lambda t: t.value)
    two = tmp_path / "two.journal"
    assert main(["calibrate", "--study", str(two), "--trials", "1", "--case", "3", "--units", "2", "--versions", "1",
                 "--runs", "1", "--start-from", str(one), "--no-progress"]) == 0
    st_two, spec_two = open_study(two)
    first = next(t for t in st_two.trials if t.state.name == "COMPLETE")
    assert spec_two.scope == "two-trailers"
    shared = {k: v for k, v in best.params.items() if k != "task_reading"}  # task readings are per scope
    assert {k: first.params[k] for k in shared} == shared  # the one-trailer winner, scored on case 3
    assert first.params["task_reading"] in TASK_READINGS["two-trailers"]
    assert first.params["two_trailer_start_angle"] == 6 and first.params["rig_update"] == "simultaneous"


def test_rescoring_keeps_its_results(tmp_path):
    path = tmp_path / "s.journal"
    run_study(path, StudySpec.make((1,), (3,), (2,), 1, 13), 2)
    first = rescore(path, 1, 1, 99)
    again = rescore(path, 1, 1, 99)  # stored, not run again
    assert [(n, s.mad) for n, s in first] == [(n, s.mad) for n, s in again]


@pytest.mark.parametrize("setting, message", [
    ("arithmetic=fixedpoint", "somrl: error: arithmetic: must be one of 'float', 'integer', got 'fixedpoint'"),
    ("input_resolution=0", "somrl: error: input_resolution: must be a finite number > 0 (input units per degree), got 0"),
])
def test_train_refuses_bad_arithmetic_settings_in_one_line(setting, message, capsys):
    assert main(["train", "--runs", "1", "--trials", "1", "--set", setting, "--no-progress"]) == 2
    assert capsys.readouterr().err.strip() == message


def test_train_runs_the_integer_build(capsys):
    assert main(["train", "--runs", "2", "--trials", "20", "--units", "4", "--set", "arithmetic=integer",
                 "--set", "input_resolution=4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["config"]["arithmetic"] == "integer" and out["config"]["input_resolution"] == 4


@pytest.mark.slow
def test_kill_9_during_a_trial_loses_only_that_trial(tmp_path):
    """A real `somrl calibrate` process killed mid-trial (SIGKILL): the journal still loads, the
    finished trials are kept, and the next run scores the interrupted point first."""
    import os
    import signal
    import subprocess
    import sys
    import time

    study = tmp_path / "k.journal"
    args = [sys.executable, "-m", "somrl", "calibrate", "--study", str(study), "--case", "2", "--units", "10",
            "--versions", "3,4", "--runs", "16", "--no-progress"]  # seconds per trial
    assert subprocess.run(args + ["--trials", "1"], capture_output=True).returncode == 0
    proc = subprocess.Popen(args + ["--trials", "3"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 120
        while time.time() < deadline:  # wait until the second trial is running
            st, _ = open_study(study)
            if any(t.state.name == "RUNNING" for t in st.trials):
                break
            time.sleep(0.2)
        else:
            pytest.fail("the study never started a second trial")
        time.sleep(0.2)
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    st, _ = open_study(study)
    running = [t for t in st.trials if t.state.name == "RUNNING"]
    assert [t.state.name for t in st.trials].count("COMPLETE") >= 1 and len(running) == 1
    killed = running[0].params
    assert subprocess.run(args + ["--trials", "1"], capture_output=True).returncode == 0
    st, _ = open_study(study)
    assert st.trials[running[0].number].state.name == "FAIL"
    reruns = [t for t in st.trials if t.user_attrs.get("rerun")]
    assert len(reruns) == 1 and reruns[0].params == killed


def test_every_task_reading_of_the_space_is_a_reading_of_its_scopes_tasks():
    from somrl.calibrate.space import SCOPES, Point
    from somrl.calibrate.study import _task

    for scope, readings in TASK_READINGS.items():
        assert readings, scope
        for name, reading in readings.items():
            for case in SCOPES[scope]:
                task = _task(case, Point(task={"success_test": "bumper"} | reading,
                                         two_trailer_start_angle=5.0 if case == 3 else None))
                for field, value in reading.items():
                    assert getattr(task, field) == value, (scope, name, field)
