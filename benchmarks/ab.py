"""The speed guard: a git revision against the working tree, on the same work, alternating in one run.

    python benchmarks/ab.py                  # the last commit on main against the working tree
    python benchmarks/ab.py fc34ca6          # any revision (a commit, a tag, a branch)
    python benchmarks/ab.py v0.1 --rounds 5 --configs one-trailer-v6-6,two-trailers-v4-8
    python benchmarks/ab.py fc34ca6 --count  # instructions executed (callgrind), not seconds

Run it before every change to a compiled path lands (docs/contributing.md, "The speed guard"). The revision's source
tree (``git archive``) is unpacked into a cache directory of its own, ``.ab-cache/<commit>/`` at the
top of the repository (so that its numba cache survives from one guard to the next), and imported
from there with this environment's dependencies: both sides run the same numpy and numba, and the
ratio is the code's. The working tree's side compiles into a numba cache named by a hash of its source
(:func:`tree_cache`), so that it never runs code compiled before an edit. Each side is a fresh process per round (``benchmarks/ab_worker.py``) that
compiles and warms up each configuration, then times its batch ``--repeats`` times on one thread.
Each round runs three processes: REV, the tree, and the tree again, in an order that turns by one place
every round, so that no side always runs first.

The configurations (``CONFIGS``) are the per-step paths a user meets most: one trailer with versions
1, 2 and 6 (v6 at 6 units on small-angles and at 8 on large-angles), two trailers with versions 4
and 6 at 8 units, and the cart-pole with version 2 and the pole's set. Each is 10 runs of its task's
trials, seed 0, with every field of the working tree's configuration and task given to both sides (a
field the revision does not have is left out), so that a revision with other defaults builds the same
learner on the same task.

The work must be identical on both sides: every configuration's digest (each trial's length and
outcome) is compared, and a difference is an error (exit 1). A configuration the revision cannot
run (a task it does not have) is left out with a note; a revision that does not exist or can run
none of them is one line and exit 2.

The table: each side's median seconds per batch over all rounds and repeats, the ratio REV / tree
(above 1: the tree is faster; the median of the rounds' ratios) with its range over the rounds, the tree against itself (the noise of
this machine at this moment), and a verdict (:func:`verdict`): "faster" or "slower" only where every
round's ratio lies beyond the noise band, "no difference" where every round's ratio lies within it, and
"not decided" otherwise (more rounds narrow it). When the machine is busy (its load average, less this
guard's own process, is above a quarter of a core), or the noise passes 5 %, the guard says so.

**Count mode** (``--count``). On a shared machine a fresh process's speed can vary by tens of per cent from
one run to the next, which no number of rounds sees past when the change is a few. The count mode measures
what does not vary: the instructions each batch executes, counted by valgrind's callgrind (the measure
rustc's and SQLite's performance tracking use for the same reason). Each side is one process under callgrind
with instrumentation off until the batch starts (``benchmarks/callgrind_marks.c`` frames it), so that Python's
start and numba's loading of its cache cost little and count nothing. The counts repeat to within 0.01 % from
one process to the next, whatever else the machine runs, so the sides run two at a time and one round
suffices. The verdict's floor is then :data:`COUNT_FLOOR`. Instructions are not seconds: a change that trades
instructions for memory stalls or branch misses shows in seconds only, so a verdict on a change of that kind
needs the timing mode on a quiet machine. Both sides compile for :data:`COUNT_CPU` (valgrind 3.19 runs no
AVX-512), outside valgrind first, and numba keeps those compilations in its cache beside the native ones. It
needs valgrind and its headers (Debian's ``valgrind``) and a C compiler; a side takes a few minutes.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WORKER = Path(__file__).resolve().with_name("ab_worker.py")
MARKS = Path(__file__).resolve().with_name("callgrind_marks.c")

POLE = {"half_life": 2, "saturation": 130_000, "output_init": 2, "coop_trials": 1}
CONFIGS = {
    "one-trailer-v1-6": {"task": "small-angles", "version": 1, "units": 6},
    "one-trailer-v2-6": {"task": "small-angles", "version": 2, "units": 6},
    "one-trailer-v6-6": {"task": "small-angles", "version": 6, "units": 6},
    "one-trailer-v6-8": {"task": "large-angles", "version": 6, "units": 8},
    "two-trailers-v4-8": {"task": "two-trailers", "version": 4, "units": 8},
    "two-trailers-v6-8": {"task": "two-trailers", "version": 6, "units": 8},
    "cart-pole-v2-3": {"task": "cart-pole", "version": 2, "units": 3, "trials": 40, "fields": POLE | {"critic": "task"}},
}
"""The guard's configurations: name -> task, version, units and fields (on top of ``configure``'s)."""


NOISE_FLOOR = 0.01
"""The narrowest noise band the verdict uses, as a share of the time: 1 %, below what a 2-core machine repeats."""

COUNT_FLOOR = 0.001
"""The count mode's narrowest noise band: 0.1 %, ten times what its counts have differed by between two processes."""

