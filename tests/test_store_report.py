"""The result store (resume, crash safety, config mismatch) and the report."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from somrl.cli import main
from somrl.learner import LearnerConfig
from somrl.report import bootstrap_ci, mad, markdown_report, summarise, table_csv, thesis_values
from somrl.runner.grid import grid_requests, parse_int_set, run_grid
from somrl.store import ResultStore


def _small(seed=0, **over):
    return grid_requests([1], [2, 3], [1, 4], runs=2, seed=seed, trials=20, overrides=over or None)


def _keys(requests):
    """``{(units, version): key}`` of a list of requests."""
    return {(r.units, r.version): r.key for r in requests}


def test_resume_redoes_only_unfinished_cells(tmp_path):
    store = ResultStore(tmp_path / "s")
    computed, reused = run_grid(store, _small(), threads=1)
    assert len(computed) == 4 and reused == []
    cells_dir = tmp_path / "s" / "cells"
    k = _keys(_small())
    # a crash after the .npz and before the .json: that cell is redone, the rest reused
    (cells_dir / f"{k[2, 4]}.json").unlink()
    # a crash that left a half-written, corrupt .npz behind a stale marker: redone too
    npz = cells_dir / f"{k[3, 1]}.npz"
    npz.write_bytes(npz.read_bytes()[:50])
    (cells_dir / f".{k[3, 4]}.npz.123.tmp").write_bytes(b"partial")
    store2 = ResultStore(tmp_path / "s")
    computed, reused = run_grid(store2, _small(), threads=1)
    assert sorted(computed) == sorted([k[2, 4], k[3, 1]])
    assert sorted(reused) == sorted([k[2, 1], k[3, 4]])
    assert not list(cells_dir.glob(".*.tmp"))
    # the redone cells equal a fresh computation (results depend on the request alone)
    fresh = ResultStore(tmp_path / "fresh")
    run_grid(fresh, _small(), threads=2)
    a = {c.request.key: c for c in store2.cells()}
    b = {c.request.key: c for c in fresh.cells()}
    assert a.keys() == b.keys()
    for k, cell in a.items():
        np.testing.assert_array_equal(cell.success, b[k].success)
        np.testing.assert_array_equal(cell.lengths, b[k].lengths)


def test_a_changed_request_is_another_cell_and_a_report_does_not_mix_them(tmp_path, capsys):
    store = ResultStore(tmp_path / "s")
    run_grid(store, _small(), threads=1)
    default = LearnerConfig().half_life
    computed, reused = run_grid(store, _small(half_life=10), threads=1)
    assert len(computed) == 4 and reused == []
    computed, reused = run_grid(store, _small(seed=5), threads=1)
    assert len(computed) == 4 and reused == []
    assert sorted(c.request.config["half_life"] for c in store.cells()) == sorted([default] * 8 + [10] * 4)
    # nothing was recomputed, and every cell's key names its position and hashes its request
    assert set(_keys(_small()).values()) < {c.request.key for c in store.cells()}
    assert main(["report", str(tmp_path / "s"), "--out", str(tmp_path / "r"), "--no-curves"]) == 2
    err = capsys.readouterr().err.strip()
    assert "two cells for case 1, 2 units, version 1" in err and "report one grid per store" in err
    assert "\n" not in err


def test_request_round_trip_and_key_stability():
    from somrl.store.store import CellRequest
    from somrl.tasks import TASKS, Task

    for t in TASKS.values():
        for task in (t, t.replace(success_test="point", rig_update="sequential").replace(noise={"jitter": 1.5}),
                     t.replace(noise={"wheel_slip": 0.2, "hitch_dropout": 0.5})):
            assert Task.from_dict(json.loads(json.dumps(task.to_dict()))) == task
    (req,) = grid_requests([1], [8], [6], runs=100, seed=0)
    again = CellRequest.from_dict(json.loads(json.dumps(req.as_dict())))
    assert again == req and again.key == req.key
    # the key of the thesis's case-1 cell at 8 units, version 6, with today's defaults: a change to
    # the request's encoding (or to a default) shows up here
    assert req.key.startswith("small-angles-hougen-v6-u08-") and len(req.key.rsplit("-", 1)[1]) == 12
    # pinned: the key of this cell in the stores computed on 2026-12-14, rebuilt from the task and the
    # configuration of the time; fields added since (the config's log_every, the task's noise sources,
    # start_from and the other task readings) must leave it alone at their defaults. Every config field
    # is given (not taken from today's defaults), so that a recalibration leaves this key alone.
    import dataclasses

    from somrl.learner import LearnerConfig
    from somrl.tasks import literal_task

    then_fields = {"arithmetic": "float", "input_resolution": 1.4, "word_size": 32, "overflow": "saturate",
                   "base_eligibility": 1000, "saturation": 9225, "half_life": 271, "decay": "half-life",
                   "fire_on": "every-step", "output_init": 176, "sign_zero": "negative", "som_width_start": 6.0,
                   "som_width_trials": 49, "som_width_shape": "linear", "som_init": "random",
                   "som_update": "joint", "coop_width": 2, "coop_trials": 250, "schedule": "staircase",
                   "log_length": 1000, "log_every": 1, "boxes": "grid", "critic": "task", "critic_baseline": "mean",
                   "critic_trials": 10, "critic_half_life": 10.0, "critic_signal": "binary", "critic_scale": 1.0}
    assert set(then_fields) == {f.name for f in dataclasses.fields(LearnerConfig)} - {"version", "units"}
    then = LearnerConfig(version=6, units=8, **then_fields)
    old = CellRequest(literal_task("small-angles").to_dict(), then.to_dict(), 100, 500, 0)
    assert old.key == "small-angles-hougen-v6-u08-d5264f49095e"
    assert req.key == CellRequest(req.task, dict(req.config), 100, req.trials, 0).key
    assert req.key != CellRequest(req.task, req.config | {"half_life": 1}, 100, req.trials, 0).key
    with pytest.raises(ValueError, match="method: must be one of hougen, boxes, ase-ace, sarsa, dqn, ppo"):
        CellRequest(req.task, req.config, 1, 1, 0, method="spark")
    peer = CellRequest(req.task, {"units": 6}, 1, 1, 0, method="boxes")
    assert peer.key.startswith("small-angles-boxes-") and len(peer.key.rsplit("-", 1)[1]) == 12


def test_a_somrl_0_1_store_is_refused_with_the_command_that_upgrades_it(tmp_path, capsys):
    from somrl.tasks import get_task

    out = tmp_path / "s"
    store = ResultStore(out)
    run_grid(store, _small(), threads=1)
    before = {(c.request.units, c.request.version): c.success.copy() for c in store.cells()}
    # rewrite the store in the first format: cells named by grid position, the task as its summary
    for meta_path in list((out / "cells").glob("*.json")):
        meta = json.loads(meta_path.read_text())
        r = meta["request"]
        name = f"case1-u{r['config']['units']:02d}-v{r['config']['version']}"
        meta["format_version"] = 1
        meta["request"] = {"case": 1, "task": get_task("small-angles").summary(), "config": r["config"],
                           "runs": r["runs"], "trials": r["trials"], "seed": r["seed"]}
        meta_path.with_suffix(".npz").rename(out / "cells" / f"{name}.npz")
        (out / "cells" / f"{name}.json").write_text(json.dumps(meta))
        meta_path.unlink()
    assert main(["report", str(out), "--no-curves"]) == 2
    err = capsys.readouterr().err
    assert "is in the first format" in err and f"somrl upgrade-store {out}" in err
    assert main(["upgrade-store", str(out)]) == 0
    assert "4 cells" in capsys.readouterr().out
    assert main(["upgrade-store", str(out)]) == 0  # nothing left to do: said so, not "0 cells ... keyed"
    assert capsys.readouterr().out.startswith(f"nothing to convert: {out} is in today's format already")
    store = ResultStore(out, create=False)
    assert {(c.request.units, c.request.version): c.success for c in store.cells()}.keys() == before.keys()
    for c in store.cells():
        np.testing.assert_array_equal(c.success, before[(c.request.units, c.request.version)])
    computed, reused = run_grid(store, _small(), threads=1)  # the upgraded cells are the requests' cells
    assert computed == [] and len(reused) == 4
    assert main(["reproduce", "--out", str(out), "--case", "1", "--units", "2,3", "--versions", "1,4", "--runs", "2",
                 "--trials", "20"]) == 0  # nothing to run: no "0 cells to run: 0/1" line
    out_err = capsys.readouterr()
    assert "cells to run" not in out_err.err


@pytest.mark.parametrize("args, field", [
    (["--case", "4"], "case"), (["--units", "1-3"], "units"), (["--versions", "0-6"], "versions"),
    (["--units", "x"], "units"), (["--runs", "0"], "runs"), (["--trials", "0"], "trials"),
])
def test_reproduce_bad_input(tmp_path, capsys, args, field):
    assert main(["reproduce", "--out", str(tmp_path / "s"), "--no-progress", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("somrl: error:") and field in err and "\n" not in err


def test_kill_9_leaves_no_cell_that_reads_as_finished_but_is_not(tmp_path):
    out = tmp_path / "s"
    cmd = [sys.executable, "-m", "somrl", "reproduce", "--out", str(out), "--case", "1,2", "--units", "2-10",
           "--runs", "3", "--trials", "300", "--no-progress", "--threads", "1"]  # long enough to be killed mid-way
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline and len(list((out / "cells").glob("*.json"))) < 3:
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    store = ResultStore(out)
    finished = {c.request.key for c in store.cells()}
    assert 3 <= len(finished) < 108
    requests = grid_requests([1, 2], range(2, 11), range(1, 7), 3, 0, 300)
    assert {r.key for r in requests} >= finished
    # every cell that reads as finished is complete: bitwise the cell computed afresh from its request
    fresh = ResultStore(tmp_path / "fresh")
    run_grid(fresh, [r for r in requests if r.key in finished], threads=2)
    again = {c.request.key: c for c in fresh.cells()}
    for c in store.cells():
        assert c.success.shape == (3, 300)
        np.testing.assert_array_equal(c.success, again[c.request.key].success)
        np.testing.assert_array_equal(c.lengths, again[c.request.key].lengths)
    unfinished = [r for r in requests if r.key not in finished]
    computed, reused = run_grid(store, unfinished[:2] + [r for r in requests if r.key in finished], threads=1)
    assert set(reused) == finished and len(computed) == 2


def test_report_layout_matches_the_thesis_csv(tmp_path):
    store = ResultStore(tmp_path / "s")
    run_grid(store, grid_requests([1, 3], [2, 3], range(1, 7), 2, 0, 10), threads=2)
    assert main(["report", str(tmp_path / "s"), "--out", str(tmp_path / "r")]) == 0
    # each value: the cell's ultimate success rate, by its definition (the mean success over the last
    # 50 trials of every run, here all 10), in percent with two decimals
    rates = {(c.request.case, c.request.units, c.request.version): 100 * c.success[:, -50:].mean()
             for c in store.cells()}
    assert len(rates) == 24 and len(set(rates.values())) > 1  # values that a mix-up of cells would change
    for table, case in (("5.2", 1), ("5.4", 3)):
        rows = list(csv.reader((tmp_path / "r" / f"table-{table}.csv").open()))
        assert rows[0] == ["case", "units_per_dim", "v1", "v2", "v3", "v4", "v5", "v6"]
        assert [r[:2] for r in rows[1:]] == [[str(case), "2"], [str(case), "3"]]
        for r in rows[1:]:
            assert r[2:] == [f"{rates[case, int(r[1]), v]:.2f}" for v in range(1, 7)]
    assert not (tmp_path / "r" / "table-5.3.csv").exists()  # case 2 was not run
    md = (tmp_path / "r" / "report.md").read_text()
    assert "Table 5.2" in md and "MAD over 12 cells" in md and "Table 5.3" not in md
    pages = sorted((tmp_path / "r" / "curves").glob("*.png"))
    assert [p.name for p in pages] == ["case1-u02.png", "case1-u03.png", "case3-u02.png", "case3-u03.png"]


def test_the_shipped_thesis_table_holds_the_values_of_the_thesis():
    """Tables 5.2-5.4, cases 1-3 at 2-10 units and versions 1-6; spot values typed from the text."""
    shipped = thesis_values()
    assert sorted(shipped) == [(c, u, v) for c in (1, 2, 3) for u in range(2, 11) for v in range(1, 7)]
    rows = {(1, 2): [4.24, 2.34, 47.08, 45.40, 3.24, 2.94],  # Table 5.2, first row
            (1, 10): [92.82, 98.70, 73.80, 86.26, 91.38, 96.32],  # its last row, misaligned in the text
            (2, 8): [62.44, 62.36, 32.44, 34.16, 60.24, 86.24],  # Table 5.3
            (3, 2): [10.32, 10.32, 25.70, 28.46, 12.74, 25.84],  # Table 5.4, first and last rows
            (3, 10): [42.40, 60.12, 34.72, 35.74, 64.28, 75.62]}
    for (case, units), values in rows.items():
        assert [shipped[case, units, v] for v in range(1, 7)] == values


def test_mad_and_bootstrap_on_hand_made_data():
    assert mad([(1.0, 2.0), (5.0, 3.0), (10.0, 10.0)]) == pytest.approx(1.0)
    assert bootstrap_ci(np.full(10, 40.0)) == (40.0, 40.0)
    vals = np.array([0.0] * 50 + [100.0] * 50)
    lo, hi = bootstrap_ci(vals, seed=1)
    # the mean of 100 fair coin flips x 100: standard error 5, so the 95 % interval is about 50 +- 10
    assert 38 < lo < 45 and 55 < hi < 62
    assert bootstrap_ci(vals, seed=1) == (lo, hi)  # seeded


def test_summary_and_markdown_from_synthetic_cells():
    from somrl.store.store import Cell, CellRequest

    cells = []
    for v in (1, 2):
        success = np.zeros((4, 100), dtype=bool)
        success[:, -50:] = [[True] * 50, [True] * 25 + [False] * 25, [False] * 50, [True] * 50]  # 62.5 %
        req = CellRequest({"name": "large-angles", "case": 2}, {"units": 8, "version": v}, 4, 100, 0)
        cells.append(Cell(req, success, np.ones((4, 100), dtype=np.int32), {}))
    s = summarise(cells)
    assert s[(2, 8, 1)].ours == pytest.approx(62.5)
    assert s[(2, 8, 1)].thesis == 62.44 and s[(2, 8, 2)].diff == pytest.approx(62.5 - 62.36)
    assert table_csv(s, 2) == "case,units_per_dim,v1,v2,v3,v4,v5,v6\n2,8,62.50,62.50,,,,\n"
    md = markdown_report(s)
    assert "MAD over 2 cells: **0.10 pp**" in md


def test_parse_int_set():
    assert parse_int_set("2-4,7", "units", 2, 10) == [2, 3, 4, 7]
    assert parse_int_set("all", "case", 1, 3) == [1, 2, 3]
    with pytest.raises(ValueError, match="units: values must lie in 2-10"):
        parse_int_set("1-3", "units", 2, 10)
    with pytest.raises(ValueError, match="case: expected"):
        parse_int_set("3-1", "case", 1, 3)


@pytest.mark.slow
def test_small_grid_end_to_end(tmp_path, capsys):
    """The whole pipeline on a small grid: all cases, all versions, 2 sizes, 2 runs, full-length runs."""
    out = tmp_path / "grid"
    assert main(["reproduce", "--out", str(out), "--runs", "2", "--units", "2,3", "--no-progress"]) == 0
    assert "36 cells computed, 0 reused" in capsys.readouterr().out
    assert main(["reproduce", "--out", str(out), "--runs", "2", "--units", "2,3", "--no-progress"]) == 0
    assert "0 cells computed, 36 reused" in capsys.readouterr().out
    assert main(["report", str(out)]) == 0
    rates = {(c.request.case, c.request.units, c.request.version): 100 * c.success[:, -50:].mean()
             for c in ResultStore(out, create=False).cells()}
    for table, case in (("5.2", 1), ("5.3", 2), ("5.4", 3)):  # every cell's ultimate rate, in its place
        rows = list(csv.reader((out / f"table-{table}.csv").open()))
        assert rows[1:] == [[str(case), str(u)] + [f"{rates[case, u, v]:.2f}" for v in range(1, 7)] for u in (2, 3)]
    (path,) = (out / "cells").glob("two-trailers-hougen-v6-u03-*.json")
    meta = json.loads(path.read_text())
    assert meta["request"]["trials"] == 1000 and meta["request"]["runs"] == 2
    assert meta["request"]["config"]["version"] == 6 and "somrl_version" in meta
    assert len(list((out / "curves").glob("*.png"))) == 6


def test_claims_are_judged_by_their_stated_criteria():
    from somrl.report.claims import check_claims
    from somrl.report.tables import CellSummary

    def summ(values):
        return {k: CellSummary(*k, 10, x, (x, x), None) for k, x in values.items()}

    thesis = thesis_values()
    small = {(2, u, v): x for u in range(2, 6) for v, x in ((1, 1.0), (2, 4.9))}
    claims = {name: (holds, detail) for name, holds, detail in check_claims(summ(small), [], thesis)}
    holds, detail = next(v for k, v in claims.items() if k.startswith("v1 and v2 learn nothing"))
    assert holds is True and "v2@5: 4.9" in detail
    small[(2, 5, 2)] = 6.0
    claims = {name: holds for name, holds, _ in check_claims(summ(small), [], thesis)}
    assert claims[next(k for k in claims if k.startswith("v1 and v2 learn nothing"))] is False
    assert claims[next(k for k in claims if k.startswith("v2 oscillates"))] is None  # case 3 not computed


def test_the_grid_uses_the_two_trailer_set_for_case_3_only(monkeypatch):
    import somrl.tasks.truck as truck_module
    from somrl.runner.grid import grid_requests

    monkeypatch.setitem(truck_module.TWO_TRAILER_SET, "half_life", 77)
    reqs = grid_requests([1, 3], [2], [1], runs=1, seed=0, overrides={"coop_trials": 9})
    by_case = {r.case: r.config for r in reqs}
    assert by_case[3]["half_life"] == 77 and by_case[1]["half_life"] != 77
    assert by_case[1]["coop_trials"] == by_case[3]["coop_trials"] == 9  # overrides on top of either set


def test_damaged_cells_are_named_by_report_plot_and_reproduce(tmp_path, capsys):
    out = tmp_path / "s"
    argv = ["reproduce", "--out", str(out), "--case", "1", "--units", "2-3", "--versions", "1,4", "--runs", "2",
            "--trials", "20", "--no-progress", "--threads", "1"]
    assert main(argv) == 0
    cells_dir = out / "cells"
    k = _keys(grid_requests([1], [2, 3], [1, 4], runs=2, seed=0, trials=20))
    npz = cells_dir / f"{k[3, 1]}.npz"
    npz.write_bytes(npz.read_bytes()[:50])  # truncated
    (cells_dir / f"{k[2, 4]}.json").write_text("{not json")  # garbage
    (cells_dir / f"{k[2, 1]}.json").unlink()  # deleted: its .npz is left
    store = ResultStore(out, create=False)
    assert dict(store.damaged()) == {
        k[2, 1]: "its .json is missing (interrupted before it was written, or deleted)",
        k[2, 4]: "its .json is not valid JSON",
        k[3, 1]: "its .npz does not match the checksum in its .json (truncated or changed)",
    }
    assert store.diagnose(k[2, 1])[0] == "missing"  # what a resumed run recomputes
    capsys.readouterr()
    # report refuses, naming all three and the flag; --allow-damaged reports the rest
    assert main(["report", str(out), "--out", str(tmp_path / "r"), "--no-curves"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "3 damaged cell(s)" in err and all(k[c] in err for c in ((2, 1), (2, 4), (3, 1)))
    assert err.endswith("or report the finished cells only (--allow-damaged)") and "allow_damaged" not in err
    assert not (tmp_path / "r").exists()
    assert main(["report", str(out), "--out", str(tmp_path / "r"), "--no-curves", "--allow-damaged"]) == 0
    capsys.readouterr()
    # plot run on a damaged cell names it
    assert main(["plot", "run", str(out), "--case", "1", "--units", "3", "--learner-version", "1",
                 "--out", str(tmp_path / "run.png")]) == 2
    assert f"cell {k[3, 1]} is damaged" in capsys.readouterr().err
    # reproduce says which cells it recomputes and why, and then the store is whole again
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert f"recomputing cell {k[2, 4]}: its .json is not valid JSON" in err
    assert f"recomputing cell {k[3, 1]}: its .npz does not match" in err
    assert store.damaged() == [] and len(store.cells()) == 4


def test_ctrl_c_in_reproduce_says_what_was_kept_and_exits_130(tmp_path):
    out = tmp_path / "s"
    # a grid long enough (108 cells of 4 x 1000 trials, tens of seconds) to be interrupted after its first cell
    cmd = [sys.executable, "-m", "somrl", "reproduce", "--out", str(out), "--case", "1,2", "--units", "2-10",
           "--runs", "4", "--trials", "1000", "--threads", "1"]
    # a shell may start background jobs with SIGINT ignored, and Python then never sees Ctrl-C: give the
    # command the default disposition, as a terminal does
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 120
    while time.time() < deadline and not list((out / "cells").glob("*.json")):
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130
    kept = len(ResultStore(out).cells())
    assert 1 <= kept < 108
    assert f"interrupted: {kept} of 108 cells are kept in {out}; the same command resumes with the others" in err
    assert "Traceback" not in err


def test_progress_lines_for_a_log_file(capsys):
    from somrl.cli import _LineProgress

    bar = _LineProgress(every=0.0)
    with bar:
        job = bar.add_task("3 cells to run", total=9)
        bar.update(job, completed=4, description="cell case1-u02-v1")
    assert "cell case1-u02-v1: 4/9 (" in capsys.readouterr().err


def test_a_table_without_thesis_values_says_so_instead_of_nan():
    from somrl.store.store import Cell, CellRequest

    req = CellRequest({"name": "small-angles", "case": 1}, {"units": 12, "version": 1}, 2, 60, 0)  # no thesis cell
    md = markdown_report(summarise([Cell(req, np.ones((2, 60), dtype=bool), np.ones((2, 60), np.int32), {})]))
    assert "nan" not in md and "No cell here has a value in the thesis's table" in md


def test_the_stratified_bootstrap_of_the_iqm_is_the_resample_by_resample_loop():
    """The vectorised IQM of every resample against a plain loop (each resample drawn, then its own
    trim_mean): the same intervals, bitwise, with ties, infinities and several strata; and within
    rounding of the IQM by sorting."""
    import math

    from scipy.stats import trim_mean

    from somrl.stats import percentile_interval, stratified_bootstrap

    def plain(strata, reps, seed, by_sorting=False):
        rng = np.random.default_rng(seed)
        strata = [np.asarray(s, dtype=np.float64) for s in strata]
        stats = []
        for _ in range(reps):
            x = np.concatenate([s[rng.integers(0, s.size, s.size)] for s in strata])
            cut = int(0.25 * x.size)  # int(proportion * n) from each end
            stats.append(np.mean(np.sort(x)[cut:x.size - cut]) if by_sorting else trim_mean(x, 0.25))
        return tuple(float(v) for v in percentile_interval(np.array(stats), 0.95))

    g = np.random.default_rng(5)
    for n in (1, 2, 3, 7, 30, 31):
        x = g.normal(100, 40, n)
        y = np.round(x)
        y[::3] = math.inf
        for strata in ([x], [y], [g.integers(1, 500, n).astype(float), g.normal(0, 1, n + 2)]):
            got = stratified_bootstrap(strata, reps=300, seed=n)
            want = plain(strata, 300, n)
            assert all(a == b or (math.isnan(a) and math.isnan(b)) for a, b in zip(got, want)), (n, got, want)
            np.testing.assert_allclose(got, plain(strata, 300, n, by_sorting=True), rtol=1e-12)
