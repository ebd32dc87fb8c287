"""Borrowed views (somrl.views): they alias their owners, and the compiled trial loops count no references."""

from __future__ import annotations

import re
from typing import NamedTuple

import numpy as np
import pytest
from numba import njit

from somrl.views import borrowed, borrowed_record


class Inner(NamedTuple):
    scale: float
    data: np.ndarray


class Outer(NamedTuple):
    n: int
    values: np.ndarray
    inner: Inner


@njit(cache=False)
def _bump(rec):
    r = borrowed_record(rec)
    for i in range(r.values.shape[0]):
        r.values[i] += r.n
    r.inner.data[0] = r.inner.scale
    return r.values.sum() + r.inner.data.sum()


@njit(cache=False)
def _draws(rng, n):
    view = borrowed(rng)
    out = np.empty(2 * n)
    for i in range(n):
        out[2 * i] = view.random()
        out[2 * i + 1] = rng.random()
    return out


def test_a_borrowed_record_is_its_owner():
    rec = Outer(3, np.arange(4.0), Inner(-2.5, np.ones(2)))
    assert _bump(rec) == pytest.approx(0 + 1 + 2 + 3 + 12 - 2.5 + 1)
    np.testing.assert_array_equal(rec.values, [3.0, 4.0, 5.0, 6.0])  # written through the view
    np.testing.assert_array_equal(rec.inner.data, [-2.5, 1.0])


def test_a_borrowed_generator_draws_from_its_owners_stream():
    got = _draws(np.random.default_rng(7), 5)
    np.testing.assert_array_equal(got, np.random.default_rng(7).random(10))  # one stream, in turn


def _nrt_calls(py_func, args, name: str) -> int:
    """The reference-count calls in the LLVM IR of ``py_func``'s own function, compiled afresh for
    ``args`` (a function loaded from numba's cache has no IR to read)."""
    fresh = njit(nogil=True)(py_func)
    fresh(*args)
    ir = fresh.inspect_llvm(fresh.signatures[0])
    bodies = [f for f in re.split(r"^(?=define )", ir, flags=re.MULTILINE)
              if f.startswith("define") and re.search(rf"@\"?_ZN(?!7cpython)[^(\n]*{name}", f.split("\n")[0])]
    assert len(bodies) == 1, f"{name}: found {len(bodies)} bodies in the IR"
    return len(re.findall(r"call [^\n]*@NRT_(?:incref|decref)\b", bodies[0]))


@njit(cache=False, inline="always")
def _helper(rec, i):
    return rec.values[i % rec.values.shape[0]] * rec.inner.scale


def _loop(rec, n):
    total = 0.0
    for i in range(n):
        total += _helper(rec, i)
    return total


def _loop_borrowed(rec, n):
    rec = borrowed_record(rec)
    total = 0.0
    for i in range(n):
        total += _helper(rec, i)
    return total


def test_the_reference_count_check_sees_an_unborrowed_record():
    # the check below would pass vacuously if it could not see a counted binding: here it must
    rec = Outer(3, np.arange(4.0), Inner(0.5, np.ones(2)))
    assert njit(_loop)(rec, 10) == njit(_loop_borrowed)(rec, 10) == 6.5
    assert _nrt_calls(_loop, (rec, 10), "5_loop") > 0
    assert _nrt_calls(_loop_borrowed, (rec, 10), "14_loop_borrowed") == 0


@pytest.mark.slow
def test_the_batch_runners_trial_loop_counts_no_references():
    # every record and array the per-step loop hands on is borrowed (somrl.views: the rule); a
    # binding left unborrowed shows here as NRT_incref/NRT_decref calls in the loop's function
    from somrl.learner.presets import configure
    from somrl.learner.system import allocate, init_system
    from somrl.runner.batch import episode_work, run_task, task_arguments
    from somrl.seeds import generators
    from somrl.tasks import get_task

    task = get_task("small-angles")
    p = configure(task, 6, 3).task_params(task)
    targs = task_arguments(task, p)
    s = allocate(p)
    rng_agent, rng_start, rng_sense = generators(0, 0)
    init_system(rng_agent, p, targs[0], targs[1], s)
    args = (p, s, rng_start, rng_sense, targs[2], 2, True, np.zeros(2, np.bool_), np.zeros(2, np.int64),
            episode_work(targs))
    assert _nrt_calls(run_task.py_func, args, "8run_task") == 0