COUNT_CPU = {"NUMBA_CPU_NAME": "haswell",
             "NUMBA_CPU_FEATURES": "+64bit,+aes,+avx,+avx2,+bmi,+bmi2,+cmov,+cx16,+cx8,+f16c,+fma,+fxsr,+lzcnt,+mmx,"
                                   "+movbe,+pclmul,+popcnt,+sahf,+sse,+sse2,+sse3,+sse4.1,+sse4.2,+ssse3,-avx512f"}
"""The CPU numba compiles for in the count mode, on x86-64: what valgrind (3.19) shows a program, AVX2 and not
AVX-512. Stated outright, so that a side compiles at full speed first, outside valgrind, into numba's cache, and
the counted process finds it there (numba's cache keys a compilation by this CPU and its features)."""

BUSY_LOAD = 0.25
"""Load average beyond the guard's own process (one core) at which the machine counts as busy."""


def verdict(ratios: list[float], noise: list[float], floor: float = NOISE_FLOOR) -> str:
    """The verdict on one configuration from each round's REV / tree ratio and each round's tree / tree ratio
    (the same code twice: the machine's noise). The noise band is the self-ratios' spread around 1, at least
    ``floor``; "faster" (the tree) when every ratio is above the band, "slower" when every ratio is
    below it, "no difference" when every ratio is inside it, else "not decided"."""
    band = max(floor, *(abs(r - 1.0) for r in noise))
    if min(ratios) > 1.0 + band:
        return "faster"
    if max(ratios) < 1.0 - band:
        return "slower"
    if all(abs(r - 1.0) <= band for r in ratios):
        return f"no difference (within ±{100 * band:.{0 if band >= 0.01 else 1}f} %)"
    return "not decided"


def busy() -> float:
    """The load average of the last minute beyond this guard's own process (0 where the system has none)."""
    try:
        return max(0.0, os.getloadavg()[0] - 1.0)
    except OSError:
        return 0.0


class GuardError(Exception):
    """A one-line reason the guard cannot run (exit 2)."""


def git(*args: str) -> str:
    out = subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True)
    if out.returncode != 0:
        raise GuardError(out.stderr.strip().splitlines()[-1] if out.stderr.strip() else f"git {' '.join(args)} failed")
    return out.stdout.strip()


def default_revision() -> str:
    """The last commit on main (``main``, else ``origin/main``), else HEAD."""
    for ref in ("main", "origin/main"):
        try:
            return git("rev-parse", "--verify", "--quiet", f"{ref}^{{commit}}")
        except GuardError:
            continue
    return git("rev-parse", "HEAD")


def unpack(rev: str) -> Path:
    """The revision's ``src`` tree in the guard's cache (unpacked once per commit)."""
    try:
        sha = git("rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}")
    except GuardError:
        raise GuardError(f"revision: {rev!r} is not a commit of this repository") from None
    dest = ROOT / ".ab-cache" / sha
    if (dest / "src" / "somrl" / "__init__.py").exists():
        return dest / "src"
    dest.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=dest.parent) as tmp:
        tar = Path(tmp) / "src.tar"
        out = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", "-o", str(tar), sha, "src"],
                             capture_output=True, text=True)
        if out.returncode != 0:
            raise GuardError(f"revision: {rev} has no src tree to time ({out.stderr.strip()})")
        with tarfile.open(tar) as t:
            t.extractall(Path(tmp) / "tree", filter="data")
        (Path(tmp) / "tree" / "src").rename(dest / "src")
    return dest / "src"


def run_side(src: Path, configs: dict, repeats: int, describe: bool = False, count: Path | None = None) -> dict:
    """One worker process on ``src``: name -> its JSON line. ``count``: the marks library (count mode), with
    each line's ``counts``, the instructions of each repeat."""
    payload = json.dumps([{"name": n, "seed": 0, "runs": 10, "trials": None} | c for n, c in configs.items()])
    cmd = [sys.executable, str(WORKER), "--src", str(src), "--configs", payload, "--repeats", str(repeats),
           *(["--describe"] if describe else [])]
    with tempfile.TemporaryDirectory() as dumps:
        env = os.environ | tree_cache(src)
        if count is not None:
            env |= {"PYTHONHASHSEED": "0"} | (COUNT_CPU if platform.machine() in ("x86_64", "AMD64") else {})
            # compile outside valgrind first (the worker's warm-up and one batch), into numba's cache
            subprocess.run([*cmd[:cmd.index("--repeats")], "--repeats", "1"], capture_output=True, text=True,
                           cwd=tempfile.gettempdir(), env=env)
            cmd = [*counting_prefix(Path(dumps)), *cmd, "--count", str(count)]
        out = subprocess.run(cmd, capture_output=True, text=True, cwd=tempfile.gettempdir(), env=env)
        counted = read_dumps(Path(dumps)) if count is not None else {}
    rows = {}
    for line in out.stdout.splitlines():
        if line.startswith("{"):
            row = json.loads(line)
            if "name" not in row:
                raise GuardError(f"worker on {src}: {row.get('error', line)}")
            if count is not None and "secs" in row:
                row["counts"] = [counted[f"{row['name']}#{i}"] for i in range(len(row["secs"]))]
            rows[row["name"]] = row
    if out.returncode != 0 and not rows:
        tail = out.stderr.strip().splitlines()
        raise GuardError(f"worker on {src} failed: {tail[-1] if tail else out.returncode}")
    return rows


