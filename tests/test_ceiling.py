"""The ceiling: sign policies scored against a plain reference, the search, the table and its CLI."""

import json
import math

import gymnasium as gym
import numpy as np
import pytest

from somrl.cli import main
from somrl.learner import LearnerConfig
from somrl.learner.presets import configure
from somrl.report.ceilings import ceiling_markdown, ceiling_rows, thesis_margin
from somrl.runner import run_batch
from somrl.runner.ceiling import (
    Ceiling,
    CeilingSearch,
    CeilingTable,
    ceiling_config,
    clopper_pearson,
    find_ceiling,
    policy_table,
)
from somrl.runner.policy import PolicySystem, draw_starts, improve_policy
from somrl.tasks import TASKS

SMALL, TWO = TASKS["small-angles"], TASKS["two-trailers"]


def _reference_region(inputs_deg, bounds_deg, eta, resolution=None):
    """A plain reading of the uniform partition: equal boxes over each input's range, first
    input most significant; an input beyond the range belongs to the outermost box. With
    ``resolution`` (integer systems), inputs are read as floor(degrees x resolution) and the
    boxes' centres are whole units, lo + (2j + 1)(hi - lo) / (2 eta) truncated, hi and lo the
    bounds rounded to units: the nearest centre wins, ties to the lower box."""
    label = 0
    for x, (lo, hi) in zip(inputs_deg, bounds_deg):
        if resolution is None:
            j = math.floor((x - lo) / (hi - lo) * eta)
            j = min(max(j, 0), eta - 1)
        else:
            q = math.floor(x * resolution)
            a, b = round(lo * resolution), round(hi * resolution)
            centres = [a + int((2 * k + 1) * (b - a) / (2 * eta)) for k in range(eta)]
            dist = [abs(q - c) for c in centres]
            j = dist.index(min(dist))
        label = label * eta + j
    return label


def _reference_trial(task, eta, policy, start, resolution=None):
    """One trial through the Gymnasium environment, the policy looked up by the plain partition."""
    env = gym.make("somrl/TruckBacking-v0", task=task).unwrapped
    bounds = np.degrees(task.input_bounds)
    obs, _ = env.reset(seed=0, options={"distance": start[0], "goal_angle": math.degrees(start[1]),
                                        "hitch_angles": list(np.degrees(start[2:]))})
    visited = set()
    while True:
        u = _reference_region(np.degrees(obs), bounds, eta, resolution)
        visited.add(u)
        obs, _, terminated, truncated, info = env.step(int(policy[u]))
        if terminated or truncated:
            return bool(info.get("is_success")), visited


@pytest.mark.parametrize("task, eta", [(SMALL, 3), (SMALL, 4), (SMALL.replace(partition_hitch=40), 4),
                                       (TWO, 2), (TWO.replace(partition_goal=30, success_test="point"), 3)],
                         ids=["small-3", "small-4", "small-4-hitch40", "two-2", "two-3-goal30-point"])
def test_policy_outcomes_match_the_environment_driven_by_a_plain_partition(task, eta):
    # random sign policies often circle until the 100,000-step cap; a step limit (a failure of the task,
    # read by both the compiled scorer and the env) ends those trials sooner, the rules unchanged
    task = task.replace(max_steps=800)
    rng = np.random.default_rng(11)
    cfg = ceiling_config(task, eta)
    ps = PolicySystem(task, cfg)
    resolution = cfg.input_resolution if cfg.integer else None  # the two-trailer set reads integers
    starts = draw_starts(task, 12, seed=5, stream=1)
    for _ in range(4):
        policy = rng.integers(0, 2, ps.n_units).astype(np.uint8)
        success, visited = ps.outcomes(policy, starts)
        for i, start in enumerate(starts):
            ref_success, ref_visited = _reference_trial(task, eta, policy, start, resolution)
            assert success[i] == ref_success
            assert set(np.flatnonzero(visited[i])) == ref_visited
        assert ps.score(policy[None, :], starts)[0] == success.sum()


