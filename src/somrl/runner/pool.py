"""The one thread pool every batch of runs uses, with a Ctrl-C that cannot hang it.

The compiled runs release the GIL, so threads give every core to them (:func:`run_threads`). The
batch runner (:func:`somrl.runner.run_batch`) and the local engine (:class:`somrl.runner.engines.LocalEngine`,
under the grid, ``compare``, ``tune``, the ceilings and the robot commands) both run on it.

Ctrl-C. Python raises ``KeyboardInterrupt`` wherever the main thread is when the signal arrives.
Inside ``concurrent.futures``' waiting, that can be between taking a future's lock and the block
that releases it; a worker that then finishes its run waits for that lock for ever, while the main
thread waits for the worker (``somrl reproduce`` hung so, about once in 40 Ctrl-Cs). So while the pool
runs, the main thread's SIGINT handler only records the signal, and the main thread, in its own
code: stops handing out runs, waits for the runs already running (compiled code cannot be stopped
part-way; each one that finishes is handed over, and kept, as any finished run is), then raises
``KeyboardInterrupt``. A second Ctrl-C stops that wait as well: ``KeyboardInterrupt`` at once (the
runs still running finish on their threads before the process can exit). The handler is the
caller's again once the pool is done; outside the main thread (where Python allows no handler) a
Ctrl-C cannot reach the pool's thread anyway.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

__all__ = ["run_threads"]

POLL = 0.1
"""Seconds between the main thread's looks at a recorded Ctrl-C while it waits for runs."""


def run_threads(fn: Callable, calls: Sequence[tuple], threads: int,
                on_done: Callable[[int, object], None] | None = None) -> list:
    """``[fn(*args) for args in calls]``, computed on up to ``threads`` threads, started in the order
    of ``calls``; ``on_done(k, result)`` is called in the calling thread as call ``k`` finishes. An
    exception of a call (or of ``on_done``) stops the others from starting and is raised once those
    running are done. With one thread, or one call, everything runs in the calling thread."""
    calls = list(calls)
    results: list = [None] * len(calls)
    if threads <= 1 or len(calls) <= 1:
        for k, args in enumerate(calls):
            results[k] = fn(*args)
            if on_done is not None:
                on_done(k, results[k])
        return results
    interrupts: list[int] = []
    previous = _record_interrupts(interrupts)
    workers = min(threads, len(calls))
    pool = ThreadPoolExecutor(max_workers=workers)
    queue = iter(enumerate(calls))
    pending: dict = {}  # future -> call index: at most two per thread, so each wait looks at a few

    def hand_out() -> None:
        for k, args in queue:
            pending[pool.submit(fn, *args)] = k
            if len(pending) >= 2 * workers:
                return

    stopping = False
    try:
        hand_out()
        while pending:
            done, _ = wait(pending, timeout=POLL, return_when=FIRST_COMPLETED)
            for f in done:
                k = pending.pop(f)
                if not f.cancelled():
                    results[k] = f.result()
                    if on_done is not None:
                        on_done(k, results[k])
            if interrupts and not stopping:  # the first Ctrl-C: hand out no more runs
                stopping = True
                for f in list(pending):
                    if f.cancel():
                        del pending[f]  # queued, not started: only those running stay
            if len(interrupts) > 1 or (stopping and not pending):
                raise KeyboardInterrupt
            if not stopping:
                hand_out()
    except BaseException:
        pool.shutdown(wait=len(interrupts) <= 1, cancel_futures=True)  # cancels every queued future
        raise
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
    pool.shutdown(wait=True)
    return results


def _record_interrupts(interrupts: list[int]):
    """Make SIGINT append to ``interrupts`` and return the handler it replaced; ``None`` (nothing
    replaced) outside the main thread, or where SIGINT is ignored (a background job) or not Python's."""
    if threading.current_thread() is not threading.main_thread():
        return None
    current = signal.getsignal(signal.SIGINT)
    if current in (signal.SIG_IGN, None):
        return None
    return signal.signal(signal.SIGINT, lambda signum, frame: interrupts.append(signum))
