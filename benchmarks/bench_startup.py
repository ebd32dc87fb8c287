"""Start-up: how long the CLI takes before it does any work, on a warm numba cache.

    python benchmarks/bench_startup.py [--repeat 7]
    python benchmarks/bench_startup.py --cold    # and the README's somrl train on an empty cache

* ``somrl --help`` and ``somrl tasks``: the whole command (neither loads numba);
* ``somrl train --runs 1 --trials 1``: the whole command, which is its start-up (imports,
  loading the compiled kernels from numba's on-disk cache, the first call's dispatch) plus one
  trial of a few hundred steps (well under a millisecond); and whether it compiled anything
  (``NUMBA_DEBUG_CACHE`` reports every cache load and every save: a save means a compile).

Best and median of ``--repeat`` runs, after one warm-up run that fills the cache if needed.
With ``--cold``, also the README's first command as a new user meets it: ``somrl train`` (its
default) with numba's cache (``NUMBA_CACHE_DIR``) an empty temporary directory, then the same
command again on the cache it filled. The project's targets: ``somrl --help`` under 0.3 s, the cold
``somrl train`` within 10 s on two cores (measured: 7.2 and 7.8 s here, 8.9 s in a fresh install; the
commit before the two-core compile and LLVM inlining, 1462ea2, 20.9-21.5 s); ``benchmarks/compile_breakdown.py``
splits the cold compile kernel by kernel.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

COMMANDS = {
    "somrl --help": ["--help"],
    "somrl tasks": ["tasks"],
    "somrl train --runs 1 --trials 1": ["train", "--task", "small-angles", "--runs", "1", "--trials", "1",
                                        "--no-progress"],
}


def _run(args: list[str], env=None) -> tuple[float, str]:
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "somrl", *args], capture_output=True, text=True, env=env, check=True)
    return time.perf_counter() - t0, out.stdout + out.stderr


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=7)
    p.add_argument("--cold", action="store_true", help="also somrl train on an empty numba cache, then warm")
    args = p.parse_args()
    for name, cmd in COMMANDS.items():
        _run(cmd)  # warm-up: fills numba's cache on a fresh install
        times = [_run(cmd)[0] for _ in range(args.repeat)]
        print(f"{name:34s} best {min(times):.3f} s, median {statistics.median(times):.3f} s")
    _, log = _run(COMMANDS["somrl train --runs 1 --trials 1"], env={**os.environ, "NUMBA_DEBUG_CACHE": "1"})
    loaded = sum("data loaded" in ln for ln in log.splitlines())
    saved = sum("data saved" in ln or "index saved" in ln for ln in log.splitlines())
    print(f"warm `somrl train`: {loaded} kernels loaded from numba's cache, {saved} compiled and saved")
    if args.cold:
        with tempfile.TemporaryDirectory() as cache:
            env = {**os.environ, "NUMBA_CACHE_DIR": cache}
            cold = _run(["train", "--no-progress"], env=env)[0]
            warm = _run(["train", "--no-progress"], env=env)[0]
        print(f"somrl train (the README's default): {cold:.1f} s on an empty numba cache, {warm:.1f} s warm")


if __name__ == "__main__":
    main()
