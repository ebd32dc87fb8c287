"""The first run's compile on two cores (somrl.learner.compiling): the helper saves the trial's end and the run's
start in numba's cache, the batch decides when to use it, and the runs are the same with it."""

import json
import os
import subprocess
import sys

import numpy as np

from somrl.learner.presets import configure
from somrl.runner.batch import run_batch
from somrl.tasks import get_task

TASK, VERSION, UNITS = "cart-pole", 2, 3  # a small compile


def _python(code: str, cache, stdin: str | None = None) -> str:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    r = subprocess.run([sys.executable, "-c", code], input=stdin, capture_output=True, text=True, env=env,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout


def test_the_helper_saves_the_trials_end_and_the_runs_start_in_numbas_cache(tmp_path):
    task = get_task(TASK)
    request = json.dumps({"task": task.to_dict(), "config": configure(task, VERSION, UNITS).to_dict()})
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    subprocess.run([sys.executable, "-m", "somrl.learner.compiling"], input=request, text=True, env=env,
                   check=True, timeout=300)
    # a fresh process on that cache loads both (a hit each, no compile)
    out = _python(f"""
import numpy as np
from somrl.learner.presets import configure
from somrl.learner.system import allocate, end_trial, init_system, system_bounds
from somrl.tasks import get_task
task = get_task({TASK!r}); p = configure(task, {VERSION}, {UNITS}).task_params(task); s = allocate(p)
b = task.input_bounds; lo, hi = system_bounds(p, b[:, 0], b[:, 1])
for fn, args in ((end_trial, (p, s, True, 0.0)), (init_system, (np.random.default_rng(0), p, lo, hi, s))):
    fn.compile(tuple(fn.typeof_pyval(a) for a in args))
    print(fn.__name__, sum(fn.stats.cache_hits.values()), sum(fn.stats.cache_misses.values()))
""", tmp_path)
    assert out.split("\n")[:2] == ["end_trial 1 0", "init_system 1 0"], out


def test_a_cold_batch_compiles_on_two_cores_once_and_runs_as_without(tmp_path):
    want = run_batch(TASK, runs=2, trials=30, seed=3, threads=1, version=VERSION, units=UNITS)
    out = _python(f"""
import numpy as np
from somrl.learner.compiling import compile_on_two_cores
from somrl.learner.presets import configure
from somrl.runner.batch import run_batch
from somrl.tasks import get_task
task = get_task({TASK!r}); cfg = configure(task, {VERSION}, {UNITS}); prepared = cfg.prepare(task)
print(compile_on_two_cores(task, cfg, prepared, 1))  # one thread: not used
print(compile_on_two_cores(task, cfg, prepared, 2))  # an empty cache: used
print(compile_on_two_cores(task, cfg, prepared, 2))  # compiled now: not again
r = run_batch({TASK!r}, runs=2, trials=30, seed=3, threads=2, version={VERSION}, units={UNITS})
print(r.lengths.tolist()); print(r.success.astype(int).tolist())
""", tmp_path)
    lines = out.strip().split("\n")
    assert lines[:3] == ["False", "True", "False"], out
    np.testing.assert_array_equal(np.array(json.loads(lines[3])), want.lengths)
    np.testing.assert_array_equal(np.array(json.loads(lines[4])), want.success.astype(int))
    # a later process finds the loop in the cache: no helper
    again = _python(f"""
from somrl.learner.compiling import compile_on_two_cores
from somrl.learner.presets import configure
from somrl.tasks import get_task
task = get_task({TASK!r}); cfg = configure(task, {VERSION}, {UNITS})
print(compile_on_two_cores(task, cfg, cfg.prepare(task), 2))
""", tmp_path)
    assert again.strip() == "False", again
