"""The peers on the task they were published on: ASE/ACE on the cart-pole of Barto, Sutton and
Anderson (1983) with the paper's parameters and its 162 threshold boxes balances the pole within
the paper's runs about as often as published, and fails to when a rule of its critic or of its
eligibility trace is broken; the task's thresholds, the peers' ``boxes`` field, and bad input.

docs/comparison.md ("The peers on the task they were published on") has the full measurement
(100 runs) beside the published figures."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from somrl.peers import method_config
from somrl.store import CellRequest
from somrl.tasks import TASKS, Task, get_task
from somrl.tasks.cart_pole import PAPER_BOX_THRESHOLDS

CART = get_task("cart-pole")
PAPER_RUN = CART.replace(run_cap=500_000)  # the paper's runs: 100 trials or 500,000 steps
RUNS = 20
# The project's target for the share of runs that balance a 100,000-step trial within 100 trials is
# 45-80 %. Over 20 runs, a share within the target gives at least 4 and at most 20 balancing runs
# but for a chance of 1 % or less at either end (binomial, p = 0.45 below, p = 0.80 above).
# Measured (seed 0): 15 of these 20 runs within the paper's run cap (57 of 100; 64 of 100 without it).
LOW, HIGH = 4, 20


def _balancing_runs(**fields) -> int:
    from somrl.runner import run_many

    (r,) = run_many([(PAPER_RUN, method_config("ase-ace", boxes="task", **fields), RUNS, 100, 0)], threads=2)
    return int(r.success.any(axis=1).sum())  # a success is a trial that reached the 100,000-step cap


@pytest.mark.slow  # about 9 s on 2 cores with warm numba caches (the paper's setting alone: 7 s)
def test_ase_ace_balances_as_published_and_not_with_its_rules_broken():
    paper = _balancing_runs()
    assert LOW <= paper <= HIGH, paper
    # (a) the critic's TD error without gamma p(t): r^ = r - p(t - 1). (Its sign cannot be turned
    # from the configuration; gamma = 0 removes the term the sign would act on.)
    no_prediction = _balancing_runs(gamma=0.0)
    # (b) the ASE's trace does not decay over time: delta = 0 leaves the one-step trace e = y x, so
    # only the last action before a change of the critic's prediction is credited.
    one_step_trace = _balancing_runs(delta=0.0)
    assert no_prediction < LOW and one_step_trace < LOW, (no_prediction, one_step_trace)


# ---- the task's thresholds and the peers' choice of boxes

def test_the_cart_pole_has_the_papers_162_boxes():
    assert CART.box_thresholds == PAPER_BOX_THRESHOLDS == ((-0.8, 0.8), (-0.5, 0.5), (-6.0, -1.0, 0.0, 1.0, 6.0),
                                                           (-50.0, 50.0))
    thresholds, counts = CART.box_table  # in the inputs' units: m, m/s, rad, rad/s
    assert counts.tolist() == [2, 2, 5, 2] and int(np.prod(counts + 1)) == 162
    np.testing.assert_array_equal(thresholds[2], [math.radians(v) for v in (-6.0, -1.0, 0.0, 1.0, 6.0)])
    np.testing.assert_array_equal(thresholds[3, :2], [-math.radians(50.0), math.radians(50.0)])
    assert np.isnan(thresholds[0, 2:]).all()
    # the default is left out of the task's plain data (stored keys stay), another value is kept
    assert "box_thresholds" not in CART.to_dict()
    other = CART.replace(box_thresholds=((0.0,), (), (-3.0, 3.0), (0.0,)))
    d = json.loads(json.dumps(other.to_dict()))
    assert d["box_thresholds"] == [[0.0], [], [-3.0, 3.0], [0.0]]
    back = Task.from_dict(d)
    assert back == other and back.box_table[1].tolist() == [1, 0, 2, 1]


@pytest.mark.parametrize("value,message", [
    (((0.8, -0.8), (-0.5, 0.5), (0.0,), (0.0,)), "input 0 (x)'s thresholds must increase strictly"),
    (((-0.8, 0.8), (-0.5, 0.5), (-1.0, -1.0), (0.0,)), "input 2 (theta)'s thresholds must increase strictly"),
    (((-0.8, 0.8), (-0.5, math.inf), (0.0,), (0.0,)), "input 1 (x_dot)'s thresholds must be finite"),
    (((-0.8, 0.8), (-0.5, 0.5), (0.0,), (math.nan,)), "input 3 (theta_dot)'s thresholds must be finite"),
    (((-0.8, 0.8), (-0.5, 0.5), (0.0,)), "must be one sequence of thresholds per input"),
    ("0.8", "must be one sequence of thresholds per input"),
    (((-0.8, 0.8), (-0.5, 0.5), (0.0,), ("a",)), "must be one sequence of numbers per input"),
])
def test_bad_thresholds_name_the_field(value, message):
    with pytest.raises(ValueError, match=rf"^box_thresholds: {re.escape(message)}"):
        CART.replace(box_thresholds=value)


def test_the_peers_choose_their_boxes_with_one_field():
    for method in ("boxes", "ase-ace"):
        grid, task = method_config(method), method_config(method, boxes="task")
        assert grid.boxes == "grid" and "boxes" not in grid.to_dict()  # stored keys of grid peers stay
        assert task.to_dict()["boxes"] == "task" and type(task).from_dict(task.to_dict()) == task
        assert "boxes=task" in task.describe() and "boxes" not in grid.describe()
        request = CellRequest(CART.to_dict(), grid.to_dict(), 2, 5, 0, method)
        assert CellRequest.from_dict(json.loads(json.dumps(request.as_dict()))).digest == request.digest
        with pytest.raises(ValueError, match=r"^boxes: must be one of 'grid', 'task', got 'paper'"):
            method_config(method, boxes="paper")
        with pytest.raises(ValueError, match=r"^boxes: 'task' needs a task with box thresholds of its own"):
            task.prepare(TASKS["small-angles"])
        # the task's boxes on the cart-pole: 162 of them, whatever units says
        prepared = task.prepare(CART)
        plant, lo, hi = prepared  # (plant, lo, hi) as every compiled peer's, and the thresholds
        assert plant.params == CART.kernel_params().params and lo.shape == hi.shape == (4,)
        assert prepared.counts.tolist() == [2, 2, 5, 2]
        from somrl.runner import run_many

        a, b = run_many([(CART, task, 2, 5, 1), (CART, task.replace(units=3), 2, 5, 1)], threads=2)
        np.testing.assert_array_equal(a.lengths, b.lengths)


# sha256(success, lengths)[:16] of 3 runs of 40 trials on seed 1, computed before the peers had a choice
# of boxes: the grid's runs are unchanged
GRID_BEFORE = {("small-angles", "boxes"): "d395710709dd39aa", ("small-angles", "ase-ace"): "e6cd343043edcd77",
               ("two-trailers", "boxes"): "0c3211a583d6addf", ("cart-pole", "ase-ace"): "41029400e0ddfca5"}


@pytest.mark.parametrize("task,method", sorted(GRID_BEFORE))
def test_the_grid_peers_run_as_before(task, method):
    import hashlib

    from somrl.runner import run_many

    (r,) = run_many([(get_task(task), method_config(method), 3, 40, 1)], threads=1)
    assert hashlib.sha256(r.success.tobytes() + r.lengths.tobytes()).hexdigest()[:16] == GRID_BEFORE[(task, method)]