def tree_cache(src: Path) -> dict:
    """``NUMBA_CACHE_DIR`` for the working tree's side: a folder of ``.ab-cache`` named by a hash of the tree's
    source. numba finds a cached function stale only when its own file changes, so after an edit to a function
    it calls (a plant's step, say) the tree's ``__pycache__`` would still hand the guard the code compiled
    before the edit. A revision's tree never changes and keeps its own cache (``{}``)."""
    if src != ROOT / "src":
        return {}
    h = hashlib.sha256()
    for f in sorted(src.rglob("*.py")):
        h.update(str(f.relative_to(src)).encode() + b"\0" + f.read_bytes() + b"\0")
    cache = ROOT / ".ab-cache" / f"tree-{h.hexdigest()[:16]}"
    for old in (ROOT / ".ab-cache").glob("tree-*"):
        if old != cache:
            shutil.rmtree(old, ignore_errors=True)
    return {"NUMBA_CACHE_DIR": str(cache)}


def counting_prefix(dumps: Path) -> list[str]:
    """The command that runs a worker under callgrind, instrumenting nothing until the marks say so."""
    valgrind = shutil.which("valgrind")
    if valgrind is None:
        raise GuardError("count: needs valgrind (Debian's valgrind package)")
    return [valgrind, "--tool=callgrind", "--instr-atstart=no", "--collect-atstart=no",
            f"--callgrind-out-file={dumps}/cg.%p"]


def marks_library() -> Path:
    """``benchmarks/callgrind_marks.c`` built into the guard's cache (again when the source changes)."""
    lib = ROOT / ".ab-cache" / "callgrind_marks.so"
    if lib.exists() and lib.stat().st_mtime >= MARKS.stat().st_mtime:
        return lib
    cc = shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")
    if cc is None:
        raise GuardError("count: needs a C compiler (cc or gcc) to build benchmarks/callgrind_marks.c")
    lib.parent.mkdir(parents=True, exist_ok=True)
    tmp = lib.with_suffix(f".{os.getpid()}.tmp")
    out = subprocess.run([cc, "-O2", "-shared", "-fPIC", "-o", str(tmp), str(MARKS)], capture_output=True, text=True)
    if out.returncode != 0:
        first = out.stderr.strip().splitlines()[0] if out.stderr.strip() else f"exit {out.returncode}"
        raise GuardError(f"count: cannot build benchmarks/callgrind_marks.c (valgrind's headers?): {first}")
    tmp.replace(lib)
    return lib


_TRIGGER = re.compile(r"^desc: Trigger: Client Request: (.+)$")


