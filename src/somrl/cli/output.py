"""What the commands print: rounded JSON, progress (a rich bar, or a line every 30 s in a log), the store wiring."""

from __future__ import annotations

import contextlib
import sys
import threading
import time
from pathlib import Path

from somrl.files import check_folder


def _tidy(obj, digits: int = 10):
    """Floats rounded for printing (``66.10000000000001`` -> ``66.1``), recursively."""
    if isinstance(obj, float):
        return round(obj, digits)
    if isinstance(obj, dict):
        return {k: _tidy(v, digits) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_tidy(v, digits) for v in obj]
    return obj


class _LineProgress:
    """Progress for a log file: a line on stderr at most every ``every`` seconds (the
    interface of the part of ``rich.progress.Progress`` the commands use)."""

    def __init__(self, every: float = 30.0) -> None:
        from rich.console import Console

        self.console = Console(stderr=True, highlight=False)
        self._clock = time.monotonic
        self._every = every
        self._start = self._last = self._clock()
        self._tasks: dict[int, list] = {}
        self._stop = threading.Event()
        self._beat = threading.Thread(target=self._heartbeat, daemon=True)

    def __enter__(self):
        self._beat.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        if exc[0] is None:  # the last state of every task, so that a log ends at what was done
            for task_id in list(self._tasks):
                self._print(task_id)

    def _heartbeat(self) -> None:
        """A line every ``every`` seconds in which nothing was printed, also while one long piece of
        work (a 100-unit trial, a large ceiling) gives no update: a log never falls silent."""
        if self._every <= 0:  # every update prints already
            return
        while not self._stop.wait(max(self._every / 3, 0.05)):
            if self._clock() - self._last >= self._every and self._tasks:
                self._last = self._clock()
                task_id = max(self._tasks)
                self._print(task_id, still=True)

    def add_task(self, description: str, total=None) -> int:
        self._tasks[len(self._tasks)] = [description, 0, total, None]
        self._print(len(self._tasks) - 1)  # what is starting (the first run: that it compiles)
        return len(self._tasks) - 1

    def remove_task(self, task_id: int) -> None:
        if task_id in self._tasks:
            self._print(task_id)
            del self._tasks[task_id]

    def update(self, task_id: int, completed=None, total=None, description=None) -> None:
        task = self._tasks[task_id]
        for i, value in ((0, description), (1, completed), (2, total)):
            if value is not None:
                task[i] = value
        now = self._clock()
        finished = task[2] is not None and task[1] >= task[2]
        if finished or now - self._last >= self._every:
            self._last = now
            self._print(task_id)

    def _print(self, task_id: int, still: bool = False) -> None:
        task = self._tasks.get(task_id)
        if task is None:
            return
        state = (task[0], task[1], task[2])
        if state == task[3] and not still:  # printed already
            return
        task[3] = state
        done = f"{task[1]}/{task[2]}" if task[2] else f"{task[1]}"
        elapsed = self._clock() - self._start
        left = ""
        if task[2] and 0 < task[1] < task[2]:  # at the rate so far
            from somrl.runner.estimate import describe_seconds

            left = f", about {describe_seconds(elapsed * (task[2] - task[1]) / task[1])} left"
        self.console.print(f"{task[0]}: {done} ({'still working, ' if still else ''}{elapsed:.0f} s{left})",
                           soft_wrap=True)


def _fast_kernel_start() -> None:
    """Before a command's first compiled kernel: numba, when it first sets up its compiler (also to
    load kernels from its cache), imports scipy's BLAS wrappers only to note whether np.convolve-
    style helpers may call BLAS (``numba.np.arraymath._HAVE_BLAS``). somrl's kernels use no linear
    algebra, and that import is a third of a warm command's start-up (0.13 s of 0.9, measured), so
    the CLI's process hides scipy from that one probe; linear algebra still works (numba imports
    BLAS when a kernel needs it) and scipy imports normally afterwards."""

    if "numba.np.arraymath" in sys.modules or "scipy.linalg.cython_blas" in sys.modules:
        return
    sys.modules["scipy.linalg.cython_blas"] = None  # type: ignore[assignment]  (import -> ImportError)
    try:
        import numba.np.arraymath  # noqa: F401  (runs the probe once)
    finally:
        del sys.modules["scipy.linalg.cython_blas"]


def _progress(enabled: bool):
    """Progress on stderr (stdout stays clean for --json): a rich bar on a terminal, and a
    line every 30 s when stderr goes to a file or a pipe."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    if enabled and not sys.stderr.isatty():
        return _LineProgress()
    return Progress(
        TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
        TimeRemainingColumn(), transient=True, disable=not enabled, console=Console(stderr=True),
    )


def _announcing(enabled: bool, repeats: int = 1, what: str = ""):
    """The command's estimate line on stderr before its runs start, and this machine's rates kept
    (:func:`somrl.runner.estimate.announcing`); nothing with ``enabled`` False (--no-progress)."""
    from somrl.runner import estimate

    if not enabled:
        return contextlib.nullcontext()
    return estimate.announcing(lambda line: print(line, file=sys.stderr, flush=True), repeats, what)


def _rows_in_order(found, rows):
    """``rows`` (sorted by case and size) in the order of ``found``."""
    by = {(r["task"], r["units"]): r for r in rows}
    return [by[(c.task.name, c.units)] for c in found]


def _with_store(out: str, threads, engine: str, scheduler, no_progress: bool, what: str, compute):
    """Run ``compute(store=, threads=, engine=, progress=)`` in the library's stored session
    (:func:`somrl.runner.session.stored_session`: the engine asked for, the batches kept as cells
    of the result store ``out/store``, Ctrl-C saying what was kept), with a progress bar."""

    from somrl.runner.session import stored_session

    check_folder(out, "out")
    with stored_session(Path(out) / "store", engine, threads, scheduler) as (store, runner), \
            _progress(not no_progress) as bar, _announcing(not no_progress):
        return compute(store=store, threads=threads, engine=runner, progress=_RunCount(bar, what))


class _RunCount:
    """The runs finished, on a progress display: ``expect(total)`` (the engines call it first,
    :class:`somrl.runner.engines.LocalEngine`) gives the bar its total."""

    def __init__(self, bar, what: str) -> None:
        self.bar, self.task_id = bar, bar.add_task(what, total=None)

    def __call__(self, n: int) -> None:
        self.bar.update(self.task_id, completed=n)

    def expect(self, total: int) -> None:
        self.bar.update(self.task_id, completed=0, total=total)
