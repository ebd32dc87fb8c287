"""Files written atomically: a temporary file in the same folder, then a rename."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["write_atomic", "check_writable"]


def write_atomic(path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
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


def check_writable(path, name: str) -> Path:
    """Fail early, with a one-line message naming the option ``name``, when ``path`` cannot be
    written as a file: its folder does not exist, or it is an existing folder."""
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"{name}: {path} is a folder; give a file name")
    parent = p.resolve().parent
    if not parent.is_dir():
        raise ValueError(f"{name}: folder {parent} does not exist")
    return p
