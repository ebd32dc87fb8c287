"""Write the table of the shipped tasks into docs/tasks.md and the environment's docstring.

    python docs/task_docs.py            # rewrite both where they differ
    python docs/task_docs.py --check    # exit 1, naming the files, where they differ (the tests run this)

The table is :func:`somrl.tasks.describe.task_table`, made from each task's ``Task.summary()``; it
stands between the two marker lines of :mod:`somrl.tasks.describe` in each file, indented as the
first marker is.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from somrl.files import write_atomic
from somrl.tasks.describe import TABLE_BEGIN, TABLE_END, task_table

ROOT = Path(__file__).resolve().parents[1]
FILES = (ROOT / "docs" / "tasks.md", ROOT / "src" / "somrl" / "env" / "truck_backing.py")


def with_table(text: str, table: str, name: str) -> str:
    """``text`` with the table between its markers (a one-line error when they are missing)."""
    lines = text.split("\n")
    try:
        begin = next(i for i, ln in enumerate(lines) if ln.strip() == TABLE_BEGIN)
        end = next(i for i in range(begin + 1, len(lines)) if lines[i].strip() == TABLE_END)
    except StopIteration:
        raise ValueError(f"{name}: the task table's marker lines are missing") from None
    indent = lines[begin][: len(lines[begin]) - len(lines[begin].lstrip())]
    body = [indent + ln for ln in table.split("\n")]
    return "\n".join(lines[: begin + 1] + body + lines[end:])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only report the files that differ")
    args = parser.parse_args()
    table = task_table()
    stale = []
    for path in FILES:
        text = path.read_text()
        new = with_table(text, table, str(path.relative_to(ROOT)))
        if new != text:
            stale.append(str(path.relative_to(ROOT)))
            if not args.check:
                write_atomic(path, new.encode())
    if stale:
        print(("differ from the tasks: " if args.check else "rewritten: ") + ", ".join(stale))
    return 1 if stale and args.check else 0


if __name__ == "__main__":
    sys.exit(main())