def test_policy_system_refuses_bad_input():
    ps = PolicySystem(SMALL, ceiling_config(SMALL, 2))
    with pytest.raises(ValueError, match="policies: need rows of 4 signs"):
        ps.score(np.zeros((2, 5), dtype=np.uint8), draw_starts(SMALL, 3, 0, 1))
    with pytest.raises(ValueError, match="config: sign policies are the policies of a fixed partition"):
        PolicySystem(SMALL, LearnerConfig(version=3, units=2))
    with pytest.raises(ValueError, match="task: sign policies are scored on the exact task"):
        PolicySystem(TASKS["robot"], LearnerConfig(version=1, units=2))
    with pytest.raises(ValueError, match="task: the ceiling is defined on the exact task; robot has noise"):
        ceiling_config(TASKS["robot"], 2)
    with pytest.raises(ValueError, match="search: unknown field"):
        CeilingSearch.from_dict({"colour": 1})
    assert CeilingSearch.from_dict({"fresh": 7}, CeilingSearch.quick()) == CeilingSearch.quick().__class__(
        **{**CeilingSearch.quick().__dict__, "fresh": 7})


def test_exhaustive_ceiling_at_2_units_is_the_best_of_every_policy_on_its_confirm_starts():
    search = CeilingSearch.tiny()
    c = find_ceiling(SMALL, 2, search, seed=3, threads=2)
    assert c.exhaustive and c.kind == "exhaustive" and c.starts == search.fresh
    ps = PolicySystem(SMALL, ceiling_config(SMALL, 2))
    every = ((np.arange(16)[:, None] >> np.arange(4)) & 1).astype(np.uint8)
    confirm = ps.score(every, draw_starts(SMALL, search.confirm, 3, 3))
    chosen = int(np.flatnonzero((every == c.policy).all(axis=1))[0])
    assert confirm[chosen] == confirm.max()
    fresh = ps.score(c.policy[None, :], draw_starts(SMALL, search.fresh, 3, 9))[0]
    assert fresh == c.successes  # the reported score is on the fresh starts
    # the percent and its exact 95 % interval, computed here with scipy from the same counts
    from scipy.stats import binomtest

    assert 0 < c.successes < c.starts and c.percent == pytest.approx(100 * c.successes / c.starts)
    ci = binomtest(c.successes, c.starts).proportion_ci(0.95, method="exact")
    assert c.interval == pytest.approx((100 * ci.low, 100 * ci.high), abs=1e-9)
    # the same search with another number of threads: the same answer, bitwise
    again = find_ceiling(SMALL, 2, search, seed=3, threads=1)
    np.testing.assert_array_equal(again.policy, c.policy)
    assert again.successes == c.successes


def test_the_ceiling_bounds_the_fixed_learners():
    c = find_ceiling(SMALL, 2, CeilingSearch.tiny(), seed=0)
    for version in (1, 2):
        cfg = configure(SMALL, version, 2)
        rate = run_batch(SMALL, cfg, runs=4, seed=1, threads=2).ultimate_success_rate()
        assert rate <= c.interval[1] + 5.0  # 4 runs x 50 trials: a few points of noise


def test_greedy_flips_repair_a_flipped_region_and_never_lose():
    task, eta = SMALL, 4
    cfg = ceiling_config(task, eta)
    ps = PolicySystem(task, cfg)
    starts = draw_starts(task, 150, seed=2, stream=5)
    # a good policy (the exhaustive one at 4 units, region by region: hitch rows, goal columns)
    good = np.array([int(c == "R") for c in "LLRR" "RRRL" "RRLL" "LLLL"], dtype=np.uint8)
    base = int(ps.score(good[None, :], starts)[0])
    _success, visited = ps.outcomes(good, starts)
    u = int(np.argmax(visited.sum(axis=0)))  # the busiest region
    bad = good.copy()
    bad[u] ^= 1
    worse = int(ps.score(bad[None, :], starts)[0])
    assert worse < base
    fixed, score = improve_policy(task.to_dict(), cfg.to_dict(), bad, starts, sweeps=3)
    assert score >= base and score == ps.score(fixed[None, :], starts)[0]


