"""Facts of the thesis that several layers use, each written once: the versions of Table 5.1,
the three cases of §5.1 and their tables, the ultimate success rate (§5.1), and the thesis's
Tables 5.2-5.4.

Pure Python and numpy: importing it loads no compiled code, so reports and figures can use it
on a machine that never compiles anything.

>>> VERSION_NAMES[4], CASE_NAMES[2], TABLES[3]
('direct & cooperative', 'large angles', '5.4')
>>> ultimate_rates(np.array([[0] * 60 + [1] * 40, [1] * 100], dtype=bool)).tolist()
[80.0, 100.0]
"""

from __future__ import annotations

import csv
import io
from importlib import resources
from pathlib import Path

import numpy as np

__all__ = ["VERSIONS", "PARTITIONS", "FIXED", "DIRECT", "INDEXED", "RESPONSES", "VERSION_NAMES", "CASE_TASKS", "CASE_NAMES", "TABLES",
           "ULTIMATE_TRIALS", "ROBOT_UNITS", "ultimate_rates", "thesis_values"]

VERSIONS = range(1, 7)
PARTITIONS = ("fixed", "direct", "indexed")  # §4.1.1, §4.2.1, §4.2.3
FIXED, DIRECT, INDEXED = range(3)  # their indices, as the compiled kernels take them
RESPONSES = ("individual", "cooperative")  # §4.1.3, §4.3
VERSION_NAMES = {v: f"{PARTITIONS[(v - 1) // 2]} & {RESPONSES[(v - 1) % 2]}" for v in VERSIONS}
"""Table 5.1: versions 1-2 fixed, 3-4 direct, 5-6 indexed; odd individual, even cooperative."""

CASE_TASKS = {1: "small-angles", 2: "large-angles", 3: "two-trailers"}
CASE_NAMES = {1: "small angles", 2: "large angles", 3: "two trailers"}
TABLES = {1: "5.2", 2: "5.3", 3: "5.4"}

ULTIMATE_TRIALS = 50
"""The ultimate success rate is the success rate over the last 50 trials of a run (§5.1)."""

ROBOT_UNITS = 8
"""Units per input on the robot (§5.2: "the number of neural units per dimension was chosen to be 8")."""


def ultimate_rates(success: np.ndarray, last: int = ULTIMATE_TRIALS) -> np.ndarray:
    """Each run's ultimate success rate, percent, from ``success[run, trial]``."""
    success = np.asarray(success)
    return 100.0 * success[:, -min(last, success.shape[1]):].mean(axis=1)


def thesis_values(path: str | Path | None = None) -> dict[tuple[int, int, int], float]:
    """``{(case, units, version): percent}``: Tables 5.2-5.4 from the thesis CSV (the copy shipped
    as ``somrl/data/thesis-ultimate-success-rates.csv`` by default; the last row of Table 5.2,
    misaligned in the text, taken as 92.82, 98.70, 73.80, 86.26, 91.38, 96.32)."""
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
                out[(int(row["case"]), int(row["units_per_dim"]), v)] = float(row[f"v{v}"])
    except (KeyError, TypeError, ValueError, csv.Error):
        out = {}
    if not out:
        raise ValueError(f"{path} is not a table of rates in {layout}")
    return out
