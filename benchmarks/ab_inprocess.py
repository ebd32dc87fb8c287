"""The speed guard's finer check: a revision against the working tree in one process, with a control.

    python benchmarks/ab_inprocess.py 1462ea2                                  # about 4 min on 2 cores
    python benchmarks/ab_inprocess.py 1462ea2 --configs two-trailers-v6-8 --repeats 16

``benchmarks/ab.py`` starts a fresh process per side and round. On a shared machine the speed of a fresh
process varies by tens of per cent, which swamps a change of a few. This check loads three copies of somrl
into one process, each under a package name of its own (its imports rewritten), and times the same batches
in turn:

* ``rev``, the revision;
* ``control``, the same revision again;
* ``tree``, the working tree.

The order turns by one place every repeat. Each batch is timed in this thread's CPU seconds (the batch runs
on it: one thread), and the best of the repeats is compared.

A copy's position costs it some speed: ``rev / control`` (the seconds of the same code) has measured
0.93-1.00. So the tree is read against the control, not against ``rev``: ``control / tree`` above 1 means the
tree is faster. The cart-pole's configuration (its pole set) is left out.

The configurations are ``benchmarks/ab.py``'s, and the work must be identical: each copy's first batch (its
compile) is compared with the others', and a difference is an error. The copies are renamed packages, so the
trial loops compile in this process without numba's cache (:func:`somrl.tasks.episode.plant_loop`).
"""

from __future__ import annotations

import argparse
import importlib
import re
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ab import CONFIGS, ROOT, GuardError, default_revision, unpack  # the guard's own module (CONFIGS, unpack)

_IMPORT = re.compile(r"\b(from|import) somrl\b")


def renamed_copy(src: Path, name: str, into: Path) -> None:
    """``src/somrl`` copied to ``into/name``, its imports of somrl rewritten to ``name``."""
    dest = into / name
    shutil.copytree(src / "somrl", dest, ignore=shutil.ignore_patterns("__pycache__"))
    for f in dest.rglob("*.py"):
        text = _IMPORT.sub(lambda m: f"{m.group(1)} {name}", f.read_text())
        f.write_text(text.replace('"somrl.', f'"{name}.'))


def timed(batch, config: dict) -> tuple[float, object]:
    fields = {k: config[k] for k in ("version", "units")}
    t = time.thread_time()
    r = batch.run_batch(config["task"], runs=10, trials=config.get("trials"), seed=0, threads=1, **fields)
    return time.thread_time() - t, r


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("rev", nargs="?", default=None, help="the revision to time against (default: main)")
    ap.add_argument("--configs", default=None, help="a comma-separated subset of benchmarks/ab.py's")
    ap.add_argument("--repeats", type=int, default=12)
    args = ap.parse_args(argv)
    names = args.configs.split(",") if args.configs else [n for n, c in CONFIGS.items() if "fields" not in c]
    unknown = [n for n in names if n not in CONFIGS or "fields" in CONFIGS[n]]
    if unknown or args.repeats < 1:
        print(f"ab_inprocess: --configs must name some of {', '.join(n for n, c in CONFIGS.items() if 'fields' not in c)}"
              f" and --repeats be >= 1, got {','.join(unknown) or args.repeats}", file=sys.stderr)
        return 2
    try:
        rev_src = unpack(args.rev or default_revision())
    except GuardError as err:
        print(f"ab_inprocess: {err}", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        copies = {"rev": rev_src, "control": rev_src, "tree": ROOT / "src"}
        for side, src in copies.items():
            renamed_copy(src, f"somrl_ab_{side}", Path(tmp))
        sys.path.insert(0, tmp)
        batches = {side: importlib.import_module(f"somrl_ab_{side}.runner.batch") for side in copies}
        sides = list(batches)
        print(f"REV {args.rev or 'main'}: best of {args.repeats} (thread CPU seconds), one thread\n")
        print("| configuration | rev s | control s | tree s | rev / control | control / tree |")
        print("|---|---|---|---|---|---|")
        for name in names:
            config = CONFIGS[name]
            first = {side: timed(batches[side], config)[1] for side in sides}  # compile, warm up
            ref = first["rev"]
            for side, r in first.items():
                if not (np.array_equal(r.lengths, ref.lengths) and np.array_equal(r.success, ref.success)):
                    print(f"ab_inprocess: {name}: the {side} copy did other work than the revision", file=sys.stderr)
                    return 1
            secs: dict[str, list[float]] = {side: [] for side in sides}
            for k in range(args.repeats):
                for side in sides[k % 3:] + sides[:k % 3]:
                    secs[side].append(timed(batches[side], config)[0])
            best = {side: min(v) for side, v in secs.items()}
            med = {side: statistics.median(v) for side, v in secs.items()}
            print(f"| {name} | {best['rev']:.3f} | {best['control']:.3f} | {best['tree']:.3f} | "
                  f"{best['rev'] / best['control']:.3f} | {best['control'] / best['tree']:.3f} "
                  f"(median {med['control'] / med['tree']:.3f}) |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
