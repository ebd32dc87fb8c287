"""Figures (matplotlib, Agg backend). Imported only when something is drawn."""

from __future__ import annotations

import io
from pathlib import Path

from somrl.files import write_atomic

FORMATS = ("png", "svg", "pdf")


def check_format(fmt: str, field: str = "format") -> str:
    """``fmt`` if it is one of :data:`FORMATS`; else a one-line error naming ``field``."""
    if fmt not in FORMATS:
        raise ValueError(f"{field}: must be one of {', '.join(FORMATS)}, got {fmt!r}")
    return fmt


def save_figure(fig, path: str | Path) -> Path:
    """Write a matplotlib figure in the format of ``path``'s extension (png, svg, pdf), atomically."""

    path = Path(path)
    fmt = path.suffix.lstrip(".").lower()
    if fmt not in FORMATS:
        raise ValueError(f"out: the file name must end in .png, .svg or .pdf, got {path.name!r}")
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt)
    write_atomic(path, buf.getvalue())
    return path
