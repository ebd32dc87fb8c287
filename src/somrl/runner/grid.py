"""The Chapter 5 experiment grid (§5.1): cases x units per dimension x versions; and any list of
batches computed through a result store (:func:`compute_batches`)."""

from __future__ import annotations

from collections.abc import Callable, Sequence

from somrl.fields import check_integer
from somrl.learner.config import checked_overrides
from somrl.learner.presets import configure
from somrl.peers import config_from_dict
from somrl.runner.batch import BatchResult
from somrl.runner.engines import Job, LocalEngine, run_many
from somrl.store.store import CellRequest, ResultStore
from somrl.tasks import Task, get_task
from somrl.thesis import CASE_TASKS

__all__ = ["CASE_TASKS", "grid_requests", "run_grid", "parse_int_set", "format_int_set", "compute_batches"]


def format_int_set(values) -> str:
    """The inverse of :func:`parse_int_set`: ``[2, 3, 4, 6]`` -> ``"2-4, 6"`` (runs of consecutive
    integers as ranges, the others listed)."""
    out, run = [], []
    for v in sorted({int(x) for x in values}):
        if run and v == run[-1] + 1:
            run.append(v)
            continue
        if run:
            out.append(f"{run[0]}-{run[-1]}" if len(run) > 2 else ", ".join(map(str, run)))
        run = [v]
    if run:
        out.append(f"{run[0]}-{run[-1]}" if len(run) > 2 else ", ".join(map(str, run)))
    return ", ".join(out)


def parse_int_set(text: str, name: str, lo: int, hi: int) -> list[int]:
    """``"2-10"``, ``"2,4,6"``, ``"3"`` or ``"all"`` -> sorted integers within [lo, hi].

    >>> parse_int_set("2-4,6", "units", 2, 10), format_int_set([2, 3, 4, 6]), format_int_set([2, 6])
    ([2, 3, 4, 6], '2-4, 6', '2, 6')
    """
    text = str(text).strip()
    if text == "all":
        return list(range(lo, hi + 1))
    values: set[int] = set()
    try:
        for part in text.split(","):
            a, sep, b = part.strip().partition("-")
            if sep:
                start, stop = int(a), int(b)
                if start > stop:
                    raise ValueError
                values.update(range(start, stop + 1))
            else:
                values.add(int(a))
    except ValueError:
        raise ValueError(f"{name}: expected a number, a range like {lo}-{hi}, a list like {lo},{hi} "
                         f"or 'all', got {text!r}") from None
    bad = sorted(v for v in values if v < lo or v > hi)
    if bad:
        raise ValueError(f"{name}: values must lie in {lo}-{hi}, got {bad}")
    return sorted(values)


def grid_requests(
    cases: Sequence[int], units: Sequence[int], versions: Sequence[int], runs: int, seed: int,
    trials: int | None = None, overrides: dict | None = None,
) -> list[CellRequest]:
    """One request per cell. Every cell of a grid uses the same ``seed``: run i of every cell
    draws its start positions from the same stream (common random numbers across versions
    and sizes), and its initial weights from the same seed."""
    check_integer("runs", runs, "an integer >= 1", lo=1, plain=True)
    check_integer("seed", seed, "an integer >= 0", lo=0, plain=True)
    check_integer("trials", trials, "an integer >= 1", lo=1, none=True, plain=True)
    overrides = checked_overrides(overrides)
    out = []
    for case in cases:
        if case not in CASE_TASKS:
            raise ValueError(f"case: must be {format_int_set(CASE_TASKS)}, got {case!r}")
        task = get_task(CASE_TASKS[case])
        for u in units:
            for v in versions:
                cfg = configure(task, v, u, **(overrides or {}))
                out.append(CellRequest(task.to_dict(), cfg.to_dict(), runs,
                                       task.trials if trials is None else trials, seed))
    return out


def run_grid(
    store: ResultStore,
    requests: Sequence[CellRequest],
    threads: int | None = None,
    overwrite: bool = False,
    on_start: Callable[[list[CellRequest]], None] | None = None,
    on_runs: Callable[[int], None] | None = None,
    on_damaged: Callable[[list[tuple[str, str]]], None] | None = None,
    on_cell: Callable[[CellRequest], None] | None = None,
    engine=None,
) -> tuple[list[str], list[str]]:
    """Compute every request not already finished in ``store``; return (computed, reused) keys.

    All requests are checked first, so a stored cell with another request stops the grid
    before anything is computed (:class:`somrl.store.ConfigMismatch`). ``overwrite`` recomputes
    finished cells too. Damaged cells are recomputed; ``on_damaged`` gets their ``(key, reason)``
    first.

    The runs of all cells to compute go to one engine (:mod:`somrl.runner.engines`; default a
    :class:`~somrl.runner.engines.LocalEngine` of ``threads`` threads), the most expensive
    first, so the cores stay busy to the end. Each cell is written to the store as soon as its
    last run is in (the store is the only writer), and ``on_cell`` is called; ``on_runs(n)`` gets
    the number of runs finished. An interrupted grid keeps the cells written so far.
    """

    todo, reused, damaged = [], [], []
    for req in requests:
        state = store.status(req)
        if overwrite and state == "finished":
            state = "missing"
        if state == "damaged":
            damaged.append((req.key, store.diagnose(req.key)[1]))
        (reused if state == "finished" else todo).append(req)
    if damaged and on_damaged:
        on_damaged(damaged)
    if on_start:
        on_start(todo)
    jobs = [Job(Task.from_dict(r.task), config_from_dict(r.method, r.config), r.runs, r.trials, r.seed) for r in todo]

    def write(b: int, result) -> None:
        store.write(todo[b], result.success, result.lengths, result.wall_seconds,
                    compute_seconds=result.compute_seconds)
        if on_cell:
            on_cell(todo[b])

    if jobs:
        (engine or LocalEngine(threads)).run(jobs, on_job=write, on_runs=on_runs)
    return [r.key for r in todo], [r.key for r in reused]


def compute_batches(batches: Sequence[tuple], store: ResultStore | None = None, threads: int | None = None,
                    progress: Callable[[int], None] | None = None, engine=None) -> list[BatchResult]:
    """The batches ``(task, config, runs, trials, seed)`` of any method (:mod:`somrl.peers`) on one
    engine (:func:`somrl.runner.engines.run_many`), or, with a ``store``, as cells of it: the cells it
    holds are reused, the others computed and written, so an interrupted caller resumes. Each
    result's ``compute_seconds`` is its runs' compute time, summed, when known."""

    if store is None:
        return run_many(list(batches), threads=threads, progress=progress, engine=engine)
    batches = [(get_task(b[0]), *b[1:]) for b in batches]
    requests = [CellRequest(task.to_dict(), config.to_dict(), int(runs), task.trials if trials is None else int(trials),
                            int(seed), config.method) for task, config, runs, trials, seed in batches]
    run_grid(store, requests, threads=threads, on_runs=progress, engine=engine)
    cells = [store.read(r) for r in requests]
    return [BatchResult(task.name, config, int(seed), cell.success, cell.lengths,
                        compute_seconds=cell.meta.get("compute_seconds"))
            for (task, config, _, _, seed), cell in zip(batches, cells)]
