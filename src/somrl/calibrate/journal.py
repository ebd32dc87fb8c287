"""The study files the calibration and the tuning share: an Optuna journal, its lock, and Ctrl-C.

A study (:mod:`somrl.calibrate.study`, :mod:`somrl.calibrate.tuning`) is an Optuna journal file.
One process writes it at a time (:func:`locked`); its records are whole before anything reads or
appends to it (:func:`check_records`); a new study's folder is made (:func:`make_folder`); what an
error or Ctrl-C leaves behind is released (:func:`release_study_files`, :func:`interrupt`); trials a
killed process left running are failed and drawn again (:func:`fail_interrupted`). The searches
(:mod:`somrl.calibrate.tuning`, :mod:`somrl.calibrate.env_tuning`) open their studies with
:func:`open_search` and draw each setting from :func:`tpe_sampler`.
"""

from __future__ import annotations

import contextlib
import json
import os
import warnings
from collections.abc import Callable, Iterator
from pathlib import Path

from somrl.errors import Interrupted, Repaired
from somrl.files import check_writable, write_atomic

__all__ = ["locked", "check_study_file", "make_folder", "release_study_files", "check_records", "open_journal", "stored_spec",
           "interrupt", "fail_interrupted", "open_search", "complete_trials", "tpe_sampler"]


_HELD: set[Path] = set()
"""The study files this process holds the lock of (:func:`locked`): the ones it may repair."""


@contextlib.contextmanager
def locked(path: Path) -> Iterator[None]:
    import fcntl

    lock = path.with_name(path.name + ".somrl-lock")  # (Optuna's journal uses "<file>.lock" for its writes)
    try:
        fd = os.open(lock, os.O_CREAT | os.O_RDWR, 0o644)
    except OSError as e:  # a folder that cannot be written to: refused before any trial runs
        raise ValueError(f"study: cannot write the lock {lock} ({e.strerror})") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ValueError(f"study: another process is working on {path} (lock {lock.name})") from None
        _HELD.add(path.resolve())
        try:
            yield
        finally:
            _HELD.discard(path.resolve())
            lock.unlink(missing_ok=True)  # still held: no lock file is left behind
    finally:
        os.close(fd)


def check_study_file(path) -> Path:
    """A study's path: a file, or nothing yet (checked before its folder is made or anything runs)."""
    path = Path(path)
    if path.exists() and not path.is_file():
        raise ValueError(f"study: {path} is not a file")
    return path


def make_folder(path: Path) -> None:
    """A new study's folder is made, as ``reproduce --out`` makes its own (checked first, as ``tune --out``'s
    is: :func:`somrl.files.check_writable` with ``make_folders``)."""
    check_writable(path, "study", make_folders=True)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"study: cannot create the folder {path.parent} ({e.strerror})") from None


def release_study_files(path: str | Path) -> None:
    """Leave no empty file behind after an error or an interrupt: the journal Optuna creates on open
    (when nothing was written to it) and the lock of an interrupted write (Optuna's
    ``<journal>.lock``). Only for a study this process was writing: another writer's lock is live."""
    path = Path(path)
    lock = Path(str(path) + ".lock")
    if lock.is_symlink() or (lock.is_file() and lock.stat().st_size == 0):
        lock.unlink(missing_ok=True)
    if path.is_file() and path.stat().st_size == 0:
        path.unlink(missing_ok=True)


def check_records(path: Path) -> None:
    """A journal's records are whole before anything reads or appends to it, so that a study never
    loses its finished trials. Each line is one JSON record, and a write that was cut off (a crash, a
    full disk, a copy stopped early) leaves a last line without its end: Optuna would fail to read the
    file, and a write appended after that line would join it into a line no reader can parse, after
    which the study could not be opened at all. The writer (the process holding the study's lock)
    drops the cut record, rewriting the file atomically, and warns (:class:`somrl.errors.Repaired`);
    the trial whose record it was is then unfinished, as when it was cut. A reader takes the lock to do
    the same, and is refused in one line while another process holds it (its write may be live). A
    complete line that is not a record (damage no write makes) is refused and left as it is."""
    data = path.read_bytes()
    end = data.rfind(b"\n") + 1
    for number, line in enumerate(data[:end].splitlines(), start=1):
        try:
            json.loads(line)
        except ValueError as e:
            if number == 1:  # not a journal at all: Optuna's reading refuses it (open_journal)
                return
            raise ValueError(f"study: {path} line {number} is not a journal record ({e}); the file is left as it "
                             f"is") from None
    if end == len(data) or end == 0:  # whole; or no record at all, which is no journal to mend
        return
    if path.resolve() not in _HELD:  # a reader: no write is live once it holds the lock (else refused)
        with locked(path):
            return check_records(path)

    write_atomic(path, data[:end])
    whole = data[:end].count(b"\n")
    warnings.warn(Repaired(f"study: {path} ended in a cut record ({len(data) - end} bytes of an interrupted "
                           f"write); it was dropped, and the study's {whole} whole records kept"),
                  stacklevel=2)


