"""Facts of the thesis that several layers use, each written once: the versions of Table 5.1,
the three cases of §5.1, their tasks and tables, the position of a cell in Tables 5.2-5.4, the
ultimate success rate (§5.1), and the thesis's Tables 5.2-5.4.

Pure Python and numpy: importing it loads no compiled code, so reports and figures can use it
on a machine that never compiles anything; NumPy itself is imported where it is used (the
configuration reads this module, and ``somrl --help`` starts without NumPy).

>>> VERSION_NAMES[4], CASE_NAMES[2], TABLES[3], case_of("two-trailers"), case_of("robot")
('direct & cooperative', 'large angles', '5.4', 3, 0)
>>> import numpy as np
>>> ultimate_rates(np.array([[0] * 60 + [1] * 40, [1] * 100], dtype=bool)).tolist()
[80.0, 100.0]
>>> CellPosition(case=2, units=8, version=6) == (2, 8, 6)
True
"""

from __future__ import annotations

import csv
import io
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    import numpy as np

__all__ = ["VERSIONS", "PARTITIONS", "FIXED", "DIRECT", "INDEXED", "RESPONSES", "VERSION_NAMES", "CASE_TASKS", "CASE_NAMES", "TABLES",
           "case_of", "CellPosition", "cell_position", "ULTIMATE_TRIALS", "ROBOT_UNITS", "ultimate_rates",
           "thesis_values"]

VERSIONS = range(1, 7)
"""Table 5.1: the thesis's six versions of the learning system, 1-6."""
PARTITIONS = ("fixed", "direct", "indexed")  # §4.1.1, §4.2.1, §4.2.3
FIXED, DIRECT, INDEXED = range(3)  # their indices, as the compiled kernels take them
RESPONSES = ("individual", "cooperative")  # §4.1.3, §4.3
VERSION_NAMES = {v: f"{PARTITIONS[(v - 1) // 2]} & {RESPONSES[(v - 1) % 2]}" for v in VERSIONS}
"""Table 5.1: versions 1-2 fixed, 3-4 direct, 5-6 indexed; odd individual, even cooperative."""

CASE_TASKS = {1: "small-angles", 2: "large-angles", 3: "two-trailers"}
"""The case numbers of Tables 5.2-5.4 and the names of their tasks (§5.1.1-5.1.3); each task's
``case`` (:class:`somrl.tasks.Task`) is looked up here (:func:`case_of`)."""
CASE_NAMES = {case: task.replace("-", " ") for case, task in CASE_TASKS.items()}
TABLES = {1: "5.2", 2: "5.3", 3: "5.4"}

_TASK_CASES = {task: case for case, task in CASE_TASKS.items()}


def case_of(task: str) -> int:
    """The case number of the task named ``task`` in Tables 5.2-5.4 (:data:`CASE_TASKS`), 0 for a
    task outside them."""
    return _TASK_CASES.get(task, 0)


class CellPosition(NamedTuple):
    """The position of a cell in Tables 5.2-5.4: its case (the table), its units per input
    dimension (the row) and its version (the column). The key of the thesis's values
    (:func:`thesis_values`) and of the report's summaries; as a tuple, ``(case, units, version)``."""

    case: int
    units: int
    version: int


def cell_position(cell) -> CellPosition:
    """The :class:`CellPosition` of a cell request (anything with ``case``, ``units`` and
    ``version``, as :class:`somrl.store.CellRequest`) or of a stored cell (its ``request``'s)."""
    r = getattr(cell, "request", cell)
    return CellPosition(*(getattr(r, f) for f in CellPosition._fields))


ULTIMATE_TRIALS = 50
"""§5.1: the ultimate success rate is the success rate over the last 50 trials of a run."""

ROBOT_UNITS = 8
"""Units per input on the robot (§5.2: "the number of neural units per dimension was chosen to be 8")."""


def ultimate_rates(success: np.ndarray, last: int = ULTIMATE_TRIALS) -> np.ndarray:
    """Each run's ultimate success rate, percent, from ``success[run, trial]``."""
    import numpy as np

    success = np.asarray(success)
    return 100.0 * success[:, -min(last, success.shape[1]):].mean(axis=1)


def thesis_values(path: str | Path | None = None) -> dict[CellPosition, float]:
    """``{(case, units, version): percent}`` (:class:`CellPosition` keys): Tables 5.2-5.4 from the
    thesis CSV (the copy shipped as ``somrl/data/thesis-ultimate-success-rates.csv`` by default;
    the last row of Table 5.2, misaligned in the text, taken as 92.82, 98.70, 73.80, 86.26, 91.38,
    96.32)."""
    if path is None:
        text = resources.files("somrl.data").joinpath("thesis-ultimate-success-rates.csv").read_text()
    else:
        try:
            text = Path(path).read_text()
        except (OSError, UnicodeDecodeError) as e:
            raise ValueError(f"{path} cannot be read as a CSV table ({type(e).__name__})") from None
    layout = "the thesis CSV layout: a header case,units_per_dim,v1,...,v6 and one row per case and size"
    out = {}
    try:
        for row in csv.DictReader(io.StringIO(text)):
            for v in VERSIONS:
                at = CellPosition(case=int(row["case"]), units=int(row["units_per_dim"]), version=v)
                out[at] = float(row[f"v{v}"])
    except (KeyError, TypeError, ValueError, csv.Error):
        out = {}
    if not out:
        raise ValueError(f"{path} is not a table of rates in {layout}")
    return out
