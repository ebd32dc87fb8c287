"""What the first run compiles, kernel by kernel: ``somrl train``'s compiles on an empty numba cache.

    python benchmarks/compile_breakdown.py                 # somrl train's default, fresh cache
    python benchmarks/compile_breakdown.py -- --task cart-pole

Runs ``somrl train --runs 2 --trials 5 --no-progress [ARGS]`` in a process whose numba cache
(``NUMBA_CACHE_DIR``) is an empty temporary directory, with numba's compile events recorded
(``numba.core.event``), and prints each compiled function's own seconds (its compile less the
compiles of the functions it called that were compiled meanwhile), its total, and the wall time of
the whole command.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile

CHILD = r"""
import json, sys, time
start = time.perf_counter()
from numba.core import event
records = []
def name(ev):
    f = ev.data["dispatcher"].py_func
    return f"{f.__module__}.{f.__qualname__}"
class Rec(event.Listener):
    def on_start(self, ev):
        records.append(("start", name(ev), time.perf_counter()))
    def on_end(self, ev):
        records.append(("end", name(ev), time.perf_counter()))
event.register("numba:compile", Rec())
from somrl.cli.app import main
rc = main(["train", "--runs", "2", "--trials", "5", "--no-progress", *sys.argv[1:]])
print(json.dumps({"records": records, "wall": time.perf_counter() - start, "rc": rc}))
"""


def main() -> None:
    args = sys.argv[1:]
    if args[:1] == ["--"]:
        args = args[1:]
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = subprocess.run([sys.executable, "-c", CHILD, *args], capture_output=True, text=True, env=env)
    line = [x for x in out.stdout.splitlines() if x.startswith('{"records"')]
    if not line:
        sys.exit(f"compile_breakdown: the command failed: {out.stderr.strip().splitlines()[-1:]}")
    data = json.loads(line[0])
    own, total, stack = {}, {}, []
    for kind, name, t in data["records"]:
        if kind == "start":
            stack.append([name, t, 0.0])
        else:
            n, t0, child = stack.pop()
            dt = t - t0
            total[n] = total.get(n, 0.0) + dt
            own[n] = own.get(n, 0.0) + dt - child
            if stack:
                stack[-1][2] += dt
    print(f"somrl train --runs 2 --trials 5 {' '.join(args)}: {data['wall']:.1f} s wall on an empty cache, "
          f"{sum(own.values()):.1f} s compiling ({len(own)} functions)\n")
    print("| function | own s | with callees s |\n|---|---|---|")
    for n in sorted(own, key=own.get, reverse=True)[:25]:
        print(f"| {n} | {own[n]:.2f} | {total[n]:.2f} |")


if __name__ == "__main__":
    main()
