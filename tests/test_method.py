"""The one base class of every method (somrl.method.Method): each registered method subclasses it, names its
entries and settings, enters a comparison and a tuning through it, and stored results keep loading."""

import dataclasses

import numpy as np
import pytest

from somrl.learner.config import CRITIC_SETTINGS, LearnerConfig, best_units
from somrl.learner.presets import configure
from somrl.method import Method
from somrl.peers import (
    METHODS,
    entries,
    entry_class,
    entry_method,
    method_agent,
    method_class,
    published_config,
)
from somrl.runner.compare import COMPARE_METHODS, method_entry, split_entry
from somrl.tasks import get_task


@pytest.mark.parametrize("method", METHODS)
def test_every_method_subclasses_the_base_and_round_trips_its_data(method):
    cls = method_class(method)
    assert issubclass(cls, Method) and dataclasses.is_dataclass(cls)
    assert cls.method == method and cls.label
    config = cls()
    assert cls.from_dict(config.to_dict()) == config
    assert config.describe().startswith(cls.label if method != "hougen" else "version")
    for entry in cls.entries():
        assert entry_method(entry) == method and entry_class(entry) is cls
    assert set(cls.settings) <= {"published", "tuned", *CRITIC_SETTINGS} and "published" in cls.settings


def test_the_entries_are_each_class_s_and_hougen_s_are_its_versions():
    assert COMPARE_METHODS == tuple(entries())
    assert [e for e, m in entries().items() if m == "hougen"] == ["v1", "v2", "v3", "v4", "v5", "v6"]
    assert LearnerConfig(version=3).entry() == "v3" and method_class("sarsa")().entry() == "sarsa"
    with pytest.raises(ValueError, match="methods: must be among v1, v2"):
        entry_method("v7")
    with pytest.raises(ValueError, match="Hougen's entries are v1"):
        LearnerConfig.entry_version("boxes")


@pytest.mark.parametrize("task", ["small-angles", "two-trailers", "cart-pole"])
def test_hougen_enters_as_published_at_the_thesis_s_best_size_with_the_task_s_set(task):
    t = get_task(task)
    for v in (2, 6):
        want = configure(t, v, best_units(t, v))
        assert LearnerConfig.published(f"v{v}", t) == want == published_config(f"v{v}", t) == method_entry(f"v{v}", t)
        assert method_entry(f"v{v}:relative-critic", t) == want.replace(critic="relative")
        fields = {"units": 4, "half_life": 9}
        assert LearnerConfig.tuned(f"v{v}", t, fields) == configure(t, v, 4, half_life=9)


def test_a_peer_enters_with_its_published_values_and_on_the_task_s_boxes_where_it_has_them():
    boxes = entry_class("boxes")
    assert boxes.published("boxes", get_task("small-angles")) == boxes(trust=20.0, decay=0.99)
    assert boxes.published("boxes", get_task("cart-pole")).boxes == "task"
    assert entry_class("sarsa").published("sarsa", get_task("cart-pole")) == entry_class("sarsa")()
    assert entry_class("sarsa").tuned("sarsa", None, {"alpha": 0.5}) == entry_class("sarsa")(alpha=0.5)


@pytest.mark.parametrize("name, message", [
    ("dqn:tuned", "methods: dqn has no tuned setting"),
    ("boxes:relative-critic", "methods: boxes has no relative-critic setting"),
    ("sarsa:task-critic", "methods: sarsa has no task-critic setting"),
])
def test_a_setting_a_method_s_class_does_not_have_is_refused(name, message):
    with pytest.raises(ValueError, match=message):
        split_entry(name)
    assert split_entry(name.split(":")[0]) == (name.split(":")[0], "published")


def test_only_a_method_that_acts_step_by_step_gets_an_agent(tmp_path):
    from somrl.learner.agent import Agent

    task = get_task("small-angles")
    agent = method_agent(configure(task, 2, 4), task=task, seed=3)
    assert isinstance(agent, Agent) and agent.config == configure(task, 2, 4) and LearnerConfig.can_act
    assert agent.act(np.zeros(task.n_inputs)) in (0, 1)
    agent.end_trial(False)
    agent.save(tmp_path / "a.npz")
    back = Agent.load(tmp_path / "a.npz")
    assert back.config == agent.config and np.array_equal(back.system.out_w, agent.system.out_w)
    for method in METHODS[1:]:
        assert not method_class(method).can_act
        with pytest.raises(ValueError, match="runs whole runs only; step by step: Hougen"):
            method_agent(method_class(method)(), task=task)
