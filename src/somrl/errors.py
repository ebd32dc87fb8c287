"""What somrl raises and warns of beyond Python's own: :class:`Interrupted`, Ctrl-C during a
resumable computation, and :class:`Repaired`, a file mended before it was written to.

Bad input is a :class:`ValueError` whose message starts with the name of the argument or field at
fault (``"units: must be an integer >= 2, got 1"``); the command line prints that one line and
exits with code 2.
"""

from __future__ import annotations

__all__ = ["Interrupted", "Repaired"]


class Interrupted(KeyboardInterrupt):
    """Ctrl-C (or ``KeyboardInterrupt``) while a resumable computation was running, after what it
    had finished was kept: a grid's cells in its store, a study's trials in its journal.

    It is a ``KeyboardInterrupt``, so code that does not know it still stops as on Ctrl-C.
    ``kept`` says what was kept (``"3 of 108 cells are kept in results"``); ``then`` what the same
    call does when it is made again (``"resumes with the others"``).
    """

    def __init__(self, kept: str, then: str = "resumes") -> None:
        super().__init__(f"{kept}; the same call {then}")
        self.kept = kept
        self.then = then


class Repaired(UserWarning):
    """A warning: a file was mended before somrl wrote to it, and the message says what was dropped
    and what kept (a study journal's cut last record, :func:`somrl.calibrate.journal.check_records`).
    The command line prints it as one line."""
