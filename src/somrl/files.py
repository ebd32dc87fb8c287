"""Files written atomically: a temporary file in the same folder, then a rename."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["write_atomic", "check_writable", "check_folder", "cache_dir"]


def write_atomic(path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    except OSError as e:  # name the file asked for, not the temporary one
        raise type(e)(e.errno, f"cannot write {path} ({e.strerror})") from None
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)  # mkstemp makes the file private; give it the usual mode
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def cache_dir() -> Path:
    """somrl's folder in the user's cache (the measured rates, the emulator's driver): ``$SOMRL_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/somrl``, else ``~/.cache/somrl``. Not made here."""
    base = os.environ.get("SOMRL_CACHE_DIR")
    if base:
        return Path(base)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "somrl"


def _writable(folder: Path) -> bool:
    """Whether a file can be made in ``folder``: tried, with a temporary file removed at once. A
    permission check alone is not enough: for root, ``os.access`` says yes to a read-only system
    folder (``/proc``, ``/sys``) or a read-only mount, where every write then fails."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=".somrl-probe.", dir=folder)
    except OSError:
        return False
    os.close(fd)
    os.unlink(tmp)
    return True


def check_writable(path, name: str, make_folders: bool = False) -> Path:
    """Fail early, before any work, with a one-line message naming the option ``name``, when
    ``path`` cannot be written as a file: it is an existing folder, or its folder does not exist or
    cannot be written to. With ``make_folders`` (a file whose missing folders are made when it is
    written: a study's journal, ``tune --out``) a missing folder is fine when it can be made (tried,
    and removed again: nothing is left behind)."""
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"{name}: {path} is a folder; give a file name")
    parent = p.resolve().parent
    if parent.is_dir():
        if not _writable(parent):
            raise ValueError(f"{name}: folder {parent} is not writable")
        return p
    if not make_folders:
        raise ValueError(f"{name}: folder {parent} does not exist")
    _check_creatable(parent, parent, name, "is a file")
    return p


def check_folder(path, name: str) -> Path:
    """Fail early, before any work, with a one-line message naming the option ``name``, when
    ``path`` cannot be an output folder: it is a file, or it cannot be written to, or (when it does
    not exist yet) it cannot be made (tried, and removed again)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ValueError(f"{name}: {path} exists and is not a folder")
    if p.is_dir():
        if not _writable(p):
            raise ValueError(f"{name}: folder {path} is not writable")
        return p
    _check_creatable(p.resolve(), path, name, "is not a folder")
    return p


def _check_creatable(folder: Path, shown, name: str, not_a_folder: str) -> None:
    """The folder ``folder`` (``shown`` in the message) can be made and written in: its missing
    folders are made, a file is tried in the deepest, and the folders made are removed again
    (``not_a_folder``: how the message says that the nearest existing path above is not a folder)."""
    above = folder
    while not above.exists() and above != above.parent:
        above = above.parent
    if not above.is_dir():
        raise ValueError(f"{name}: cannot create the folder {shown} ({above} {not_a_folder})")
    if not _writable(above):
        raise ValueError(f"{name}: cannot create the folder {shown} ({above} is not writable)")
    missing = []
    f = folder
    while f != above:
        missing.append(f)
        f = f.parent
    made = []
    try:
        for m in reversed(missing):
            m.mkdir()
            made.append(m)
        if not _writable(folder):
            raise OSError("not writable")
    except OSError as e:
        reason = e.strerror or str(e)
        raise ValueError(f"{name}: cannot create the folder {shown} ({reason} under {above})") from None
    finally:
        for m in reversed(made):
            try:
                m.rmdir()
            except OSError:
                pass
