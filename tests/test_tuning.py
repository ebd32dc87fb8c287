"""One tuning budget for every method (somrl.calibrate.tuning, `somrl tune`): tiny searches on an easy task."""

from __future__ import annotations

import json

import numpy as np
import pytest

from somrl.calibrate.methods import PEER_UNITS, TUNED_METHODS, TUNING_SPACES, published_params, tuned_config
from somrl.calibrate.tuning import TuneResult, setting_score, tune
from somrl.cli import main
from somrl.peers import method_config
from somrl.runner.compare import method_entry
from somrl.tasks import get_task
from test_peers import EASY

TASK = EASY.replace(trials=60)
SMALL = {"budget": 3, "runs": 2, "trials": 60, "threads": 2}


@pytest.mark.parametrize("task", ["small-angles", "large-angles", "two-trailers", "cart-pole"])
def test_the_published_setting_is_in_every_space_and_is_what_compare_enters(task):
    import optuna

    t = get_task(task)
    for method in TUNED_METHODS:
        params = published_params(method, t)
        study = optuna.create_study()
        study.enqueue_trial(params)
        trial = study.ask()
        config = tuned_config(method, t, TUNING_SPACES[method](trial, t))
        for name, value in params.items():  # inside its distribution: not replaced by a draw
            assert trial.distributions[name]._contains(trial.distributions[name].to_internal_repr(value)), name
        published = method_entry(method, t)  # the comparison's "as published" entry
        assert config.to_dict() == published.to_dict(), method
        if method in ("boxes", "ase-ace"):  # the cart-pole's own 162 boxes, as published; the grid elsewhere
            assert published.boxes == ("task" if task == "cart-pole" else "grid")
            assert method_config(method).units == PEER_UNITS
        assert ("boxes" in params) == (task == "cart-pole" and method in ("boxes", "ase-ace", "v2"))


def test_every_shipped_tuning_is_what_its_fields_make_today_and_starts_as_published():
    """The comparison's tuned entries are the shipped ``best_config``s: each must still be what its
    fields make (a change of the calibrated defaults beneath it fails here), and each study's first
    setting must be today's as-published entry."""
    from importlib.resources import files

    from somrl.calibrate.tuning import shipped_config, shipped_tuning
    from somrl.data import TUNED

    shipped = sorted(p.name for p in files("somrl.data").joinpath(TUNED).iterdir() if p.name.endswith(".json"))
    assert len(shipped) >= 15
    for name in shipped:
        method, task = next((m, name[len(m) + 1:-5]) for m in TUNED_METHODS if name.startswith(m + "-"))
        t = get_task(task)
        result = shipped_tuning(method, t)
        assert (result.entry, result.task, result.seed) == (method, task, 1), name
        assert result.method == ("hougen" if method.startswith("v") else method)
        assert tuned_config(method, t, result.best_fields).to_dict() == result.best_config, name
        assert shipped_config(method, t).to_dict() == result.best_config, name
        assert tuned_config(method, t, result.published_fields).to_dict() == method_entry(method, t).to_dict(), name
        assert result.best_score == min(s.score for s in result.settings) <= result.published_score, name
    assert shipped_tuning("boxes", "robot") is None and shipped_config("boxes", "robot") is None


def test_the_cart_pole_is_scored_by_its_first_balanced_trial():
    s = np.zeros((3, 100))
    s[0, 64] = 1  # balanced first at trial 65
    s[1, [9, 50]] = 1  # at trial 10 (and later)
    score, reached, final = setting_score(s, 100, get_task("cart-pole").headline)
    assert (score, reached) == (65.0, 2) and final == pytest.approx(200 / 150)  # trials 65 and 51 are among the last 50
    assert setting_score(s, 100, "to-80")[:2] == (101.0, 0)  # 80 % of balanced trials: flat
    with pytest.raises(ValueError, match="headline: must be one of to-80, first-success"):
        setting_score(s, 100, "first")


