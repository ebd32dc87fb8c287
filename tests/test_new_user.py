"""What a new user hit, each fixed: one line and exit 2 (or the expected output), nothing lost."""

import pytest

from somrl.cli import main

TINY = ["--case", "1", "--units", "4", "--versions", "1,6", "--runs", "2"]  # 2 cells


def test_calibrate_makes_the_study_folder_and_leaves_no_lock_file(tmp_path, capsys):
    study = tmp_path / "results" / "one-trailer.journal"
    assert main(["calibrate", "--study", str(study), "--trials", "1", *TINY, "--no-progress"]) == 0
    assert study.is_file() and study.stat().st_size > 0
    assert sorted(p.name for p in study.parent.iterdir()) == ["one-trailer.journal"]
    (tmp_path / "afile").write_text("")
    assert main(["calibrate", "--study", str(tmp_path / "afile" / "s.journal"), *TINY]) == 2
    assert "study: cannot create the folder" in capsys.readouterr().err


def test_ctrl_c_in_calibrate_says_what_was_kept(tmp_path, capsys, monkeypatch):
    import somrl.calibrate.study as study_module

    study = tmp_path / "s.journal"
    assert main(["calibrate", "--study", str(study), "--trials", "1", *TINY, "--no-progress"]) == 0
    capsys.readouterr()

    def interrupted(*args, **kwargs):  # Ctrl-C during a trial's runs
        raise KeyboardInterrupt

    monkeypatch.setattr(study_module, "score_point", interrupted)
    assert main(["calibrate", "--study", str(study), "--trials", "1", "--no-progress"]) == 130
    err = capsys.readouterr().err
    assert f"interrupted: the finished trials are kept in {study}; the same command resumes" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.journal"]
    # a new study interrupted before its first trial leaves nothing behind
    new = tmp_path / "new.journal"
    assert main(["calibrate", "--study", str(new), "--trials", "1", *TINY, "--no-progress"]) == 130
    assert "no trial finished; the same command starts again" in capsys.readouterr().err
    assert not new.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["s.journal"]


@pytest.mark.slow  # waits out the engine's timeout
def test_a_scheduler_that_is_not_dask_is_one_line_within_the_timeout(tmp_path, capsys):
    import http.server
    import threading
    import time

    pytest.importorskip("distributed")
    class Quiet(http.server.BaseHTTPRequestHandler):
        def log_message(self, *args):
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        start = time.monotonic()
        code = main(["reproduce", "--out", str(tmp_path / "g"), "--engine", "dask", "--scheduler",
                     f"tcp://127.0.0.1:{server.server_address[1]}", "--no-progress"])
        elapsed = time.monotonic() - start
    finally:
        server.shutdown()
    err = capsys.readouterr().err.strip()
    assert code == 2 and "\n" not in err and err.startswith("somrl: error: scheduler:"), err
    assert elapsed < 12.0  # the engine's 10 s, and the start-up around it
    assert not (tmp_path / "g").exists()


def _two_grids(tmp_path):
    """A store holding two cells at one position (the same grid with two half-lives)."""
    from somrl.runner.grid import grid_requests, run_grid
    from somrl.store import ResultStore

    store = ResultStore(tmp_path / "s")
    for over in (None, {"half_life": 10}):
        run_grid(store, grid_requests([1], [2], [1], runs=2, seed=0, trials=60, overrides=over), threads=1)
    return tmp_path / "s"


