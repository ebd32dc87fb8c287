"""The truck-backing tasks described from their own fields (:meth:`somrl.tasks.Task.summary`).

:func:`task_table` is the table of the shipped tasks that docs/tasks.md and the environment's docstring
(:class:`somrl.env.TruckBackingEnv`) show; ``python docs/task_docs.py`` writes it into both, and a
test fails when either differs from what the tasks say, so that the text cannot drift from the code.
"""

from __future__ import annotations

from somrl.tasks import TASKS

__all__ = ["task_table", "TABLE_BEGIN", "TABLE_END"]

TABLE_BEGIN = "<!-- task table: written by docs/task_docs.py from Task.summary(); do not edit -->"
TABLE_END = "<!-- end of the task table -->"


def _deg(lo: float, hi: float, wraps: bool = False) -> str:
    text = f"±{hi:g}°" if lo == -hi else f"{lo:g}° to {hi:g}°"
    return text + (" (wraps)" if wraps else "")


def _inches(lo: float, hi: float) -> str:
    return f"{lo:g} in" if lo == hi else f"{lo:g}–{hi:g} in"


def _failure(s: dict) -> str:
    f = s["failure"]
    n = len(s["inputs"]) - 1
    hitches = "the hitch" if n == 1 else ("either hitch" if f["hitches_checked"] == n else
                                          f"the first {f['hitches_checked']} hitches")
    parts = [f"{hitches} past {f['hitch_limit_deg']:g}°"]
    if f["goal_limit_deg"] is not None:
        parts.append(f"the goal angle past {f['goal_limit_deg']:g}°")
    if f["max_steps"] is not None:
        parts.append(f"{f['max_steps']:,} steps")
    return ", ".join(parts)


def _success(s: dict) -> str:
    r = s["success"]
    what = (f"the bumper ({r['bumper_width_in']:g} in) touches" if r["test"] == "bumper"
            else "the rear point is inside")
    along = " along its path" if r.get("along") == "path" else ""
    return f"{what} a {r['target_radius_in']:g} in disc{along}"


def _row(s: dict) -> str:
    bounds = ", ".join(f"{name} {_deg(lo, hi, wraps=name == 'goal' and s['failure']['goal_limit_deg'] is None)}"
                       for name, (lo, hi) in zip(s["inputs"], s["input_bounds_deg"]))
    start = s["start"]
    distance = _inches(*start["distance_in"]) + (" (the cab's front)" if s.get("start_from") == "cab-front" else "")
    hitch = ", ".join(_deg(lo, hi) for lo, hi in start["hitch_angle_deg"])
    noise = ", ".join(s["noise"]) if s.get("noise") else "none"
    cells = [f"`{s['name']}`", f"§{s['section']}", str(len(s["inputs"]) - 1), bounds, distance,
             _deg(*start["goal_angle_deg"]), hitch, _failure(s), _success(s), f"{s['trials_per_run']:,}", noise]
    return "| " + " | ".join(cells) + " |"


def task_table(tasks=None) -> str:
    """The markdown table of ``tasks`` (default: the shipped truck-backing tasks, as
    :data:`somrl.tasks.TASKS` holds them, under somrl's readings): one row per task."""

    if tasks is None:
        tasks = list(TASKS.values())
    head = ("| task | thesis | trailers | inputs (observation bounds) | start distance | start goal angle "
            "| start hitch angle(s) | failure | success | trials per run | noise |")
    rule = "|" + "---|" * 11
    return "\n".join([head, rule, *(_row(t.summary()) for t in tasks)])