@pytest.mark.parametrize("method", ["v2", "ase-ace"])
def test_a_cart_pole_search_scores_the_first_balance_and_searches_the_decoder(method):
    cart = get_task("cart-pole").replace(trial_cap=300)  # "balanced" at 300 steps: a tiny, fast search
    result = tune(method, cart, budget=4, runs=2, trials=50, threads=2)
    assert result.headline == "first-success" and "first success" in result.to_dict()["scoring"]
    assert {s.fields["boxes"] for s in result.settings} <= {"task", "grid"}
    for s in result.settings:
        config = tuned_config(method, cart, s.fields)
        assert config.boxes == s.fields["boxes"]
        if s.fields["boxes"] == "task":  # units unused: one configuration per decoder
            assert config.units == 6
    assert TuneResult.from_dict(json.loads(result.to_json())).headline == "first-success"
    data = json.loads(result.to_json())  # the entry and the method's one name; a file of before, "method" alone
    assert (data["entry"], data["method"]) == (method, result.method) and TuneResult.from_dict(data) == result
    old = {k: v for k, v in data.items() if k != "entry"} | {"method": method}
    assert TuneResult.from_dict(old) == result


@pytest.mark.parametrize("method", ["sarsa", "v6"])
def test_a_search_starts_as_published_never_ends_worse_and_repeats(method):
    result = tune(method, TASK, **SMALL)
    assert len(result.settings) == 3 == result.budget
    first = result.settings[0]
    published = method_entry(method, TASK)
    assert tuned_config(method, TASK, first.fields).to_dict() == published.to_dict()
    assert result.published_fields == first.fields and result.published_score == first.score
    assert result.best_score <= result.published_score
    assert result.best_score == min(s.score for s in result.settings)
    assert 50 <= result.best_score <= 61  # trials to 80 % over a 50-trial window, or trials + 1
    assert tuned_config(method, TASK, result.best_fields).to_dict() == result.best_config
    assert tune(method, TASK, **SMALL).to_dict() == result.to_dict()  # deterministic
    assert json.loads(result.to_json())["best_fields"] == result.best_fields


def test_a_study_resumes_with_only_the_missing_settings_and_draws_as_one_session(tmp_path):
    path = tmp_path / "sub" / "sarsa.journal"
    scored = []
    args = {**SMALL, "study": path, "on_setting": scored.append}
    two = tune("sarsa", TASK, **(args | {"budget": 2}))
    assert len(scored) == 2 and len(two.settings) == 2 and path.is_file()
    again = tune("sarsa", TASK, **(args | {"budget": 2}))
    assert len(scored) == 2 and again.to_dict() == two.to_dict()  # nothing missing: nothing run
    three = tune("sarsa", TASK, **(args | {"budget": 3}))
    assert len(scored) == 3 and [s.number for s in scored] == [0, 1, 2]
    assert three.to_dict() == tune("sarsa", TASK, **SMALL).to_dict()  # the same as one in-memory session
    assert tune("sarsa", TASK, **(args | {"budget": 2})).settings == three.settings[:2]
    assert not list(path.parent.glob("*lock"))
    with pytest.raises(ValueError, match=r"^study: .* differs in runs from what is asked"):
        tune("sarsa", TASK, **(args | {"runs": 3}))
    with pytest.raises(ValueError, match=r"^study: .* differs in method from what is asked"):
        tune("boxes", TASK, **(args | {"budget": 1}))


def test_the_score_is_the_median_trials_to_80_counting_never_as_trials_plus_one():
    good = np.ones(60, dtype=bool)
    late = np.r_[np.zeros(15, dtype=bool), np.ones(45, dtype=bool)]  # trials 6-55: 40 of 50 successes
    never = np.zeros(60, dtype=bool)
    assert setting_score(np.array([good, late, never]), 60) == (55.0, 2, pytest.approx((100 + 90 + 0) / 3))
    assert setting_score(np.array([never, never, good]), 60)[:2] == (61.0, 1)