def test_plot_curves_refuses_a_store_with_two_cells_at_one_position(tmp_path, capsys):
    store = _two_grids(tmp_path)
    assert main(["plot", "curves", str(store), "--case", "1", "--units", "2", "--out", str(tmp_path / "c.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert "two cells for case 1, 2 units, version 1" in err and "\n" not in err
    assert not (tmp_path / "c.png").exists()


def test_report_refuses_a_thesis_file_that_is_not_a_thesis_table(tmp_path, capsys):
    from somrl.runner.grid import grid_requests, run_grid
    from somrl.store import ResultStore

    run_grid(ResultStore(tmp_path / "s"), grid_requests([1], [2], [1], runs=2, seed=0, trials=60), threads=1)
    assert main(["report", str(tmp_path / "s"), "--out", str(tmp_path / "r"), "--no-curves"]) == 0
    before = (tmp_path / "r" / "report.md").read_text()
    capsys.readouterr()
    (tmp_path / "result.json").write_text('{"task": "small-angles", "ultimate_success_rate": 50.0}\n')
    assert main(["report", str(tmp_path / "s"), "--out", str(tmp_path / "r"), "--no-curves",
                 "--thesis", str(tmp_path / "result.json")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("somrl: error: thesis:") and "is not a table of rates in the thesis CSV layout" in err
    assert (tmp_path / "r" / "report.md").read_text() == before  # not overwritten with less


def test_compare_defaults_to_what_the_install_can_run(monkeypatch):
    from somrl.peers import deep
    from somrl.runner.compare import DEFAULT_METHODS, check_methods, runnable_defaults

    monkeypatch.setattr(deep, "baselines_available", lambda: False)
    kept, left = runnable_defaults()
    assert left == ["dqn", "ppo"] and kept == [m for m in DEFAULT_METHODS if m not in ("dqn", "ppo")]
    with pytest.raises(ValueError, match="methods: dqn and ppo need stable-baselines3"):
        check_methods(["v6", "ppo"])
    monkeypatch.setattr(deep, "baselines_available", lambda: True)
    assert runnable_defaults() == (list(DEFAULT_METHODS), [])


def test_a_budget_below_500_has_no_ultimate_after_500(tmp_path, capsys):
    import json

    assert main(["compare", "--task", "small-angles", "--methods", "v2,boxes", "--runs", "2", "--budget", "60",
                 "--out", str(tmp_path / "c"), "--no-progress", "--json", "--threads", "1"]) == 0
    data = json.loads(capsys.readouterr().out)
    for m in ("v2", "boxes"):
        assert data["methods"][m]["ultimate_iqm"] is None  # n/a, not the last 50 of 60 trials
    table = _one(tmp_path / "c", "compare-small-angles", "md").read_text()
    assert "| n/a |" in table and "last 50 trials (IQM, %)" in table


def test_the_log_progress_line_ends_at_what_was_done(capsys):
    from somrl.cli import _LineProgress

    bar = _LineProgress(every=3600.0)  # no line on time: only the finished and the last states
    with bar:
        job = bar.add_task("small-angles, version 6, 6 units/input: runs", total=20)
        bar.update(job, completed=1)
        for n in range(2, 21):
            bar.update(job, completed=n)
        other = bar.add_task("cells", total=None)
        bar.update(other, completed=7)
    lines = capsys.readouterr().err.strip().splitlines()
    assert [ln.split(" (")[0] for ln in lines] == [
        "small-angles, version 6, 6 units/input: runs: 0/20",  # what starts, also before its first update
        "small-angles, version 6, 6 units/input: runs: 20/20", "cells: 0", "cells: 7"]


def test_the_log_progress_says_it_is_still_working_through_a_long_silence(capsys):
    import time

    from somrl.cli import _LineProgress

    with _LineProgress(every=0.2) as bar:
        job = bar.add_task("ceilings", total=3)
        time.sleep(0.7)  # one long piece of work, no update
        bar.update(job, completed=1)
    lines = [ln.split(" (")[0] + (" still" if "still working" in ln else "") for ln in
             capsys.readouterr().err.strip().splitlines()]
    assert lines[0] == "ceilings: 0/3" and "ceilings: 0/3 still" in lines and lines[-1] == "ceilings: 1/3"


def test_a_stored_computation_shows_its_total_of_runs(tmp_path, capsys):
    from somrl.cli import _LineProgress
    from somrl.cli.output import _RunCount
    from somrl.learner import LearnerConfig
    from somrl.runner.engines import run_many

    with _LineProgress(every=3600.0) as bar:
        count = _RunCount(bar, "runs")
        run_many([("small-angles", LearnerConfig(version=1, units=4), 3, 5, 0),
                  ("small-angles", LearnerConfig(version=2, units=4), 2, 5, 0)], threads=1, progress=count)
    lines = [ln.split(" (")[0] for ln in capsys.readouterr().err.strip().splitlines()]
    assert lines[0] == "runs: 0" and lines[-1] == "runs: 5/5"


def test_the_probe_names_the_regions_its_policy_letters_stand_for():
    from somrl.learner import Agent
    from somrl.runner.probe import policy_key, policy_label
    from somrl.tasks import TASKS

    task = TASKS["small-angles"]
    key = policy_key(task)
    assert key.endswith("1: hitch- goal-; 2: hitch- goal+; 3: hitch+ goal-; 4: hitch+ goal+")
    agent = Agent(version=1, units=2, task=task, seed=0)  # the regions the letters are in the order of
    assert agent.units_of([(-0.5, -0.5), (-0.5, 0.5), (0.5, -0.5), (0.5, 0.5)]).tolist() == [0, 1, 2, 3]
    assert policy_label(0b0010, 2) == "LRLL"  # region 2 (hitch- goal+) steers right
    assert policy_key(TASKS["two-trailers"]).split("; ")[1] == "2: hitch_1- hitch_2- goal+"


def test_plot_sizes_without_version_1_draws_its_legend_where_there_is_a_line(tmp_path):
    import warnings

    from somrl.plots.curves import sizes_figure
    from somrl.report.tables import CellSummary

    summary = {(1, u, 5): CellSummary(1, u, 5, 2, 40.0 + u, (30.0, 50.0), 3.2) for u in (2, 3)}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # matplotlib's "No artists with labels found" would fail this
        path = sizes_figure(summary, 1, tmp_path / "sizes.svg", thesis={(1, 2, 5): 3.2, (1, 3, 5): 2.2})
    svg = path.read_text()
    assert svg.count('<g id="legend_') == 1  # one legend box, on the version 5 panel


@pytest.mark.parametrize("assignment, message", [
    ("hitch_limit=abc", "hitch_limit: must be in (0, 180] degrees, got 'abc'"),
    ("goal_limit=abc", "goal_limit: must be in (0, 180] degrees or None, got 'abc'"),
    ("target_radius=big", "target_radius: must be a finite positive number of inches, got 'big'"),
    ("target_radius=null", "target_radius: must be a finite positive number of inches, got None"),
    ("target_radius=[1]", "target_radius: must be a finite positive number of inches, got (1,)"),
    ("target_radius=true", "target_radius: must be a finite positive number of inches, got True"),
    ("rig=5", "rig: must be a somrl.rig.Rig (on the command line, a JSON mapping of its fields), got 5"),
    ('rig={"lengths": [7, 11]}', "rig: missing field(s) ['name']"),
    ('rig={"name": "r", "lengths": [7, 11], "r": "a"}', "r: must be in (0, 7) inches, got 'a'"),
    ("distance_range=abc", "distance_range: must be a pair [low, high] of numbers (inches), got 'abc'"),
    ("distance_range=[1]", "distance_range: must be a pair [low, high] of numbers (inches), got (1,)"),
    ('hitch_angle_ranges=[[1, "a"]]', "hitch_angle_ranges[1]: must be a pair [low, high] of numbers (degrees)"),
    ("case=abc", "case: must be 0 (a task outside Tables 5.2-5.4), 1, 2 or 3, got 'abc'"),
    ("case=7", "case: must be 0 (a task outside Tables 5.2-5.4), 1, 2 or 3, got 7"),
    ("trials=true", "trials: must be an integer >= 1, got True"),
    ("max_steps=2.5", "max_steps: must be an integer >= 1 or None, got 2.5"),
    ("success_test=[1]", "success_test: must be 'bumper' or 'point', got (1,)"),
])
def test_a_task_set_of_the_wrong_type_is_one_line_naming_the_field(assignment, message, capsys):
    assert main(["train", "--runs", "1", "--trials", "1", "--no-progress", "--task-set", assignment]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_a_task_set_rig_as_json_builds_the_rig(capsys):
    from somrl.cli.options import _task

    t = _task("small-angles", ['rig={"name": "long", "lengths": [7, 12]}'])
    assert t.rig.lengths == (7.0, 12.0) and t.rig.name == "long" and t.rig.r == 0.25


def _store_with_one_cell(path):
    assert main(["reproduce", "--out", str(path), "--case", "1", "--units", "4", "--versions", "1", "--runs", "1",
                 "--trials", "60", "--no-progress"]) == 0


@pytest.mark.parametrize("command", [
    ["train", "--runs", "1", "--trials", "1", "--no-progress", "--save", "{ro}/system.npz"],
    ["tune", "--method", "boxes", "--budget", "1", "--runs", "1", "--trials", "60", "--no-progress",
     "--out", "{ro}/tuned.json"],
    ["tune", "--method", "boxes", "--budget", "1", "--runs", "1", "--trials", "60", "--no-progress",
     "--study", "{ro}/tuning.journal"],
    ["calibrate", "--study", "{ro}/c.journal", "--trials", "1", *TINY, "--no-progress"],
    ["ceiling", "--units", "2", "--quick", "--no-progress", "--markdown", "{ro}/ceilings.md"],
    ["ceiling", "--units", "2", "--quick", "--no-progress", "--out", "{ro}"],
    ["ceiling", "--units", "2", "--quick", "--no-progress", "--out", "{ro}/new/ceilings"],
    ["reproduce", "--out", "{ro}", *TINY, "--no-progress"],
    ["report", "{store}", "--out", "{ro}", "--no-curves"],
    ["report", "{ro_store}", "--no-curves"],
    ["report", "{store}", "--out", "{ro}/afile", "--no-curves"],
    ["plot", "trajectory", "--task", "small-angles", "--learner-version", "1", "--units", "4", "--out", "{ro}/t.png"],
    ["export-c", "{ro}/c", "--learner-version", "6", "--units", "4"],
    ["compare", "--methods", "boxes", "--runs", "1", "--budget", "60", "--no-progress", "--out", "{ro}"],
    ["robot-experiment", "--runs", "1", "--trials", "60", "--no-progress", "--out", "{ro}"],
])
def test_a_folder_that_cannot_be_written_to_is_one_line_before_the_work(command, tmp_path, capsys, monkeypatch):
    """A read-only folder (the check is somrl.files._writable, os.access as any user but root sees it, so
    the test holds under root too) is refused in one line, exit 2, and nothing is written or computed."""
    import somrl.files

    ro = tmp_path / "ro"
    ro.mkdir()
    (ro / "afile").write_text("")  # an existing file where a folder is asked for
    store = tmp_path / "store"
    if "{store}" in command or "{ro_store}" in command:
        _store_with_one_cell(store)
        capsys.readouterr()
    read_only = {ro.resolve(), (store.resolve() if "{ro_store}" in command else None)}
    monkeypatch.setattr(somrl.files, "_writable", lambda folder: folder.resolve() not in read_only)
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    argv = [a.format(ro=ro, store=store, ro_store=store) for a in command]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert ("not writable" in err or "exists and is not a folder" in err) and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before


def _interrupt(*args, **kwargs):
    raise KeyboardInterrupt


def test_ctrl_c_in_train_and_compare_says_so_and_exits_130(tmp_path, capsys, monkeypatch):
    import somrl.runner.batch
    import somrl.runner.compare

    monkeypatch.setattr(somrl.runner.batch, "run_job", _interrupt)
    assert main(["train", "--runs", "1", "--trials", "1", "--no-progress"]) == 130
    assert capsys.readouterr().err.strip() == "somrl: interrupted"
    monkeypatch.setattr(somrl.runner.compare, "compare", _interrupt)
    assert main(["compare", "--methods", "boxes", "--runs", "1", "--budget", "60", "--no-progress",
                 "--out", str(tmp_path / "c")]) == 130
    assert capsys.readouterr().err.strip() == (f"interrupted: the finished batches are kept in {tmp_path / 'c' / 'store'}; "
                                               f"the same command resumes")


def test_ctrl_c_in_ceiling_says_how_many_ceilings_out_keeps(tmp_path, capsys, monkeypatch):
    import somrl.runner.ceiling as ceiling_module

    real = ceiling_module.find_ceiling
    calls = []

    def second_interrupted(*args, **kwargs):  # Ctrl-C while the second ceiling is searched for
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(ceiling_module, "find_ceiling", second_interrupted)
    out = tmp_path / "ceilings"
    argv = ["ceiling", "--units", "2-3", "--quick", "--no-progress", "--out", str(out)]
    assert main(argv) == 130
    err = capsys.readouterr().err.strip()
    assert err == f"interrupted: 1 of 2 ceilings are kept in {out}; the same command resumes with the others"
    assert len(list(out.glob("*.json"))) == 1


def test_a_study_with_a_cut_last_record_is_repaired_before_anything_is_appended(tmp_path, capsys):
    import json

    study = tmp_path / "s.journal"
    assert main(["calibrate", "--study", str(study), "--trials", "2", *TINY, "--no-progress"]) == 0
    whole = study.read_bytes()
    last = whole[:-1].rfind(b"\n") + 1  # the last record: trial 1's end
    study.write_bytes(whole[:-40])  # a write cut off
    records = whole[:last].count(b"\n")
    capsys.readouterr()
    assert main(["calibrate", "--study", str(study), "--trials", "1", "--no-progress"]) == 0
    out, err = capsys.readouterr()
    assert err.strip().splitlines()[0] == (f"somrl: repaired: study: {study} ended in a cut record "
                                           f"({len(whole) - 40 - last} bytes of an interrupted write); it was "
                                           f"dropped, and the study's {records} whole records kept")
    assert "trial 0: MAD" not in out and "best: trial 0" in out  # trial 0 kept, read back from the file
    assert study.read_bytes().startswith(whole[:last])  # nothing before the cut record changed
    for line in study.read_bytes().splitlines():  # and every record whole after the new trial
        json.loads(line)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.journal"]


def test_a_study_with_a_damaged_record_is_refused_and_left_as_it_is(tmp_path, capsys):
    study = tmp_path / "s.journal"
    assert main(["calibrate", "--study", str(study), "--trials", "1", *TINY, "--no-progress"]) == 0
    lines = study.read_bytes().splitlines(keepends=True)
    lines[2] = lines[2][:10] + b"\n"
    damaged = b"".join(lines)
    study.write_bytes(damaged)
    capsys.readouterr()
    assert main(["calibrate", "--study", str(study), "--trials", "1", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"somrl: error: study: {study} line 3 is not a journal record (") and "\n" not in err
    assert err.endswith("the file is left as it is")
    assert study.read_bytes() == damaged


@pytest.mark.parametrize("argv, said, unsaid", [
    (["export-c", "{tmp}/c", "--learner-version", "3"], "-v/--learner-version: the thesis ran versions 1, 2, 5, 6",
     "error: version:"),
    (["export-c", "{tmp}/c", "--learner-version", "3"], "not 3; --any-version runs it anyway", "thesis_versions"),
    (["robot-experiment", "--out", "{tmp}/r", "-v", "4", "--no-progress"], "--any-version runs it anyway",
     "export-c"),
    (["export-c", "{tmp}/c", "--units", "40"], "--no-memory-check skips this check", "check_memory"),
    (["robot-experiment", "--out", "{tmp}/r", "--units", "60", "--no-progress"], "--no-memory-check skips",
     "export-c"),
    (["train", "-v", "9"], "somrl: error: -v/--learner-version: must be an integer 1-6 (Table 5.1), got 9", None),
    (["ceiling", "--learner-version", "4", "--no-progress"],
     "-v/--learner-version: the ceiling is defined for the fixed partition of versions 1-2", None),
    (["compare", "--methods", "v6", "--set", "v6.tunde=1", "--out", "{tmp}/c"], "unknown field(s) ['tunde'] of v6;",
     "hougen"),
    (["train", "--set", "foo=3"], "set: unknown field(s) ['foo']; allowed: arithmetic,", "units"),
    (["train", "--set", "foo=3"], "set: unknown field(s) ['foo']; allowed: arithmetic,", "version"),
])
def test_the_command_line_names_its_flags_and_methods_not_pythons(argv, said, unsaid, tmp_path, capsys):
    assert main([a.format(tmp=tmp_path) for a in argv]) == 2
    err = capsys.readouterr().err
    assert said in err and len(err.strip().splitlines()) == 1
    if unsaid is not None:
        assert unsaid not in err
    assert not list(tmp_path.iterdir())


def test_train_on_the_task_boxes_says_their_lattice_and_what_success_is_on_a_pole(capsys):
    assert main(["train", "--task", "cart-pole", "--set", "boxes=task", "--runs", "2", "--trials", "5",
                 "--no-progress"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "the task's boxes, 3 x 3 x 6 x 3 = 162 units, 2 runs of 5 trials" in out and "units/dim" not in out
    assert ("a trial succeeds when it balances the pole for 100,000 steps (the task's trial_cap); 0 of 2 runs had "
            "a success within 5 trials. The thesis's rule learns here from failure alone") in out
    assert main(["train", "--runs", "1", "--trials", "5", "--no-progress"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "6 units/input, 1 runs of 5 trials" in out and "balances the pole" not in out
    assert "a trial succeeds when the rear bumper comes within 3 in of the goal" in out  # the plant's own words
    assert main(["train", "--task", "acrobot-v1", "--runs", "1", "--trials", "3", "--no-progress"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "a trial succeeds when the tip swings above the bar within the time limit" in out
    assert "pole" not in out and "goal" not in out


def test_tune_runs_on_the_engine_asked_for(capsys, monkeypatch):
    from somrl.calibrate import tuning
    from somrl.runner.engines import LocalEngine

    assert main(["tune", "--method", "boxes", "--budget", "1", "--engine", "nope"]) == 2
    assert capsys.readouterr().err.strip() == "somrl: error: engine: must be one of local, dask, got 'nope'"
    seen = []
    real = tuning.tune
    monkeypatch.setattr(tuning, "tune", lambda *a, **kw: seen.append(kw["engine"]) or real(*a, **kw))
    assert main(["tune", "--method", "boxes", "--budget", "1", "--runs", "1", "--trials", "60", "--engine", "local",
                 "--threads", "1", "--no-progress"]) == 0
    assert len(seen) == 1 and isinstance(seen[0], LocalEngine)


def test_a_compared_version_shows_the_fields_set_on_it(tmp_path, capsys):
    import json

    out = tmp_path / "c"
    assert main(["compare", "--task", "small-angles", "--methods", "v6", "--set", "v6.half_life=50", "--settings",
                 "published", "--runs", "1", "--budget", "60", "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    data = json.loads(_one(out, "compare-small-angles", "json").read_text())
    assert data["methods"]["v6"]["description"].endswith("units/input (half_life=50)")
    from somrl.learner import LearnerConfig

    assert LearnerConfig(version=6, units=9).describe() == "version 6, 9 units/input"  # the thesis's calibration


def test_tune_makes_the_folders_of_its_out_file_as_of_its_study(tmp_path, capsys):
    """tune --out and --study both make their missing folders; where one cannot be made, one line, exit 2,
    before any setting is scored, and nothing is made."""
    args = ["tune", "--method", "boxes", "--budget", "1", "--runs", "1", "--trials", "60", "--no-progress"]
    out, study = tmp_path / "a" / "b" / "r.json", tmp_path / "c" / "s.journal"
    assert main([*args, "--out", str(out), "--study", str(study)]) == 0
    assert out.is_file() and study.is_file()
    (tmp_path / "afile").write_text("")
    before = sorted(tmp_path.rglob("*"))
    capsys.readouterr()
    assert main([*args, "--out", str(tmp_path / "afile" / "x" / "r.json")]) == 2
    err = capsys.readouterr().err
    assert f"out: cannot create the folder {tmp_path / 'afile' / 'x'} ({tmp_path / 'afile'} is a file)" in err, err
    assert len(err.strip().splitlines()) == 1 and sorted(tmp_path.rglob("*")) == before


def test_a_commands_version_is_the_learners_and_somrl_version_the_packages(capsys):
    """`-v`/`--learner-version` is Table 5.1's version; `somrl --version` the package's; a command given
    `--version` is told which is which, in one line, exit 2."""
    assert main(["--version"]) == 0 and capsys.readouterr().out.startswith("somrl ")
    assert main(["train", "--version", "6", "--runs", "1", "--trials", "1", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == ("somrl: error: --version: a command's learning-system version (Table 5.1) is "
                           "-v/--learner-version; somrl's own version is `somrl --version`"), err
    assert main(["memory", "--learner-version", "6", "--units", "4", "--task", "small-angles"]) == 0
    assert main(["memory", "-v", "6", "--units", "4", "--task", "small-angles"]) == 0


def _repeatable_options():
    """(command path, option, the command's required arguments) for every repeatable option of the CLI."""
    import typer

    from somrl.cli.app import app

    fills = {"method": "v6", "out": "{tmp}/out", "study": "{tmp}/study.jsonl"}
    suffix = {("plot", "animate"): ".gif", ("plot", "trajectory"): ".png", ("plot", "partitions"): ".png"}

    def walk(group, path):
        for name, cmd in group.commands.items():
            if hasattr(cmd, "commands"):
                yield from walk(cmd, (*path, name))
            else:
                yield (*path, name), cmd

    for path, cmd in walk(typer.main.get_command(app), ()):
        required = []
        for q in cmd.params:
            if q.required:
                value = fills.get(q.name, "{tmp}/" + q.name) + suffix.get(path, "")
                required += [value] if q.param_type_name == "argument" else [q.opts[0], value]
        if any(q.name == "no_progress" for q in cmd.params):
            required.append("--no-progress")
        for p in cmd.params:
            if p.param_type_name == "option" and p.multiple:
                yield pytest.param(path, p.opts[0], required, id=" ".join((*path, p.opts[0])))


@pytest.mark.parametrize("path, option, required", list(_repeatable_options()))
def test_every_repeatable_option_refuses_a_bad_value_naming_it_not_as_a_tuple(path, option, required, tmp_path,
                                                                                capsys):
    """A repeatable option arrives as a sequence; its error names the value given, never Python's tuple of
    them (a new user once read "got ('tunde',)")."""
    assert main([*path, *(a.format(tmp=tmp_path) for a in required), option, "tunde"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("somrl: error: ")
    assert "('tunde',)" not in err
    assert "tunde" in err or "Invalid value for" in err  # the value named, or click's own type error
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("library, cli", [
    ("version: must be an integer 1-6 (Table 5.1), got 9", "-v/--learner-version: must be an integer 1-6 (Table 5.1), got 9"),
    ("hitch_angles[1]: must be a finite number in [-15, 15] degrees, got 20.0",
     "--hitch-angles[1]: must be a finite number in [-15, 15] degrees, got 20.0"),
    ("goal_angle: must be a finite number", "--goal-angle: must be a finite number"),
    ("units: v3 does not fit; check_memory=False skips this check", "units: v3 does not fit; --no-memory-check skips this check"),
    ("versions: must be among 1-6", "versions: must be among 1-6"),  # calibrate's --versions: said as it is
    ("max_steps: must be an integer >= 1 or None", "max_steps: must be an integer >= 1 or None"),  # also a task field
    ("task: unknown task 'version'", "task: unknown task 'version'"),  # a word inside a message is left alone
    ("no field prefix at all", "no field prefix at all"),
])
def test_the_cli_says_a_library_argument_as_its_flag(library, cli):
    from somrl.cli.app import say_flags

    assert say_flags(library) == cli


def _one(folder, stem, ext):
    """The one comparison file ``<stem>-<request digest>.<ext>`` in ``folder``."""
    found = sorted(folder.glob(f"{stem}-*.{ext}"))
    assert len(found) == 1, found
    return found[0]


def test_the_first_train_output_explains_itself(capsys):
    """somrl train says the task in one line, the settings that differ from the task's set, the thesis's value
    beside ours, what a trial and the columns are, and a next command."""
    assert main(["train", "--runs", "2", "--trials", "50"]) == 0
    out = capsys.readouterr().out
    assert "the task: One trailer from small angles" in out
    assert "settings: the task's calibrated set" in out
    assert "; the thesis (Table 5.2, version 6, 6 units): 93.00 %" in out
    assert "a trial is one attempt from a random start until it succeeds or fails" in out
    assert "next: somrl train --task large-angles" in out
    assert main(["train", "--runs", "2", "--trials", "50", "-u", "4", "--set", "half_life=40"]) == 0
    out = capsys.readouterr().out
    assert "settings changed from the task's calibrated set: units=4, half_life=40" in out
    assert "the thesis (Table 5.2, version 6, 4 units): 47.26 %" in out
    assert main(["train", "--runs", "2", "--trials", "50", "--task-set", "target_radius=1.5"]) == 0
    assert "the thesis (Table" not in capsys.readouterr().out  # another task than the thesis's, as somrl reads it


def test_report_prints_its_headline(tmp_path, capsys):
    store = tmp_path / "g"
    assert main(["reproduce", "--out", str(store), *TINY, "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["report", str(store), "--no-curves"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("Table 5.2: 2 cells, ours ") and "a MAD of " in out[0]
    assert out[1].startswith("claims of Chapter 6: ")
    assert out[2].startswith("written (2 files")  # table-5.2.csv and report.md


def test_tune_refuses_before_its_progress_line(capsys):
    assert main(["tune", "--method", "boxes", "--seed", "0"]) == 2
    err = capsys.readouterr().err
    one = "somrl: error: seed: 0 is the seed of the comparison's table; tune on another (default 1)"
    assert err.strip().splitlines() == [one]


def test_list_readings_names_the_shipped_tasks_values(capsys):
    assert main(["ceiling", "--list-readings"]) == 0
    out = capsys.readouterr().out
    assert "[the text's first reading: 1.5; the shipped tasks: small-angles 3, large-angles 3]" in out
    assert "[the text's first reading: 6; the shipped tasks: two-trailers 5]" in out


def test_the_memory_tables_title_is_one_line(capsys):
    assert main(["memory", "--learner-version", "6", "--units", "8", "--task", "small-angles"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first == "version 6, 8 units/dim, small-angles (2 inputs), 16-bit words"


def test_a_progress_line_in_a_log_does_not_wrap_and_says_the_time_left(capsys):
    from somrl.cli.output import _LineProgress

    with _LineProgress(every=0) as bar:
        bar._clock, bar._start = (lambda: 0.0), 0.0
        job = bar.add_task("small-angles, version 6 (indexed partitioning, cooperative response learning), "
                           "6 units/input: runs", total=40)
        bar._clock = lambda: 10.0  # 10 s later, a quarter done
        bar.update(job, completed=10)
    lines = capsys.readouterr().err.strip().splitlines()
    assert any(ln.endswith("runs: 10/40 (10 s, about 30 s left)") and ln.startswith("small-angles, version 6")
               for ln in lines), lines


def test_a_number_prints_one_way(capsys):
    from somrl.fields import describe_fields, show_number

    assert [show_number(v) for v in (130000.0, 130000, 2.5, 1 / 3, 1e20, -3.0)] == [
        "130000", "130000", "2.5", "0.3333", "1e+20", "-3"]
    assert describe_fields({"saturation": 130000.0, "half_life": 2.0, "decay": 0.9867}) == \
        "saturation=130000, half_life=2, decay=0.9867"


def test_the_cart_pole_comparison_figure_draws_no_80_percent_line(tmp_path, monkeypatch):
    from somrl.plots import curves
    from somrl.runner.compare import compare
    from somrl.tasks import get_task

    drawn = {}
    monkeypatch.setattr(curves, "comparison_figure", lambda *a, **kw: drawn.setdefault(a[1].stem, kw["threshold"]))
    for task in ("cart-pole", "small-angles"):
        c = compare(get_task(task), ["v2"], {"v2": 1}, {"v2": 60 if task == "small-angles" else 3}, 0,
                    settings=("published",))
        curves.comparison_result_figure(c, tmp_path)
    assert sorted(drawn.values(), key=str) == [80.0, None]
