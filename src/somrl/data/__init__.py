"""Data shipped with somrl: the thesis's Tables 5.2-5.4 (``thesis-ultimate-success-rates.csv``,
read by :func:`somrl.thesis.thesis_values`) and the shared tuning budget's results
(``tuned/<method>-<task>.json``, written by ``python benchmarks/tune_all.py``; :func:`tuned_result`)."""

from __future__ import annotations

import json
from importlib.resources import files

__all__ = ["TUNED", "tuned_result"]

TUNED = "tuned"
"""The folder of the shipped tuning results."""


def tuned_result(method: str, task: str) -> dict | None:
    """The shipped tuning result of ``method`` on the task named ``task`` as plain data (the JSON of
    :class:`somrl.calibrate.tuning.TuneResult`), or ``None`` when none is shipped."""

    path = files(__name__).joinpath(TUNED, f"{method}-{task}.json")
    if not path.is_file():
        return None
    return json.loads(path.read_text(encoding="utf-8"))
