"""A first run's compile on two cores.

On an empty numba cache, the first run of a configuration compiles its kernels one after another on one core:
the trial loop (:func:`somrl.learner.episodes.run_task`) with everything it calls, among them the trial's end
(:func:`somrl.learner.system.end_trial`: the critic, partition learning, eq 4.3 and eq 4.10), and the run's
start (:func:`somrl.learner.system.init_system`). The trial's end and the run's start do not depend on the
plant, and together they are about a third of the compile. :func:`compile_on_two_cores` hands them to a helper
process, which compiles them into numba's on-disk cache while this process compiles the trial loop; when the
loop's compile reaches them, or the first run starts, numba loads them from the cache instead of compiling them
again.

Nothing in the results depends on it. Each kernel is compiled from the same source with the same flags in
either process (every somrl kernel states its ``forceinline``, docs/architecture.md, "Compiling"), and a
kernel the helper has not finished in time is compiled here as it would have been without it. It is used
only where it can help: on a machine of two cores or more, a batch given two threads or more
(:class:`somrl.runner.engines.LocalEngine`), numba's caching on (a plant from outside somrl's package turns it
off: :func:`somrl.tasks.episode.plant_loop`), and the trial loop of this configuration neither compiled in
this process nor in the cache.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

from somrl.peers import (  # the registry's names: somrl.learner.config imports this module
    HOUGEN,
    config_from_dict,
)

__all__ = ["compile_on_two_cores", "loop_signature"]

HELPER_TIMEOUT = 120.0
"""Seconds the first run waits for the helper once its own compile is done; a helper still running then is
stopped (what it has not saved is compiled when it is needed)."""


def loop_signature(p, targs) -> tuple:
    """The numba types of the trial loop's arguments for a system ``p`` on a task's ``targs``
    (:func:`somrl.learner.episodes.task_arguments`): the signature a run calls it with."""
    import numpy as np

    from somrl.learner.episodes import episode_work, run_task
    from somrl.learner.system import allocate
    from somrl.seeds import generators

    _, rng_start, rng_sense = generators(0, 0)
    args = (p, allocate(p), rng_start, rng_sense, targs[2], 0, True, np.zeros(0, np.bool_), np.zeros(0, np.int64),
            episode_work(targs))
    return tuple(run_task.typeof_pyval(a) for a in args)


def _in_cache(dispatcher, sig) -> bool | None:
    """Whether numba's on-disk cache holds ``dispatcher`` at ``sig``; ``None`` where it cannot tell (it reads
    numba's cache index through private attributes)."""
    try:
        cache = dispatcher._cache
        index = cache._cache_file._load_index()
        return cache._index_key(sig, dispatcher.targetctx.codegen()) in index
    except Exception:  # another numba: cannot tell
        return None


def compile_on_two_cores(task, config, prepared, threads: int) -> bool:
    """Compile the trial loop of ``config`` on ``task`` (``prepared``: :meth:`LearnerConfig.prepare`) with a
    helper process compiling the trial's end and the run's start (see the module docstring). Returns whether
    it did; ``False`` (nothing done) where the loop is compiled or cached already, where the machine or
    ``threads`` gives one core, or where numba's cache is off."""
    from somrl.learner.episodes import run_task
    from somrl.tasks.episode import caching

    if threads < 2 or (os.cpu_count() or 1) < 2 or not caching():
        return False
    p, targs = prepared
    sig = loop_signature(p, targs)
    if sig in run_task.overloads or _in_cache(run_task, sig) is not False:
        return False
    try:
        helper = subprocess.Popen([sys.executable, "-m", "somrl.learner.compiling"], stdin=subprocess.PIPE,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, text=True)
        helper.stdin.write(json.dumps({"task": task.to_dict(), "config": config.to_dict()}))
        helper.stdin.close()
    except (OSError, ValueError, TypeError):  # no interpreter to start, or a task that does not serialise
        return False
    try:
        run_task.compile(sig)
        helper.wait(timeout=HELPER_TIMEOUT)
    except subprocess.TimeoutExpired:
        pass
    finally:
        if helper.poll() is None:
            helper.kill()
            helper.wait()
    return True


def _helper(request: dict) -> None:
    """The helper's work: the trial's end, then the run's start, compiled into numba's cache (not run)."""
    import numpy as np

    from somrl.learner.episodes import task_arguments
    from somrl.learner.system import allocate, end_trial, init_system
    from somrl.tasks import Task

    task = Task.from_dict(request["task"])
    config = config_from_dict(HOUGEN, request["config"])
    p = config.task_params(task)
    s = allocate(p)
    lo, hi, _ = task_arguments(task, p)
    for fn, args in ((end_trial, (p, s, True, 0.0)), (init_system, (np.random.default_rng(0), p, lo, hi, s))):
        fn.compile(tuple(fn.typeof_pyval(a) for a in args))


if __name__ == "__main__":
    _helper(json.loads(sys.stdin.read()))
