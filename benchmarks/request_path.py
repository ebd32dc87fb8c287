"""The path of one ``somrl train`` request through the package: the files it runs through and the hops.

Runs ``somrl train`` in this process (typer's test runner) under ``sys.setprofile`` and records every
call of a Python function of the package until the request reaches the compiled trial loop (the
first call of a numba dispatcher of ``somrl.learner.episodes``). It prints:

* the files of the package whose functions ran (imports not counted), and the packages they are in;
* the hops: the chain of calls from the command's function (``train``) to the compiled loop, each a
  function of the package;
* how many times the task lookup (``get_task``) ran, and of those how many looked a name up (the others
  passed a task through, a type check), and how many times the run-argument check (``check_run_arguments``)
  ran.

    python benchmarks/request_path.py                      # the default: --task two-trailers -v 6 -u 6
    python benchmarks/request_path.py -- --task small-angles --runs 2
"""

from __future__ import annotations

import argparse
import os
import sys
from collections import Counter


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("train_args", nargs="*", help="arguments of somrl train (after --)")
    args = ap.parse_args(argv)
    train_args = args.train_args or ["--task", "two-trailers", "-v", "6", "-u", "6", "--runs", "2", "--trials", "5"]

    from typer.testing import CliRunner

    import somrl
    from somrl.cli import app

    root = os.path.dirname(somrl.__file__)
    files: set[str] = set()
    counts: Counter = Counter()
    stack: list[str] = []
    chain: list[str] | None = None

    def name_of(frame) -> str | None:
        path = frame.f_code.co_filename
        if not path.startswith(root):
            return None
        return os.path.relpath(path, os.path.dirname(root)).replace(os.sep, "/")

    def attr(obj, name):
        # a numba object met while the cold cache compiles can answer a missing attribute with KeyError
        try:
            return getattr(obj, name, None)
        except Exception:
            return None

    def profile(frame, event, arg):
        nonlocal chain
        if event == "call":
            rel = name_of(frame)
            if rel is not None:
                if frame.f_code.co_name != "<module>":  # a function the request ran, not a module's import
                    files.add(rel)
                counts[frame.f_code.co_name] += 1
                if frame.f_code.co_name == "get_task" and isinstance(frame.f_locals.get("task"), str):
                    counts["get_task of a name"] += 1
                stack.append(f"{rel}:{frame.f_code.co_name}")
            else:
                stack.append("")
        elif event == "return":
            if stack:
                stack.pop()
        elif event == "c_call" and chain is None:
            fn = attr(arg, "py_func") or attr(attr(arg, "__self__"), "py_func")
            if fn is not None and fn.__module__ == "somrl.learner.episodes":
                chain = [s for s in stack if s]

    runner = CliRunner()
    sys.setprofile(profile)
    try:
        result = runner.invoke(app, ["train", *train_args, "--no-progress", "--json", "--threads", "1"])
    finally:
        sys.setprofile(None)
    if result.exit_code != 0:
        raise SystemExit(f"somrl train failed (exit {result.exit_code}): {result.output} {result.exception!r}")
    start = next((i for i, s in enumerate(chain or []) if s.endswith(":train")), 0)
    hops = (chain or [])[start:]
    packages = sorted({f.split("/")[1] if f.count("/") > 1 else "(top)" for f in files})
    print(f"somrl train {' '.join(train_args)}")
    print(f"files run: {len(files)} in {len(packages)} packages ({', '.join(packages)})")
    print(f"hops from train to the compiled loop: {len(hops) - 1}")
    for h in hops:
        print(f"  {h}")
    print(f"get_task ran {counts['get_task']} time(s), {counts['get_task of a name']} of them on a name (the others "
          f"passed a task through); check_run_arguments {counts['check_run_arguments']} time(s)")


if __name__ == "__main__":
    main()