def test_ase_decisions_depend_on_sigma_over_alpha_only():
    from somrl.runner import run_many

    a, b = run_many([(TASK, method_config("ase-ace", alpha=1000.0, sigma=0.5), 2, 60, 1),
                     (TASK, method_config("ase-ace", alpha=10.0, sigma=0.005), 2, 60, 1)], threads=2)
    assert np.array_equal(a.success, b.success) and np.array_equal(a.lengths, b.lengths)


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"method": "dqn"}, "method: dqn is not tuned here"),
    ({"method": "ppo"}, "method: ppo is not tuned here"),
    ({"method": "v3"}, "method: must be one of"),
    ({"budget": 0}, "budget:"),
    ({"runs": 0}, "runs:"),
    ({"trials": 20}, "trials:"),
    ({"seed": 0}, "seed: 0 is the seed of the comparison's table"),
    ({"seed": -1}, "seed:"),
])
def test_bad_input_is_one_line_naming_the_field(kwargs, field):
    args = {"method": "boxes", "task": TASK} | SMALL | kwargs
    with pytest.raises(ValueError) as e:
        tune(**args)
    assert str(e.value).startswith(field) and "\n" not in str(e.value)


@pytest.mark.parametrize(("argv", "field"), [
    (["--method", "dqn"], "method:"),
    (["--method", "nope"], "method:"),
    (["--method", "boxes", "--budget", "0"], "budget:"),
    (["--method", "boxes", "--runs", "0"], "runs:"),
    (["--method", "boxes", "--seed", "0"], "seed:"),
    (["--method", "boxes", "--task", "nope"], "task:"),
])
def test_somrl_tune_bad_input_is_one_line_and_exit_2(argv, field, capsys, tmp_path):
    assert main(["tune", *argv, "--no-progress", "--study", str(tmp_path / "s.journal")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"somrl: error: {field}") and "\n" not in err
    assert not list(tmp_path.iterdir())  # nothing created


def test_somrl_tune_writes_and_prints_the_result(capsys, tmp_path):
    out = tmp_path / "boxes.json"
    assert main(["tune", "--method", "boxes", "--task", "small-angles", "--budget", "2", "--runs", "2",
                 "--trials", "60", "--threads", "2", "--no-progress", "--json", "--out", str(out)]) == 0
    printed = json.loads(capsys.readouterr().out)
    stored = json.loads(out.read_text())
    assert printed["best_fields"] == pytest.approx(stored["best_fields"]) and len(stored["settings"]) == 2
    assert stored["settings"][0]["fields"] == {"units": 6, "trust": 20.0, "decay": 0.99, "merit": "life"}  # K 20: 1983
    assert stored["seed"] == 1 and stored["trials"] == 60 and stored["method"] == "boxes"


def test_an_interrupted_study_keeps_its_settings_and_resumes_to_the_same_result(tmp_path):
    from somrl.errors import Interrupted

    path = tmp_path / "v6.journal"
    calls = []

    def stop_in_the_second_setting(done, total):
        calls.append(done)
        if done > SMALL["runs"]:  # a run of setting 1 has finished: Ctrl-C while it is running
            raise KeyboardInterrupt

    with pytest.raises(Interrupted, match="kept in"):
        tune("v6", TASK, **SMALL, study=path, progress=stop_in_the_second_setting)
    assert path.is_file() and not list(tmp_path.glob("*lock"))
    scored = []
    resumed = tune("v6", TASK, **SMALL, study=path, on_setting=scored.append)
    assert len(scored) == 2  # the interrupted setting again, and the last
    assert [s.fields for s in resumed.settings] == [s.fields for s in tune("v6", TASK, **SMALL).settings]
    assert [s.score for s in resumed.settings] == [s.score for s in tune("v6", TASK, **SMALL).settings]


def test_a_new_study_interrupted_before_any_setting_leaves_no_file(tmp_path):
    from somrl.errors import Interrupted

    def stop(done, total):
        raise KeyboardInterrupt

    path = tmp_path / "boxes.journal"
    with pytest.raises(Interrupted, match="no trial finished"):
        tune("boxes", TASK, **SMALL, study=path, progress=stop)
    assert not list(tmp_path.iterdir())
