"""The peers of the comparison: each learns an easy task and fails to when its update is off; the
tile coder and the boxes against plain references; the comparison's statistics on hand-made
curves; `somrl compare` end to end."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from somrl.cli import main
from somrl.learner import LearnerConfig
from somrl.learner.presets import configure
from somrl.peers import METHODS, method_config
from somrl.report.comparison import (
    comparison_table,
    iqm,
    stratified_bootstrap,
    summarise_method,
    trials_to_threshold,
    ultimate_after,
)
from somrl.runner import run_many
from somrl.runner.engines import compute_runs
from somrl.tasks import TASKS

# One steering choice decides each trial: from 12 in out with the hitch straight, holding the lock
# away from the goal's side reaches the (4 in) goal, the other lock loses it past 25 deg.
EASY = TASKS["small-angles"].replace(name="easy", distance_range=(12.0, 12.0), goal_angle_range=(-15.0, 15.0),
                                     hitch_angle_ranges=((0.0, 0.0),), goal_limit=25.0, target_radius=4.0,
                                     trials=150)
SB3 = {"ppo": {"n_steps": 64, "batch_size": 64, "learning_rate": 3e-3},
       "dqn": {"learning_starts": 50, "target_update_interval": 50, "train_freq": 1, "learning_rate": 1e-3,
               "exploration_fraction": 0.3}}


def test_the_easy_task_needs_the_right_choice():
    import gymnasium as gym

    env = gym.make("somrl/TruckBacking-v0", task=EASY)
    for goal, good in ((15.0, 0), (-15.0, 1)):
        for a in (0, 1):
            env.reset(seed=0, options={"goal_angle": goal})
            while True:
                _, _, term, _, info = env.step(a)
                if term:
                    break
            assert info["is_success"] == (a == good)


@pytest.mark.parametrize("method,fields,floor", [("boxes", {}, 85), ("boxes", {"merit": "outcome"}, 85),
                                                 ("ase-ace", {}, 85), ("sarsa", {}, 85),
                                                 ("ppo", {"policy": "stub"}, 75)])  # the stub sees the goal only
def test_each_classic_peer_learns_the_easy_task_and_not_without_its_update(method, fields, floor):
    on, off = run_many([(EASY, method_config(method, **fields), 6, 150, 3),
                        (EASY, method_config(method, **fields, learn=False), 6, 150, 3)], threads=2)
    assert on.ultimate_success_rate() >= floor, on.ultimate_success_rate()
    assert off.ultimate_success_rate() <= 70.0, off.ultimate_success_rate()


@pytest.mark.slow  # SB3's DQN and PPO learning: minutes on 2 cores
@pytest.mark.parametrize("method", ["ppo", "dqn"])
def test_sb3_learns_the_easy_task_and_not_without_its_update(method):
    pytest.importorskip("stable_baselines3")
    cfg = method_config(method, hyperparameters=SB3[method], steps_per_trial=30)
    on, off = run_many([(EASY, cfg, 2, 150, 0), (EASY, cfg.replace(learn=False), 1, 100, 0)], threads=2)
    # learning shows as a 50-episode block of at least 90 % in one of two runs, which the untrained
    # policy never reaches (its two first blocks, which cost a network step per step as learning does;
    # one untrained run: each run is a process of its own, and its start-up is half a short run's time);
    # the last block is not asked for: PPO with these settings can learn the task and lose it again
    # (measured over 300 episodes: run 0 at 100 % over episodes 100-175, then 56 %), and which run
    # does so depends on the CPU's floating-point path. Measured at 150 episodes: PPO's best block
    # 100 % (run 0, episodes 100-150), DQN's 100 % (run 1, 100-150; 98 % over 50-100); the untrained
    # policies' best 68 %
    blocks_on = on.success.reshape(2, 3, 50).mean(axis=2)
    blocks_off = off.success.reshape(1, 2, 50).mean(axis=2)
    assert blocks_on.max() >= 0.9, blocks_on
    assert blocks_off.max() <= 0.75, blocks_off
    # a seed repeats bitwise, also with two runs trained at the same time (each in its own process)
    a, b = run_many([(EASY, cfg, 1, 20, 0), (EASY, cfg, 1, 20, 0)], threads=2)
    np.testing.assert_array_equal(a.lengths, b.lengths)


def _tiles_reference(x, lo, hi, tilings, tiles):
    """Tile coding as §9.5.4 describes it, one tiling at a time, in plain Python."""
    feats = []
    for k in range(tilings):
        coords = []
        for i in range(len(x)):
            width = (hi[i] - lo[i]) / tiles
            offset = width * (((2 * i + 1) * k) % tilings) / tilings
            coords.append(min(max(math.floor((x[i] - lo[i] + offset) / width), 0), tiles))
        flat = 0
        for c in coords:
            flat = flat * (tiles + 1) + c
        feats.append(k * (tiles + 1) ** len(x) + flat)
    return feats


def _box_reference(x, lo, hi, eta):
    """Version 1's region (eq 4.1-4.2) in plain Python: in each input the nearest of the eta
    interval centres lo + (2j + 1)(hi - lo) / (2 eta), ties to the lower; first input most significant."""
    ref = 0
    for i in range(len(x)):
        centres = [lo[i] + ((2 * j + 1) * (hi[i] - lo[i])) / (2 * eta) for j in range(eta)]
        ref = ref * eta + min(range(eta), key=lambda j: (abs(centres[j] - x[i]), j))
    return ref


def test_tile_features_and_boxes_match_plain_references():
    from somrl.partition import fixed_centres, fixed_region
    from somrl.peers.sarsa import n_features, tile_features

    rng = np.random.default_rng(0)
    for d in (2, 3):
        lo, hi = -np.full(d, math.pi / 2), np.full(d, math.pi / 2)
        points = [rng.uniform(-1.7, 1.7, d) for _ in range(300)] + [lo.copy(), hi.copy(), np.zeros(d)]
        for tilings, tiles in ((8, 8), (4, 5), (1, 3)):
            out = np.zeros(tilings, dtype=np.int64)
            for x in points:
                tile_features(x, lo, hi, tilings, tiles, out)
                assert out.tolist() == _tiles_reference(x, lo, hi, tilings, tiles)
                assert np.all(out < n_features(d, tilings, tiles))
        for eta in (2, 6, 7):  # the boxes of BOXES and ASE/ACE (their kernels' fixed_region)
            centres = np.zeros((d, eta))
            fixed_centres(lo, hi, eta, centres)
            edges = [lo + k * (hi - lo) / eta for k in range(eta + 1)]  # boundaries: the lower box
            for x in points + edges:
                assert fixed_region(centres, x) == _box_reference(x, lo, hi, eta)


def test_runs_are_the_same_on_any_engine_and_thread_count():
    cfg = method_config("sarsa", tiles=4)
    a = run_many([("small-angles", cfg, 4, 30, 2)], threads=1)[0]
    b = run_many([("small-angles", cfg, 4, 30, 2)], threads=2)[0]
    s, n, _ = compute_runs(TASKS["small-angles"].to_dict(), cfg.to_dict(), 30, 2, 1, 2, "sarsa")
    np.testing.assert_array_equal(a.lengths, b.lengths)
    np.testing.assert_array_equal(n, a.lengths[1:3])  # what a Dask worker computes for runs 1-2
    np.testing.assert_array_equal(s, a.success[1:3])
    # the untimed trial that loads the kernels before the clock starts (load_kernels) leaves no trace
    for method, c in (("sarsa", cfg), ("hougen", LearnerConfig(version=6, units=5))):
        s0, n0, _ = compute_runs(TASKS["small-angles"].to_dict(), c.to_dict(), 30, 2, 0, 1, method)
        fresh_s, fresh_n = np.zeros(30, dtype=np.bool_), np.zeros(30, dtype=np.int64)
        c.run_one(c.prepare(TASKS["small-angles"]), 2, 0, 30, fresh_s, fresh_n)
        np.testing.assert_array_equal(n0[0], fresh_n)
        np.testing.assert_array_equal(s0[0], fresh_s)
    assert set(METHODS) == {"hougen", "boxes", "ase-ace", "sarsa", "dqn", "ppo"}
    with pytest.raises(ValueError, match="merit: must be 'life' or 'outcome'"):
        method_config("boxes", merit="time")
    with pytest.raises(ValueError, match=r"config: unknown field\(s\) \['tilez'\]"):
        method_config("sarsa", tilez=3)
    with pytest.raises(ValueError, match="hyperparameters: 'seed' is set by somrl"):
        method_config("ppo", hyperparameters={"seed": 3})


def test_trials_to_threshold_and_the_summaries_on_hand_made_curves():
    s = np.zeros((5, 200), dtype=bool)
    s[0, 100:] = True  # trials 101.. succeed: the 50-trial window first holds 40 successes at trial 140
    s[1, :] = True  # from the start: the first full window, trial 50
    s[2, ::2] = True  # 50 %: never
    s[3, 10:50] = True  # 40 of the first 50: exactly 80 % at trial 50
    s[4, 150:] = True
    s[4, 199] = False  # trials 151-199 succeed: the window 141-190 is the first with 40 of them
    np.testing.assert_array_equal(trials_to_threshold(s), [140, 50, np.inf, 50, 190])
    assert trials_to_threshold(s[:, :49])[0] == np.inf  # shorter than a window
    np.testing.assert_allclose(ultimate_after(s, 200), [100, 100, 50, 0, 98])
    np.testing.assert_allclose(ultimate_after(s, 100), [0, 100, 50, 0, 0])
    m = summarise_method("x", "x", s, 10.0, after=100)
    assert m.ultimate == pytest.approx(iqm([0, 100, 50, 0, 0])) and m.final == pytest.approx(iqm([100, 100, 50, 0, 98]))
    assert m.seconds_per_run == 2.0 and m.budget == 200 and m.reached == 0.8
    assert iqm([1, 2, 3, 4, 5, 6, 7, 100]) == pytest.approx(4.5)  # the middle four
    assert iqm([1, 2, 3, 4, 5, 6, np.inf, np.inf]) == pytest.approx(4.5)  # inf trimmed away
    assert iqm([1, np.inf, np.inf, np.inf]) == np.inf
    lo, hi = stratified_bootstrap([np.arange(10.0), 100 + np.arange(10.0)], reps=500)
    assert lo < iqm(np.r_[np.arange(10.0), 100 + np.arange(10.0)]) < hi
    # each stratum keeps its size: resamples never mix the strata's counts
    assert stratified_bootstrap([np.zeros(3), np.ones(3)], statistic=np.mean, reps=200) == (0.5, 0.5)


@pytest.mark.slow  # includes SB3's DQN and PPO
def test_compare_command_end_to_end_on_a_tiny_budget(tmp_path, capsys):
    pytest.importorskip("stable_baselines3")
    out = tmp_path / "cmp"
    args = ["compare", "--task", "small-angles", "--runs", "2", "--runs", "ppo=1", "--methods", "v6,boxes,ase-ace,sarsa,dqn,ppo",
            "--budget", "60", "--budget", "dqn=3", "--budget", "ppo=3", "--settings", "published", "--out", str(out),
            "--no-progress"]
    assert main(args + ["--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert list(data["methods"]) == ["v6", "boxes", "ase-ace", "sarsa", "dqn", "ppo"]
    assert data["methods"]["dqn"]["budget"] == 3 and data["methods"]["v6"]["budget"] == 60
    assert data["methods"]["ppo"]["runs"] == 1 and data["methods"]["dqn"]["runs"] == 2
    assert "version 6, 9 units/input" in data["methods"]["v6"]["description"]  # the thesis's best size, case 1
    for ext in ("png", "md", "json"):
        assert _one(out, "compare-small-angles", ext).stat().st_size > 100
    cells = sorted(p.name for p in (out / "store" / "cells").glob("*.json"))
    assert len(cells) == 6 and any(c.startswith("small-angles-sarsa-") for c in cells)
    assert main(args) == 0  # resumes: every cell reused
    text = capsys.readouterr().out
    assert "| v6: version 6, 9 units/input | 2 x 60 |" in text and "not within budget" in text
    assert "| last 50 trials (IQM, %) |" in text  # the budgets are not the 500 the ultimate rate is read at
    v6 = data["methods"]["v6"]
    assert v6["ultimate_iqm"] is None and v6["final_iqm"] is not None  # 60 < 500: no rate after 500, the last 50 of 60


@pytest.mark.parametrize("extra,message", [
    (["--methods", "v2,a2c"], "methods: must be among v1, v2"),
    (["--methods", "a2c"], "SETTING one of published, tuned, task-critic, relative-critic), got 'a2c'"),
    (["--budget", "0"], "budget: must be an integer >= 1"),
    (["--budget", "boxes=x"], "budget: expected N or METHOD=N"),
    (["--budget", "ppo=10", "--methods", "v2"], "budget: 'ppo' is not among the methods compared"),
    (["--task", "easy"], "task: unknown task 'easy'"),
    (["--runs", "0"], "runs: must be an integer >= 1"),
    (["--runs", "dqn=2", "--methods", "v2"], "runs: 'dqn' is not among the methods compared"),
    (["--runs", "boxes:tuned=2", "--methods", "boxes", "--settings", "published"],
     "runs: 'boxes:tuned' is not among the methods compared"),
    (["--settings", "best"], "settings: must be one of published, tuned, both, critic, all"),
    (["--methods", "v2:fast"], "methods: the setting after ':' must be one of published, tuned"),
    (["--methods", "dqn:tuned"], "methods: dqn has no tuned setting"),
    (["--task", "robot", "--methods", "boxes:tuned"], "methods: no tuned setting of boxes on robot"),
    (["--set", "ase-ace.gamma=2", "--methods", "ase-ace"], "gamma: must be a number in [0, 1], got 2"),
    (["--set", "sarsa.lam=-1", "--methods", "sarsa"], "lam: must be a number in [0, 1], got -1"),
    (["--set", "ase-ace.bogus=1", "--methods", "ase-ace"], "set: unknown field(s) ['bogus'] of ase-ace"),
    (["--set", "gamma=1"], "set: expected METHOD.FIELD=VALUE"),
    (["--set", "sarsa.lam=1", "--methods", "v2"], "set: sarsa not among the methods compared"),
    (["--task", "cart-pole", "--task-set", "trial_cap=0"], "trial_cap: must be an integer >= 1"),
    (["--task", "cart-pole", "--task-set", "run_cap=0"], "run_cap: must be an integer >= 1 or None"),
    (["--task", "cart-pole", "--task-set", "box_thresholds=[[0.8,-0.8],[0],[0],[0]]"],
     "box_thresholds: input 0 (x)'s thresholds must increase strictly"),
    (["--task", "cart-pole", "--task-set", "spin=1"], "task-set: unknown field(s) ['spin'] of cart-pole"),
])
def test_compare_bad_input_is_one_line_and_exit_2(tmp_path, capsys, extra, message):
    out = tmp_path / "cmp"
    assert main(["compare", "--out", str(out), "--no-progress"] + extra) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err
    assert not out.exists()


def test_hougen_enters_at_the_thesis_best_size():
    from somrl.runner.compare import best_units, method_entry

    assert [best_units(TASKS[t], v) for t in ("small-angles", "large-angles", "two-trailers") for v in (2, 6)] \
        == [8, 9, 7, 8, 8, 6]
    cfg = method_entry("v6", TASKS["two-trailers"])
    assert isinstance(cfg, LearnerConfig) and cfg.units == 6 and cfg == configure(
        TASKS["two-trailers"], 6, 6)


def test_compare_enters_each_method_as_published_and_tuned(tmp_path, capsys):
    from somrl.calibrate.tuning import shipped_config
    from somrl.runner.compare import method_entry

    out = tmp_path / "cmp"
    args = ["compare", "--task", "small-angles", "--methods", "v2,boxes", "--runs", "2", "--runs", "v2:tuned=1",
            "--runs", "boxes=3", "--budget", "60", "--out", str(out), "--no-progress", "--json"]
    assert main(args) == 0
    data = json.loads(capsys.readouterr().out)["methods"]
    # Hougen's versions enter a third time, with the other critic than the task's (the truck's: the relative one)
    assert list(data) == ["v2", "v2:tuned", "v2:relative-critic", "boxes", "boxes:tuned"]
    assert [data[n]["runs"] for n in data] == [2, 1, 2, 3, 3]  # METHOD=N sets all its entries, ENTRY=N one
    stored = json.loads(_one(out, "compare-small-angles", "json").read_text())["methods"]
    task = TASKS["small-angles"]
    for name in data:
        method, _, setting = name.partition(":")
        want = shipped_config(method, task) if setting == "tuned" else method_entry(name, task)
        assert stored[name]["config"] == want.to_dict()
    assert stored["boxes"]["config"] != stored["boxes:tuned"]["config"]
    assert stored["v2:relative-critic"]["config"] == method_entry("v2", task).replace(critic="relative").to_dict()
    assert stored["v2"]["config"].get("critic", "task") == "task"
    # as published: the 1983 paper's K 20 and DK 0.99 on BOXES's defaults, no sweep preset
    assert stored["boxes"]["config"] == method_config("boxes", trust=20.0, decay=0.99).to_dict()
    # a method with no tuning shipped on the task enters as published, and the CLI says so
    assert main(["compare", "--task", "robot", "--methods", "boxes", "--runs", "1", "--budget", "2",
                 "--out", str(tmp_path / "rb"), "--no-progress", "--json"]) == 0
    captured = capsys.readouterr()
    assert list(json.loads(captured.out)["methods"]) == ["boxes"]
    assert "as published only: boxes (no tuned setting on robot)" in captured.err
    # the cart-pole's table leads with its headline, the first balanced trial
    assert main(["compare", "--task", "cart-pole", "--task-set", "trial_cap=100", "--methods", "boxes", "--runs", "1",
                 "--budget", "2", "--settings", "published", "--out", str(tmp_path / "cp"), "--no-progress"]) == 0
    capsys.readouterr()
    assert "| first success (IQM) | runs with a success |" in _one(tmp_path / "cp", "compare-cart-pole", "md").read_text()


def test_compare_sets_a_methods_fields_and_a_tasks(tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare", "--task", "cart-pole", "--task-set", "trial_cap=200", "--methods", "ase-ace",
                 "--set", "ase-ace.gamma=1", "--set", "ase-ace.delta=0.99", "--settings", "published", "--runs", "2",
                 "--budget", "5", "--out", str(out), "--no-progress", "--json"]) == 0
    capsys.readouterr()
    stored = json.loads(_one(out, "compare-cart-pole", "json").read_text())
    assert stored["task"]["trial_cap"] == 200
    config = stored["methods"]["ase-ace"]["config"]
    assert (config["gamma"], config["delta"], config["boxes"]) == (1, 0.99, "task")  # the rest as published


def test_the_last_50_column_appears_only_for_budgets_other_than_500():
    from somrl.runner.compare import compare

    at_500 = compare("small-angles", ["v6", "boxes"], runs=2, threads=1, settings="published")
    assert "last 50 trials" not in comparison_table(at_500)
    longer = compare("small-angles", ["v6", "boxes"], runs=2, budgets={"boxes": 600}, threads=1, settings="published")
    table = comparison_table(longer)
    assert "| last 50 trials (IQM, %) |" in table and "| 2 x 600 |" in table
    rows = [line for line in table.splitlines() if line.startswith("|")]
    assert all(line.count("|") == rows[0].count("|") for line in rows)
    from somrl.report.comparison import NOT_WITHIN_BUDGET

    short = compare("small-angles", ["v6", "boxes"], runs=4, budgets={"v6": 60, "boxes": 60}, threads=1,
                    settings="published")  # v6 reaches 80 % in 1 of 4 runs within 60 trials
    assert NOT_WITHIN_BUDGET in comparison_table(short)
    for t in (table, comparison_table(at_500), comparison_table(short)):  # said exactly when it is used
        assert (NOT_WITHIN_BUDGET in t) == any("not within budget" in r for r in t.splitlines() if r.startswith("|"))


def _one(folder, stem, ext):
    """The one comparison file ``<stem>-<request digest>.<ext>`` in ``folder``."""
    found = sorted(folder.glob(f"{stem}-*.{ext}"))
    assert len(found) == 1, found
    return found[0]


def test_a_second_comparison_on_the_task_keeps_the_first_ones_files(tmp_path, capsys):
    """compare names its files by the request: another request on the same task writes beside the first's, the
    same request re-run writes the same files."""
    out = tmp_path / "c"
    base = ["compare", "--task", "small-angles", "--budget", "60", "--settings", "published", "--out", str(out),
            "--no-progress", "--json"]
    assert main(base + ["--methods", "v6", "--runs", "2"]) == 0
    first = json.loads(capsys.readouterr().out)["files"]
    assert main(base + ["--methods", "v6,boxes", "--runs", "2"]) == 0
    second = json.loads(capsys.readouterr().out)["files"]
    assert not set(first) & set(second) and all(Path(f).exists() for f in first + second)
    assert main(base + ["--methods", "v6", "--runs", "2"]) == 0
    assert json.loads(capsys.readouterr().out)["files"] == first


def test_torch_build_says_which_build_is_installed(monkeypatch):
    from importlib import metadata

    from somrl.peers import deep

    monkeypatch.setattr(metadata, "version", lambda name: "2.13.0+cpu")
    monkeypatch.setattr(metadata, "requires", lambda name: ["filelock", "sympy"])
    assert deep.torch_build() == "torch 2.13.0+cpu: a CPU build"
    monkeypatch.setattr(metadata, "version", lambda name: "2.14.1")
    monkeypatch.setattr(metadata, "requires", lambda name: ["nvidia-cublas-cu12==12.8; platform_system == 'Linux'",
                                                            "nvidia-cudnn-cu12==9.1", "sympy"])
    assert deep.torch_build().startswith("torch 2.14.1: a CUDA build (2 NVIDIA libraries")

    def missing(name):
        raise metadata.PackageNotFoundError(name)

    monkeypatch.setattr(metadata, "version", missing)
    assert deep.torch_build().startswith("torch is not installed")