def read_dumps(dumps: Path) -> dict[str, int]:
    """The instructions of each marked batch: name -> the ``totals`` (or ``summary``) of its callgrind dump."""
    counted = {}
    for f in dumps.glob("cg.*"):
        name, total = None, None
        for line in f.read_text(errors="replace").splitlines():
            m = _TRIGGER.match(line)
            if m:
                name = m.group(1).strip()
            elif line.startswith(("totals:", "summary:")) and total is None:
                total = int(line.split()[1])
        if name is not None and total is not None:
            counted[name] = total
    return counted


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("rev", nargs="?", default=None, help="the revision to time against (default: main)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=None, help="batches a side times (default 5; 1 with --count)")
    ap.add_argument("--configs", default=",".join(CONFIGS), help="comma-separated names of CONFIGS")
    ap.add_argument("--count", action="store_true",
                    help="count each batch's instructions under callgrind instead of timing it (one round)")
    args = ap.parse_args(argv)
    try:
        names = [n for n in args.configs.split(",") if n]
        unknown = [n for n in names if n not in CONFIGS]
        if unknown or not names:
            raise GuardError(f"configs: must be among {', '.join(CONFIGS)}, got {args.configs!r}")
        if args.repeats is None:
            args.repeats = 1 if args.count else 5
        if args.rounds < 1 or args.repeats < 1:
            raise GuardError("rounds, repeats: must be integers >= 1")
        rev = args.rev or default_revision()
        src_a = unpack(rev)
        configs = {n: CONFIGS[n] for n in names}
        # every field pinned to the tree's value, so that a revision with other defaults builds the same learner
        pinned = run_side(ROOT / "src", configs, 1, describe=True)
        configs = {n: c | {"fields": pinned[n]["fields"], "task_fields": pinned[n]["task_fields"]}
                   if "fields" in pinned.get(n, {}) else c for n, c in configs.items()}
        a_rounds, b_rounds, c_rounds = [], [], []
        sides = [(a_rounds, src_a), (b_rounds, ROOT / "src"), (c_rounds, ROOT / "src")]
        loads = []
        if args.count:  # one round, two sides at a time: a count does not depend on what else runs
            from concurrent.futures import ThreadPoolExecutor

            lib, args.rounds = marks_library(), 1
            with ThreadPoolExecutor(2) as pool:
                futures = [(rounds, pool.submit(run_side, src, configs, args.repeats, False, lib))
                           for rounds, src in sides]
                for rounds, future in futures:
                    rounds.append(future.result())
        else:
            for k in range(args.rounds):
                for rounds, src in sides[k % 3:] + sides[:k % 3]:  # the order turns every round
                    rounds.append(run_side(src, configs, args.repeats))
                    loads.append(busy())
                print(f"round {k + 1} of {args.rounds} done", file=sys.stderr, flush=True)
    except GuardError as err:
        print(f"ab: error: {err}", file=sys.stderr)
        return 2
    key, unit = ("counts", "Ir") if args.count else ("secs", "s")
    header = (f"| configuration | work (steps, successes) | REV {unit} | tree {unit} | REV / tree [range over rounds] | "
              "tree / tree [range] | verdict |")
    rows = [header, "|---|---|---|---|---|---|---|"]
    worst_noise = 0.0
    notes, differ, ran = [], [], 0
    for n in names:
        a = [r.get(n, {}) for r in a_rounds]
        b = [r.get(n, {}) for r in b_rounds]
        c = [r.get(n, {}) for r in c_rounds]
        if any(key not in x for x in a + b + c):
            why = next((x.get("error") for x in a + b + c if "error" in x), "not run")
            notes.append(f"{n}: left out ({why})")
            continue
        ran += 1
        if len({x["digest"] for x in a + b + c}) != 1:
            differ.append(n)
        ta = statistics.median(s for x in a for s in x[key])
        tb = statistics.median(s for x in b + c for s in x[key])
        per = [statistics.median(x[key]) / statistics.median(y[key]) for x, y in zip(a, b)]
        self_ratio = [statistics.median(x[key]) / statistics.median(y[key]) for x, y in zip(c, b)]
        if args.count:  # a process's own repeats are the same code again too
            self_ratio += [v / statistics.median(x[key]) for x in b + c for v in x[key]]
        worst_noise = max(worst_noise, *(abs(r - 1.0) for r in self_ratio))
        fmt, digits = (",.0f", 4) if args.count else (".3f", 2)
        rows.append(f"| {n} | {b[0]['steps']:,}, {b[0]['successes']:,} | {ta:{fmt}} | {tb:{fmt}} | "
                    f"{statistics.median(per):.{digits}f} [{min(per):.{digits}f}, {max(per):.{digits}f}] | "
                    f"{statistics.median(self_ratio):.{digits}f} [{min(self_ratio):.{digits}f}, "
                    f"{max(self_ratio):.{digits}f}] | "
                    f"{verdict(per, self_ratio, COUNT_FLOOR if args.count else NOISE_FLOOR)} |")
    if not ran:
        print(f"ab: error: revision {rev}: can run none of the configurations ({'; '.join(notes)})", file=sys.stderr)
        return 2
    if args.count:
        print(f"REV {rev[:12]} against the working tree: instructions per batch (callgrind), {args.repeats} "
              "repeat(s) a side, one thread\n")
    else:
        print(f"REV {rev[:12]} against the working tree, {args.rounds} rounds x {args.repeats} repeats, one thread\n")
    print("\n".join(rows))
    for line in notes:
        print(f"\n{line}")
    load = max(loads) if loads else 0.0
    if not args.count and (load > BUSY_LOAD or worst_noise > 0.05):
        print(f"\nthe machine was busy: a load average of up to {load:.2f} beyond the guard's own process, and the tree "
              f"against itself differed by up to {100 * worst_noise:.0f} %; a verdict needs every round beyond that "
              "noise, so run again on a quiet machine, or with more --rounds", file=sys.stderr)
    if differ:
        print(f"\nab: error: the work differs between the sides on {', '.join(differ)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
