"""Figures (matplotlib, Agg backend). This package's own module holds the figures' formats and checks
and loads no matplotlib (the CLI imports it at its top); each figure's module loads matplotlib when it draws."""

from __future__ import annotations

import io
from pathlib import Path

from somrl.fields import check_choice
from somrl.files import write_atomic

FORMATS = ("png", "svg", "pdf")


def check_format(fmt: str, field: str = "format") -> str:
    """``fmt`` if it is one of :data:`FORMATS`; else a one-line error naming ``field``."""
    return check_choice(field, fmt, FORMATS, f"one of {', '.join(FORMATS)}")


def check_figure_path(path: str | Path) -> Path:
    """``path`` if its extension is one of :data:`FORMATS` (any case); else a one-line error. A caller that
    trains before it draws checks here first."""
    path = Path(path)
    if path.suffix.lstrip(".").lower() not in FORMATS:
        raise ValueError(f"out: the file name must end in .png, .svg or .pdf, got {path.name!r}")
    return path


def save_figure(fig, path: str | Path) -> Path:
    """Write a matplotlib figure in the format of ``path``'s extension (png, svg, pdf), atomically."""

    path = check_figure_path(path)
    buf = io.BytesIO()
    fig.savefig(buf, format=path.suffix.lstrip(".").lower())
    write_atomic(path, buf.getvalue())
    return path
