"""The full Chapter 5 grid's wall time per engine, and its extrapolation to more cores.

    python benchmarks/bench_grid.py run [--engines local dask] [--runs 100] [--keep DIR]
    python benchmarks/bench_grid.py extrapolate STORE [--cores 2 8 64]

``run`` times ``somrl reproduce`` (all 162 cells, seed 0) into a fresh store per engine (``dask``:
a LocalCluster of one single-threaded worker per core) and checks that every engine's cells are
bitwise equal to the first engine's.

``extrapolate`` reads the measured cost of every cell of a store (``compute_seconds``: its runs'
compute times summed, i.e. its cost on one core; for the compiled methods the runs' own CPU time, so that a
busy machine does not inflate it; older stores hold the runs' wall time), splits it evenly over the cell's runs, and
schedules the runs longest first on N cores (as both engines do), printing the makespan, the
ideal (total / N) and the largest single run (a floor no number of cores can beat).
"""

from __future__ import annotations

import argparse
import heapq
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def run(args) -> None:
    base = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="somrl-grid-"))
    stores = {}
    for engine in args.engines:
        out = base / engine
        shutil.rmtree(out, ignore_errors=True)
        cmd = [sys.executable, "-m", "somrl", "reproduce", "--out", str(out), "--runs", str(args.runs), "--seed", "0",
               "--no-progress", "--engine", engine]
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        wall = time.perf_counter() - t0
        stores[engine] = out
        print(f"engine {engine:6s}: full grid ({args.runs} runs per cell) in {wall:.1f} s = {wall / 60:.2f} min")
    first = next(iter(stores.values()))
    for engine, out in stores.items():
        same = all((out / "cells" / p.name).read_bytes() == p.read_bytes() for p in (first / "cells").glob("*.npz"))
        print(f"engine {engine}: cells bitwise equal to {next(iter(stores))}'s: {same}")
    if not args.keep:
        shutil.rmtree(base)


def _makespan(costs: list[float], cores: int) -> float:
    loads = [0.0] * cores
    heapq.heapify(loads)
    for c in sorted(costs, reverse=True):
        heapq.heappush(loads, heapq.heappop(loads) + c)
    return max(loads)


def extrapolate(args) -> None:
    runs = []
    for meta_path in sorted(Path(args.store, "cells").glob("[!.]*.json")):
        meta = json.loads(meta_path.read_text())
        seconds = meta.get("compute_seconds")
        if seconds is None:
            continue
        n = meta["request"]["runs"]
        runs += [seconds / n] * n
    if not runs:
        sys.exit(f"{args.store}: no cell records compute_seconds (written by an older somrl)")
    total = float(np.sum(runs))
    print(f"{len(runs)} runs, {total:.0f} core-seconds in all; largest run {max(runs):.2f} s")
    for cores in args.cores:
        span = _makespan(runs, cores)
        print(f"{cores:4d} cores: {span:8.1f} s ({span / 60:.2f} min) longest first; ideal {total / cores:8.1f} s")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="what", required=True)
    r = sub.add_parser("run")
    r.add_argument("--engines", nargs="+", default=["local", "dask"], choices=["local", "dask"])
    r.add_argument("--runs", type=int, default=100)
    r.add_argument("--keep", default=None, help="Keep the stores in this folder.")
    e = sub.add_parser("extrapolate")
    e.add_argument("store")
    e.add_argument("--cores", type=int, nargs="+", default=[2, 8, 16, 64])
    args = p.parse_args()
    run(args) if args.what == "run" else extrapolate(args)


if __name__ == "__main__":
    main()
