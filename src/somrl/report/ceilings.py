"""The ceiling table: for each task and size, the best sign policy's score next to the thesis's
versions 1 and 2 and ours, flagging the thesis cells above the ceiling (:mod:`somrl.runner.ceiling`)."""

from __future__ import annotations

from somrl.thesis import thesis_values

__all__ = ["ceiling_rows", "ceiling_markdown"]


def ceiling_rows(ceilings: list, ours: dict | None = None, thesis: dict | None = None) -> list[dict]:
    """One plain row per ceiling: task, case, units, kind, percent, interval, the thesis's and our
    versions 1-2, and which thesis versions lie above the ceiling beyond the sampling error."""
    from somrl.runner.ceiling import thesis_margin

    thesis = thesis_values() if thesis is None else thesis
    rows = []
    for c in sorted(ceilings, key=lambda c: (c.task.case, c.task.name, c.units)):
        row = {"task": c.task.name, "case": c.task.case, "units": c.units, "kind": c.kind, "percent": c.percent,
               "interval": list(c.interval), "starts": c.starts, "above": []}
        for v in (1, 2):
            value, above = thesis_margin(c, v, thesis)
            row[f"thesis_v{v}"] = value
            row[f"ours_v{v}"] = None if ours is None else ours.get((c.task.case, c.units, v))
            if above:
                row["above"].append(f"v{v}")
        rows.append(row)
    return rows


def _num(x) -> str:
    return "–" if x is None else f"{x:.1f}"


def ceiling_markdown(rows: list[dict]) -> str:
    """The rows as a markdown table (**bold**: a thesis cell above the ceiling)."""
    lines = ["| task | units | ceiling % [95 % CI] | search | thesis v1 | thesis v2 | ours v1 | ours v2 | above |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        t1, t2 = _num(r["thesis_v1"]), _num(r["thesis_v2"])
        if "v1" in r["above"]:
            t1 = f"**{t1}**"
        if "v2" in r["above"]:
            t2 = f"**{t2}**"
        lo, hi = r["interval"]
        lines.append(f"| {r['task']} | {r['units']} | {r['percent']:.1f} [{lo:.1f}, {hi:.1f}] | {r['kind']} | {t1} | "
                     f"{t2} | {_num(r['ours_v1'])} | {_num(r['ours_v2'])} | {', '.join(r['above']) or '–'} |")
    return "\n".join(lines) + "\n"
