"""Hougen's fixed versions on a task's own boxes (``LearnerConfig.boxes="task"``): the cart-pole's
162 boxes of Barto, Sutton & Anderson (1983), read as the peers read them, on a lattice of
3 x 3 x 6 x 3 units over which cooperation (eq 4.5, eq 4.10) is taken. Plain references written
from the paper's thresholds and the thesis's equations; the batch runner, the env and a saved
agent as one system; bad input."""

from __future__ import annotations

import itertools
import json
import math
import re

import numpy as np
import pytest

from somrl.cli import main
from somrl.lattice import neighbourhood
from somrl.learner import Agent, LearnerConfig, run_agent
from somrl.learner.presets import configure
from somrl.response.kernels import cooperate
from somrl.runner import run_batch
from somrl.tasks import get_task

CART = get_task("cart-pole")
# the paper's thresholds, written out here from its text (x m, x' m/s, theta deg, theta' deg/s)
PAPER = ((-0.8, 0.8), (-0.5, 0.5), (-6.0, -1.0, 0.0, 1.0, 6.0), (-50.0, 50.0))
SIZES = (3, 3, 6, 3)


def _paper_box(x, read=lambda v: v) -> int:
    """The paper's box of input ``x`` (m, m/s, rad, rad/s): on each input the number of thresholds
    below it, a point on a threshold in the lower box; ``read`` maps a value (input or threshold,
    in the inputs' units) to what the system compares."""
    units = (lambda t: t, lambda t: t, math.radians, math.radians)
    flat = 0
    for i, thresholds in enumerate(PAPER):
        j = sum(1 for t in thresholds if read(units[i](t)) < read(x[i]))
        flat = flat * SIZES[i] + j
    return flat


def _points():
    rng = np.random.default_rng(3)
    bounds = CART.input_bounds
    pts = [rng.uniform(bounds[:, 0], bounds[:, 1]) for _ in range(400)]
    on = [[0.8, 0.0, math.radians(1.0), 0.0], [-0.8, 0.5, math.radians(-6.0), math.radians(50.0)],
          [0.0, -0.5, 0.0, math.radians(-50.0)], [0.8000001, 0.4999999, math.radians(6.0) + 1e-12, 0.0],
          [5.0, -5.0, 1.0, -9.0]]  # on thresholds, just beside them, and beyond the bounds
    return np.array(pts + on)


@pytest.mark.parametrize("version", [1, 2])
def test_the_fixed_versions_read_the_tasks_boxes_as_the_paper_does(version):
    config = configure(CART, version, 6, boxes="task")
    agent = Agent(config=config, task=CART, seed=0)
    assert agent.system.out_w.shape == (162,)
    # the task's boxes, and the pole's own fields (POLE_SET), set away from the thesis's calibration
    pole = " (saturation=130000, half_life=2, output_init=2, coop_trials=1)"
    assert config.describe() == f"version {version}, the task's boxes{pole}"
    assert config.replace(critic="relative").describe() == f"version {version}, the task's boxes, relative critic{pole}"
    pts = _points()
    np.testing.assert_array_equal(agent.units_of(pts), [_paper_box(x) for x in pts])
    assert set(agent.units_of(pts)) <= set(range(162)) and len(set(agent.units_of(pts))) > 60


def test_an_integer_system_reads_inputs_and_thresholds_in_the_same_units():
    config = configure(CART, 1, 6, boxes="task", arithmetic="integer", input_resolution=20.0)
    agent = Agent(config=config, task=CART, seed=0)
    scale = 20.0 * 180.0 / math.pi
    pts = _points()
    want = [_paper_box(x, read=lambda v: math.floor(v * scale)) for x in pts]
    np.testing.assert_array_equal(agent.units_of(pts), want)
    with pytest.raises(ValueError, match=r"^boxes: input 2's thresholds are not strictly increasing"):
        configure(CART, 1, 6, boxes="task", arithmetic="integer", input_resolution=0.5).task_params(CART)


def _plain_neighbours(u: int, radius: int) -> list[int]:
    cu = np.unravel_index(u, SIZES)
    return [v for v in range(int(np.prod(SIZES)))
            if max(abs(a - b) for a, b in zip(np.unravel_index(v, SIZES), cu)) <= radius]


@pytest.mark.parametrize("radius", [0, 1, 2, 6])
def test_neighbourhoods_on_the_tasks_lattice_are_eq_4_5(radius):
    sizes = np.array(SIZES, dtype=np.int64)
    out = np.zeros(162, dtype=np.int64)
    for u in range(162):
        m = neighbourhood(u, radius, sizes, 4, np.zeros(16, dtype=np.int64), out)
        assert out[:m].tolist() == _plain_neighbours(u, radius), u