def test_heuristic_search_is_a_lower_bound_and_reports_the_learners_policies():
    c = find_ceiling(TWO, 3, CeilingSearch.tiny(), seed=0, threads=2)
    assert not c.exhaustive and c.kind == "lower bound"
    assert sorted(c.seeds) == ["v1 run 0", "v2 run 0"]
    assert policy_table(c).count("hitch_1 [") == 3


def test_the_policy_table_speaks_the_plants_units():
    import dataclasses

    from somrl.tasks import get_task

    car = get_task("mountaincar-v0")
    c = dataclasses.replace(find_ceiling(TWO, 2, CeilingSearch.tiny(), seed=0, threads=1), task=car, units=2,
                            policy=np.array([0, 1, 1, 0], dtype=np.uint8), visits=np.ones(4, dtype=np.int64))
    table = policy_table(c)
    assert table.splitlines()[0].startswith("position / velocity") and "[-1.20, -0.30]" in table
    assert "deg" not in table and "goal" not in table


def test_clopper_pearson():
    assert clopper_pearson(0, 10)[0] == 0.0 and clopper_pearson(10, 10)[1] == 100.0
    lo, hi = clopper_pearson(50, 100)
    assert lo == pytest.approx(39.83, abs=0.01) and hi == pytest.approx(60.17, abs=0.01)


def test_thesis_margin_flags_only_beyond_both_errors():
    c = find_ceiling(SMALL, 2, CeilingSearch.tiny(), seed=0)
    value, _above = thesis_margin(c, 1)
    assert value == pytest.approx(4.24)
    fake = {(1, 2, 1): c.interval[1] + 0.1, (1, 2, 2): c.interval[1] + 5.0}
    assert thesis_margin(c, 1, fake)[1] is False  # within the thesis's own sampling error
    assert thesis_margin(c, 2, fake)[1] is True
    rows = ceiling_rows([c], ours={(1, 2, 1): 1.0, (1, 2, 2): 2.0}, thesis=fake)
    assert rows[0]["above"] == ["v2"] and rows[0]["ours_v1"] == 1.0
    assert "**" in ceiling_markdown(rows)


def test_ceiling_table_resumes_and_recomputes_a_damaged_file(tmp_path):
    table = CeilingTable(tmp_path / "c")
    search = CeilingSearch.tiny()
    a, new = table.get(SMALL, 2, search, 0)
    assert new
    b, new = table.get(SMALL, 2, search, 0)
    assert not new and b.successes == a.successes and (b.policy == a.policy).all()
    assert Ceiling.from_dict(json.loads(json.dumps(a.to_dict()))).to_dict() == a.to_dict()
    path = table.path(table.key(SMALL, 2, search, 0, None))
    path.write_text("{not json")
    c, new = table.get(SMALL, 2, search, 0)
    assert new and c.successes == a.successes
    other = table.key(SMALL.replace(target_radius=4.0), 2, search, 0, None)
    assert other != table.key(SMALL, 2, search, 0, None)


def test_ceiling_cli_tiny_exhaustive_at_2_units(tmp_path, capsys):
    md = tmp_path / "ceilings.md"
    args = ["ceiling", "--task", "small-angles", "--units", "2", "--out", str(tmp_path / "c"), "--no-progress",
            "--markdown", str(md)] + [arg for k, v in CeilingSearch.tiny().to_dict().items()
                                          for arg in ("--search", f"{k}={json.dumps(v)}")]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "small-angles, 2 units per input: ceiling" in out and "every one of the 16 policies" in out
    assert "| small-angles | 2 |" in md.read_text()
    assert main(args + ["--json"]) == 0  # resumed from the folder
    data = json.loads(capsys.readouterr().out)
    assert data["ceilings"][0]["kind"] == "exhaustive" and data["rows"][0]["units"] == 2


