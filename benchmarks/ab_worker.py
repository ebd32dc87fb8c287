"""One side of ``benchmarks/ab.py``: time the guard's configurations with the somrl found in ``--src``.

    python benchmarks/ab_worker.py --src SRC --configs JSON --repeats N [--count LIB]

``SRC`` goes first on ``sys.path``, so that ``import somrl`` is that tree's (checked: the worker refuses
to time another). Each configuration is compiled and warmed up with one short batch, then its batch is
run ``N`` times on one thread (``--describe``: print every field of each configuration and of its task
instead, which the caller pins on both sides; a field this revision does not have is left out); one JSON line per configuration gives the wall seconds of each repeat and
the work's digest (a hash of every trial's length and outcome, the steps and the successes), so that
the caller can check that both sides did the same work. With ``--count LIB`` (the guard's count mode, run
under callgrind) each timed batch is framed by ``LIB``'s ``count_start()`` and ``count_stop(name)``
(``benchmarks/callgrind_marks.c``), so that callgrind counts the instructions of that batch alone and
writes them to a dump of their own, named ``<configuration>#<repeat>``. This file uses only what every revision since
fc34ca6 has: ``somrl.runner.batch.run_batch``, and ``somrl.learner.presets.configure`` (``somrl.learner.config.configure``
before the configuration's split) or, before it,
``LearnerConfig.for_task``.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import sys
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--src", required=True)
    ap.add_argument("--configs", required=True)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--describe", action="store_true", help="print each configuration's every field instead")
    ap.add_argument("--count", default=None, help="the marks library: frame each timed batch for callgrind")
    args = ap.parse_args()
    marks = _marks(args.count)
    src = Path(args.src).resolve()
    sys.path.insert(0, str(src))
    import somrl

    where = Path(somrl.__file__).resolve()
    if src not in where.parents:
        print(json.dumps({"error": f"somrl imported from {where}, not from {src}"}), flush=True)
        sys.exit(3)
    from somrl.runner.batch import run_batch

    configure = _configure()
    known = {f.name for f in dataclasses.fields(configure("small-angles", 1, 2))}
    for c in json.loads(args.configs):
        fields = {k: v for k, v in c.get("fields", {}).items() if k in known and k not in ("version", "units")}
        try:
            task = _task(c["task"], c.get("task_fields"))
            config = configure(task, c["version"], c["units"], **fields)
        except (ValueError, TypeError, KeyError) as err:
            print(json.dumps({"name": c["name"], "error": str(err).splitlines()[0]}), flush=True)
            continue
        if args.describe:
            every = {f.name: getattr(config, f.name) for f in dataclasses.fields(config)}
            print(json.dumps({"name": c["name"], "fields": every, "task_fields": task.to_dict()}), flush=True)
            continue
        run_batch(task, config, runs=1, trials=5, seed=c["seed"], threads=1)  # compile, warm up
        secs = []
        for i in range(args.repeats):
            marks.start()
            start = time.perf_counter()
            r = run_batch(task, config, runs=c["runs"], trials=c["trials"], seed=c["seed"], threads=1)
            secs.append(time.perf_counter() - start)
            marks.stop(f"{c['name']}#{i}")
        digest = hashlib.sha256(r.lengths.astype("int64").tobytes() + r.success.astype("bool").tobytes())
        print(json.dumps({"name": c["name"], "secs": secs, "digest": digest.hexdigest()[:16],
                          "steps": int(r.lengths.sum()), "successes": int(r.success.sum())}), flush=True)


class _Marks:
    """``count_start`` and ``count_stop`` of the marks library, or nothing (timing mode)."""

    def __init__(self, lib=None):
        self.lib = lib

    def start(self) -> None:
        if self.lib is not None:
            self.lib.count_start()

    def stop(self, name: str) -> None:
        if self.lib is not None:
            self.lib.count_stop(name.encode())


def _marks(path: str | None) -> _Marks:
    if path is None:
        return _Marks()
    import ctypes

    return _Marks(ctypes.CDLL(path))


def _task(name: str, fields: dict | None):
    """The revision's task ``name``, with ``fields`` (a ``Task.to_dict``) pinned where it has them."""
    from somrl.tasks import get_task

    task = get_task(name)
    if not fields:
        return task
    base = task.to_dict()
    return type(task).from_dict(base | {k: v for k, v in fields.items() if k in base})


def _configure():
    """The revision's ``configure(task, version, units, **fields)``."""
    import importlib.util

    if importlib.util.find_spec("somrl.learner.presets") is not None:  # since the config's split
        from somrl.learner.presets import configure

        return configure
    from somrl.learner import config

    if hasattr(config, "configure"):
        return config.configure
    from somrl.tasks import get_task

    return lambda task, version, units, **fields: config.LearnerConfig.for_task(
        get_task(task), version=version, units=units, **fields)


if __name__ == "__main__":
    main()
