"""A task-first search: which readings of the tasks' text let every thesis cell of versions 1-2 lie
at or below our ceiling, on the cells that decide it.

For each task, every combination of the readings below (blocks of combinations), applied to the
task as the text states it (:func:`somrl.tasks.catalogue.literal_task`), is screened on its deciding sizes with a
cheap search (``SCREEN``; a heuristic ceiling is a lower bound, so a combination that fails the
screen may still pass a longer search, and this script says which cell ruled each out). The
guard keeps readings that make a task trivially easy out: on small-angles the 2- and 3-unit
partitions must stay below ``GUARD`` percent (the thesis's versions 1-2 reach at most 4.2 % there).

    python benchmarks/ceiling_readings.py --task small-angles --out results/ceiling-readings
    python benchmarks/ceiling_readings.py --task two-trailers --out results/ceiling-readings

Resumable: each ceiling is a file of the folder (:class:`somrl.runner.ceiling.CeilingTable`).
Writes ``readings-TASK.md`` and ``.json`` into the folder.
"""

from __future__ import annotations

import argparse
import itertools
import json
from pathlib import Path

from somrl.files import write_atomic
from somrl.report.ceilings import thesis_margin
from somrl.runner.ceiling import CeilingSearch, CeilingTable
from somrl.tasks import literal_task

SCREEN = CeilingSearch.quick()
GUARD = 50.0

GRIDS = {
    "small-angles": {
        "sizes": (4, 5), "guard": (2, 3),
        "readings": [
            {"success_test": ["bumper"], "target_radius": [1.5, 3.0, 2.25], "goal_reference": ["rear"],
             "start_from": ["rear"]},
            {"success_test": ["point"], "target_radius": [3.7]},
            {"success_test": ["bumper"], "target_radius": [1.5, 3.0], "goal_reference": ["rear", "middle"],
             "start_from": ["cab-front"]},
            {"goal_reference": ["middle"]},
            {"partition_hitch": [65.0, 45.0]},
        ],
    },
    "two-trailers": {
        "sizes": (5, 6, 7), "guard": (),
        "readings": [
            {"partition_hitch": [None, 60.0, 45.0, 30.0], "partition_goal": [None, 45.0, 30.0],
             "hitch_limit": [90.0, 45.0], "start_angle": [6, 5]},
        ],
    },
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", choices=sorted(GRIDS), required=True)
    ap.add_argument("--out", default="results/ceiling-readings")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--cached-only", action="store_true",
                    help="Compute nothing: report the combinations whose cells the folder holds, the rest as not screened.")
    args = ap.parse_args()
    grid = GRIDS[args.task]
    table = CeilingTable(args.out)
    names = list(dict.fromkeys(n for block in grid["readings"] for n in block))
    combos = [dict(zip(block, values)) for block in grid["readings"] for values in itertools.product(*block.values())]
    rows = []
    for combo in combos:
        reading = {k: v for k, v in combo.items() if v is not None}
        try:
            task = literal_task(args.task).replace(**reading)
        except ValueError as e:  # a combination the task refuses (e.g. a partition wider than failure)
            rows.append({"reading": reading, "refused": str(e)})
            continue
        row = {"reading": reading, "cells": {}, "ruled_out_by": []}
        for units in (*grid["guard"], *grid["sizes"]):
            if args.cached_only and not table.path(table.key(task, units, SCREEN, args.seed, None)).exists():
                row["not_screened"] = True
                break
            c, _ = table.get(task, units, SCREEN, args.seed, threads=args.threads)
            cell = {"percent": round(c.percent, 2), "interval": [round(x, 2) for x in c.interval], "kind": c.kind}
            for v in (1, 2):
                value, above = thesis_margin(c, v)
                cell[f"thesis_v{v}"] = value
                if above:
                    row["ruled_out_by"].append(f"{units} units: thesis v{v} {value:.1f} > ceiling {c.percent:.1f}")
            if units in grid["guard"] and c.percent > GUARD:
                row["ruled_out_by"].append(f"{units} units: ceiling {c.percent:.1f} > guard {GUARD:g} (trivially easy)")
            row["cells"][units] = cell
            print(json.dumps({"reading": reading, "units": units, **cell}), flush=True)
            if row["ruled_out_by"]:
                break  # one deciding cell is enough
        row["passes"] = not row["ruled_out_by"] and not row.get("not_screened")
        rows.append(row)
    out = Path(args.out)
    write_atomic(out / f"readings-{args.task}.json", json.dumps(rows, indent=1).encode())
    lines = [f"| {' | '.join(names)} | passes | deciding cell |", "|" + "---|" * (len(names) + 2)]
    for r in rows:
        if "refused" in r:
            continue
        vals = [str(r["reading"].get(n, "default")) for n in names]
        verdict = "not screened" if r.get("not_screened") and not r["ruled_out_by"] else ("yes" if r["passes"] else "no")
        lines.append(f"| {' | '.join(vals)} | {verdict} | {'; '.join(r['ruled_out_by']) or '–'} |")
    write_atomic(out / f"readings-{args.task}.md", ("\n".join(lines) + "\n").encode())
    print(f"{sum(r.get('passes', False) for r in rows)} of {len(rows)} combinations pass")


if __name__ == "__main__":
    main()