@pytest.mark.parametrize("field, value, message", [
    ("elite", 0.0, "elite: must be a number in (0, 1), got 0.0"),
    ("elite", 1.0, "elite: must be a number in (0, 1), got 1.0"),
    ("smoothing", 1, "smoothing: must be a number in [0, 1), got 1"),
    ("smoothing", True, "smoothing: must be a number in [0, 1), got True"),
    ("smoothing", math.nan, "smoothing: must be a number in [0, 1), got nan"),
    ("smoothing", -0.1, "smoothing: must be a number in [0, 1), got -0.1"),
    ("fresh", 0, "fresh: must be a whole number >= 1, got 0"),
    ("fresh", 2.0, "fresh: must be a whole number >= 1, got 2.0"),
    ("restarts", True, "restarts: must be a whole number >= 1, got True"),
    ("keep", (2048, 0), "keep: must be two whole numbers >= 1, got (2048, 0)"),
    ("screen", 5, "screen: must be two whole numbers >= 1, got 5"),
    ("screen", (), "screen: must be two whole numbers >= 1, got ()"),
    ("screen", (30, 200, 5), "screen: must be two whole numbers >= 1, got (30, 200, 5)"),
    ("confirm", (3, 4), "confirm: must be a whole number >= 1, got (3, 4)"),
    ("learner_runs", -1, "learner_runs: must be a whole number >= 0, got -1"),
])
def test_ceiling_search_fields_are_checked(field, value, message):
    with pytest.raises(ValueError) as e:
        CeilingSearch(**{field: value})
    assert str(e.value) == message


def test_ceiling_search_field_bounds_are_allowed():
    s = CeilingSearch(smoothing=0.0, elite=0.999, learner_runs=0, keep=(1, 1))
    assert (s.smoothing, s.elite, s.learner_runs, s.keep) == (0.0, 0.999, 0, (1, 1))


@pytest.mark.parametrize("args, message", [
    (["--task", "nope"], "task: unknown task 'nope'"),
    (["--units", "1"], "units: values must lie in 2-1000"),
    (["--learner-version", "4"], "-v/--learner-version: the ceiling is defined for the fixed partition of versions 1-2"),
    (["--reading", "bumper=1"], "--reading: unknown field(s) ['bumper'] of small-angles; allowed: name, "),
    (["--reading", "goal_reference=cab"], "goal_reference: must be one of rear, middle, hitch"),
    (["--reading", "start_angle=5"], "start_angle: only the two-trailers task"),
    (["--task", "robot"], "task: the ceiling is defined on the exact task"),
    (["--search", "fresh=0"], "fresh: must be a whole number >= 1"),
    (["--search", "screen=5"], "screen: must be two whole numbers >= 1, got 5"),
    (["--search", "colour=1"], "search: unknown field(s) ['colour']"),
])
def test_ceiling_cli_bad_input_is_one_line_exit_2(args, message, capsys):
    assert main(["ceiling", "--no-progress", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


@pytest.mark.slow
def test_ceiling_on_a_dask_cluster_equals_the_local_one():
    pytest.importorskip("distributed")
    from somrl.runner.engines import DaskEngine, LocalEngine

    search = CeilingSearch.tiny()
    local = find_ceiling(TWO, 2, search, seed=4, engine=LocalEngine(2))
    with DaskEngine(workers=2) as engine:
        remote = find_ceiling(TWO, 2, search, seed=4, engine=engine)
    np.testing.assert_array_equal(remote.policy, local.policy)
    np.testing.assert_array_equal(remote.visits, local.visits)
    assert remote.successes == local.successes and remote.policies_scored == local.policies_scored


def test_engines_map_keeps_the_order_of_the_calls():
    from somrl.runner.engines import LocalEngine

    assert LocalEngine(2).map(lambda a, b: a * b, [(i, 2) for i in range(9)]) == [2 * i for i in range(9)]