def test_cooperation_on_the_tasks_lattice_is_eq_4_10():
    w = np.random.default_rng(5).normal(size=162)
    got = w.copy()
    T = 13  # beta = 1 / (2 + (T - 1) div 10) = 1/3 on the staircase
    cooperate(got, 1, T, True, np.array(SIZES, dtype=np.int64), 4, np.zeros(162), np.zeros(16, dtype=np.int64),
              np.zeros(162, dtype=np.int64))
    beta = 1.0 / 3.0
    want = [(1 - beta) * w[i] + beta * w[_plain_neighbours(i, 1)].mean() for i in range(162)]
    np.testing.assert_allclose(got, want, rtol=1e-12)


def test_the_runner_the_env_and_a_saved_agent_are_one_system(tmp_path):
    import gymnasium as gym

    import somrl

    config = configure(CART, 2, 6, boxes="task", coop_width=2)
    batch = run_batch(CART, config, runs=1, trials=6, seed=4, threads=1, keep_first=True)
    env = gym.make(somrl.CART_POLE_ENV_ID)
    from somrl.seeds import run_seeds

    agent_seed, env_seed = run_seeds(4, 0)
    agent = Agent(config=config, task=CART, seed=agent_seed)
    out = run_agent(agent, env, 6, seed=env_seed)
    np.testing.assert_array_equal(out.lengths, batch.lengths[0])
    for a, b in zip(agent.system, batch.first_system):
        np.testing.assert_array_equal(a, b)
    agent.save(tmp_path / "cart.npz")
    loaded = Agent.load(tmp_path / "cart.npz")
    assert loaded.config == config and loaded.box_table is not None
    np.testing.assert_array_equal(loaded.system.out_w, agent.system.out_w)
    pts = _points()
    np.testing.assert_array_equal(loaded.units_of(pts), agent.units_of(pts))
    from_env = Agent.for_env(env, config=config, seed=agent_seed)  # the env's task gives the thresholds
    np.testing.assert_array_equal(from_env.units_of(pts), agent.units_of(pts))


def test_the_grid_is_unchanged_and_boxes_is_stored_only_when_set():
    assert "boxes" not in configure(CART, 2, 6).to_dict()
    task_boxes = configure(CART, 2, 6, boxes="task")
    assert task_boxes.to_dict()["boxes"] == "task"
    assert LearnerConfig.from_dict(task_boxes.to_dict()) == task_boxes
    p = configure(CART, 2, 6).task_params(CART)
    assert p.n_units == 6 ** 4 and p.sizes.tolist() == [6] * 4 and p.box_counts.shape == (0,)


@pytest.mark.parametrize("fields,message", [
    ({"version": 3, "boxes": "task"}, "boxes: 'task' (a task's own thresholds) needs the fixed partition"),
    ({"version": 1, "boxes": "cube"}, "boxes: must be one of"),
])
def test_bad_boxes_name_the_field(fields, message):
    with pytest.raises(ValueError, match="^" + re.escape(message)):
        LearnerConfig(**fields)


def test_the_task_boxes_need_a_task_that_has_them(capsys):
    config = LearnerConfig(version=1, boxes="task")
    with pytest.raises(ValueError, match=r"^boxes: 'task' needs a task with box thresholds of its own"):
        run_batch("small-angles", config, runs=1, trials=1)
    with pytest.raises(ValueError, match=r"^boxes: 'task' needs the task's thresholds"):
        Agent(config=config, bounds=[(-1, 1)] * 4)
    assert main(["train", "--task", "small-angles", "-v", "1", "--set", "boxes=task", "--runs", "1",
                 "--trials", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("somrl: error: boxes: 'task' needs a task with box thresholds") and "\n" not in err
    assert main(["train", "--task", "cart-pole", "-v", "2", "--set", "boxes=task", "--runs", "2", "--trials", "3",
                 "--threads", "1", "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    batch = run_batch("cart-pole", configure("cart-pole", 2, 6, boxes="task"), runs=2, trials=3, seed=0, threads=1)
    assert cli["lengths_by_run"] == batch.lengths.tolist()


def test_the_lattice_labels_every_box_once():
    """Each box of the 162 is one unit: the corners of every box classify to distinct labels."""
    agent = Agent(config=configure(CART, 1, 6, boxes="task"), task=CART, seed=0)
    mids = []
    edges = [(-1.0, *PAPER[0], 1.0), (-1.0, *PAPER[1], 1.0), (-10.0, *PAPER[2], 10.0), (-100.0, *PAPER[3], 100.0)]
    for j in itertools.product(*(range(n) for n in SIZES)):
        x = [(edges[i][j[i]] + edges[i][j[i] + 1]) / 2 for i in range(4)]
        mids.append([x[0], x[1], math.radians(x[2]), math.radians(x[3])])
    assert agent.units_of(np.array(mids)).tolist() == list(range(162))
