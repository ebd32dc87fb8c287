"""A resumable computation into a result store, on an engine: what ``somrl reproduce`` and
``somrl compare`` wrap around their work, for library callers alike.

Used as::

    from somrl.runner.grid import grid_requests, run_grid
    from somrl.runner.session import stored_session

    requests = grid_requests([1], [4], [2, 6], runs=10, seed=0)
    with stored_session("results", engine="local") as (store, engine):
        run_grid(store, requests, engine=engine)  # Ctrl-C: somrl.errors.Interrupted says what was kept
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence
from pathlib import Path

from somrl.errors import Interrupted
from somrl.files import check_folder
from somrl.runner.batch import check_run_arguments
from somrl.runner.engines import make_engine
from somrl.store import ResultStore

__all__ = ["stored_session"]


@contextlib.contextmanager
def stored_session(store_dir: str | Path, engine: str = "local", threads: int | None = None,
                   scheduler: str | None = None, requests: Sequence | None = None) -> Iterator[tuple]:
    """Yield ``(store, engine)``: the :class:`somrl.store.ResultStore` at ``store_dir`` (created)
    and the entered engine ``engine`` (:func:`somrl.runner.engines.make_engine`).

    Every argument is checked, and the engine reached (a Dask scheduler too), before the store is
    created, so that bad input writes nothing. A ``KeyboardInterrupt`` in the body becomes
    :class:`somrl.errors.Interrupted`, which says what the store kept: the finished cells among
    ``requests`` (:class:`somrl.store.CellRequest`) when they are given, else its finished batches.
    The same call then resumes: a finished cell is reused.
    """

    check_run_arguments(threads=threads)
    path = Path(store_dir)
    check_folder(path, "out")
    runner = make_engine(engine, threads=threads, scheduler=scheduler)
    with runner:  # reach the cluster before anything is written
        store = ResultStore(path)
        try:
            yield store, runner
        except KeyboardInterrupt:
            if requests is not None:
                kept = sum(store.diagnose(r.key)[0] == "finished" for r in requests)
                raise Interrupted(f"{kept} of {len(requests)} cells are kept in {path}",
                                  "resumes with the others") from None
            raise Interrupted(f"the finished batches are kept in {path}") from None