def open_journal(path: Path, study_name: str, kind: str) -> tuple:
    """``(storage, exists)``: the Optuna journal at ``path`` (a file; ``exists`` when it holds
    anything), refused in one line when it is a folder or not a somrl ``kind`` study (a new
    journal that fails to open leaves no file behind), its records checked first
    (:func:`check_records`); the caller has checked the path (:func:`check_study_file`). Shared by the
    calibration and the tuning."""
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    exists = path.exists() and path.stat().st_size > 0
    if exists:
        check_records(path)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        storage = JournalStorage(JournalFileBackend(str(path)))
        names = [s.study_name for s in storage.get_all_studies()] if exists else []
    except Exception as e:  # a file that is not an Optuna journal
        if not exists:
            release_study_files(path)
        raise ValueError(f"study: {path} is not a somrl {kind} study ({type(e).__name__})") from None
    if exists and study_name not in names:
        raise ValueError(f"study: {path} is not a somrl {kind} study")
    return storage, exists


def stored_spec(study, path: Path, version: str, made_with: str, uses: str):
    """The spec a study stored, refused in one line when it was made with another version of the
    search space (``made_with``/``uses``: how the message names it)."""
    stored = study.user_attrs.get("spec")
    if not isinstance(stored, dict) or stored.get("space") != version:
        found = stored.get("space") if isinstance(stored, dict) else None
        raise ValueError(f"study: {path} was made with {made_with} {found!r}; this somrl {uses} "
                         f"{version!r}: start a new study file")
    return stored


def interrupt(path: Path, new: bool = False, finished: int = 0) -> Interrupted:
    """What Ctrl-C in a study's run kept (:func:`somrl.calibrate.study.run_study`,
    :func:`~somrl.calibrate.study.rescore`, :func:`somrl.calibrate.tuning.tune`), after the files were
    released: a study this call created and that finished no trial is removed (it held only its spec)."""
    release_study_files(path)
    if new and not finished:
        path.unlink(missing_ok=True)
        return Interrupted("no trial finished", "starts again")
    return Interrupted(f"the finished trials are kept in {path}",
                       "resumes (the trial that was running is scored again)")


def fail_interrupted(study) -> list:
    """Trials left RUNNING by a killed process (we hold the lock, so no one else runs them): each
    is marked failed; the points they had drawn are returned, to be scored again first."""
    from optuna.trial import TrialState

    redo = []
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study.tell(t.number, state=TrialState.FAIL)
        if t.params:  # a trial killed before it drew its point lost nothing
            redo.append((t.params, t.distributions))
    return redo


def open_search(path: Path, study_name: str, kind: str, spec: dict, version: str, made_with: str, first: dict,
                direction: str, holds: Callable[[dict], str]):
    """A search's study at ``path`` (the task tuning's and the environment tuning's): created with
    ``spec`` and ``first`` queued as its first setting, or loaded, one whose spec differs from ``spec`` being
    refused in one line that says what it holds (``holds(stored spec)``)."""
    import optuna

    storage, exists = open_journal(path, study_name, kind)
    if not exists:
        study = optuna.create_study(storage=storage, study_name=study_name, direction=direction)
        study.set_user_attr("spec", spec)
        study.enqueue_trial(first)
        return study
    study = optuna.load_study(study_name=study_name, storage=storage)
    stored = stored_spec(study, path, version, made_with, "tunes with")
    diffs = [k for k in spec if stored.get(k) != spec[k]]
    if diffs:
        raise ValueError(f"study: {path} differs in {', '.join(diffs)} from what is asked (it holds {holds(stored)}); "
                         f"ask for those, or start a new study file")
    return study


def complete_trials(study) -> list:
    """The study's finished trials, in the order they were asked."""
    from optuna.trial import TrialState

    return sorted(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)), key=lambda t: t.number)


def tpe_sampler(startup: int, *key: int):
    """TPE for the next setting of a search, seeded from ``key`` (its seed and the settings finished, and a
    search's own salt): the same draws whether a study is made in one session or several."""
    import numpy as np
    import optuna

    state = int(np.random.SeedSequence(list(key)).generate_state(1)[0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        return optuna.samplers.TPESampler(seed=state, multivariate=True, n_startup_trials=startup)
